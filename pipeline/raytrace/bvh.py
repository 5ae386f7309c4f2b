"""A wide bounding-volume hierarchy over the scene's triangles, built and traversed with NumPy.

Built top-down, one level at a time for all nodes of that level: each node is split by the binned
surface-area heuristic (the plane of least area × triangles on both sides), down to leaves of at
most LEAF triangles; boxes are merged bottom-up; then every three binary levels are collapsed into
one, so that an inner node has up to WIDTH = 8 children.

Traversal works on packets, not single rays: the rays are sorted so that neighbours share an octant
of directions and nearby origins and directions (Morton codes), and cut into packets of PACKET.
1. Packets descend the tree breadth-first, one test per packet and child box, from interval bounds
   on the slab distances of the packet's rays (a box none of its rays can enter is left out). A
   leaf is left out too when every ray of the packet starts on one side of each of its triangles'
   planes and moves away from it (a shadow ray leaving its own surface).
   A packet that enters SPLIT or more children of a node is wider than they are: its parts of FAN
   rays go on in its place, and a part's rays in turn.
2. The leaves reached are tested again by the parts of the packets that reached them, then by their
   rays: each ray's candidates (leaf, entry distance).
3. Candidates are taken nearest first, in rounds (the k-th candidate of every ray at once), against
   the triangles of their leaf as dense blocks (Möller–Trumbore in float64, as `intersect_triangles`
   computes it). A ray skips the candidates whose entry lies beyond its nearest hit so far; a shadow
   ray stops at its first hit.
Boxes and slab tests are float32; boxes are widened by 1e-5 of the scene's reach, far more than the
rounding of any of these tests, so no box a ray passes through is ever left out: the hits are the
exact nearest Möller–Trumbore hits, whatever the hierarchy and the packets.
In scenes of at most DENSE triangles `closest_hits` does not traverse: every ray meets every
triangle (`dense`), the same Möller–Trumbore hits (on an exact tie, the lower triangle index);
`all_hits` and `disc_may_meet` still walk the hierarchy."""

from dataclasses import dataclass
from functools import partial

import numpy as np
from numpy.typing import ArrayLike

from ..ranges import ranges
from ..raster.rasterize import corner_max, corner_min
from .dense import DENSE, Planes, dense_hits, triangle_planes

LEAF = 4
WIDTH = 8  # three binary levels per node
FAN = 16  # rays of a packet's part, parts of a packet
PACKET = FAN * FAN
SPLIT = (3, 3)  # a packet, a part entering this many children of a node goes on as its finer groups
CHUNK = 1 << 17  # rays traversed together (bounds the temporaries)
PAIRS = 1 << 13  # group-node pairs tested together (temporaries in cache)
BLOCK = 1 << 14  # ray-triangle tests made together (temporaries in cache)
BINS = 16  # candidate planes per axis for the surface-area heuristic
EPSILON = 1e-12
EMPTY = np.iinfo(np.int64).min  # an unused child slot
CONE_MARGIN = 1e-9  # of the coordinates' reach: how far clear of a cone a sphere must lie (rounding)


@dataclass
class BVH:
    lo: np.ndarray  # (N, 3, WIDTH) float32 boxes of each inner node's children, by component
    hi: np.ndarray
    child: np.ndarray  # (N, WIDTH) inner node index, −1 − leaf index for a leaf, EMPTY for no child
    root: np.ndarray  # (2, 3) float32 box of everything
    leaf_lo: np.ndarray  # (L, 3) float32 leaf boxes
    leaf_hi: np.ndarray
    leaf_tris: np.ndarray  # (L, LEAF) the triangles of each leaf, padded with −1
    leaf_size: np.ndarray  # (L,) how many
    leaf_planes: np.ndarray  # (L, 4, LEAF) each triangle's plane n·x = c: (n, c), n = e1 × e2
    leaf_margin: np.ndarray  # (L, 2, LEAF) how far clear of a plane a packet must be, in n·x and in n·d
    corners: np.ndarray  # (9, T) first corner v0 and edges e1, e2 of every triangle, by component
    dense: Planes | None = None  # for at most DENSE triangles: closest hits without the hierarchy


def _half_area(lo, hi):
    d = np.maximum(hi - lo, 0.0)
    return d[0] * d[1] + d[1] * d[2] + d[2] * d[0]


