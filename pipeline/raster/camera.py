"""Blender's camera conventions: world -> clip space, and the view ray through each pixel.

Clip coordinates are (x, y, d, w): x/w and y/w in [−1, 1] span the image, d is the depth along the
camera's −Z and w the perspective divisor (w = d for perspective, 1 for orthographic).
"""

import numpy as np

from .. import models
from ..ops import numpy_ops
from ..scene import Camera


def frustum(camera: Camera, width: int, height: int) -> tuple[float, float, float, float]:
    """(sx, sy, cx, cy): half-extents of the image at unit depth (or in units, orthographic) and
    the centre offset from the shift; the field of view spans the larger side (sensor fit Auto)."""
    larger = max(width, height)
    s = np.tan(camera.fov / 2) if camera.projection == "perspective" else camera.ortho_scale / 2
    return s * width / larger, s * height / larger, 2 * s * camera.shift[0], 2 * s * camera.shift[1]


def to_camera(camera: Camera, points: np.ndarray) -> np.ndarray:
    world_to_camera = np.linalg.inv(camera.matrix)
    return points @ world_to_camera[:3, :3].T + world_to_camera[:3, 3]


def to_clip(camera: Camera, width: int, height: int, points: np.ndarray) -> np.ndarray:
    """(N, 4) clip coordinates of world points, stored coordinate by coordinate (each column
    contiguous: the rasterizer gathers them one at a time, and np.take copies a strided source)."""
    sx, sy, cx, cy = frustum(camera, width, height)
    v = to_camera(camera, points)
    d = -v[:, 2]
    w = d if camera.projection == "perspective" else np.ones_like(d)
    return np.stack([(v[:, 0] - cx * w) / sx, (v[:, 1] - cy * w) / sy, d, w]).T


def view_vectors(camera: Camera, points: np.ndarray) -> np.ndarray:
    """V: unit vectors from world points towards the viewer."""
    orthographic = float(camera.projection == "orthographic")
    V = models.view_vector(numpy_ops, camera.position, camera.matrix[:3, 2], orthographic, points)
    return np.broadcast_to(V, np.shape(points))


def pixel_rays(
    camera: Camera, width: int, height: int, pixels: np.ndarray, offset: tuple[float, float] = (0.0, 0.0)
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World-space origin, unit direction and depth-to-distance factor of the rays through the
    centres of flat pixel indices `pixels` (row 0 at the top of the image), moved by `offset` pixels."""
    origin, direction = _rays(camera, width, height, pixels, offset)
    per_depth = _length(direction)
    return origin, direction / per_depth[:, None], per_depth


def distance_per_depth(camera: Camera, width: int, height: int, pixels: np.ndarray) -> np.ndarray:
    """The depth-to-distance factor of `pixel_rays`, alone."""
    return _length(_rays(camera, width, height, pixels, (0.0, 0.0))[1])


def _length(v):
    """Lengths of (n, 3) vectors, the squares summed in order as np.linalg.norm does."""
    return np.sqrt((v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1]) + v[:, 2] * v[:, 2])


def _rays(camera, width, height, pixels, offset):
    """Origins and directions (one unit of depth long) of the rays through pixel centres."""
    sx, sy, cx, cy = frustum(camera, width, height)
    x = 2 * (pixels % width + 0.5 + offset[0]) / width - 1
    y = 1 - 2 * (pixels // width + 0.5 + offset[1]) / height
    m = camera.matrix[:3, :3]
    if camera.projection == "perspective":
        local = np.stack([cx + x * sx, cy + y * sy, -np.ones_like(x)], 1)
        return np.broadcast_to(camera.position, local.shape), local @ m.T
    local = np.stack([cx + x * sx, cy + y * sy, np.zeros_like(x)], 1)
    return local @ m.T + camera.position, np.broadcast_to(-m[:, 2], local.shape)
