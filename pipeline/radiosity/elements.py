"""The scene's surfaces as Lambertian patches and elements (Cohen, Greenberg, Immel & Brock 1986).

Every triangle of the scene is subdivided (`subdivide`) until no edge is longer than the patch size:
the patches, which shoot light; each patch again until no edge is longer than the element size: the
elements, which receive it and carry the solution. A patch's radiosity is the area-weighted mean of
its elements'. Surfaces are one-sided, as in the hemicube papers: an element receives and reflects
light on the side its triangle's winding faces (Blender's face orientation); its back is black.
Reflectance ρ = p_d per channel, times the mean of the diffuse map over the element where there is
one; emission E = the material's emission (times its emission map's mean), per channel.
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InputError
from ..meshes.normals import unit
from ..raster.geometry import build_soup
from ..scene import Radiosity, Scene
from ..texture.sample import as_rgb, sample_level
from .subdivide import subdivide

MAX_ELEMENTS = 400_000  # bounds the solver's memory (one form-factor row per patch over the elements)
MAX_PATCHES = 20_000
SAMPLES_PER_SIDE = 4  # a material's maps are averaged over SAMPLES_PER_SIDE² points of each element


class RadiosityError(InputError):
    """Radiosity settings that cannot be met for this scene; the message names the setting."""


@dataclass
class Elements:
    corners: np.ndarray  # (N, 3, 3) world positions
    triangles: np.ndarray  # (N, 3) vertex indices into `positions` (shared where neighbours meet)
    positions: np.ndarray  # (V, 3)
    normal: np.ndarray  # (N, 3) unit, the receiving side
    area: np.ndarray  # (N,)
    centroid: np.ndarray  # (N, 3)
    origin: np.ndarray  # (N,) the scene triangle (raster soup order) the element lies in
    bary: np.ndarray  # (N, 3, 3) its corners' barycentrics in that triangle
    patch: np.ndarray  # (N,) the patch it belongs to, ascending (each patch's elements are contiguous)
    reflectance: np.ndarray  # (N, 3) ρ
    emission: np.ndarray  # (N, 3) E
    patches: "Patches"
    soup: object  # the scene's triangle soup (raster.geometry), as the rasterizer sees it

    @cached_property
    def patch_starts(self) -> np.ndarray:
        return np.flatnonzero(np.r_[True, self.patch[1:] != self.patch[:-1]])

    def per_patch(self, values: np.ndarray) -> np.ndarray:
        """Per patch, the area-weighted mean (P, ...) of element values (N, ...) (every patch has
        elements)."""
        return self.per_patch_of(np.arange(len(self.area)), values)[1]

    def per_patch_of(self, at: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """`per_patch` of values (k, ...) at some elements `at` (k,) ascending, the others 0: the
        patches they lie in (m,) and the means there (m, ...)."""
        patch = self.patch[at]
        starts = np.flatnonzero(np.r_[len(at) > 0, patch[1:] != patch[:-1]])
        shape = (-1,) + (1,) * (np.ndim(values) - 1)
        sums = np.add.reduceat(values * self.area[at].reshape(shape), starts, axis=0) if len(at) else values
        patch = patch[starts]
        return patch, sums / np.maximum(self.patches.area[patch], 1e-300).reshape(shape)


@dataclass
class Patches:
    corners: np.ndarray  # (P, 3, 3)
    normal: np.ndarray  # (P, 3)
    area: np.ndarray  # (P,)
    centroid: np.ndarray  # (P, 3)


def _triangle_frames(corners, geometric):
    """(unit normal, area, centroid) of triangles, the normal on the side of `geometric` (the scene
    triangle's normal: a mirroring transform reverses the winding, not the side)."""
    cross = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    side = np.where(np.einsum("ij,ij->i", cross, geometric) < 0, -1.0, 1.0)
    return unit(cross) * side[:, None], 0.5 * np.linalg.norm(cross, axis=1), corners.mean(1)


def _topology(scene, soup):
    """World positions (V, 3) and triangles (T, 3) of every drawn object's mesh, in the soup's order,
    vertices shared within a mesh: the soup's corners welded back onto their mesh vertices."""
    triangles, offset = [], 0
    for obj in scene.objects:
        if len(obj.mesh.triangles):
            triangles.append(obj.mesh.triangles + offset)
            offset += len(obj.mesh.positions)
    triangles = np.concatenate(triangles) if triangles else np.zeros((0, 3), np.int64)
    positions = np.zeros((offset, 3))
    positions[triangles.ravel()] = soup.positions.reshape(-1, 3)
    return positions, triangles


def sample_bary(n: int) -> np.ndarray:
    """Barycentrics (n², 3) of the centroids of a triangle cut into n² equal triangles."""
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    up = (i + j) < n
    lower = np.stack([(i + 1 / 3), (j + 1 / 3)], -1)[up]
    upper = np.stack([(i + 2 / 3), (j + 2 / 3)], -1)[(i + j) < n - 1]
    ab = np.concatenate([lower, upper]) / n
    return np.concatenate([ab, 1 - ab.sum(1, keepdims=True)], 1)


def _map_mean(texture_map, corner_uvs, bary):
    """Mean RGB of a texture map over elements whose corners have barycentrics `bary` (n, 3, 3) in
    triangles with UVs `corner_uvs` (n, 3, 2): level 0, the map's magnification filter."""
    points = np.einsum("sk,nkj->nsj", sample_bary(SAMPLES_PER_SIDE), bary)
    uv = np.einsum("nsj,njc->nsc", points, corner_uvs).reshape(-1, 2)
    texels = sample_level(
        texture_map.texture.levels[0], uv, texture_map.sampler.mag_filter == "linear", texture_map.sampler
    )
    return as_rgb(texels).reshape(len(bary), -1, 3).mean(1)


def _materials(soup, origin, bary):
    """(ρ, E) per element (n, 3) from the soup's materials and their diffuse and emission maps."""
    reflectance, emission = np.zeros((len(origin), 3)), np.zeros((len(origin), 3))
    entry = soup.material[origin]
    for m in np.unique(entry):
        at = np.flatnonzero(entry == m)
        material = soup.materials[m]
        values = {
            "diffuse": np.broadcast_to(material.diffuse, (len(at), 3)).astype(float),
            "emission": np.broadcast_to(
                material.emission if material.active_terms.emission else 0.0, (len(at), 3)
            ).astype(float),
        }
        for kind in values:
            texture_map = material.textures.get(kind)
            if texture_map is not None:
                values[kind] = values[kind] * _map_mean(texture_map, soup.corner_uvs(texture_map)[origin[at]], bary[at])
        reflectance[at], emission[at] = values["diffuse"], values["emission"]
    return reflectance, emission


PATCHES_ACROSS = 8  # the default patch size: the scene's bounding-box diagonal over this
ELEMENTS_ACROSS_PATCH = 4  # the default element size: the patch size over this


def extent(corners: ArrayLike) -> float:
    """The diagonal of the bounding box of points (..., 3) (1 for none)."""
    points = np.asarray(corners).reshape(-1, 3)
    return float(np.linalg.norm(points.max(0) - points.min(0))) if len(points) else 1.0


def sizes(settings: Radiosity, diagonal: float) -> tuple[float, float]:
    """(patch size, element size) of the settings, their defaults from the scene's diagonal. With
    stochastic form factors every element shoots (a patch of many elements would cast its rays from
    parts the elements' light does not come from): the patches are the elements."""
    patch = settings.patch_size or diagonal / PATCHES_ACROSS
    element = settings.element_size or patch / ELEMENTS_ACROSS_PATCH
    return (element, element) if settings.form_factors == "stochastic" else (patch, element)


def _size_source(settings: Radiosity, patches: bool) -> tuple[str, str]:
    """The setting the patch (`patches`) or element size comes from, and how it was derived from
    others ('' when given): with stochastic form factors the patches are the elements."""
    if patches and settings.form_factors != "stochastic":
        return "patch_size", "" if settings.patch_size else f"the scene's diagonal / {PATCHES_ACROSS}"
    patch = f"the patch size {settings.patch_size:g}" if settings.patch_size else "the default patch size"
    derived = "" if settings.element_size else f"{patch} / {ELEMENTS_ACROSS_PATCH}"
    if patches:
        derived = "; ".join(filter(None, [derived, "stochastic form factors: every element is a patch"]))
    return "element_size", derived


def _too_fine(source: tuple[str, str], size: float, cuts: str) -> RadiosityError:
    """The error for a size (`_size_source`'s setting and derivation) that `cuts` the scene too finely."""
    setting, derived = source
    named = f"{size:g} ({derived})" if derived else f"{size:g}"
    larger = setting.replace("_", " ")
    return RadiosityError(f"radiosity.{setting}: {named} cuts the scene{cuts}: give a larger {larger}")


def _check_count(corners, size, limit, source):
    """Refuse a size that must cut the surface into more than `limit` triangles: one whose edges
    are at most `size` long covers at most √3/4 size² (equilateral). `source`: `_size_source`'s."""
    cross = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    least = 0.5 * np.linalg.norm(cross, axis=1).sum() / (np.sqrt(3) / 4 * size * size)
    if least > limit:
        raise _too_fine(source, size, f"'s surface into more than {least:,.0f} triangles (at most {limit:,})")


def scene_elements(scene: Scene, settings: Radiosity) -> Elements:
    """The scene's patches and elements at the settings' sizes (edge lengths, world units)."""
    soup = build_soup(scene, facing=False)
    positions, triangles = _topology(scene, soup)
    patch_size, element_size = sizes(settings, extent(soup.positions))
    patch_source, element_source = _size_source(settings, True), _size_source(settings, False)
    _check_count(soup.positions, element_size, MAX_ELEMENTS, element_source)
    _check_count(soup.positions, patch_size, MAX_PATCHES, patch_source)
    emitting = np.array(
        [np.any(np.asarray(m.emission) > 0) and m.active_terms.emission for m in soup.materials] or [False]
    )[soup.material]
    try:  # emitters are shot element by element: their light is the one that shows the approximations most
        patch_mesh = subdivide(positions, triangles, np.where(emitting, element_size, patch_size), MAX_PATCHES)
    except ValueError as e:
        raise _too_fine(patch_source, patch_size, f" into {e} (at most {MAX_PATCHES:,} patches)") from None
    try:
        fine = subdivide(patch_mesh.positions, patch_mesh.triangles, element_size, MAX_ELEMENTS)
    except ValueError as e:
        raise _too_fine(element_source, element_size, f" into {e} (at most {MAX_ELEMENTS:,} elements)") from None
    by_patch = np.argsort(fine.origin, kind="stable")  # each patch's elements side by side
    patch, triangles = fine.origin[by_patch], fine.triangles[by_patch]
    # an element's corners in its scene triangle: through its patch's corners
    bary = np.einsum("nij,njk->nik", fine.bary[by_patch], patch_mesh.bary[patch])
    origin = patch_mesh.origin[patch]
    corners = fine.positions[triangles]
    normal, area, centroid = _triangle_frames(corners, soup.geometric_of(origin))
    patch_corners = patch_mesh.positions[patch_mesh.triangles]
    patches = Patches(patch_corners, *_triangle_frames(patch_corners, soup.geometric_of(patch_mesh.origin)))
    reflectance, emission = _materials(soup, origin, bary)
    return Elements(
        corners,
        triangles,
        fine.positions,
        normal,
        area,
        centroid,
        origin,
        bary,
        patch,
        reflectance,
        emission,
        patches,
        soup,
    )
