"""The radiosity solution seen from a camera: computed once per scene (it does not depend on the
view), drawn by the rasterizer with Gouraud interpolation of the irradiance at the elements'
vertices, times the reflectance ρ of each pixel (its diffuse map at full detail).

display "solution": B = E + ρ·H, everything the solver computed (direct light with shadows and
all interreflection); "combined", as the course puts the two models together: the local model
gives the direct light (its terms, without the ambient term the interreflection replaces) and the
radiosity solution the indirect, ρ·H_patches (the light from every patch: the emitters' and what
the surfaces reflect; the lights' direct part is the local model's).
"""

import dataclasses
import hashlib
from collections import OrderedDict

import numpy as np

from ..raster.geometry import Soup, build_soup
from ..raster.render import gbuffer
from ..raster.shade import shade, texture_color
from ..scene import Ambient, Mesh, Object, Scene
from .elements import Elements
from .nodal import corner_values
from .solve import Solution, solve

CACHE_SIZE = 2  # solutions kept: a scene seen from another camera (or again) is not solved again
_SOLVED = OrderedDict()


def solution_key(scene: Scene) -> str:
    """A key of what the solution depends on: geometry, materials' ρ and E, lights, settings."""
    h = hashlib.blake2b(digest_size=20)
    settings = dataclasses.replace(scene.radiosity, display="solution")
    h.update(repr(settings).encode())
    for light in scene.lights:
        h.update(repr(dataclasses.replace(light, halo=None)).encode())
    for obj in scene.objects:
        mesh = obj.mesh
        for array in (mesh.positions, mesh.triangles, mesh.material, obj.matrix, mesh.uvs, *mesh.uv_maps.values()):
            if array is not None:
                h.update(np.ascontiguousarray(array).tobytes())
        for m in obj.materials:
            h.update(repr((m.diffuse.tolist(), np.asarray(m.emission).tolist(), m.active_terms.emission)).encode())
            for kind in ("diffuse", "emission", "displacement"):
                if kind in m.textures:
                    t = m.textures[kind]
                    h.update(repr((kind, t.sampler, t.uv_map, t.strength)).encode())
                    h.update(np.ascontiguousarray(t.texture.pixels).tobytes())
    return h.hexdigest()


def solution_of(scene: Scene) -> Solution:
    """The radiosity solution of the scene, solved once for each scene content."""
    key = solution_key(scene)
    if key in _SOLVED:
        _SOLVED.move_to_end(key)
        return _SOLVED[key]
    solution = solve(scene, scene.radiosity)
    _SOLVED[key] = solution
    while len(_SOLVED) > CACHE_SIZE:
        _SOLVED.popitem(last=False)
    return solution


def display_scene(scene: Scene, elements: Elements) -> Scene:
    """The elements as one world-space mesh with the soup's materials (opaque, undisplaced), for the
    rasterizer to find which element each pixel sees."""
    materials = [
        dataclasses.replace(
            m, alpha=1.0, textures={k: v for k, v in m.textures.items() if k not in ("alpha", "displacement")}
        )
        for m in elements.soup.materials
    ]
    mesh = Mesh(elements.positions, elements.triangles, material=elements.soup.material[elements.origin])
    return dataclasses.replace(scene, objects=[Object("radiosity elements", mesh, materials=materials)])


def surface_values(
    soup: Soup, kind: str, tri: np.ndarray, bary: np.ndarray, dbary: tuple[np.ndarray, np.ndarray] | None
) -> np.ndarray:
    """p_d (kind "diffuse") or the emission e (n, 3) of samples, times the material's map of that kind."""
    out = np.zeros((len(tri), 3))
    entry = soup.material[tri]
    for m in np.unique(entry):
        at = np.flatnonzero(entry == m)
        material = soup.materials[m]
        base = material.diffuse if kind == "diffuse" else (material.emission if material.active_terms.emission else 0)
        value = np.broadcast_to(np.asarray(base, float), (len(at), 3))
        texture_map = material.textures.get(kind)
        if texture_map is not None:
            d = None if dbary is None else tuple(x[at] for x in dbary)
            value = value * texture_color(texture_map, soup.corner_uvs(texture_map)[tri[at]], bary[at], d)
        out[at] = value
    return out


def radiosity_samples(scene: Scene, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Premultiplied rgb (P, 3) and alpha (P,) of the scene's radiosity display at width × height samples."""
    solution = solution_of(scene)
    elements = solution.elements
    r = scene.render
    rgb = (
        np.zeros((width * height, 3))
        if r.transparent
        else np.tile(np.asarray(r.background, float), (width * height, 1))
    )
    alpha = np.zeros(width * height) if r.transparent else np.ones(width * height)
    if not len(elements.area):
        return rgb, alpha
    g = gbuffer(display_scene(scene, elements), width, height)
    seen = g.tri
    tri = elements.origin[seen]
    bary = np.einsum("ni,nik->nk", g.bary, elements.bary[seen])
    dbary = None if g.dbary is None else tuple(np.einsum("ni,nik->nk", d, elements.bary[seen]) for d in g.dbary)
    combined = scene.radiosity.display == "combined"
    irradiance = solution.patch_irradiance if combined else solution.irradiance
    H = np.einsum("ni,nik->nk", g.bary, corner_values(elements, irradiance)[seen])
    soup = build_soup(scene)
    reflected = surface_values(soup, "diffuse", tri, bary, dbary) * H
    if combined:  # the local model's direct light; the interreflection replaces its ambient term
        local = dataclasses.replace(scene, ambient=Ambient(scene.ambient.color, 0.0))
        color = shade(local, soup, tri, bary, dbary) + reflected
    else:
        color = surface_values(soup, "emission", tri, bary, dbary) + reflected
    rgb[g.hit], alpha[g.hit] = color, 1.0
    return rgb, alpha
