"""Rays against a few triangles, every ray against every triangle: the tracer's path for scenes of
at most DENSE triangles (`bvh.closest_hits`). In a box of large walls every ray that leaves a wall
starts inside several leaf boxes, and the packets' tests and rounds cost more than testing all the
triangles. Measured (131k rays, the Cornell box's walls cut into T triangles): rays leaving the
walls 0.124 against the hierarchy's 0.34 s at T = 32, 0.20 against 0.37 s at 62; rays from inside
the box 0.107 against 0.083 s at 32, 0.19 against 0.10 s at 62. Hence DENSE = 32.

Each triangle is its plane n·x = c (n = e1 × e2) and two affine maps of a point of that plane to
its barycentrics, u(x) = U·x + u₀ and v(x) = V·x + v₀ (x = v0 + u e1 + v e2), so that all the dot
products are matrix products: for a ray o + t d, t = (c − n·o) / n·d, u = U·o + t U·d + u₀, and
the same for v. The hits are Möller–Trumbore's (the same test |n·d| > EPSILON, u, v ≥ 0,
u + v ≤ 1), to rounding."""

from dataclasses import dataclass

import numpy as np

DENSE = 32  # triangles at most for the dense path (measured above)
TESTS = 1 << 16  # ray-triangle tests made together (temporaries in cache)


@dataclass
class Planes:
    """Every triangle's plane and barycentric maps, as one matrix: x ↦ x · maps + offsets gives
    (n·x − c, u(x), v(x)) for the T triangles, (3T,) in that order."""

    maps: np.ndarray  # (3, 3T)
    offsets: np.ndarray  # (3T,)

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
    return Planes(np.ascontiguousarray(maps.T), offsets)


def dense_hits(
    planes: Planes, origin: np.ndarray, direction: np.ndarray, t_min: np.ndarray, best: tuple, epsilon: float
) -> None:
    """Each ray's nearest hit in (t_min, best distance) written into best = (distance, triangle, u, v)."""
    T = planes.count
    step = max(1, TESTS // T)
    for s in range(0, len(origin), step):
        _block(planes, T, slice(s, s + step), origin, direction, t_min, best, epsilon)


def _block(planes, T, rays, origin, direction, t_min, best, epsilon):
    at = planes.offsets + origin[rays] @ planes.maps  # (k, 3T): n·o − c, u(o), v(o)
    along = direction[rays] @ planes.maps  # n·d, U·d, V·d
    facing = np.abs(along[:, :T]) > epsilon
    t = -at[:, :T] / np.where(facing, along[:, :T], 1.0)
    u = at[:, T : 2 * T] + t * along[:, T : 2 * T]
    v = at[:, 2 * T :] + t * along[:, 2 * T :]
    best_t, best_tri, best_u, best_v = (b[rays] for b in best)  # views: written in place
    hit = facing & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > t_min[rays, None]) & (t < best_t[:, None])
    t = np.where(hit, t, np.inf)
    nearest = np.argmin(t, axis=1)
    row = np.arange(len(t))
    found = np.isfinite(t[row, nearest])
    r, k = np.flatnonzero(found), nearest[found]
    best_t[r], best_tri[r], best_u[r], best_v[r] = t[r, k], k, u[r, k], v[r, k]
