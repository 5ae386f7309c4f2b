"""A bounding-volume hierarchy over the scene's triangles, built and traversed with NumPy.

Built top-down, one level at a time for all nodes of that level: each node's triangles are
sorted along the longest axis of their centroids' extent and split at the median, down to leaves
of at most LEAF triangles; boxes are merged bottom-up. Traversal keeps a stack per ray and, at each
step, pops one node for every ray still searching (a whole batch at once: a loop per step, none per
ray), visiting the nearer child first so that hits found early prune the farther boxes."""

from dataclasses import dataclass

import numpy as np

LEAF = 4
EPSILON = 1e-12


@dataclass
class BVH:
    lo: np.ndarray  # (N, 3) node boxes
    hi: np.ndarray
    left: np.ndarray  # (N,) first child, -1 for leaves (the second child is left + 1)
    start: np.ndarray  # (N,) first triangle of the node in `order`
    count: np.ndarray  # (N,) number of triangles
    order: np.ndarray  # (T,) triangle indices, each node's contiguous
    leaf_tris: np.ndarray  # (N, LEAF) the triangles of each leaf, padded with −1
    v0: np.ndarray  # (T, 3) first corner and edges of every triangle (Möller–Trumbore)
    e1: np.ndarray
    e2: np.ndarray


def _ranges(start, count):
    """The positions start[i] .. start[i] + count[i] − 1 of every range, concatenated."""
    return np.repeat(start, count) + np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)


def build(corners):
    """The BVH of triangles `corners` (T, 3, 3)."""
    T = len(corners)
    if not T:
        empty = np.zeros((0, 3))
        return BVH(empty, empty, np.zeros(0, int), np.zeros(0, int), np.zeros(0, int), np.zeros(0, int),
                   np.zeros((0, LEAF), int), empty, empty, empty)
    centroid = corners.mean(1)
    order = np.arange(T)
    start, count, left, depth = np.zeros(1, int), np.array([T]), np.full(1, -1), np.zeros(1, int)
    todo = np.flatnonzero(count > LEAF)
    level = 0
    while len(todo):
        s, c = start[todo], count[todo]
        positions = _ranges(s, c)
        segment = np.repeat(np.arange(len(todo)), c)
        points = centroid[order[positions]]
        first = np.r_[0, np.cumsum(c)[:-1]]
        extent = np.maximum.reduceat(points, first) - np.minimum.reduceat(points, first)
        axis = np.argmax(extent, axis=1)[segment]
        order[positions] = order[positions][np.lexsort((points[np.arange(len(points)), axis], segment))]
        half = c // 2
        left[todo] = len(start) + 2 * np.arange(len(todo))
        level += 1
        start = np.r_[start, np.stack([s, s + half], 1).ravel()]
        count = np.r_[count, np.stack([half, c - half], 1).ravel()]
        left = np.r_[left, np.full(2 * len(todo), -1)]
        depth = np.r_[depth, np.full(2 * len(todo), level)]
        todo = len(start) - 2 * len(todo) + np.flatnonzero(count[-2 * len(todo):] > LEAF)
    lo, hi = _boxes(corners[order], start, count, left, depth)
    # Boxes are tested in float32 (half the memory traffic): widened by far more than its rounding.
    pad = 1e-5 * np.abs(np.concatenate([lo, hi])).max()
    lo, hi = (lo - pad).astype(np.float32), (hi + pad).astype(np.float32)
    slot = np.arange(LEAF)
    leaf_tris = np.where((slot < count[:, None]) & (left[:, None] < 0),
                         order[np.minimum(start[:, None] + slot, T - 1)], -1)
    v0 = corners[:, 0]
    return BVH(lo, hi, left, start, count, order, leaf_tris, v0, corners[:, 1] - v0, corners[:, 2] - v0)


def _boxes(sorted_corners, start, count, left, depth):
    """Node boxes: leaves from their triangles, inner nodes from their children, deepest first."""
    lo, hi = np.empty((len(start), 3)), np.empty((len(start), 3))
    leaves = np.flatnonzero(left < 0)
    leaves = leaves[np.argsort(start[leaves])]
    lo[leaves] = np.minimum.reduceat(sorted_corners.min(1), start[leaves])
    hi[leaves] = np.maximum.reduceat(sorted_corners.max(1), start[leaves])
    for level in range(depth.max(), -1, -1):
        inner = np.flatnonzero((depth == level) & (left >= 0))
        lo[inner] = np.minimum(lo[left[inner]], lo[left[inner] + 1])
        hi[inner] = np.maximum(hi[left[inner]], hi[left[inner] + 1])
    return lo, hi


def _slabs(bvh, node, origin, inv_dir):
    """Entry and exit distances of rays into node boxes (the slab method, axis by axis)."""
    enter, leave = None, None
    for k in range(3):
        t0 = (bvh.lo[node, k] - origin[:, k]) * inv_dir[:, k]
        t1 = (bvh.hi[node, k] - origin[:, k]) * inv_dir[:, k]
        near, far = np.minimum(t0, t1), np.maximum(t0, t1)
        enter = near if enter is None else np.maximum(enter, near)
        leave = far if leave is None else np.minimum(leave, far)
    return enter, leave