def _sah_left(centroid, lo, hi, segment, count):
    """Which triangles of the nodes being split (grouped by node, `segment`) go to the left child:
    the plane of least surface-area cost (area × triangles on each side) among BINS − 1 planes per
    axis through the node's centroid extent; the median where no plane separates anything."""
    m = len(count)
    first = np.r_[0, np.cumsum(count)[:-1]]
    c_lo, c_hi = np.minimum.reduceat(centroid, first), np.maximum.reduceat(centroid, first)
    scale = BINS / np.maximum(c_hi - c_lo, 1e-300)
    bins = np.minimum(((centroid - c_lo[segment]) * scale[segment]).astype(np.int64), BINS - 1).T
    costs = []
    for b in bins:
        at = b * m + segment  # bin-major (BINS, m): running over the bins is then whole rows
        n_left = np.cumsum(np.bincount(at, minlength=BINS * m).reshape(BINS, m), 0)[:-1]
        box_lo, box_hi = np.full((3, BINS * m), np.inf), np.full((3, BINS * m), -np.inf)
        for k in range(3):
            np.minimum.at(box_lo[k], at, lo[:, k])
            np.maximum.at(box_hi[k], at, hi[:, k])
        box_lo, box_hi = box_lo.reshape(3, BINS, m), box_hi.reshape(3, BINS, m)
        left = _half_area(_running(np.minimum, box_lo), _running(np.maximum, box_hi))[:-1]
        right = _half_area(_running(np.minimum, box_lo, True), _running(np.maximum, box_hi, True))[1:]
        n_right = count - n_left
        cost = left * n_left + right * n_right
        costs.append(np.where((n_left > 0) & (n_right > 0), cost, np.inf))
    costs = np.concatenate(costs)  # (3 · (BINS − 1), m)
    best = np.argmin(costs, 0)
    axis, plane = np.divmod(best, BINS - 1)
    rank = np.arange(len(segment)) - first[segment]
    on = axis[segment]
    chosen = bins[on, np.arange(len(on))]
    split = np.isfinite(costs[best, np.arange(m)])
    return np.where(split[segment], chosen <= plane[segment], rank < count[segment] // 2)


def _running(ufunc, boxes, backwards=False):
    """ufunc accumulated over the bins of boxes (3, bins, m), from the first bin (or the last):
    bin after bin over whole rows of m, some 8× faster than ufunc.accumulate along a short axis."""
    out = boxes.copy()
    bins = boxes.shape[1]
    for j in range(bins - 2, -1, -1) if backwards else range(1, bins):
        previous = j + 1 if backwards else j - 1
        ufunc(out[:, j], out[:, previous], out=out[:, j])
    return out


def _partition(order, positions, segment, first, left):
    """Each segment's left triangles first, then the others (both in their order); the left counts."""
    is_left = left.astype(np.int64)
    before = np.cumsum(is_left) - is_left
    lefts_before = before - before[first][segment]
    n_left = np.add.reduceat(is_left, first)
    rank = np.arange(len(segment)) - first[segment]
    dest = first[segment] + np.where(left, lefts_before, n_left[segment] + rank - lefts_before)
    order[positions[dest]] = order[positions]
    return n_left


def _binary(corners):
    """The binary tree, split by the surface-area heuristic: (start, count, left, depth) per node
    and the triangle order (each node's triangles consecutive)."""
    T = len(corners)
    centroid = (corners[:, 0] + corners[:, 1] + corners[:, 2]) / 3  # as corners.mean(1) sums them, in order
    tri_lo, tri_hi = corner_min(corners), corner_max(corners)
    order = np.arange(T)
    start, count, left, depth = np.zeros(1, int), np.array([T]), np.full(1, -1), np.zeros(1, int)
    todo = np.flatnonzero(count > LEAF)
    level = 0
    while len(todo):
        s, c = start[todo], count[todo]
        positions = ranges(s, c)
        segment = np.repeat(np.arange(len(todo)), c)
        tri = order[positions]
        rows = (np.take(a, tri, axis=0) for a in (centroid, tri_lo, tri_hi))  # np.take: a quarter of indexing's time
        goes_left = _sah_left(*rows, segment, c)
        half = _partition(order, positions, segment, np.r_[0, np.cumsum(c)[:-1]], goes_left)
        left[todo] = len(start) + 2 * np.arange(len(todo))
        level += 1
        start = np.r_[start, np.stack([s, s + half], 1).ravel()]
        count = np.r_[count, np.stack([half, c - half], 1).ravel()]
        left = np.r_[left, np.full(2 * len(todo), -1)]
        depth = np.r_[depth, np.full(2 * len(todo), level)]
        todo = len(start) - 2 * len(todo) + np.flatnonzero(count[-2 * len(todo) :] > LEAF)
    return start, count, left, depth, order


def _boxes(sorted_corners, start, count, left, depth):
    """Node boxes: leaves from their triangles, inner nodes from their children, deepest first."""
    lo, hi = np.empty((len(start), 3)), np.empty((len(start), 3))
    leaves = np.flatnonzero(left < 0)
    leaves = leaves[np.argsort(start[leaves])]
    lo[leaves] = np.minimum.reduceat(corner_min(sorted_corners), start[leaves])
    hi[leaves] = np.maximum.reduceat(corner_max(sorted_corners), start[leaves])
    for level in range(depth.max(), -1, -1):
        inner = np.flatnonzero((depth == level) & (left >= 0))
        lo[inner] = np.minimum(lo[left[inner]], lo[left[inner] + 1])
        hi[inner] = np.maximum(hi[left[inner]], hi[left[inner] + 1])
    return lo, hi


def _collapse(left):
    """The wide nodes: each binary node kept takes its descendants three levels down (a leaf stops
    early). Returns the binary node of every child slot (N, WIDTH), −1 where empty, and the binary
    node of every wide node, both in breadth-first order."""
    rows, kept, level = [], [np.zeros(1, int)], np.zeros(1, int)
    while len(level):
        slots = level[:, None]
        for _ in range(3):
            inner = (slots >= 0) & (left[np.maximum(slots, 0)] >= 0)
            first = left[np.maximum(slots, 0)]
            slots = np.concatenate([np.where(inner, first, slots), np.where(inner, first + 1, -1)], 1)
        rows.append(slots)
        level = slots[(slots >= 0) & (left[np.maximum(slots, 0)] >= 0)]
        kept.append(level)
    return np.concatenate(rows), np.concatenate(kept)


def build(corners: ArrayLike) -> BVH:
    """The BVH of triangles `corners` (T, 3, 3)."""
    corners = np.asarray(corners, float)
    T = len(corners)
    v0 = corners[:, 0]
    e1, e2 = corners[:, 1] - v0, corners[:, 2] - v0
    components = np.concatenate([v0, e1, e2], 1).T.copy()
    if not T:
        empty = np.zeros((0, 3), np.float32)
        return BVH(
            np.zeros((0, 3, WIDTH), np.float32),
            np.zeros((0, 3, WIDTH), np.float32),
            np.zeros((0, WIDTH), np.int64),
            np.zeros((2, 3), np.float32),
            empty,
            empty,
            np.zeros((0, LEAF), np.int64),
            np.zeros(0, np.int64),
            np.zeros((0, 4, LEAF)),
            np.zeros((0, 2, LEAF)),
            components,
        )
    start, count, left, depth, order = _binary(corners)
    lo, hi = _boxes(corners[order], start, count, left, depth)
    # Boxes are tested in float32 (half the memory traffic): widened by far more than its rounding.
    pad = 1e-5 * np.abs(np.concatenate([lo, hi])).max()
    lo, hi = (lo - pad).astype(np.float32), (hi + pad).astype(np.float32)
    slots, wide = _collapse(left)
    leaves = np.flatnonzero(left < 0)
    leaf_id = np.full(len(left), -1)
    leaf_id[leaves] = np.arange(len(leaves))
    wide_id = np.full(len(left), -1)
    wide_id[wide] = np.arange(len(wide))
    safe = np.maximum(slots, 0)
    child = np.where(slots < 0, EMPTY, np.where(left[safe] < 0, -1 - leaf_id[safe], wide_id[safe]))
    if left[0] < 0:  # a single leaf: the root holds it
        child = np.array([[-1] + [EMPTY] * (WIDTH - 1)])
    slot = np.arange(LEAF)
    leaf_tris = np.where(slot < count[leaves, None], order[np.minimum(start[leaves, None] + slot, T - 1)], -1)
    planes, margins = _planes(v0, e1, e2, np.abs(corners).max())
    return BVH(
        lo[safe].transpose(0, 2, 1).copy(),
        hi[safe].transpose(0, 2, 1).copy(),
        child,
        np.stack([lo[0], hi[0]]),
        lo[leaves],
        hi[leaves],
        leaf_tris,
        count[leaves],
        planes[:, leaf_tris].transpose(1, 0, 2),
        margins[:, leaf_tris].transpose(1, 0, 2),
        components,
        triangle_planes(v0, e1, e2) if T <= DENSE else None,
    )


def _planes(v0, e1, e2, reach):
    """Each triangle's plane (n, c) with n = e1 × e2 and c = n·v0, and the margins beyond which
    Möller–Trumbore's rounding cannot turn a ray's side of the plane or the sign of n·d: 1e-12 of
    |e1|·|e2| times the coordinates' reach, and times 1 (unit directions). Padding slots (−1)
    read the last triangle, which a culling test ignores."""
    n = np.cross(e1, e2)
    scale = 1e-12 * np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1)
    return np.concatenate([n.T, np.einsum("ij,ij->i", n, v0)[None]]), np.stack([scale * (reach + 1.0), scale])


