"""§9.4 mapping functions: planar, cylindrical and spherical projections to per-corner UVs.

Around an axis A with perpendicular directions (e1, e2) — for the course's Y axis (e1, e2) = (X, Z),
so θ = atan2(x, z) as in the course; for Z, (X, −Y); for X, (Y, Z):
- cylindrical: u = θ/2π, v = (h − h_min)/H along A;
- spherical: u = θ/2π, v = φ/π + ½ with the latitude φ = asin(h/R).
The seam is handled per face, better than a per-vertex map can: a face whose corners span more
than ½ in u gets 1 added to its corners below ½, so no face jumps across u = 0/1 (rendered with
REPEAT in u); corners on the axis (the poles), where θ is undefined, take the mean u of the face's
other corners instead of pinching to one value.
"""

import numpy as np

AXES = {"x": (0, 1, 2), "y": (1, 0, 2), "z": (2, 0, 1)}  # axis, e1, e2 (e2 negated for z)
SIGN_E2 = {"x": 1.0, "y": 1.0, "z": -1.0}
PROJECTIONS = ("planar", "cylindrical", "spherical")


def _frame(points, axis):
    a, i1, i2 = AXES[axis]
    return points[..., a], points[..., i1], SIGN_E2[axis] * points[..., i2]


def _bounds01(x):
    lo, hi = x.min(), x.max()
    return (x - lo) / (hi - lo) if hi > lo else np.zeros_like(x)


PLANAR = {"x": (1, 2), "y": (0, 2), "z": (0, 1)}  # (u, v) coordinates when projecting along the axis


def planar(positions, triangles, axis="z"):
    """Drop `axis`, scale the other two to the mesh's bounds: UVs in [0, 1]."""
    p = np.asarray(positions, float)
    i, j = PLANAR[axis]
    uv = np.stack([_bounds01(p[:, i]), _bounds01(p[:, j])], -1)
    return uv[triangles]


def _angle_u(e1, e2):
    return np.mod(np.arctan2(e1, e2) / (2 * np.pi), 1.0)


def _fix_seam_and_poles(u, on_axis):
    """Per-face u (T, 3): continuous across the seam; pole corners take their face's mean."""
    u = u.copy()
    known = ~on_axis
    lo = np.where(known, u, np.inf).min(1)
    hi = np.where(known, u, -np.inf).max(1)
    crosses = (hi - lo) > 0.5
    u[crosses[:, None] & (u < 0.5) & known] += 1.0
    count = known.sum(1)
    mean = np.where(known, u, 0.0).sum(1) / np.maximum(count, 1)
    return np.where(on_axis, mean[:, None], u)


def cylindrical(positions, triangles, axis="z", center=(0.0, 0.0, 0.0)):
    """u = θ/2π around `axis` through `center`, v = height along it scaled to [0, 1]."""
    h, e1, e2 = _frame(np.asarray(positions, float) - center, axis)
    radius = np.hypot(e1, e2)
    on_axis = (radius <= 1e-9 * max(radius.max(), 1e-300))[triangles]
    u = _fix_seam_and_poles(_angle_u(e1, e2)[triangles], on_axis)
    return np.stack([u, _bounds01(h)[triangles]], -1)


def spherical(positions, triangles, axis="z", center=(0.0, 0.0, 0.0)):
    """u = θ/2π around `axis` through `center`, v = φ/π + ½ with φ = asin(h/R) the latitude."""
    h, e1, e2 = _frame(np.asarray(positions, float) - center, axis)
    R = np.sqrt(h * h + e1 * e1 + e2 * e2)
    v = np.arcsin(np.clip(np.divide(h, R, out=np.zeros_like(R), where=R > 0), -1, 1)) / np.pi + 0.5
    on_axis = (np.hypot(e1, e2) <= 1e-9 * max(R.max(), 1e-300))[triangles]
    u = _fix_seam_and_poles(_angle_u(e1, e2)[triangles], on_axis)
    return np.stack([u, v[triangles]], -1)


def project(kind, positions, triangles, axis="z"):
    """Per-corner UVs (T, 3, 2) of a mesh by one of PROJECTIONS, in its object space."""
    return {"planar": planar, "cylindrical": cylindrical, "spherical": spherical}[kind](positions, triangles, axis)
