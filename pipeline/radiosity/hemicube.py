"""Form factors by the hemicube (Cohen & Greenberg 1985), drawn with Ombrage's own rasterizer.

A half cube of side 2 stands on the shooting patch's centre, its top face at distance 1 along the
normal: the top face (R × R pixels) and four half side faces (R × R/2). Every element is drawn into
each face with the rasterizer (`raster.clip`, `raster.rasterize`: the same clipping, fill rule and
perspective depth as the images), the nearest element of each pixel kept (an item buffer), and each
pixel adds its delta form factor to that element:
  top face, pixel centre (x, y, 1):       ΔF = ΔA / (π (x² + y² + 1)²)
  side face, pixel centre (1, y, z):      ΔF = z ΔA / (π (y² + z² + 1)²),   ΔA = (2/R)².
The delta form factors are scaled to sum to 1 (their sum is 1 − O(1/R²)), so what a patch shoots is
exactly what its hemicube sees plus what leaves the scene: energy is conserved whatever R.
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..raster.clip import clip_triangles
from ..raster.rasterize import rasterize
from ..scene import Camera

# Per face: (horizontal axis, its sign), (vertical axis, its sign), (depth axis, its sign), full height;
# axes of the patch's frame (u, v, n).
FACES = (
    ((0, 1), (1, 1), (2, 1), True),
    ((1, 1), (2, 1), (0, 1), False),
    ((1, -1), (2, 1), (0, -1), False),
    ((0, -1), (2, 1), (1, 1), False),
    ((0, 1), (2, 1), (1, -1), False),
)


@lru_cache(maxsize=8)
def delta_form_factors(resolution: int) -> tuple[np.ndarray, ...]:
    """Per face, the delta form factor of each pixel (row 0 at the top), all five summing to 1."""
    r = resolution
    across = -1 + 2 * (np.arange(r) + 0.5) / r
    area = (2 / r) ** 2
    top_y = 1 - 2 * (np.arange(r) + 0.5) / r
    x, y = np.meshgrid(across, top_y)
    faces = [area / (np.pi * (x * x + y * y + 1) ** 2)]
    side_z = 1 - (np.arange(r // 2) + 0.5) / (r // 2)
    h, z = np.meshgrid(across, side_z)
    faces += [z * area / (np.pi * (h * h + z * z + 1) ** 2)] * 4
    total = sum(f.sum() for f in faces)
    return tuple((f / total).ravel() for f in faces)


def frame(normal: np.ndarray) -> np.ndarray:
    """Orthonormal frames (..., 3, 3) with columns (u, v, n), n the unit normals (..., 3)."""
    helper = np.where(np.abs(normal[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    u = np.cross(normal, helper)
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    return np.stack([u, np.cross(normal, u), normal], -1)


@dataclass
class HemicubeShooter:
    """Rows of form factors F(patch → element) by hemicubes of `resolution` over `corners` (N, 3, 3)."""

    corners: np.ndarray
    resolution: int
    near: float  # what lies nearer the patch's plane than this is not seen (its own plane's elements)
    far: float

    def row(self, centre: np.ndarray, normal: np.ndarray) -> np.ndarray:
        """F from a patch at `centre` facing `normal` to every element (N,): the share of the power it
        shoots that lands on each (on either side of it)."""
        local = (self.corners - centre) @ frame(normal)
        above = np.flatnonzero((local[..., 2] > self.near).any(1))
        local = local[above]
        camera = Camera(clip_start=self.near, clip_end=self.far)
        r = self.resolution
        F = np.zeros(len(self.corners))
        for ((ha, hs), (va, vs), (da, ds), full), weights in zip(FACES, delta_form_factors(r), strict=True):
            x, y, d = hs * local[..., ha], vs * local[..., va], ds * local[..., da]
            height = r if full else r // 2
            if not full:  # the half face spans the elevations 0 to 45°: y in [0, d] maps to [−d, d]
                y = 2 * y - d
            outside = (x > d).all(1) | (x < -d).all(1) | (y > d).all(1) | (y < -d).all(1) | (d < self.near).all(1)
            keep = np.flatnonzero(~outside)
            if not len(keep):
                continue
            clip = np.stack([x[keep], y[keep], d[keep], d[keep]], -1)
            clip, _, tri = clip_triangles(clip, camera, r, height)
            frags = rasterize(clip, r, height)
            if not len(frags.pixel):
                continue
            pixel, nearest = _item_buffer(frags, r * height)
            F += np.bincount(above[keep[tri[frags.tri[nearest]]]], weights[pixel], len(F))
        return F


def _item_buffer(frags, pixels):
    """(pixel, fragment) of the nearest fragment at each covered pixel, by pixel: a z-buffer, its
    ties (equal depths) going to the lowest triangle's fragment, whatever order fragments come in
    (a triangle covers a pixel once)."""
    depth = np.full(pixels, np.inf)
    np.minimum.at(depth, frags.pixel, frags.depth)
    front = np.flatnonzero(frags.depth == depth[frags.pixel])
    lowest = np.full(pixels, np.iinfo(np.int64).max)
    np.minimum.at(lowest, frags.pixel[front], frags.tri[front])
    won = front[frags.tri[front] == lowest[frags.pixel[front]]]
    nearest = np.full(pixels, -1)
    nearest[frags.pixel[won]] = won
    pixel = np.flatnonzero(nearest >= 0)
    return pixel, nearest[pixel]
