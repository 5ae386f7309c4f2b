"""Normals and centres of a mesh's facets and vertices, as the course and Blender define them.

Facet normals by Newell's method (the sum of the facet's triangle cross products); vertex normals
the normalized sum of the unit normals of the facets around each vertex (course §6.2); facet
centres the average of their vertices (the face position Blender interpolates).
"""

import numpy as np


def unit(v):
    """Vectors scaled to length 1 (zero vectors stay zero)."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def facet_normals(mesh):
    """Unit facet normals (F,) by Newell's method, F = number of facets."""
    p = mesh.positions[mesh.triangles]
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    n_facets = mesh.polygons.max() + 1 if len(mesh.polygons) else 0
    summed = np.stack([np.bincount(mesh.polygons, cross[:, k], n_facets) for k in range(3)], 1)
    return unit(summed)


def _facet_vertices(mesh):
    """Unique (facet, vertex) pairs (n, 2): each vertex of each facet once."""
    facets = np.repeat(mesh.polygons, 3)
    vertices = mesh.triangles.ravel()
    if np.array_equal(mesh.polygons, np.arange(len(mesh.polygons))):  # triangles only: all unique
        return np.stack([facets, vertices], 1)
    key = np.sort(facets * len(mesh.positions) + vertices)
    key = key[np.concatenate(([True], key[1:] != key[:-1]))]
    return np.stack([key // len(mesh.positions), key % len(mesh.positions)], 1)


def vertex_normals(mesh, facet_n):
    """Course §6.2: the normalized sum of the unit normals of the facets around each vertex."""
    fv = _facet_vertices(mesh)
    summed = np.stack([np.bincount(fv[:, 1], facet_n[fv[:, 0], k], len(mesh.positions)) for k in range(3)], 1)
    return unit(summed)


def facet_centroids(mesh):
    """Average of each facet's vertices (the face position Blender interpolates)."""
    fv = _facet_vertices(mesh)
    n = np.bincount(fv[:, 0])
    return np.stack([np.bincount(fv[:, 0], mesh.positions[fv[:, 1], k]) for k in range(3)], 1) / n[:, None]