def intersect_triangles(
    bvh: BVH, tri: ArrayLike, origin: np.ndarray, direction: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Möller–Trumbore: distance and barycentrics (u, v) of rays against triangles, inf on a miss;
    BLOCK pairs at a time (their temporaries in cache, the memory of one block reused by the next)."""
    tri = np.asarray(tri)
    blocks = [
        _block_hits(bvh, tri[None, s : s + BLOCK], origin[s : s + BLOCK], direction[s : s + BLOCK])
        for s in range(0, len(tri), BLOCK)
    ]
    if not blocks:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    return tuple(np.concatenate([block[k][0] for block in blocks]) for k in range(3))


def _dot(a, b):
    """a · b by components, summed as NumPy's einsum sums three terms (the ray tracer's earlier
    versions used it: the same hits, to the last bit)."""
    return (a[0] * b[0] + a[2] * b[2]) + a[1] * b[1]


def _cross(a, b):
    """a × b by components (3, ...), broadcast."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _squared(v):
    """|v|² by components, summed as `_dot` sums."""
    return _dot(v, v)


def _block_hits(bvh, tri, o, d):
    """Möller–Trumbore for rays (n, 3) against blocks of triangles (k, n), −1 for none (slot-major,
    so that every operation runs along the n rays): distance (inf on a miss) and barycentrics u, v,
    all (k, n)."""
    c = np.take(bvh.corners, np.maximum(tri, 0), axis=1)  # np.take: a third of indexing's time
    v0, e1, e2 = c[0:3], c[3:6], c[6:9]
    o, d = o.T, d.T
    p = _cross(d, e2)
    det = _dot(e1, p)
    ok = (np.abs(det) > EPSILON) & (tri >= 0)
    inv = 1.0 / np.where(ok, det, 1.0)
    s = (o[0] - v0[0], o[1] - v0[1], o[2] - v0[2])
    u = _dot(s, p) * inv
    q = _cross(s, e1)
    v = _dot(d, q) * inv
    t = _dot(e2, q) * inv
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1)
    return np.where(hit, t, np.inf), u, v


