"""Homogeneous clipping of triangles against the near and far planes and a guard band.

Each clipped corner carries its barycentric coordinates in the original triangle, so shading
always interpolates the original triangle's attributes, whatever clipping did to it.
"""

import numpy as np

from ..scene import Camera

# Screen coordinates stay within ±2^16 pixels so fixed-point edge functions fit in int64.
GUARD_PIXELS = 2.0**16


def planes(camera: Camera, width: int, height: int) -> list[tuple[np.ndarray, float]]:
    """Inside-positive affine planes over clip coordinates (x, y, d, w): (coefficients, constant)."""
    g = 2 * GUARD_PIXELS / max(width, height) - 1
    return [
        (np.array([0.0, 0, 1, 0]), -camera.clip_start),
        (np.array([0.0, 0, -1, 0]), camera.clip_end),
        (np.array([-1.0, 0, 0, g]), 0.0),
        (np.array([1.0, 0, 0, g]), 0.0),
        (np.array([0.0, -1, 0, g]), 0.0),
        (np.array([0.0, 1, 0, g]), 0.0),
    ]


def _roll(a, first):
    """Rotate each triangle's corners so that corner `first` comes first (winding preserved)."""
    order = (first[:, None] + np.arange(3)) % 3
    return np.take_along_axis(a, order.reshape(order.shape + (1,) * (a.ndim - 2)), axis=1)


def _cut(clip, bary, dist, a, b):
    """Clip position and barycentrics where edge a -> b crosses the plane."""
    t = (dist[:, a] / (dist[:, a] - dist[:, b]))[:, None]
    return clip[:, a] + t * (clip[:, b] - clip[:, a]), bary[:, a] + t * (bary[:, b] - bary[:, a])


def clip_against(
    clip: np.ndarray, bary: np.ndarray, tri: np.ndarray, coeffs: np.ndarray, const: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    dist = clip @ coeffs + const
    inside = dist >= 0
    n_in = inside.sum(1)
    keep = n_in == 3
    out_clip, out_bary, out_tri = [clip[keep]], [bary[keep]], [tri[keep]]
    for n, special in ((1, inside), (2, ~inside)):
        sel = n_in == n
        if not sel.any():
            continue
        first = np.argmax(special[sel], axis=1)
        c, w, d = _roll(clip[sel], first), _roll(bary[sel], first), _roll(dist[sel], first)
        if n == 1:  # corner 0 inside: one smaller triangle
            (c01, w01), (c02, w02) = _cut(c, w, d, 0, 1), _cut(c, w, d, 0, 2)
            out_clip.append(np.stack([c[:, 0], c01, c02], 1))
            out_bary.append(np.stack([w[:, 0], w01, w02], 1))
            out_tri.append(tri[sel])
        else:  # corner 0 outside: the quad (1, 2, 2→0, 0→1) as two triangles
            (c20, w20), (c01, w01) = _cut(c, w, d, 2, 0), _cut(c, w, d, 0, 1)
            out_clip += [np.stack([c[:, 1], c[:, 2], c20], 1), np.stack([c[:, 1], c20, c01], 1)]
            out_bary += [np.stack([w[:, 1], w[:, 2], w20], 1), np.stack([w[:, 1], w20, w01], 1)]
            out_tri += [tri[sel], tri[sel]]
    return np.concatenate(out_clip), np.concatenate(out_bary), np.concatenate(out_tri)


def needs_clipping(clip_vertices: np.ndarray, camera: Camera, width: int, height: int) -> bool:
    """Whether any of the (V, 4) clip-space vertices lies outside a plane (then some triangle may)."""
    all_planes = planes(camera, width, height)
    coeffs = np.stack([c for c, _ in all_planes], 1)
    consts = np.array([k for _, k in all_planes])
    return bool((clip_vertices @ coeffs + consts < 0).any())


def clip_triangles(
    clip: np.ndarray, camera: Camera, width: int, height: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Clip (T, 3, 4) triangles; returns clipped corners, their original barycentrics (n, 3, 3)
    and the original triangle of each (n,). Only triangles crossing a plane are split."""
    tri = np.arange(len(clip))
    bary = np.broadcast_to(np.eye(3), (len(clip), 3, 3))
    all_planes = planes(camera, width, height)
    coeffs = np.stack([c for c, _ in all_planes], 1)
    consts = np.array([k for _, k in all_planes])
    outside = clip @ coeffs + consts < 0  # (T, 3, planes)
    # A triangle wholly beyond one plane leaves nothing (nor do its pieces, which lie inside it).
    beyond = outside.all(1).any(1)
    if beyond.any():
        clip, bary, tri, outside = clip[~beyond], bary[~beyond], tri[~beyond], outside[~beyond]
    # Pieces of a clipped triangle lie inside it, so only planes the input crosses can cut anything.
    crossed = outside.any(axis=(0, 1))
    # A triangle with no corner beyond any of them, by the distances the cuts compute, stays whole
    # and comes before every piece (where cutting them all plane after plane leaves it); only the
    # others go through the cuts.
    whole = np.ones(len(clip), bool)
    for k in np.flatnonzero(crossed):
        whole &= ~((clip @ coeffs[:, k] + consts[k]) < 0).any(1)
    kept = (clip[whole], bary[whole], tri[whole])
    clip, bary, tri = clip[~whole], bary[~whole], tri[~whole]
    for k in np.flatnonzero(crossed):
        dist = clip @ coeffs[:, k] + consts[k]
        crossing = (dist < 0).any(1)
        if not crossing.any():  # what crossed was already cut away by an earlier plane
            continue
        c, b, t = clip_against(clip[crossing], bary[crossing], tri[crossing], coeffs[:, k], consts[k])
        keep = ~crossing
        clip = np.concatenate([clip[keep], c])
        bary = np.concatenate([bary[keep], b])
        tri = np.concatenate([tri[keep], t])
    return tuple(np.concatenate(pair) for pair in zip(kept, (clip, bary, tri), strict=True))
