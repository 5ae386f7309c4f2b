"""Deferred shading (course §6): each shaded sample is lit once, per the object's shading mode.

flat: one evaluation per facet, at its centroid with its facet normal; gouraud: evaluations at
the triangle's corners, colours interpolated; phong: normals interpolated and renormalized, one
evaluation per sample. Samples are (triangle, barycentrics in that triangle).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import models
from ..meshes.normals import unit
from ..models import Terms
from ..ops import numpy_ops
from ..scene import SHADING_MODES, Scene, TextureMap
from ..texture import sample
from ..texture.maps import (
    MAPPED_COEFFICIENT,
    coverage,
    cube_face,
    equirect,
    modulated,
    with_environment,
    with_light_map,
)
from ..texture.sample import alpha_of, as_rgb, level_gradient, level_view, sample_level
from ..texture.texture import CubeMap
from .camera import view_vectors
from .geometry import Soup

FLAT, GOURAUD, PHONG = (SHADING_MODES.index(m) for m in ("flat", "gouraud", "phong"))
SAMPLES_PER_CHUNK = 1 << 16


@dataclass
class RayHits:
    """What ray-traced samples add (§10.2): V = −D of each ray, the sample's `surface` (P and N,
    N turned to the side the ray arrives on) and each light's RGB visibility (n, 3) from shadow
    rays. Such samples are lit where they are: with the facet normal on flat objects, the
    interpolated normal otherwise (a ray tracer has no vertices to light, so Gouraud shades as Phong)."""

    view: np.ndarray
    position: np.ndarray
    normal: np.ndarray
    visibility: list | None = None

    def take(self, index: np.ndarray) -> RayHits:
        vis = None if self.visibility is None else [v[index] for v in self.visibility]
        return RayHits(self.view[index], self.position[index], self.normal[index], vis)


def _illuminate(scene, material, terms, P, N, rays=None):
    V = view_vectors(scene.camera, P) if rays is None else rays.view
    I = models.illumination(
        numpy_ops,
        terms,
        material.law,
        material,
        scene.ambient.I_a,
        scene.lights,
        P,
        N,
        V,
        None if rays is None else rays.visibility,
    )
    return np.broadcast_to(I, P.shape)


def _shading_normal(soup, tri, bary, side):
    """The interpolated normal, renormalized (the facet's on flat objects), turned by `side` (±1) when given."""
    N = unit(np.einsum("ni,nik->nk", bary, soup.normals_of(tri)))
    if soup.facet_centroids is not None:  # some object is flat-shaded: its samples' facet normals
        flat = np.flatnonzero(soup.shading[tri] == FLAT)
        N[flat] = soup.facet_normals_of(tri[flat])
    return N if side is None else N * side[:, None]


def surface(
    soup: Soup, tri: np.ndarray, bary: np.ndarray, side: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """§6.3 / §7.2: the local model's P and N at samples, interpolated by their barycentrics (N
    renormalized; the facet's normal on flat objects, §6.1), N turned by `side` (±1) when given."""
    return np.einsum("ni,nik->nk", bary, soup.corners_of(tri)), _shading_normal(soup, tri, bary, side)


def _sample_surface(soup, tri, bary, rays):
    """P and N at the samples: `surface`'s, or the ray-traced samples' own (`RayHits`)."""
    return surface(soup, tri, bary) if rays is None else (rays.position, rays.normal)


def _lit_terms(scene, soup, m, terms, tri, bary, material=None, normal_map=None, dbary=None, bump_map=None, rays=None):
    """The terms `terms` of material entry m (or `material`, its values per sample) at the
    samples, per the object's shading mode (with a normal or bump map's tilt, in Phong shading)."""
    material, mode = material or soup.materials[m], soup.material_shading[m]
    if mode == PHONG or rays is not None:
        P, N = _sample_surface(soup, tri, bary, rays)
        if normal_map is not None:
            N = _mapped_normal(soup, normal_map, tri, bary, dbary, N)
        if bump_map is not None:
            N = _bumped_normal(soup, bump_map, tri, bary, dbary, N)
        return _illuminate(scene, material, terms, P, N, rays)
    # Flat and Gouraud light each triangle that is seen once, then spread the result.
    seen, index = np.unique(tri, return_inverse=True)
    if mode == FLAT:
        return _illuminate(scene, material, terms, soup.facet_centroids[seen], soup.facet_normals_of(seen))[index]
    corners = _illuminate(
        scene, material, terms, soup.corners_of(seen).reshape(-1, 3), soup.normals_of(seen).reshape(-1, 3)
    ).reshape(-1, 3, 3)
    return np.einsum("ni,nik->nk", bary, corners[index])


_MAP_OF_COEFFICIENT = {field: kind for kind, field in MAPPED_COEFFICIENT.items()}


def _map_of_term(term, maps):
    """The texture map that multiplies a term's coefficient (§9.2), or None."""
    if term == "ambient":
        diffuse = maps.get("diffuse")
        return "diffuse" if diffuse is not None and diffuse.modulate_ambient else None
    kind = _MAP_OF_COEFFICIENT[term]
    return kind if kind in maps else None


def _shade_material(scene, soup, m, tri, bary, dbary, rays=None):
    material = soup.materials[m]
    maps = material.textures
    terms = material.active_terms
    if not maps:
        return _lit_terms(scene, soup, m, terms, tri, bary, rays=rays)
    # Lighting is linear in e, p_a, p_d and p_s: the terms a map multiplies are lit apart (at
    # faces, vertices or pixels, per the shading mode) and multiplied by the map per pixel.
    groups = {}
    for term in ("emission", "ambient", "diffuse", "specular"):
        if getattr(terms, term):
            groups.setdefault(_map_of_term(term, maps), []).append(term)
    gloss = maps.get("gloss")
    if gloss is not None and soup.material_shading[m] == PHONG:  # §9.2 gloss: n·T, per pixel
        texel = texture_color(gloss, soup.corner_uvs(gloss)[tri], bary, dbary)
        material = dataclasses.replace(material, shininess=modulated(numpy_ops, "shininess", material.shininess, texel))
    color = np.zeros((len(tri), 3))
    for name, group in groups.items():
        only = Terms(**{t: t in group for t in Terms.__dataclass_fields__})
        part = _lit_terms(scene, soup, m, only, tri, bary, material, maps.get("normal"), dbary, maps.get("bump"), rays)
        if name is not None:  # lit with the unmapped coefficient, then multiplied by its map per pixel
            texel = texture_color(maps[name], soup.corner_uvs(maps[name])[tri], bary, dbary)
            part = modulated(numpy_ops, MAPPED_COEFFICIENT[name], part, texel)
        color += part
    if "environment" in maps and terms.specular:
        color = with_environment(numpy_ops, color, *_environment(scene, soup, m, tri, bary, dbary, rays))
    light = maps.get("light")
    if light is not None:  # precomputed light, multiplied or added
        baked = texture_color(light, soup.corner_uvs(light)[tri], bary, dbary)
        color = with_light_map(numpy_ops, color, *((baked, 0.0) if light.blend == "multiply" else (1.0, baked)))
    return color


def _mapped_normal(soup, normal_map, tri, bary, dbary, N):
    """§9.2 tangent-space normal map, as Blender's Normal Map node: c = 2·texel − 1 and
    N′ = normalize(c_x·T + c_y·B + c_z·N) with B = sign·(N × T), T the interpolated tangent."""
    c = 2.0 * texture_color(normal_map, soup.corner_uvs(normal_map)[tri], bary, dbary) - 1.0
    frame = np.einsum("ni,nik->nk", bary, soup.tangents[tri])
    T, sign = frame[:, :3], np.sign(frame[:, 3:])
    B = sign * np.cross(N, T)
    return unit(c[:, :1] * T + c[:, 1:2] * B + c[:, 2:3] * N)


def _bumped_normal(soup, bump_map, tri, bary, dbary, N):
    """§9.2 bump map (height h = mean RGB, LINEAR), as Blender's Bump node: with the pixel's
    footprint dP/dx, dP/dy, R_x = dP/dy × N, R_y = N × dP/dx, det = dP/dx · R_x and
    N′ = normalize(|det|·N − d·sign(det)·(∂h/∂x·R_x + ∂h/∂y·R_y)), d the map's strength; the
    result only depends on the surface gradient of h, whatever the footprint's axes."""
    corner_uv, corners = soup.corner_uvs(bump_map)[tri], soup.corners_of(tri)
    uv = np.einsum("ni,nik->nk", bary, corner_uv)
    slopes = level_gradient(bump_map.texture.levels[0], uv, bump_map.sampler)
    dh_du, dh_dv = (coverage(numpy_ops, as_rgb(g)) for g in slopes)
    duv_dx, duv_dy = (np.einsum("ni,nik->nk", d, corner_uv) for d in dbary)
    dP_dx, dP_dy = (np.einsum("ni,nik->nk", d, corners) for d in dbary)
    R_x, R_y = np.cross(dP_dy, N), np.cross(N, dP_dx)
    det = np.einsum("nk,nk->n", dP_dx, R_x)
    dh_dx = dh_du * duv_dx[:, 0] + dh_dv * duv_dx[:, 1]
    dh_dy = dh_du * duv_dy[:, 0] + dh_dv * duv_dy[:, 1]
    gradient = dh_dx[:, None] * R_x + dh_dy[:, None] * R_y
    return unit(np.abs(det)[:, None] * N - (bump_map.strength * np.sign(det))[:, None] * gradient)


def _environment(scene, soup, m, tri, bary, dbary, rays=None):
    """§9.3 environment reflection's (p_s, E(R)): the equirectangular or cube map in the mirror
    direction of V about the shading normal (`surface`: the facet's on flat objects), read on level 0."""
    material, maps = soup.materials[m], soup.materials[m].textures
    P, N = _sample_surface(soup, tri, bary, rays)
    R = models.reflect(numpy_ops, N, view_vectors(scene.camera, P) if rays is None else rays.view)
    env = maps["environment"]
    linear = env.sampler.mag_filter == "linear"
    if isinstance(env.texture, CubeMap):  # faces clamp at their edges, as OpenGL's cube maps do
        face, st = cube_face(R)
        sampler = dataclasses.replace(env.sampler, wrap_s="clamp_to_edge", wrap_t="clamp_to_edge")
        texel = np.zeros((len(R), env.texture.faces[0].pixels.shape[2]), np.float32)
        for f in np.unique(face):
            at = face == f
            texel[at] = sample_level(env.texture.faces[f].levels[0], st[at], linear, sampler)
    else:
        uv = np.stack(equirect(numpy_ops, (R[:, 0], R[:, 1], R[:, 2])), -1)
        texel = sample_level(env.texture.levels[0], uv, linear, env.sampler)
    specular = maps.get("specular")
    p_s = material.specular
    if specular is not None:
        specular_texel = texture_color(specular, soup.corner_uvs(specular)[tri], bary, dbary)
        p_s = modulated(numpy_ops, "specular", p_s, specular_texel)
    return p_s, as_rgb(texel)


def texture_color(
    texture_map: TextureMap, corner_uvs: np.ndarray, bary: np.ndarray, dbary: Sequence[np.ndarray]
) -> np.ndarray:
    """RGB of a texture map at samples with corner UVs (n, 3, 2), barycentrics and their derivatives."""
    uv = np.einsum("ni,nik->nk", bary, corner_uvs)
    duv = [np.einsum("ni,nik->nk", d, corner_uvs) for d in dbary]
    if texture_map.show_levels:
        return level_view(texture_map.texture, texture_map.sampler, *duv)
    value = sample(texture_map.texture, texture_map.sampler, uv, *duv)
    if texture_map.channel == "alpha":  # §9.2: the image's own alpha channel, as a grey value
        return np.repeat(alpha_of(value)[:, None], 3, 1)
    return as_rgb(value)


def shade(
    scene: Scene,
    soup: Soup,
    tri: np.ndarray,
    bary: np.ndarray,
    dbary: tuple[np.ndarray, np.ndarray] | None = None,
    rays: RayHits | None = None,
) -> np.ndarray:
    """Colours (n, 3) of samples on triangles `tri` at barycentrics `bary` (n, 3), whose
    derivatives along x and y `dbary` textured materials need; `rays` (RayHits) for ray-traced hits.
    SAMPLES_PER_CHUNK samples at a time: the temporaries of one chunk stay in cache, and its memory
    serves the next (each sample's colour is its own)."""
    chunks = [slice(s, s + SAMPLES_PER_CHUNK) for s in range(0, len(tri), SAMPLES_PER_CHUNK)]
    if len(chunks) <= 1:
        return _shade(scene, soup, tri, bary, dbary, rays)
    return np.concatenate(
        [
            _shade(
                scene,
                soup,
                tri[c],
                bary[c],
                None if dbary is None else tuple(d[c] for d in dbary),
                None if rays is None else rays.take(c),
            )
            for c in chunks
        ]
    )


def _shade(scene, soup, tri, bary, dbary, rays):
    material = soup.material[tri]
    if len(soup.materials) == 1:
        return _shade_material(scene, soup, 0, tri, bary, dbary, rays)
    color = np.empty((len(tri), 3))
    order = np.argsort(material, kind="stable")
    bounds = np.flatnonzero(np.diff(material[order])) + 1
    for group in np.split(order, bounds):
        if len(group):
            d = None if dbary is None else tuple(x[group] for x in dbary)
            color[group] = _shade_material(
                scene, soup, material[group[0]], tri[group], bary[group], d, None if rays is None else rays.take(group)
            )
    return color


def alphas(soup: Soup, tri: np.ndarray) -> np.ndarray:
    """Material alpha t of each sample's triangle."""
    return np.array([m.alpha for m in soup.materials] or [1.0])[soup.material[tri]]


def alpha_mapped(soup: Soup, tri: np.ndarray) -> np.ndarray:
    """Whether each sample's material has an alpha map."""
    return np.array(["alpha" in m.textures for m in soup.materials] or [False])[soup.material[tri]]


def fragment_coverage(soup: Soup, tri: np.ndarray, bary: np.ndarray, dbary: Sequence[np.ndarray]) -> np.ndarray:
    """The alpha maps' values at samples (all on alpha-mapped materials)."""
    out = np.empty(len(tri))
    material = soup.material[tri]
    for m in np.unique(material):
        at = material == m
        alpha_map = soup.materials[m].textures["alpha"]
        rgb = texture_color(alpha_map, soup.corner_uvs(alpha_map)[tri[at]], bary[at], tuple(d[at] for d in dbary))
        out[at] = coverage(numpy_ops, rgb)
    return out