def _spread_table():
    """Every 10-bit integer with two zero bits inserted between its bits (Morton interleaving)."""
    x = np.arange(1024, dtype=np.uint64)
    for shift, mask in ((16, 0x030000FF), (8, 0x0300F00F), (4, 0x030C30C3), (2, 0x09249249)):
        x = (x | (x << np.uint64(shift))) & np.uint64(mask)
    return x


SPREAD = _spread_table()


def _morton(points, bits):
    """Morton codes of (3, n) points quantized to `bits` per axis over their extent."""
    lo, hi = points.min(1), points.max(1)
    top = (1 << bits) - 1
    scale = top / np.maximum(hi - lo, 1e-30)
    q = [np.minimum(((points[k] - lo[k]) * scale[k]).astype(np.intp), top) << (10 - bits) for k in range(3)]
    return SPREAD[q[0]] | (SPREAD[q[1]] << np.uint64(1)) | (SPREAD[q[2]] << np.uint64(2))


def _coherent_order(origin, direction, octant, grouped):
    """The rays sorted by direction octant, then (unless `grouped`: rays that travel together are
    already next to each other) by origin, then direction, along Morton curves."""
    if grouped:
        return np.argsort(octant, kind="stable")
    key = (octant.astype(np.uint64) << np.uint64(60)) | (_morton(origin, 10) << np.uint64(30)) | _morton(direction, 7)
    return np.argsort(key)


