"""Form factors by rays (Wallace, Elmquist & Haines 1989): exact where nothing is in the way, with
visibility by shadow rays through the scene's bounding-volume hierarchy.

The form factor from a receiving element's centre to a shooting patch is the differential-area-to-
polygon form factor (`contour`), times the share of `samples` shadow rays from the centre to points
spread over the patch that reach it. Reciprocity gives what shooting needs:
F(patch → element) = F(element → patch) · A_element / A_patch.
"""

from dataclasses import dataclass

import numpy as np

from ..raytrace.bvh import build, closest_hits
from .contour import element_to_triangle

BATCH_RAYS = 1 << 18  # rays traced per call of the tracer (bounds the temporaries)


def triangle_points(corners: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Uniform points (..., 3) of triangles (..., 3, 3) from points of the unit square (..., 2), the
    leading axes broadcast against each other."""
    a, b = u[..., 0], u[..., 1]
    flip = a + b > 1
    a, b = np.where(flip, 1 - a, a)[..., None], np.where(flip, 1 - b, b)[..., None]
    v0 = corners[..., 0, :]
    return v0 + a * (corners[..., 1, :] - v0) + b * (corners[..., 2, :] - v0)


@dataclass
class RayShooter:
    """Rows of form factors F(patch → element) from element centres to patches, with `samples`
    shadow rays per pair through the hierarchy of the scene's triangles `blockers` (T, 3, 3)."""

    centroid: np.ndarray  # (N, 3) element centres
    normal: np.ndarray  # (N, 3)
    area: np.ndarray  # (N,)
    blockers: np.ndarray
    samples: int
    offset: float  # rays start this far off their surface
    seed: int = 0

    def __post_init__(self):
        self.bvh = build(self.blockers)
        self.rng = np.random.default_rng(self.seed)

    def row(self, corners: np.ndarray, normal: np.ndarray, area: float) -> np.ndarray:
        """F from the patch `corners` (3, 3) facing `normal` with `area` to every element (N,)."""
        centre = corners.mean(0)
        to_patch = centre - self.centroid
        facing = (np.einsum("ij,ij->i", to_patch, self.normal) > 0) & (to_patch @ normal < 0)
        at = np.flatnonzero(facing)
        P, N = self.centroid[at], self.normal[at]
        F = element_to_triangle(P, N, np.broadcast_to(corners, (len(at), 3, 3)))
        F *= self._visible(P + self.offset * N, corners)
        row = np.zeros(len(self.centroid))
        row[at] = F * self.area[at] / area
        return row

    def _visible(self, origins, corners):
        """Share of `samples` rays from each origin to points spread over the triangle that reach it."""
        n = len(origins)
        if not n:
            return np.zeros(0)
        # the samples' rays traced together, up to BATCH_RAYS at a time (the same draws as one
        # sample after another)
        seen = []
        step = max(1, BATCH_RAYS // n)
        for first in range(0, self.samples, step):
            count = min(step, self.samples - first)
            u = self.rng.random((count, 2, n)).transpose(0, 2, 1).reshape(-1, 2)
            target = triangle_points(corners, u)
            start = np.tile(origins, (count, 1))
            ray = target - start
            distance = np.linalg.norm(ray, axis=1)
            direction = ray / distance[:, None]
            _, hit, _, _ = closest_hits(
                self.bvh, start, direction, np.zeros(len(u)), distance * (1 - 1e-6) - self.offset, any_hit=True
            )
            seen.append((hit < 0).reshape(count, n))
        return np.concatenate(seen).mean(0)
