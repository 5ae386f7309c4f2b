"""The benchmark's scene: a Phong-shaded UV sphere of about N triangles, lit by a point light,
framed so that it spans 70 % of the image height (shared by the NumPy and the Blender runs)."""

import numpy as np

from ombrage.pipeline import scene as S
from ombrage.pipeline.meshes import primitives
from ombrage.pipeline.recipe import look_at

SIZES = {"10k": 102, "100k": 318, "1M": 1001}  # segments, rings = segments / 2: segments² − 2·segments triangles
RESOLUTIONS = [(640, 480), (1920, 1080)]
DISTANCE = 6.0


def fov_for(width, height):
    """Field of view across the larger side that makes the unit sphere span 70 % of the height."""
    half_height = np.tan(np.arcsin(1 / DISTANCE)) / 0.7
    return 2 * np.arctan(half_height * max(width, height) / height)


def benchmark_scene(size, width, height):
    seg = SIZES[size]
    camera = S.Camera(matrix=look_at(np.array([0.0, -DISTANCE, 0.0]), np.zeros(3), np.array([0.0, 0, 1])),
                      fov=fov_for(width, height))
    return S.Scene(render=S.RenderSettings(width, height), camera=camera, ambient=S.Ambient(intensity=0.1),
                   lights=[S.Light(position=np.array([3.0, -4.0, 3.0]))],
                   objects=[S.Object("sphere", primitives.uv_sphere(seg, seg // 2), shading="phong")])