@dataclass
class Bounds:
    """Interval bounds of groups of rays: packets, their parts, single rays."""

    o_lo: np.ndarray  # (3, N) float32 bounds of the group's origins and inverse directions
    o_hi: np.ndarray
    i_lo: np.ndarray
    i_hi: np.ndarray
    t_lo: np.ndarray  # (N,) and of their segments
    t_hi: np.ndarray
    single: bool = False  # single rays: lower and upper bounds are the same

    def directions(self, group: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Float64 bounds of the unit directions of groups `group` (one octant each: d = 1 / i), (3, m) each."""
        return _widened(1.0 / self.i_hi[:, group], 1.0 / self.i_lo[:, group])


@dataclass
class Packets:
    """Rays regrouped by packets of PACKET = FAN² rays, each cut into FAN parts of FAN rays (a
    packet's rays share their octant; −1 pads). Group g of a level holds groups FAN·g .. FAN·g +
    FAN − 1 of the next: packets, parts, rays."""

    ray: np.ndarray  # (P·PACKET,) ray index, −1 for padding (which repeats the packet's first ray)
    levels: list  # Bounds of the packets, of their parts and of each ray


def _coarser(b):
    """The bounds of groups of FAN consecutive groups of bounds b."""
    n = len(b.t_lo) // FAN

    def fold(f, a):
        return _fold(f, a.reshape(a.shape[:-1] + (n, FAN)))

    return Bounds(
        fold(np.minimum, b.o_lo),
        fold(np.maximum, b.o_hi),
        fold(np.minimum, b.i_lo),
        fold(np.maximum, b.i_hi),
        fold(np.minimum, b.t_lo),
        fold(np.maximum, b.t_hi),
    )


def _packets(ray, octant, origin, inv_dir, t_min, t_max):
    """Packets of the sorted rays `ray` (octants `octant`): each octant's run padded to whole packets."""
    first = np.flatnonzero(np.r_[True, octant[1:] != octant[:-1]])
    size = np.diff(np.r_[first, len(ray)])
    padded = -(-size // PACKET) * PACKET
    slot = ranges(np.cumsum(padded) - padded, size)
    grid = np.full(padded.sum(), -1)
    grid[slot] = ray
    grid = grid.reshape(-1, PACKET)
    real = grid >= 0
    filled = np.where(real, grid, grid[:, :1]).ravel()
    o, i = origin[:, filled], inv_dir[:, filled]
    lo = np.where(real.ravel(), t_min[filled], np.inf).astype(np.float32)
    hi = np.where(real.ravel(), t_max[filled], -np.inf).astype(np.float32)
    rays = Bounds(o, o, i, i, lo, hi, single=True)
    parts = _coarser(rays)
    return Packets(grid.ravel(), [_coarser(parts), parts, rays])


def _fold(ufunc, a):
    """ufunc reduced over the last axis (a power of two) by halves: whole-array operations, which
    NumPy runs much faster than a reduction along a short axis."""
    while a.shape[-1] > 1:
        half = a.shape[-1] // 2
        a = ufunc(a[..., :half], a[..., half:])
    return a[..., 0]


def _enters(b, g, lo, hi):
    """Whether any ray of groups g (m,) with bounds b may enter boxes (lo, hi) (m, 3, k)."""
    enter, leave = _slab(b, g, lo, hi)
    return enter <= leave


def _slab(b, g, lo, hi):
    """Bounds on where rays of groups g (m,) with bounds b enter and leave boxes (lo, hi) (m, 3, k):
    the least entry and the farthest exit over each group (a single ray's own, for rays)."""
    return _slab_of(b, lambda a: a[..., g, None], lo, hi)


def _children_slab(b, parent, lo, hi):
    """`_slab` of the FAN finer groups (bounds b) of each coarser group `parent` (m,) against one
    box per parent (lo, hi) (m, 3): (m, FAN) each, the FAN groups read as consecutive rows of b."""

    def rows(a):
        return a.reshape(a.shape[:-1] + (-1, FAN))[..., parent, :]

    return _slab_of(b, rows, lo[:, :, None], hi[:, :, None])


def _slab_of(b, take, lo, hi):
    """`_slab` with the groups' bounds read by `take` (arrays (..., N) to (..., m, n)) against
    boxes (m, 3, n) or (m, 3, 1). Whichever way a ray goes along an axis, it crosses the slab's
    planes at (lo − o)·i and (hi − o)·i, entering at the lesser: over a group, lo − o ≥ lo − o_hi
    and hi − o ≤ hi − o_lo, and each product is linear in i, so its bounds lie at the ends of the
    group's interval of i."""
    enter, leave = take(b.t_lo), take(b.t_hi)
    o_lo, i_lo = take(b.o_lo), take(b.i_lo)
    o_hi, i_hi = (o_lo, i_lo) if b.single else (take(b.o_hi), take(b.i_hi))
    for k in range(3):
        to_lo, to_hi = lo[:, k] - o_hi[k], hi[:, k] - o_lo[k]
        if b.single:
            t_lo, t_hi = to_lo * i_lo[k], to_hi * i_lo[k]
            enter, leave = np.maximum(enter, np.minimum(t_lo, t_hi)), np.minimum(leave, np.maximum(t_lo, t_hi))
        else:
            a, c, d, e = to_lo * i_lo[k], to_lo * i_hi[k], to_hi * i_lo[k], to_hi * i_hi[k]
            enter = np.maximum(enter, np.minimum(np.minimum(a, c), np.minimum(d, e)))
            leave = np.minimum(leave, np.maximum(np.maximum(a, c), np.maximum(d, e)))
    return enter, leave


def _reach(bvh, pk):
    """(group, leaf) pairs per level (packets, parts, rays): the leaves the groups may reach,
    breadth-first from the root. A group that enters SPLIT or more children of a node is wider
    than they are: its finer groups go on in its place (a part's rays, a packet's parts)."""
    found = [([np.zeros(0, np.int64)], [np.zeros(0, np.int64)]) for _ in pk.levels]
    top = pk.levels[0]
    n = len(top.t_lo)
    lo, hi = (np.broadcast_to(corner[:, None], (n, 3, 1)) for corner in bvh.root)
    todo = [(0, np.flatnonzero(_enters(top, np.arange(n), lo, hi)[:, 0]), None)]
    while todo:
        level, group, node = todo.pop()
        node = np.zeros(len(group), np.int64) if node is None else node
        if len(group) > PAIRS:  # in cache-sized batches
            todo += [(level, group[s : s + PAIRS], node[s : s + PAIRS]) for s in range(PAIRS, len(group), PAIRS)]
            group, node = group[:PAIRS], node[:PAIRS]
        child, lo, hi = (np.take(a, node, axis=0) for a in (bvh.child, bvh.lo, bvh.hi))
        enters = _enters(pk.levels[level], group, lo, hi) & (child != EMPTY)
        wide = (enters.sum(1) >= SPLIT[level]) if level + 1 < len(pk.levels) else np.zeros(len(group), bool)
        for finer in (False, True) if wide.any() else (False,):
            pair, slot = np.nonzero(enters & (wide == finer)[:, None])
            g, c = group[pair], child[pair, slot]
            if finer:  # the finer groups that may enter each child
                enter, leave = _children_slab(
                    pk.levels[level + 1], g, bvh.lo[node[pair], :, slot], bvh.hi[node[pair], :, slot]
                )
                sub, part = np.nonzero(enter <= leave)
                level_c, g, c = level + 1, g[sub] * FAN + part, c[sub]
            else:
                level_c = level
            leaf = c < 0
            found[level_c][0].append(g[leaf])
            found[level_c][1].append(-1 - c[leaf])
            if (~leaf).any():
                todo.append((level_c, g[~leaf], c[~leaf]))
    return [(np.concatenate(groups), np.concatenate(leaves)) for groups, leaves in found]


def _widened(lo, hi):
    """Float64 bounds of values whose float32 roundings lie in [lo, hi]."""
    lo, hi = lo.astype(float), hi.astype(float)
    return lo - np.abs(lo) * 2.0**-22 - 1e-38, hi + np.abs(hi) * 2.0**-22 + 1e-38


def _moving_away(bvh, b, group, leaf):
    """Whether every ray of each group (bounds b) starts on one side of each triangle plane of its
    leaf (clear of it by the margin) and moves further to that side: then none can hit the leaf at
    a distance > 0 (a shadow ray leaving the surface it starts on, say)."""
    plane, margin = (np.take(a, leaf, axis=0) for a in (bvh.leaf_planes, bvh.leaf_margin))  # (m, 4|2, LEAF)
    o_lo, o_hi = _widened(b.o_lo[:, group], b.o_hi[:, group])  # (3, m)
    d_lo, d_hi = b.directions(group)
    side, heading = [-plane[:, 3], -plane[:, 3]], [0.0, 0.0]  # [least, most] of n·o − c and of n·d
    for k in range(3):
        n = plane[:, k]
        for bounds, out in (((o_lo, o_hi), side), ((d_lo, d_hi), heading)):
            at_lo, at_hi = n * bounds[0][k, :, None], n * bounds[1][k, :, None]
            out[0] = out[0] + np.minimum(at_lo, at_hi)
            out[1] = out[1] + np.maximum(at_lo, at_hi)
    front = (side[0] > margin[:, 0]) & (heading[0] > margin[:, 1])
    back = (side[1] < -margin[:, 0]) & (heading[1] < -margin[:, 1])
    slot = np.arange(LEAF)
    return ((front | back) | (slot >= bvh.leaf_size[leaf, None])).all(1)


def _candidates(bvh, pk):
    """(ray, leaf, entry) of every ray that enters the box of a leaf its packet may reach: the
    pairs found by `_reach` at each level, less the leaves their group is moving away from, pass
    their leaves to the next level's groups, which test the leaf box again, down to single rays."""
    found = _reach(bvh, pk)
    out = [(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.float32))]
    for level in range(len(pk.levels)):
        group, leaf = found[level]
        for s in range(0, len(group), PAIRS):
            out.append(_finer_candidates(bvh, pk, level, group[s : s + PAIRS], leaf[s : s + PAIRS]))
    return tuple(np.concatenate(c) for c in zip(*out, strict=True))


def _finer_candidates(bvh, pk, level, group, leaf):
    """The candidates of (group, leaf) pairs at `level` (each group may enter its leaf's box):
    level after level, the leaves a group moves away from are dropped, then each of its FAN finer
    groups tests the leaf's box, down to rays."""
    last = len(pk.levels) - 1
    lo, hi = np.take(bvh.leaf_lo, leaf, axis=0), np.take(bvh.leaf_hi, leaf, axis=0)
    if level == last:  # rays the traversal brought here: their entry distance
        return pk.ray[group], leaf, _slab(pk.levels[last], group, lo[:, :, None], hi[:, :, None])[0][:, 0]
    while True:
        near = ~_moving_away(bvh, pk.levels[level], group, leaf)
        group, leaf, lo, hi = group[near], leaf[near], lo[near], hi[near]
        enter, leave = _children_slab(pk.levels[level + 1], group, lo, hi)
        pair, slot = np.nonzero(enter <= leave)
        group, leaf, lo, hi, level = group[pair] * FAN + slot, leaf[pair], lo[pair], hi[pair], level + 1
        if level == last:
            return pk.ray[group], leaf, enter[pair, slot]


def _rounds(ray, entry):
    """The candidates, ordered by ray then entry distance, as rounds: round r holds (the positions of)
    the r-th candidate of every ray that has one."""
    # entries are ≥ t_min ≥ 0: their float32 bits sort as the distances do
    order = np.argsort((ray.astype(np.uint64) << np.uint64(32)) | entry.view(np.uint32).astype(np.uint64))
    ray = ray[order]
    first = np.ones(len(ray), bool)
    first[1:] = ray[1:] != ray[:-1]
    start = np.flatnonzero(first)
    count = np.diff(np.r_[start, len(ray)])
    most_first = np.argsort(-count)
    start, fewer = start[most_first], -count[most_first]  # ascending
    return order, [start[: np.searchsorted(fewer, -r)] + r for r in range(-fewer[0] if len(fewer) else 0)]


def _traverse_chunk(bvh, origin, direction, t_min, rays32, best, ray, octant, mode):
    """Candidates of rays `ray` (sorted), then their triangles, round by round (see the module)."""
    best_t, best_tri = best[0], best[1]
    pk = _packets(ray, octant, *rays32, t_min, best_t)
    cand_ray, cand_leaf, cand_entry = _candidates(bvh, pk)
    if mode == "all":
        return _all_hits(bvh, cand_ray, cand_leaf, origin, direction, t_min, best_t)
    order, rounds = _rounds(cand_ray, cand_entry)
    cand_ray, cand_leaf, cand_entry = cand_ray[order], cand_leaf[order], cand_entry[order]
    for c in rounds:
        rr = cand_ray[c]
        live = (cand_entry[c] <= best_t[rr]) if mode == "closest" else (best_tri[rr] < 0)
        for width, block in _blocks(bvh, cand_leaf, c[live]):
            _leaf_round(bvh, cand_leaf[block], cand_ray[block], width, origin, direction, t_min, best)


def _blocks(bvh, leaf, candidates):
    """The candidates in blocks of leaves of one size (no padded triangle tested), each of about
    BLOCK triangle tests: (size, candidates) pairs."""
    size = bvh.leaf_size[leaf[candidates]]
    candidates = candidates[np.argsort(size, kind="stable")]
    bounds = np.r_[0, np.cumsum(np.bincount(size, minlength=LEAF + 1))]
    for width in range(1, LEAF + 1):
        step = BLOCK // width
        for s in range(bounds[width], bounds[width + 1], step):
            yield width, candidates[s : min(s + step, bounds[width + 1])]


def _leaf_round(bvh, leaf, ray, width, origin, direction, t_min, best):
    """Rays (one candidate leaf each, of `width` triangles, no ray twice) against their leaf's
    triangles; keep the nearer hits."""
    best_t, best_tri, best_u, best_v = best
    tri = bvh.leaf_tris[leaf, :width].T
    t, u, v = _block_hits(bvh, tri, origin[ray], direction[ray])
    t[t <= t_min[ray]] = np.inf
    nearest = t.min(0)
    better = np.flatnonzero(nearest < best_t[ray])
    k = np.argmin(t[:, better], axis=0)
    r = ray[better]
    best_t[r], best_tri[r] = nearest[better], tri[k, better]
    best_u[r], best_v[r] = u[k, better], v[k, better]


def _all_hits(bvh, ray, leaf, origin, direction, t_min, t_max):
    """(ray, distance, triangle) of every hit of the candidates in (t_min, t_max)."""
    parts = [(np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int64))]
    for width, block in _blocks(bvh, leaf, np.arange(len(ray))):
        r, tri = ray[block], bvh.leaf_tris[leaf[block], :width].T
        t, _, _ = _block_hits(bvh, tri, origin[r], direction[r])
        k, row = np.nonzero((t > t_min[r]) & (t < t_max[r]))
        parts.append((r[row], t[k, row], tri[k, row]))
    return tuple(np.concatenate(p) for p in zip(*parts, strict=True))


def _prepare(origin, direction, grouped):
    """Origins and inverse directions in float32, by component (3, n); the rays' coherent order and
    their octants in that order."""
    direction = np.ascontiguousarray(direction.T)
    # a huge finite 1/d for d = 0 keeps 0·(1/d) = 0 on a slab's plane (no NaN); boxes in float32
    inv_dir = (1.0 / np.where(np.abs(direction) < 1e-30, np.copysign(1e-30, direction), direction)).astype(np.float32)
    origin = np.ascontiguousarray(origin.T, dtype=np.float32)
    sign = np.signbit(direction)
    octant = (sign[0] | (sign[1] << 1) | (sign[2] << 2)).astype(np.uint8)
    order = _coherent_order(origin, direction.astype(np.float32), octant, grouped)
    return origin, inv_dir, order, octant[order]


def disc_may_meet(bvh: BVH, origin: np.ndarray, centre: ArrayLike, radius: float) -> np.ndarray:
    """Whether any segment from a point `origin` (n, 3) to a point of the disc of `radius` about
    `centre` facing it (the cone of shadow rays towards an extended light, course §10.2) may meet a
    triangle.
    The cones descend the tree into the boxes that both their box of segments may enter (the same
    interval tests as a packet's) and their cone does not pass clear of (the boxes' bounding
    spheres); then each triangle of the leaves reached is left out when the cone lies wholly on one
    side of its plane, or misses its bounding sphere. False is certain; True is only possible."""
    n = len(origin)
    if not n or not len(bvh.leaf_tris):
        return np.zeros(n, bool)
    C = np.asarray(centre, float)
    cone = _Cone(origin, C - origin, radius, CONE_MARGIN * (np.abs(C).max() + np.abs(origin).max() + radius))
    meets = np.zeros(n, bool)
    for c, leaf in _cone_leaves(bvh, cone, _segment_box(origin, *_disc_bounds(C, radius, cone.axis, origin))):
        meets[c[_cone_near_triangles(bvh, cone.take(c), leaf).any(1)]] = True
    return meets


@dataclass
class _Cone:
    """The segments from each apex P (n, 3) to the points of a disc of `radius` facing it, its centre
    at P + axis·length."""

    apex: np.ndarray
    towards: np.ndarray  # (n, 3) from the apex to the disc's centre
    radius: float
    margin: float  # how far beyond the cone a sphere must lie (rounding)

    def __post_init__(self):
        self.length = np.linalg.norm(self.towards, axis=1)
        self.axis = self.towards / self.length[:, None]

    def take(self, at: np.ndarray) -> "_Cone":
        """The cones `at`."""
        return _Cone(self.apex[at], self.towards[at], self.radius, self.margin)

    def misses(self, centre: np.ndarray, rho: np.ndarray) -> np.ndarray:
        """Whether spheres (centres (3, m, k), radii (m, k), k per cone) lie clear of the cones: at
        height h = (B − P)·axis and distance d off the axis, beyond the side (d·cos α − h·sin α > ρ,
        tan α = radius / length) or the ends (h < −ρ, h > length + ρ)."""
        rho = rho + self.margin
        v = centre - self.apex.T[:, :, None]
        axis = self.axis.T[:, :, None]
        h = _dot(v, axis)
        d = np.sqrt(_squared(_cross(v, axis)))  # not sqrt(|v|² − h²), which loses d near the axis
        length = self.length[:, None]
        return (d * length - h * self.radius > rho * np.hypot(length, self.radius)) | (h < -rho) | (h > length + rho)


def _disc_bounds(C, radius, w, origin):
    """Bounds (lo, hi) on the vectors from each origin to the points of the disc about C facing it
    (unit normal ±w): the disc reaches radius·sqrt(1 − w_k²) from its centre along axis k."""
    reach = radius * np.sqrt(np.maximum(1.0 - w * w, 0.0)) * (1 + 1e-9) + 1e-12 * (radius + np.abs(C).max())
    return C - reach - origin, C + reach - origin


def _segment_box(origin, d_lo, d_hi):
    """Bounds of the segments from each origin to origin + D, D within [d_lo, d_hi] (one group each)."""
    n = len(origin)
    o = np.ascontiguousarray(origin.T, dtype=np.float32)
    straddles = (d_lo <= 0) & (d_hi >= 0)  # no bound on 1/D along that axis
    with np.errstate(divide="ignore"):
        i_lo = np.where(straddles, -1e30, 1.0 / d_hi).T.astype(np.float32)
        i_hi = np.where(straddles, 1e30, 1.0 / d_lo).T.astype(np.float32)
    return Bounds(o, o, i_lo, i_hi, np.zeros(n, np.float32), np.ones(n, np.float32), False)


def _cone_leaves(bvh, cone, box):
    """(cones, leaves) batches: the leaves reached breadth-first through the boxes each cone's box
    of segments `box` may enter and whose bounding spheres the cone does not miss."""
    todo = [(np.arange(len(cone.apex)), np.zeros(len(cone.apex), np.int64))]
    while todo:
        c, node = todo.pop()
        if len(c) > PAIRS:
            todo += [(c[s : s + PAIRS], node[s : s + PAIRS]) for s in range(PAIRS, len(c), PAIRS)]
            c, node = c[:PAIRS], node[:PAIRS]
        lo32, hi32, child = (np.take(a, node, axis=0) for a in (bvh.lo, bvh.hi, bvh.child))  # (m, 3, WIDTH)
        enters = _enters(box, c, lo32, hi32) & (child != EMPTY)
        lo, hi = lo32.astype(float).transpose(1, 0, 2), hi32.astype(float).transpose(1, 0, 2)
        enters &= ~cone.take(c).misses((lo + hi) / 2, np.sqrt(_squared(hi - lo)) / 2)
        pair, slot = np.nonzero(enters)
        c, reached = c[pair], child[pair, slot]
        leaf = reached < 0
        if leaf.any():
            yield c[leaf], -1 - reached[leaf]
        if (~leaf).any():
            todo.append((c[~leaf], reached[~leaf]))


def _cone_near_triangles(bvh, cone, leaf):
    """(m, LEAF): whether each cone (one per leaf) may meet each triangle of its leaf: not when the
    apex and the whole disc (n·C − c ± radius·|n × axis|) lie beyond the plane's margin on one side
    of the triangle's plane n·x = c, nor when the cone misses the triangle's bounding sphere."""
    plane, margin = bvh.leaf_planes[leaf], bvh.leaf_margin[leaf][:, 0]  # (m, 4, LEAF), (m, LEAF)
    normal, offset = plane[:, :3], plane[:, 3]
    side_P = np.einsum("mkl,mk->ml", normal, cone.apex) - offset
    side_C = np.einsum("mkl,mk->ml", normal, cone.apex + cone.towards) - offset
    spread = cone.radius * np.sqrt(_squared(_cross(normal.transpose(1, 0, 2), cone.axis.T[:, :, None])))
    clear = ((side_P > margin) & (side_C - spread > margin)) | ((side_P < -margin) & (side_C + spread < -margin))
    corners = bvh.corners[:, bvh.leaf_tris[leaf]]  # (9, m, LEAF): v0, e1, e2
    v0, e1, e2 = corners[0:3], corners[3:6], corners[6:9]
    B = v0 + (e1 + e2) / 3
    rho = np.sqrt(np.max([_squared(B - v0), _squared(B - v0 - e1), _squared(B - v0 - e2)], 0))
    return ~(clear | cone.misses(B, rho)) & (np.arange(LEAF) < bvh.leaf_size[leaf, None])


def closest_hits(
    bvh: BVH,
    origin: np.ndarray,
    direction: np.ndarray,
    t_min: float | np.ndarray,
    t_max: float | np.ndarray,
    any_hit: bool = False,
    grouped: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(distance, triangle, u, v) of each ray's nearest hit in (t_min, t_max), triangle −1 if none;
    with `any_hit`, a ray stops at the first hit found (shadow rays; the dense path finds the nearest
    anyway). `grouped`: rays that travel together are next to each other already (the samples of
    one point), no need to sort them."""
    n = len(origin)
    origin, direction = np.asarray(origin, float), np.asarray(direction, float)
    t_min = np.broadcast_to(np.asarray(t_min, float), n)
    best = (np.array(np.broadcast_to(t_max, n), float), np.full(n, -1), np.zeros(n), np.zeros(n))
    if not n or not len(bvh.leaf_tris):
        return best
    if bvh.dense is not None:
        dense_hits(bvh.dense, partial(intersect_triangles, bvh), origin, direction, t_min, best)
        return best
    o32, i32, order, octant = _prepare(origin, direction, grouped)
    for s in range(0, n, CHUNK):
        _traverse_chunk(
            bvh,
            origin,
            direction,
            t_min,
            (o32, i32),
            best,
            order[s : s + CHUNK],
            octant[s : s + CHUNK],
            "any" if any_hit else "closest",
        )
    return best


def all_hits(
    bvh: BVH,
    origin: np.ndarray,
    direction: np.ndarray,
    t_min: float | np.ndarray,
    t_max: float | np.ndarray,
    grouped: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every hit of the rays in (t_min, t_max): (ray, distance, triangle), in no particular order."""
    n = len(origin)
    origin, direction = np.asarray(origin, float), np.asarray(direction, float)
    t_min = np.broadcast_to(np.asarray(t_min, float), n)
    t_max = np.broadcast_to(np.asarray(t_max, float), n)
    if not n or not len(bvh.leaf_tris):
        return np.zeros(0, int), np.zeros(0), np.zeros(0, int)
    o32, i32, order, octant = _prepare(origin, direction, grouped)
    parts = [
        _traverse_chunk(
            bvh,
            origin,
            direction,
            t_min,
            (o32, i32),
            (t_max, None, None, None),
            order[s : s + CHUNK],
            octant[s : s + CHUNK],
            "all",
        )
        for s in range(0, n, CHUNK)
    ]
    return tuple(np.concatenate(p) for p in zip(*parts, strict=True))