def _cross(a, b):
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1], a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], 1)


def intersect_triangles(bvh, tri, origin, direction):
    """Möller–Trumbore: distance and barycentrics (u, v) of rays against triangles, inf on a miss."""
    e1, e2 = bvh.e1[tri], bvh.e2[tri]
    p = _cross(direction, e2)
    det = np.einsum("ij,ij->i", e1, p)
    ok = np.abs(det) > EPSILON
    inv = 1.0 / np.where(ok, det, 1.0)
    s = origin - bvh.v0[tri]
    u = np.einsum("ij,ij->i", s, p) * inv
    q = _cross(s, e1)
    v = np.einsum("ij,ij->i", direction, q) * inv
    t = np.einsum("ij,ij->i", e2, q) * inv
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1)
    return np.where(hit, t, np.inf), u, v


def closest_hits(bvh, origin, direction, t_min, t_max, any_hit=False):
    """(distance, triangle, u, v) of each ray's nearest hit in (t_min, t_max), triangle −1 if none;
    with `any_hit`, a ray stops at the first hit found (shadow rays)."""
    n = len(origin)
    best_t, best_tri = t_max.astype(float).copy(), np.full(n, -1)
    best_u, best_v = np.zeros(n), np.zeros(n)
    if not len(bvh.order):
        return best_t, best_tri, best_u, best_v
    # a huge finite 1/d for d = 0 keeps 0·(1/d) = 0 on a slab's plane (no NaN); boxes in float32
    inv_dir = (1.0 / np.where(np.abs(direction) < 1e-30, np.copysign(1e-30, direction), direction)).astype(np.float32)
    box_origin = origin.astype(np.float32)
    # per ray, a stack of nodes whose box it enters, with the entry distance
    width = 2 * int(np.log2(len(bvh.start) + 1)) + 4
    stack, stack_t = np.zeros(n * width, np.int32), np.zeros(n * width, np.float32)  # ray r's at r·width + i
    enter, leave = _slabs(bvh, np.zeros(n, int), box_origin, inv_dir)
    searching = np.flatnonzero((enter <= leave) & (leave > t_min) & (enter < best_t))
    stack_t[searching * width] = enter[searching]
    top = np.zeros(n, np.int64)
    top[searching] = 1
    while len(searching):
        ray = searching
        top[ray] -= 1
        slot = ray * width + top[ray]
        node, entry = stack[slot], stack_t[slot]
        live = entry < best_t[ray]  # a nearer hit found since the box was pushed prunes it
        ray, node = ray[live], node[live]
        leaf = bvh.left[node] < 0
        hit = _leaf_hits(bvh, ray[leaf], node[leaf], origin, direction, t_min, best_t, best_tri, best_u, best_v)
        if any_hit:
            top[hit] = 0
        _push_children(bvh, ray[~leaf], node[~leaf], box_origin, inv_dir, t_min, best_t, stack, stack_t, top, width)
        searching = searching[top[searching] > 0]
    return best_t, best_tri, best_u, best_v


def _push_children(bvh, ray, node, origin, inv_dir, t_min, best_t, stack, stack_t, top, width):
    """Test both children's boxes and push those the ray enters, the nearer on top."""
    first = bvh.left[node]
    o, d = origin[ray], inv_dir[ray]
    hits, entries = [], []
    for child in (first, first + 1):
        enter, leave = _slabs(bvh, child, o, d)
        hits.append((enter <= leave) & (leave > t_min[ray]) & (enter < best_t[ray]))
        entries.append(enter)
    second_nearer = entries[1] < entries[0]
    near = np.where(second_nearer, first + 1, first)
    far = np.where(second_nearer, first, first + 1)
    near_hit = np.where(second_nearer, hits[1], hits[0])
    far_hit = np.where(second_nearer, hits[0], hits[1])
    near_t, far_t = np.minimum(entries[0], entries[1]), np.maximum(entries[0], entries[1])
    for push, child, t in ((far_hit, far, far_t), (near_hit, near, near_t)):
        r = ray[push]
        slot = r * width + top[r]
        stack[slot], stack_t[slot] = child[push], t[push]
        top[r] += 1


def _leaf_hits(bvh, ray, node, origin, direction, t_min, best_t, best_tri, best_u, best_v):
    """Test each ray against the triangles of its leaf (one leaf per ray) and keep the nearest
    hit so far; returns the rays that found one."""
    tri = bvh.leaf_tris[node]  # (n, LEAF)
    rays = np.repeat(ray, LEAF)
    flat = tri.ravel()
    t, u, v = intersect_triangles(bvh, np.maximum(flat, 0), origin[rays], direction[rays])
    t = np.where((flat >= 0) & (t > t_min[rays]), t, np.inf).reshape(-1, LEAF)
    pick = np.argmin(t, axis=1)
    row = np.arange(len(ray))
    nearest = t[row, pick]
    better = nearest < best_t[ray]
    r, k = ray[better], (row * LEAF + pick)[better]
    best_t[r], best_tri[r], best_u[r], best_v[r] = nearest[better], flat[k], u[k], v[k]
    return r
