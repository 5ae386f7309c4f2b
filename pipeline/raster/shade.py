"""Deferred shading (course §6): each shaded sample is lit once, per the object's shading mode.

flat: one evaluation per facet, at its centroid with its facet normal; gouraud: evaluations at
the triangle's corners, colours interpolated; phong: normals interpolated and renormalized, one
evaluation per sample. Samples are (triangle, barycentrics in that triangle).
"""

import numpy as np

from .. import models
from ..ops import numpy_ops
from ..models import Terms
from ..scene import SHADING_MODES
from ..texture import sample
from .camera import view_vectors

FLAT, GOURAUD, PHONG = (SHADING_MODES.index(m) for m in ("flat", "gouraud", "phong"))


def _illuminate(scene, material, terms, P, N):
    I = models.illumination(numpy_ops, terms, material.law, material,
                            scene.ambient.I_a, scene.lights, P, N, view_vectors(scene.camera, P))
    return np.broadcast_to(I, P.shape)


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def _lit(scene, soup, m, terms, tri, bary):
    """The terms `terms` of material entry m at the samples, per the object's shading mode."""
    material, mode = soup.materials[m], soup.material_shading[m]
    if mode == PHONG:
        P = np.einsum("ni,nik->nk", bary, soup.positions[tri])
        N = _unit(np.einsum("ni,nik->nk", bary, soup.corner_normals[tri]))
        return _illuminate(scene, material, terms, P, N)
    # Flat and Gouraud light each triangle that is seen once, then spread the result.
    seen, index = np.unique(tri, return_inverse=True)
    if mode == FLAT:
        return _illuminate(scene, material, terms, soup.facet_centroids[seen], soup.facet_normals[seen])[index]
    corners = _illuminate(scene, material, terms, soup.positions[seen].reshape(-1, 3),
                          soup.corner_normals[seen].reshape(-1, 3)).reshape(-1, 3, 3)
    return np.einsum("ni,nik->nk", bary, corners[index])


def _split(terms, modulate_ambient):
    """The terms a diffuse map multiplies (diffuse, and ambient unless told otherwise) and the rest."""
    ambient_in = terms.ambient and modulate_ambient
    return (Terms(emission=False, ambient=ambient_in, diffuse=terms.diffuse, specular=False),
            Terms(emission=terms.emission, ambient=terms.ambient and not ambient_in, diffuse=False,
                  specular=terms.specular))


def _shade_material(scene, soup, m, tri, bary, dbary):
    material = soup.materials[m]
    diffuse_map = material.textures.get("diffuse")
    if diffuse_map is None:
        return _lit(scene, soup, m, material.active_terms, tri, bary)
    # §9.2: the texture replaces p_d (and p_a) by p_d·T. Lighting is linear in them, so flat and
    # Gouraud shading light the two parts at faces / vertices and multiply by T per pixel.
    T = texture_color(diffuse_map, soup.uvs[tri], bary, dbary)
    modulated, rest = _split(material.active_terms, diffuse_map.modulate_ambient)
    return T * _lit(scene, soup, m, modulated, tri, bary) + _lit(scene, soup, m, rest, tri, bary)


def texture_color(texture_map, corner_uvs, bary, dbary):
    """RGB of a texture map at samples with corner UVs (n, 3, 2), barycentrics and their derivatives."""
    uv = np.einsum("ni,nik->nk", bary, corner_uvs)
    duv = [np.einsum("ni,nik->nk", d, corner_uvs) for d in dbary]
    value = sample(texture_map.texture, texture_map.sampler, uv, *duv)
    return np.broadcast_to(value[:, :3] if value.shape[1] >= 3 else value[:, :1], (len(uv), 3))


def shade(scene, soup, tri, bary, dbary=None):
    """Colours (n, 3) of samples on triangles `tri` at barycentrics `bary` (n, 3), whose
    derivatives along x and y `dbary` textured materials need."""
    material = soup.material[tri]
    if len(soup.materials) == 1:
        return _shade_material(scene, soup, 0, tri, bary, dbary)
    color = np.empty((len(tri), 3))
    order = np.argsort(material, kind="stable")
    bounds = np.flatnonzero(np.diff(material[order])) + 1
    for group in np.split(order, bounds):
        if len(group):
            d = None if dbary is None else tuple(x[group] for x in dbary)
            color[group] = _shade_material(scene, soup, material[group[0]], tri[group], bary[group], d)
    return color


def alphas(soup, tri):
    """Material alpha t of each sample's triangle."""
    return np.array([m.alpha for m in soup.materials] or [1.0])[soup.material[tri]]
