"""Which element holds a point of a scene triangle, from the point's barycentrics (u, v) in it.

The elements of a scene triangle tile it (`subdivide`); each is a triangle of the (u, v) plane,
u and v the weights of the scene triangle's corners 1 and 2 (as Möller–Trumbore gives them). Each
scene triangle's unit square is cut into a grid of some sixteen times as many cells as it has
elements; a cell lists the elements that meet it. A point is in the element of its cell whose least
barycentric is greatest (the one it lies in; the nearest, where rounding puts it on an edge).
"""

import numpy as np

from ..ranges import ranges

OVERLAP_MARGIN = 1e-9  # cells are widened by this (in u, v) when listing the elements that meet them
CELLS_ACROSS = 4  # grid cells per side over √(elements): some 16 cells an element, one to three elements a cell


def _overlaps(corner, winding, i, j, side):
    """Whether triangles (n, 3, 2) of the (u, v) plane, wound `winding` (n,) (±1), meet cells (i, j)
    of grids `side` across, (n,) each: no edge of the triangle has the whole cell (widened by
    OVERLAP_MARGIN) outside it."""
    lo = np.stack([i, j], 1) / side[:, None] - OVERLAP_MARGIN
    hi = np.stack([i + 1, j + 1], 1) / side[:, None] + OVERLAP_MARGIN
    cell = np.stack([lo, np.stack([hi[:, 0], lo[:, 1]], 1), hi, np.stack([lo[:, 0], hi[:, 1]], 1)], 1)  # (n, 4, 2)
    a, b, c = corner[:, 0], corner[:, 1], corner[:, 2]
    meets = np.ones(len(i), bool)
    for p, q in ((a, b), (b, c), (c, a)):
        edge, to = (q - p)[:, None], cell - p[:, None]
        inside = winding[:, None] * (edge[..., 0] * to[..., 1] - edge[..., 1] * to[..., 0])
        meets &= (inside >= 0).any(1)
    return meets


class ElementLocator:
    """The element (N elements, `origin` (N,) their scene triangle of T, `bary` (N, 3, 3) their corners'
    barycentrics in it) at points given by scene triangle and (u, v)."""

    def __init__(self, origin: np.ndarray, bary: np.ndarray, triangles: int):
        corner = bary[:, :, 1:]  # (N, 3, 2): the corners' (u, v)
        a, b, c = corner[:, 0], corner[:, 1], corner[:, 2]
        det = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
        inverse = 1.0 / np.where(det == 0, 1.0, det)
        # per element: its corner a's (u, v), then the rows of the inverse of [b − a, c − a] (λ1, λ2 of p − a)
        self.geometry = np.stack([a[:, 0], a[:, 1], (c - a)[:, 1], -(c - a)[:, 0], -(b - a)[:, 1], (b - a)[:, 0]], 1)
        self.geometry[:, 2:] *= inverse[:, None]
        count = np.bincount(origin, minlength=triangles)
        self.side = np.maximum(np.ceil(CELLS_ACROSS * np.sqrt(count)), 1).astype(np.int64)  # (T,) cells per side
        self.first = np.r_[0, np.cumsum(self.side**2)[:-1]]  # (T,) each triangle's first cell
        side = self.side[origin, None]
        lo = np.clip(np.floor(corner.min(1) * side), 0, side - 1).astype(np.int64)
        hi = np.clip(np.floor(corner.max(1) * side), 0, side - 1).astype(np.int64)
        extent = hi - lo + 1
        cells = extent[:, 0] * extent[:, 1]
        element = np.repeat(np.arange(len(origin)), cells)
        k = ranges(np.zeros(len(origin), np.int64), cells)
        i, j = lo[element, 0] + k // extent[element, 1], lo[element, 1] + k % extent[element, 1]
        keep = _overlaps(corner[element], np.sign(det)[element], i, j, self.side[origin[element]])
        element, i, j = element[keep], i[keep], j[keep]
        cell = self.first[origin[element]] + i * self.side[origin[element]] + j
        order = np.argsort(cell, kind="stable")
        self.elements = element[order]
        self.starts = np.searchsorted(cell[order], np.arange(self.first[-1] + self.side[-1] ** 2 + 1))

    def __call__(self, triangle: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """The element (n,) at each point (u, v) (n,) of scene triangle `triangle` (n,)."""
        side = self.side[triangle]
        i = np.clip((u * side).astype(np.int64), 0, side - 1)
        j = np.clip((v * side).astype(np.int64), 0, side - 1)
        cell = self.first[triangle] + i * side + j
        start, count = self.starts[cell], self.starts[cell + 1] - self.starts[cell]
        # round k tests the k-th candidate of a prefix of them (NumPy radix-sorts 16-bit keys)
        key = -count.astype(np.int16 if count.max(initial=0) < 1 << 15 else np.int64)
        most = np.argsort(key, kind="stable")
        start, fewer = start[most], -count[most]
        u, v = u[most], v[most]
        found, score = np.full(len(u), -1), np.full(len(u), -np.inf)
        for k in range(int(-fewer[0]) if len(fewer) else 0):
            n = int(np.searchsorted(fewer, -k))  # the points with more than k candidates
            e = self.elements[start[:n] + k]
            g = self.geometry[e]
            du, dv = u[:n] - g[:, 0], v[:n] - g[:, 1]
            l1, l2 = g[:, 2] * du + g[:, 3] * dv, g[:, 4] * du + g[:, 5] * dv
            least = np.minimum(np.minimum(l1, l2), 1 - l1 - l2)
            better = np.flatnonzero(least > score[:n])
            found[better], score[better] = e[better], least[better]
        out = np.empty_like(found)
        out[most] = found
        return out
