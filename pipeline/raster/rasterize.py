"""Coverage: which pixel centres each triangle covers, with exact integer edge functions.

Screen positions are snapped to 1/4096 pixel and edge functions evaluated in int64, so two
triangles sharing an edge agree exactly on it; a centre on the edge belongs to the one triangle
whose edge normal points to +x (or +y when the edge is horizontal): no cracks, no double coverage.
Pixel centres are at +0.5; row 0 is the top of the image. Coverage uses the snapped positions;
barycentrics are computed from the exact ones, so interpolated values move continuously with the
vertices (a vertex nudged across a snapping step does not shift them by 1/4096 pixel).
"""

from dataclasses import dataclass

import numpy as np

SUBPIXEL = 4096  # 1/4096 pixel: positions snap by at most 1/8192 pixel
CANDIDATES_PER_CHUNK = 1 << 20  # bounds memory and keeps temporaries in cache-friendly sizes


@dataclass
class Fragments:
    pixel: np.ndarray  # (n,) flat pixel index
    tri: np.ndarray  # (n,) clipped-triangle index
    lam: np.ndarray  # (n, 3) screen-space (affine) barycentrics
    depth: np.ndarray  # (n,) view depth, perspective-correct


def _setup(clip, width, height):
    """Snapped screen corners, oriented counter-clockwise on screen, and the kept triangles."""
    x, y = _screen(clip, width, height)
    X = np.rint(x * SUBPIXEL).astype(np.int64)
    Y = np.rint(y * SUBPIXEL).astype(np.int64)
    area = (X[:, 1] - X[:, 0]) * (Y[:, 2] - Y[:, 0]) - (X[:, 2] - X[:, 0]) * (Y[:, 1] - Y[:, 0])
    flip = area < 0
    for a in (X, Y, x, y):
        a[flip] = a[flip][:, [0, 2, 1]]
    return X, Y, np.abs(area), flip, _planes(x, y, corners=2)


def _screen(clip, width, height):
    """Exact screen positions (pixels, row 0 at the top) of clip-space corners."""
    w = clip[:, :, 3]
    return (clip[:, :, 0] / w + 1) * (width / 2), (1 - clip[:, :, 1] / w) * (height / 2)


def _planes(x, y, corners=3):
    """Per corner i < `corners`, (A, B, C) with λ_i = A·x + B·y + C at screen point (x, y), from
    the exact (unsnapped) corners: A and B are the screen-space derivatives of λ_i."""
    x1, y1, x2, y2 = np.roll(x, -1, 1), np.roll(y, -1, 1), np.roll(x, -2, 1), np.roll(y, -2, 1)
    area = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    inv = np.divide(1.0, area, out=np.zeros_like(area), where=area != 0)[:, None]
    return np.stack([(y1 - y2) * inv, (x2 - x1) * inv, (x1 * y2 - x2 * y1) * inv], -1)[:, :corners]


def screen_planes(clip, width, height):
    """(T, 3, 3) barycentric planes of clip-space triangles, corners in their own order."""
    return _planes(*_screen(clip, width, height))


def _min3(a):
    return np.minimum(np.minimum(a[:, 0], a[:, 1]), a[:, 2])


def _max3(a):
    return np.maximum(np.maximum(a[:, 0], a[:, 1]), a[:, 2])


def _bbox(X, Y, width, height):
    h = SUBPIXEL // 2
    i0 = np.clip(-((h - _min3(X)) // SUBPIXEL), 0, width)
    i1 = np.clip((_max3(X) - h) // SUBPIXEL, -1, width - 1)
    j0 = np.clip(-((h - _min3(Y)) // SUBPIXEL), 0, height)
    j1 = np.clip((_max3(Y) - h) // SUBPIXEL, -1, height - 1)
    return i0, j0, np.maximum(i1 - i0 + 1, 0), np.maximum(j1 - j0 + 1, 0)


def _edges(X, Y, i0, j0):
    """Per edge i (opposite corner i): value at the bbox's first pixel centre (with the fill-rule
    bias) and steps per pixel in x and y."""
    X1, Y1 = np.roll(X, -1, 1), np.roll(Y, -1, 1)
    X2, Y2 = np.roll(X, -2, 1), np.roll(Y, -2, 1)
    a, b = Y1 - Y2, X2 - X1
    owner = (a > 0) | ((a == 0) & (b > 0))
    px = (i0 * SUBPIXEL + SUBPIXEL // 2)[:, None]
    py = (j0 * SUBPIXEL + SUBPIXEL // 2)[:, None]
    e0 = a * (px - X1) + b * (py - Y1) - (~owner)
    return e0, a * SUBPIXEL, b * SUBPIXEL


def _chunk_fragments(sel, nx, ny, i0, j0, e0, sa, sb, planes, width):
    counts = nx[sel] * ny[sel]
    starts = np.cumsum(counts) - counts
    local = np.repeat(np.arange(len(sel)), counts)
    k = np.arange(counts.sum()) - starts[local]
    nxl = nx[sel][local]
    dy = k // nxl
    dx = k - dy * nxl
    t = sel[local]
    e = [e0[t, i] + sa[t, i] * dx + sb[t, i] * dy for i in range(3)]
    inside = (e[0] >= 0) & (e[1] >= 0) & (e[2] >= 0)
    t, dx, dy = t[inside], dx[inside], dy[inside]
    px, py = (i0[t] + dx + 0.5)[:, None], (j0[t] + dy + 0.5)[:, None]
    p = planes[t]  # two corners' planes: the third barycentric is what they leave
    lam01 = p[:, :, 0] * px + p[:, :, 1] * py + p[:, :, 2]
    lam = np.concatenate([lam01, 1.0 - lam01.sum(1, keepdims=True)], 1)
    pixel = (j0[t] + dy) * width + i0[t] + dx
    return t, pixel, lam


def _chunks(counts):
    """Split triangle indices into runs of about CANDIDATES_PER_CHUNK candidate pixels."""
    chunk = (np.cumsum(counts) - counts) // CANDIDATES_PER_CHUNK
    return np.split(np.arange(len(counts)), np.flatnonzero(np.diff(chunk)) + 1)


def rasterize(clip, width, height):
    """Fragments of (n, 3, 4) clip-space triangles (after clipping: every w > 0)."""
    X, Y, area, flip, planes = _setup(clip, width, height)
    i0, j0, nx, ny = _bbox(X, Y, width, height)
    live = np.flatnonzero((area > 0) & (nx > 0) & (ny > 0))
    e0, sa, sb = _edges(X[live], Y[live], i0[live], j0[live])
    i0, j0, nx, ny, planes = i0[live], j0[live], nx[live], ny[live], planes[live]
    parts = [_chunk_fragments(sel, nx, ny, i0, j0, e0, sa, sb, planes, width)
             for sel in _chunks(nx * ny) if len(sel)]
    if not parts:
        empty = np.zeros(0, np.int64)
        return Fragments(empty, empty, np.zeros((0, 3)), np.zeros(0))
    t, pixel, lam = (np.concatenate(p) for p in zip(*parts))
    tri = live[t]
    # Undo the on-screen reordering so lam refers to the triangle's own corners.
    swapped = flip[tri]
    lam[swapped] = lam[swapped][:, [0, 2, 1]]
    inv_w = 1.0 / clip[tri, :, 3]
    depth = np.einsum("ij,ij->i", lam, clip[tri, :, 2] * inv_w) / np.einsum("ij,ij->i", lam, inv_w)
    return Fragments(pixel, tri, lam, depth)

