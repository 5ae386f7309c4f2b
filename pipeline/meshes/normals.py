"""Normals and centres of a mesh's facets and vertices, as the course and Blender define them.

Facet normals by Newell's method (the sum of the facet's triangle cross products); vertex normals
the normalized sum of the unit normals of the facets around each vertex (course §6.2); facet
centres the average of their vertices (the face position Blender interpolates).
"""

import numpy as np

from ..scene import Mesh


def unit(v: np.ndarray) -> np.ndarray:
    """Vectors scaled to length 1 (zero vectors stay zero). The squares are summed component by
    component, in order, as np.linalg.norm sums them, without its slow reduction along a short axis."""
    squares = v * v
    total = squares[..., 0]
    for k in range(1, v.shape[-1]):
        total = total + squares[..., k]
    length = np.sqrt(total)
    with np.errstate(divide="ignore", invalid="ignore"):
        scaled = v / length[..., None]
    scaled[length == 0] = 0.0
    return scaled


def triangle_cross(positions: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(T, 3) cross products (p1 − p0) × (p2 − p0) of triangles (T, 3) over positions (V, 3),
    component by component (as np.cross computes them, on contiguous arrays)."""
    coords, corners = np.ascontiguousarray(positions.T), np.ascontiguousarray(triangles.T)
    corner = [[np.take(coords[k], corners[c]) for k in range(3)] for c in range(3)]
    a = [corner[1][k] - corner[0][k] for k in range(3)]
    b = [corner[2][k] - corner[0][k] for k in range(3)]
    return np.stack([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]], 1)


def facet_normals(mesh: Mesh) -> np.ndarray:
    """Unit facet normals (F,) by Newell's method, F = number of facets."""
    cross = triangle_cross(mesh.positions, mesh.triangles)
    if _one_triangle_per_facet(mesh):
        return unit(cross)
    n_facets = mesh.polygons.max() + 1 if len(mesh.polygons) else 0
    summed = np.stack([np.bincount(mesh.polygons, cross[:, k], n_facets) for k in range(3)], 1)
    return unit(summed)


def _one_triangle_per_facet(mesh):
    return np.array_equal(mesh.polygons, np.arange(len(mesh.polygons)))


def _facet_vertices(mesh):
    """Unique (facet, vertex) pairs as two arrays: each vertex of each facet once, by facet."""
    facets = np.repeat(mesh.polygons, 3)
    vertices = mesh.triangles.ravel()
    if _one_triangle_per_facet(mesh):  # triangles only: all unique
        return facets, vertices
    if _facets_of_at_most_two_triangles(mesh):
        first = _first_in_facet(mesh).ravel()
        return facets[first], vertices[first]
    key = np.sort(facets * len(mesh.positions) + vertices)
    key = key[np.concatenate(([True], key[1:] != key[:-1]))]
    return key // len(mesh.positions), key % len(mesh.positions)


def _facets_of_at_most_two_triangles(mesh):
    """Whether each facet's triangles are one or two consecutive ones, facets in increasing order."""
    step = np.diff(mesh.polygons)
    if len(step) and (step < 0).any():
        return False
    return not len(step) or not ((step[1:] == 0) & (step[:-1] == 0)).any()


def _first_in_facet(mesh):
    """(T, 3): whether each corner's vertex is met there first in its facet (triangles of at most
    two per facet, consecutive): not earlier in its triangle, nor in the facet's other triangle."""
    c = [np.ascontiguousarray(column) for column in mesh.triangles.T]  # whole-array compares, corner by corner
    first = np.ones(mesh.triangles.shape, bool)
    first[:, 1] = c[1] != c[0]
    first[:, 2] = (c[2] != c[0]) & (c[2] != c[1])
    second = np.flatnonzero(mesh.polygons[1:] == mesh.polygons[:-1]) + 1  # a facet's second triangle
    before = [np.take(column, second - 1) for column in c]
    for k in range(3):
        vertex = np.take(c[k], second)
        first[second, k] &= (vertex != before[0]) & (vertex != before[1]) & (vertex != before[2])
    return first


def vertex_normals(mesh: Mesh, facet_n: np.ndarray) -> np.ndarray:
    """Course §6.2: the normalized sum of the unit normals of the facets around each vertex."""
    facets, vertices = _facet_vertices(mesh)
    summed = np.stack(
        [
            np.bincount(vertices, np.take(np.ascontiguousarray(facet_n[:, k]), facets), len(mesh.positions))
            for k in range(3)
        ],
        1,
    )
    return unit(summed)


def facet_centroids(mesh: Mesh) -> np.ndarray:
    """Average of each facet's vertices (the face position Blender interpolates)."""
    facets, vertices = _facet_vertices(mesh)
    n = np.bincount(facets)
    return np.stack([np.bincount(facets, mesh.positions[vertices, k]) for k in range(3)], 1) / n[:, None]
