"""Coverage: which pixel centres each triangle covers, with exact integer edge functions.
Fragments come block of triangles after block, in no particular order within one (the image's
and the hemicube's z-buffers break ties by triangle, not by arrival).

Screen positions are snapped to 1/4096 pixel and edge functions evaluated in int64, so two
triangles sharing an edge agree exactly on it; a centre on the edge belongs to the one triangle
whose edge normal points to +x (or +y when the edge is horizontal): no cracks, no double coverage.
Pixel centres are at +0.5; row 0 is the top of the image. Coverage uses the snapped positions;
barycentrics are computed from the exact ones, so interpolated values move continuously with the
vertices (a vertex nudged across a snapping step does not shift them by 1/4096 pixel).
"""

from dataclasses import dataclass

import numpy as np

from ..ranges import ranges

SUBPIXEL = 4096  # 1/4096 pixel: positions snap by at most 1/8192 pixel
CANDIDATES_PER_CHUNK = 1 << 20  # bounds memory and keeps temporaries in cache-friendly sizes
# Triangles set up at once: their per-triangle temporaries (about forty arrays) stay in the cache,
# and the memory of one block serves the next (fresh memory costs a page fault per 4 KiB on its
# first touch, which dominated a first frame of 1M triangles).
TRIANGLES_PER_BLOCK = 1 << 16


@dataclass
class Fragments:
    pixel: np.ndarray  # (n,) flat pixel index
    tri: np.ndarray  # (n,) clipped-triangle index
    lam: np.ndarray  # (n, 3) screen-space (affine) barycentrics
    depth: np.ndarray  # (n,) view depth, perspective-correct


def _vertex_screen(clip, shared, width, height):
    """((x, y, X, Y) per vertex: exact and snapped screen positions, clip-space vertices, vertex
    index (n, 3)) of the triangles: the mesh's vertices when `shared`, else each clipped
    triangle's own corners as vertices of their own."""
    if shared is None:
        clip_vertices, vertex_index = clip.reshape(-1, 4), np.arange(3 * len(clip)).reshape(-1, 3)
    else:
        clip_vertices, vertex_index = shared
    x, y = _screen(clip_vertices, width, height)
    return (x, y, _snapped(x), _snapped(y)), clip_vertices, vertex_index


def _blocks(n):
    """Slices of TRIANGLES_PER_BLOCK triangles out of n."""
    return [slice(start, min(n, start + TRIANGLES_PER_BLOCK)) for start in range(0, n, TRIANGLES_PER_BLOCK)]


def _setup(screen, vertex_index, width, height, margin=0):
    """The triangles (vertex index (n, 3) into `screen`'s per-vertex positions) that cover a pixel
    centre's bounding box (`live`, a non-zero area): their snapped screen corners oriented
    counter-clockwise on screen, by corner (3 arrays each), whether that reordered them, the
    barycentric planes of their first two corners (from the exact positions) and their bounding
    boxes of pixel centres. The others are dropped before any per-triangle work. With a `margin`
    (1/SUBPIXEL pixels), boxes grow by it and triangles of no area are kept (`covering`)."""
    x, y, vertex_X, vertex_Y = screen
    X, Y = np.take(vertex_X, vertex_index), np.take(vertex_Y, vertex_index)
    i0, j0, nx, ny = _bbox(X, Y, width, height, margin)
    area = (X[:, 1] - X[:, 0]) * (Y[:, 2] - Y[:, 0]) - (X[:, 2] - X[:, 0]) * (Y[:, 1] - Y[:, 0])
    live = np.flatnonzero(((area != 0) | (margin > 0)) & (nx > 0) & (ny > 0))
    flip = area[live] < 0
    # the vertex indices oriented, then each coordinate gathered once
    corners = _oriented(np.take(vertex_index, live, axis=0), flip)
    X, Y, x, y = ([np.take(a, c) for c in corners] for a in (vertex_X, vertex_Y, x, y))
    inv_area = _inverse_area(x, y)
    planes = [_plane(x, y, corner, inv_area) for corner in (0, 1)]
    return live, X, Y, flip, planes, (i0[live], j0[live], nx[live], ny[live])


