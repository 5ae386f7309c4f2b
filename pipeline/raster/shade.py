"""Deferred shading (course §6): each shaded sample is lit once, per the object's shading mode.

flat: one evaluation per facet, at its centroid with its facet normal; gouraud: evaluations at
the triangle's corners, colours interpolated; phong: normals interpolated and renormalized, one
evaluation per sample. Samples are (triangle, barycentrics in that triangle).
"""

import numpy as np

from .. import models
from ..ops import numpy_ops
from ..scene import SHADING_MODES
from .camera import view_vectors

FLAT, GOURAUD, PHONG = (SHADING_MODES.index(m) for m in ("flat", "gouraud", "phong"))


def _illuminate(scene, material, P, N):
    I = models.illumination(numpy_ops, material.active_terms, material.law, material,
                            scene.ambient.I_a, scene.lights, P, N, view_vectors(scene.camera, P))
    return np.broadcast_to(I, P.shape)


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def _shade_material(scene, soup, m, tri, bary):
    material, mode = soup.materials[m], soup.material_shading[m]
    if mode == PHONG:
        P = np.einsum("ni,nik->nk", bary, soup.positions[tri])
        N = _unit(np.einsum("ni,nik->nk", bary, soup.corner_normals[tri]))
        return _illuminate(scene, material, P, N)
    # Flat and Gouraud light each triangle that is seen once, then spread the result.
    seen, index = np.unique(tri, return_inverse=True)
    if mode == FLAT:
        return _illuminate(scene, material, soup.facet_centroids[seen], soup.facet_normals[seen])[index]
    corners = _illuminate(scene, material, soup.positions[seen].reshape(-1, 3),
                          soup.corner_normals[seen].reshape(-1, 3)).reshape(-1, 3, 3)
    return np.einsum("ni,nik->nk", bary, corners[index])


def shade(scene, soup, tri, bary):
    """Colours (n, 3) of samples on triangles `tri` at barycentrics `bary` (n, 3)."""
    material = soup.material[tri]
    if len(soup.materials) == 1:
        return _shade_material(scene, soup, 0, tri, bary)
    color = np.empty((len(tri), 3))
    order = np.argsort(material, kind="stable")
    bounds = np.flatnonzero(np.diff(material[order])) + 1
    for group in np.split(order, bounds):
        if len(group):
            color[group] = _shade_material(scene, soup, material[group[0]], tri[group], bary[group])
    return color


def alphas(soup, tri):
    """Material alpha t of each sample's triangle."""
    return np.array([m.alpha for m in soup.materials] or [1.0])[soup.material[tri]]
