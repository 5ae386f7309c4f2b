"""How much a UV map distorts the surface (course §9.4's concern with mapping functions).

- Blender's UV stretch overlay: area stretch per face 1 − min(r, 1/r), r = (A_uv/A) / (ΣA_uv/ΣA);
  angle stretch per corner |θ_uv − θ|/π. 0 is undistorted.
- Sander et al. (2001) texture stretch of the map UV → surface, per triangle from the singular
  values Γ ≥ γ of its Jacobian: L2 = √((Γ² + γ²)/2), L∞ = Γ; over the mesh L2 = √(Σ L2²·A / ΣA) and
  L∞ = max Γ, both scaled by √(ΣA_uv/ΣA) so that an isometry up to scale gives exactly 1.
"""

from dataclasses import dataclass

import numpy as np


@dataclass
class Distortion:
    area: float  # mean area stretch, weighted by surface area
    angle: float  # mean angle stretch over corners
    l2: float
    linf: float
    face_area: np.ndarray  # (T,) per-triangle area stretch
    corner_angle: np.ndarray  # (T, 3)


def _corner_angles(p):
    """(T, 3) interior angles of triangles with corners p (T, 3, d)."""
    a = np.roll(p, -1, 1) - p
    b = np.roll(p, 1, 1) - p
    cos = np.einsum("tkd,tkd->tk", a, b) / np.maximum(np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1), 1e-300)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def _area3(p):
    return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=-1)


def _area2(q):
    e1, e2 = q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]
    return 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])


def distortion(mesh, uvs):
    """Distortion of per-corner UVs (T, 3, 2) over a scene mesh."""
    p, q = mesh.positions[mesh.triangles], np.asarray(uvs, float)
    area, uv_area = _area3(p), _area2(q)
    total, uv_total = area.sum(), uv_area.sum()
    ratio = np.divide(uv_area, area, out=np.zeros_like(area), where=area > 0) * (total / max(uv_total, 1e-300))
    face_area = 1.0 - np.where(ratio > 1, 1 / np.maximum(ratio, 1e-300), ratio)
    corner_angle = np.abs(_corner_angles(q) - _corner_angles(p)) / np.pi
    # Jacobian ∂p/∂(s, t): solve [q1−q0, q2−q0] J = [p1−p0, p2−p0] per triangle
    duv = np.stack([q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]], 1)  # (T, 2, 2)
    dp = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], 1)  # (T, 2, 3)
    ok = np.abs(np.linalg.det(duv)) > 1e-300
    J = np.zeros((len(p), 2, 3))
    J[ok] = np.linalg.solve(duv[ok], dp[ok])
    a, b, c = (np.einsum("tk,tk->t", J[:, i], J[:, j]) for i, j in ((0, 0), (0, 1), (1, 1)))
    root = np.sqrt((a - c) ** 2 + 4 * b * b)
    big, small = np.sqrt(np.maximum((a + c + root) / 2, 0)), np.sqrt(np.maximum((a + c - root) / 2, 0))
    scale = np.sqrt(uv_total / total)
    l2 = np.sqrt(np.sum((big ** 2 + small ** 2) / 2 * area) / total) * scale
    return Distortion(float(np.sum(face_area * area) / total), float(corner_angle.mean()), float(l2),
                      float(big.max() * scale), face_area, corner_angle)