def _oriented(corners, flip):
    """The corners (T, 3) as three arrays, the last two swapped where `flip`."""
    c0, c1, c2 = corners.T
    return c0.copy(), np.where(flip, c2, c1), np.where(flip, c1, c2)


def _screen(clip, width, height):
    """Exact screen positions (pixels, row 0 at the top) of clip-space points (..., 4)."""
    w = clip[..., 3]
    return (clip[..., 0] / w + 1) * (width / 2), (1 - clip[..., 1] / w) * (height / 2)


def _snapped(a):
    """Screen coordinates snapped to 1/SUBPIXEL pixel, as integers."""
    return np.rint(a * SUBPIXEL).astype(np.int64)


def _inverse_area(x, y):
    """1 / (twice the signed area) of triangles given by corner (x, y: 3 arrays each), 0 for none."""
    area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0])
    return np.divide(1.0, area, out=np.zeros_like(area), where=area != 0)


def _plane(x, y, i, inv_area):
    """(A, B, C) with λ_i = A·x + B·y + C at screen point (x, y), for corner i of triangles given
    by corner (x, y: 3 arrays each), from the exact (unsnapped) corners: A and B are the
    screen-space derivatives of λ_i; `inv_area` is their `_inverse_area`."""
    x1, y1, x2, y2 = x[(i + 1) % 3], y[(i + 1) % 3], x[(i + 2) % 3], y[(i + 2) % 3]
    return (y1 - y2) * inv_area, (x2 - x1) * inv_area, (x1 * y2 - x2 * y1) * inv_area


def corner_coordinates(
    clip: np.ndarray | None, shared: tuple[np.ndarray, np.ndarray] | None, tri: np.ndarray, coordinates: tuple
) -> list[np.ndarray]:
    """[clip[tri, :, k] for k in coordinates]: clip coordinates of the corners of triangles `tri`
    (n, 3 each), read from the vertices when the triangles are the mesh's (`shared`); np.take:
    half the time of indexing."""
    if shared is None:
        return [np.take(clip[..., k], tri, axis=0) for k in coordinates]
    clip_vertices, vertex_index = shared
    corners = np.take(vertex_index, tri, axis=0)
    return [np.take(clip_vertices[:, k], corners) for k in coordinates]


def screen_planes(clip: np.ndarray, width: int, height: int) -> np.ndarray:
    """(T, 3, 3) barycentric planes of clip-space triangles, corners in their own order."""
    x, y = (a.T for a in _screen(clip, width, height))
    inv_area = _inverse_area(x, y)
    return np.stack([np.stack(_plane(x, y, i, inv_area), -1) for i in range(3)], 1)


def corner_min(a: np.ndarray) -> np.ndarray:
    """The least of each triangle's three corners, a (T, 3, ...): whole-array minimums, which NumPy
    runs several times faster than a reduction along the short axis 1."""
    return np.minimum(np.minimum(a[:, 0], a[:, 1]), a[:, 2])


def corner_max(a: np.ndarray) -> np.ndarray:
    """The greatest of each triangle's three corners (or each color's three channels, a (n, 3)), as
    `corner_min`."""
    return np.maximum(np.maximum(a[:, 0], a[:, 1]), a[:, 2])


