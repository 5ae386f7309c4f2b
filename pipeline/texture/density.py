"""Texel density: how many texels of a texture one unit of surface carries, on average."""

import numpy as np


def texels_per_unit(positions, uvs, width, height):
    """√(Σ texel area / Σ surface area) over triangles with world corners (T, 3, 3) and UVs (T, 3, 2)."""
    p, q = np.asarray(positions, float), np.asarray(uvs, float)
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
    e1, e2 = q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]
    uv_area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]).sum()
    return float(np.sqrt(uv_area * width * height / area)) if area > 0 else 0.0
