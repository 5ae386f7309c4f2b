"""Rays against a few triangles, every ray against every triangle: the tracer's path for scenes of
at most DENSE triangles (`bvh.closest_hits`). In a box of large walls every ray that leaves a wall
starts inside several leaf boxes, and the packets' tests and rounds cost more than testing all the
triangles. `benchmarks/dense.py` (the Cornell box's walls cut into T triangles, 262k rays, one run,
2026-12-15 13:31): the hierarchy's time over this path's 2.29× for rays leaving the walls and
1.56× for rays from inside the room at T = 32, 1.32× and 1.27× at 62, 0.83× and 0.71× at 118.
Hence DENSE = 64.

Each triangle is its plane n·x = c (n = e1 × e2) and two affine maps of a point of that plane to
its barycentrics, u(x) = U·x + u₀ and v(x) = V·x + v₀ (x = v0 + u e1 + v e2), so that all the dot
products are matrix products: for a ray o + t d, t = (c − n·o) / n·d, u = U·o + t U·d + u₀, and
the same for v. These find the candidates, with a margin of SLACK on the barycentrics and on the
distance range (far beyond their rounding), and so does every ray within SLACK of parallel to a
triangle's plane (where t and the barycentrics lose their precision); Möller–Trumbore (`exact`,
the hierarchy's own test) decides among them. The hits are the exact nearest Möller–Trumbore
hits, as the hierarchy's: the same distances; on an exact tie (a ray through an edge two
triangles share) the lower triangle index, where the hierarchy takes the one it reached first."""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

DENSE = 64  # triangles at most for the dense path (measured above)
TESTS = 1 << 16  # ray-triangle tests made together (temporaries in cache)
SLACK = 1e-6  # the candidates' margin: on barycentrics, and on the range's ends relative to 1 + |end|

Exact = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass
class Planes:
    """Every triangle's plane and barycentric maps, as one matrix: x ↦ x · maps + offsets gives
    (n·x − c, u(x), v(x)) for the T triangles, (3T,) in that order."""

    maps: np.ndarray  # (3, 3T)
    offsets: np.ndarray  # (3T,)
    normal_length: np.ndarray  # (T,) |n|

    @property
    def count(self) -> int:
        return len(self.offsets) // 3


def triangle_planes(v0: np.ndarray, e1: np.ndarray, e2: np.ndarray) -> Planes:
    """The Planes of triangles with first corners v0 and edges e1, e2 (T, 3) each."""
    n = np.cross(e1, e2)
    square = np.maximum(np.einsum("ij,ij->i", n, n), 1e-300)[:, None]  # degenerate: never hit (n·d = 0)
    U, V = np.cross(e2, n) / square, np.cross(n, e1) / square
    maps = np.concatenate([n, U, V])
    offsets = -np.einsum("ij,ij->i", maps, np.tile(v0, (3, 1)))
    return Planes(np.ascontiguousarray(maps.T), offsets, np.sqrt(square[:, 0]))


def dense_hits(
    planes: Planes,
    exact: Exact,
    origin: np.ndarray,
    direction: np.ndarray,
    t_min: np.ndarray,
    best: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
) -> None:
    """Each ray's nearest hit in (t_min, best distance) written into best = (distance, triangle, u, v);
    `exact(triangles, origins, directions)` is Möller–Trumbore's (distance, u, v), inf on a miss."""
    step = max(1, TESTS // planes.count)
    for s in range(0, len(origin), step):
        _block(planes, exact, slice(s, min(s + step, len(origin))), origin, direction, t_min, best)


def _candidates(planes, origin, direction, t_min, t_max):
    """(ray, triangle) pairs (by ray) whose planes' hit lies in the triangle and the range, to
    SLACK, or that run within SLACK of parallel to the plane."""
    T = planes.count
    at = planes.offsets + origin @ planes.maps  # (k, 3T): n·o − c, u(o), v(o)
    along = direction @ planes.maps  # n·d, U·d, V·d
    with np.errstate(divide="ignore", invalid="ignore"):  # parallel: inf or NaN, never a candidate
        t = -at[:, :T] / along[:, :T]
        u = at[:, T : 2 * T] + t * along[:, T : 2 * T]
        v = at[:, 2 * T :] + t * along[:, 2 * T :]
        inside = (u >= -SLACK) & (v >= -SLACK) & (u + v <= 1 + SLACK)
    lo, hi = t_min - SLACK * (1 + np.abs(t_min)), t_max + SLACK * (1 + np.abs(t_max))
    grazing = np.abs(along[:, :T]) <= SLACK * np.linalg.norm(direction, axis=1)[:, None] * planes.normal_length
    return np.nonzero((inside & (t > lo[:, None]) & (t < hi[:, None])) | grazing)


def _block(planes, exact, rays, origin, direction, t_min, best):
    """The rays of the slice `rays`: their candidates decided by Möller–Trumbore, the nearest kept."""
    ray, tri = _candidates(planes, origin[rays], direction[rays], t_min[rays], best[0][rays])
    if not len(ray):
        return
    r = rays.start + ray
    t, u, v = exact(tri, origin[r], direction[r])
    t[~((t > t_min[r]) & (t < best[0][r]))] = np.inf
    new_ray = np.r_[True, r[1:] != r[:-1]]  # the pairs come by ray
    nearest = np.minimum.reduceat(t, np.flatnonzero(new_ray))[np.cumsum(new_ray) - 1]
    won = np.flatnonzero((t == nearest) & np.isfinite(t))
    first = np.ones(len(won), bool)
    first[1:] = r[won][1:] != r[won][:-1]  # a tie: the first triangle
    won = won[first]
    for b, value in zip(best, (t, tri, u, v), strict=True):
        b[r[won]] = value[won]