def _bbox(X, Y, width, height, margin=0):
    h = SUBPIXEL // 2
    i0 = np.clip(-((h - corner_min(X) + margin) // SUBPIXEL), 0, width)
    i1 = np.clip((corner_max(X) + margin - h) // SUBPIXEL, -1, width - 1)
    j0 = np.clip(-((h - corner_min(Y) + margin) // SUBPIXEL), 0, height)
    j1 = np.clip((corner_max(Y) + margin - h) // SUBPIXEL, -1, height - 1)
    return i0, j0, np.maximum(i1 - i0 + 1, 0), np.maximum(j1 - j0 + 1, 0)


def _edges(X, Y, i0, j0, margin=0, degenerate=None):
    """Per edge i (opposite corner i): value at the bbox's first pixel centre (with the fill-rule
    bias) and steps per pixel in x and y, three arrays each. With a `margin` (1/SUBPIXEL pixels),
    no fill rule: a centre counts within the margin of the edge, on either side; `degenerate`
    triangles (no area) count at every centre of their box."""
    px = i0 * SUBPIXEL + SUBPIXEL // 2
    py = j0 * SUBPIXEL + SUBPIXEL // 2
    e0, sa, sb = [], [], []
    for i in range(3):
        X1, Y1, X2, Y2 = X[(i + 1) % 3], Y[(i + 1) % 3], X[(i + 2) % 3], Y[(i + 2) % 3]
        a, b = Y1 - Y2, X2 - X1
        if margin:  # e / |(a, b)| is the distance to the edge in 1/SUBPIXEL pixels
            bias = np.ceil(margin * np.hypot(a, b)).astype(np.int64) + 1
            bias[degenerate] = np.iinfo(np.int64).max // 4
        else:
            bias = -(~((a > 0) | ((a == 0) & (b > 0)))).astype(np.int64)  # the fill rule
        e0.append(a * (px - X1) + b * (py - Y1) + bias)
        sa.append(np.where(degenerate, 0, a) * SUBPIXEL if margin else a * SUBPIXEL)
        sb.append(np.where(degenerate, 0, b) * SUBPIXEL if margin else b * SUBPIXEL)
    return e0, sa, sb


def _covered(sel, nx, ny, e0, sa, sb):
    """(triangle, dx, dy) of the pixel centres (i0 + dx, j0 + dy) that triangles `sel` cover, row
    by row: in each row of a triangle's box, the run of centres inside its three edges, bounded
    exactly in integers (edge i holds where e0 + sb·dy + sa·dx ≥ 0), with no centre tested alone."""
    rows = ny[sel]
    t = np.repeat(sel, rows)
    dy = ranges(np.zeros(len(sel), np.int64), rows)
    first, last = np.zeros(len(t), np.int64), nx[t] - 1
    for i in range(3):
        step, at_row = sa[i][t], e0[i][t] + sb[i][t] * dy
        divisor = np.where(step == 0, 1, np.abs(step))
        # step > 0: dx ≥ ceil(−at_row / step); step < 0: dx ≤ floor(at_row / −step); 0: the whole row or none
        first = np.where(step > 0, np.maximum(first, -(at_row // divisor)), first)
        last = np.where(step < 0, np.minimum(last, at_row // divisor), last)
        last = np.where((step == 0) & (at_row < 0), -1, last)
    count = np.maximum(last - first + 1, 0)
    run = np.flatnonzero(count)
    t, dy, first, count = t[run], dy[run], first[run], count[run]
    return np.repeat(t, count), ranges(first, count), np.repeat(dy, count)


def _covered_small(sel, nx, ny, e0, sa, sb):
    """`_covered` for triangles whose box holds at most 2 × 2 pixel centres: the four centres
    tested for all of them at once (no enumeration), one corner of the box after the other."""
    e0, sa, sb = ([a[sel] for a in arrays] for arrays in (e0, sa, sb))
    t, dxs, dys = [], [], []
    for dx, dy in ((0, 0), (1, 0), (0, 1), (1, 1)):
        inside = (dx < nx[sel]) & (dy < ny[sel])
        for i in range(3):
            inside &= e0[i] + (sa[i] if dx else 0) + (sb[i] if dy else 0) >= 0
        covered = sel[inside]
        t.append(covered)
        dxs.append(np.full(len(covered), dx))
        dys.append(np.full(len(covered), dy))
    return np.concatenate(t), np.concatenate(dxs), np.concatenate(dys)


def _fragments(t, dx, dy, i0, j0, planes, width):
    """Pixel and screen-space barycentrics of the covered centres (triangle t, dx, dy)."""
    px, py = i0[t] + dx + 0.5, j0[t] + dy + 0.5
    # two corners' planes: the third barycentric is what they leave
    lam0, lam1 = (A[t] * px + B[t] * py + C[t] for A, B, C in planes)
    pixel = (j0[t] + dy) * width + i0[t] + dx
    return t, pixel, (lam0, lam1, 1.0 - (lam0 + lam1))


def _chunks(counts):
    """Split triangle indices into runs of about CANDIDATES_PER_CHUNK candidate pixels."""
    chunk = (np.cumsum(counts) - counts) // CANDIDATES_PER_CHUNK
    return np.split(np.arange(len(counts)), np.flatnonzero(np.diff(chunk)) + 1)


def covering(
    clip: np.ndarray | None, width: int, height: int, margin: float, shared: tuple[np.ndarray, np.ndarray] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(pixel, triangle) of every pixel centre within `margin` pixels of a triangle's snapped
    screen projection, whatever the fill rule: every triangle a ray through that centre can meet,
    for margins beyond the snapping (1/8192 pixel) and the rounding of the ray's own arithmetic."""
    m = int(np.ceil(margin * SUBPIXEL))
    screen, _, vertex_index = _vertex_screen(clip, shared, width, height)
    parts = [_block_covering(screen, vertex_index, block, width, height, m) for block in _blocks(len(vertex_index))]
    if not parts:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    return tuple(np.concatenate(c) for c in zip(*parts, strict=True))


def _block_covering(screen, vertex_index, block, width, height, margin):
    """`covering` of the triangles `block` (a slice of vertex_index)."""
    live, X, Y, flip, planes, (i0, j0, nx, ny) = _setup(screen, vertex_index[block], width, height, margin)
    degenerate = ((X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0])) == 0
    e0, sa, sb = _edges(X, Y, i0, j0, margin, degenerate)
    covered = [_covered(sel, nx, ny, e0, sa, sb) for sel in _chunks(nx * ny) if len(sel)]
    if not covered:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    t, dx, dy = (np.concatenate(c) for c in zip(*covered, strict=True))
    return (j0[t] + dy) * width + i0[t] + dx, live[t] + block.start


def rasterize(
    clip: np.ndarray | None, width: int, height: int, shared: tuple[np.ndarray, np.ndarray] | None = None
) -> Fragments:
    """Fragments of (n, 3, 4) clip-space triangles (after clipping: every w > 0); `shared`:
    (clip-space vertices, vertex index (n, 3)) when the triangles are the mesh's, unclipped, so
    that screen positions are computed once per vertex (then `clip` is not read and may be None)."""
    screen, clip_vertices, vertex_index = _vertex_screen(clip, shared, width, height)
    parts = [
        _block_fragments(screen, clip_vertices, vertex_index, block, width, height)
        for block in _blocks(len(vertex_index))
    ]
    if not parts:
        return Fragments(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0))
    return Fragments(*(np.concatenate(c) for c in zip(*parts, strict=True)))


def _block_fragments(screen, clip_vertices, vertex_index, block, width, height):
    """(pixel, triangle, barycentrics, depth) of the fragments of the triangles `block`."""
    live, X, Y, flip, planes, (i0, j0, nx, ny) = _setup(screen, vertex_index[block], width, height)
    e0, sa, sb = _edges(X, Y, i0, j0)
    small = np.flatnonzero((nx <= 2) & (ny <= 2))
    covered = [
        _covered_small(sel, nx, ny, e0, sa, sb) for sel in np.array_split(small, 1 + len(small) // CANDIDATES_PER_CHUNK)
    ]
    rest = np.flatnonzero((nx > 2) | (ny > 2))
    covered += [_covered(rest[sel], nx, ny, e0, sa, sb) for sel in _chunks((nx * ny)[rest]) if len(sel)]
    parts = [_fragments(*c, i0, j0, planes, width) for c in covered if len(c[0])]
    if not parts:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0)
    t, pixel = (np.concatenate(p) for p in list(zip(*parts, strict=True))[:2])
    lam0, lam1, lam2 = (np.concatenate(c) for c in zip(*(p[2] for p in parts), strict=True))
    # Undo the on-screen reordering so lam refers to the triangle's own corners.
    swapped = flip[t]
    lam = np.stack([lam0, np.where(swapped, lam2, lam1), np.where(swapped, lam1, lam2)], 1)
    tri = live[t] + block.start
    d, w = corner_coordinates(None, (clip_vertices, vertex_index), tri, (2, 3))
    inv_w = 1.0 / w
    depth = np.einsum("ij,ij->i", lam, d * inv_w) / np.einsum("ij,ij->i", lam, inv_w)
    return pixel, tri, lam, depth
