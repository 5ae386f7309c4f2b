"""Form factors by rays cast from the shooting patch (Malley's method; stochastic radiosity, Neumann et
al. 1995): every element shoots as a patch of its own (`elements.sizes`), casting `element_rays` rays
from stratified points over its area in cosine-distributed stratified directions, and F(patch →
element) is the share of them whose nearest hit is the element's front. The rays are traced against
the scene's own triangles, far fewer than the elements, and each hit is then placed in the element
of its triangle that holds it (`locate`): the same hits, found in fewer steps. Each ray carries
an equal share of the power, so a shot loses exactly what leaves the scene or lands on a back. Its
cost is the rays; its error is noise, ~1/√(hits), which the elements' Gouraud averaging smooths.

Emitting patches, whose light shows every error most (the direct light), are shot by the exact
contour integral with shadow rays (`rays.RayShooter`) instead. Rows are cast in batches of patches:
the patch that shoots and the next ones by unshot power that have no row yet.
"""

from dataclasses import dataclass, field

import numpy as np

from ..raytrace.bvh import build, closest_hits
from .hemicube import frame
from .locate import ElementLocator
from .rays import BATCH_RAYS, triangle_points

# Strata per side of a tile of directions traced together (consecutive tiles fill the tracer's packets);
# it orders the directions drawn for a patch's origins, so the seed's results depend on it.
TILE = 8
MAX_KEPT_HITS = 1 << 28  # elements × rays per element: the rows kept (8 bytes a hit) stay under 2 GiB


def _cells(count):
    """The √count × √count grid `stratified` jitters: its side and each cell's row and column."""
    side = int(np.sqrt(count))
    i, j = np.divmod(np.arange(side * side), side)
    return side, i, j


def stratified(count: int, rng: np.random.Generator, copies: int = 1) -> np.ndarray:
    """`copies` sets of `count` points of the unit square, (copies · count, 2) one set after another:
    each one point per cell of a √count × √count jittered grid (the rest, if count is not a square,
    uniform)."""
    side, i, j = _cells(count)
    grid = (np.stack([i, j], 1) + rng.random((copies, side * side, 2))) / side
    return np.concatenate([grid, rng.random((copies, count - side * side, 2))], 1).reshape(-1, 2)


def tile_order(count: int) -> np.ndarray:
    """`stratified`'s points reordered (a permutation (count,)) by TILE × TILE tiles of its grid:
    consecutive points then lie close together, and so do their directions (a packet's rays)."""
    side, i, j = _cells(count)
    return np.r_[np.lexsort((j % TILE, i % TILE, j // TILE, i // TILE)), np.arange(side * side, count)]


def cosine_directions(u: np.ndarray) -> np.ndarray:
    """Cosine-distributed directions (n, 3) about +z from points of the unit square (n, 2): a uniform
    point of the disc (Shirley's concentric map), lifted to the hemisphere (Malley)."""
    a, b = 2 * u[:, 0] - 1, 2 * u[:, 1] - 1
    first = np.abs(a) > np.abs(b)
    r = np.where(first, a, b)
    phi = np.where(first, np.pi / 4 * b / np.where(a == 0, 1, a), np.pi / 2 - np.pi / 4 * a / np.where(b == 0, 1, b))
    x, y = r * np.cos(phi), r * np.sin(phi)
    return np.stack([x, y, np.sqrt(np.maximum(0.0, 1 - x * x - y * y))], 1)


@dataclass
class StochasticShooter:
    """Rows F(patch → element) from rays cast by the patches against the scene's triangles, each hit
    placed in its element."""

    blockers: np.ndarray  # (T, 3, 3) the scene's triangles, which the elements tile
    locate: ElementLocator  # the element at a point of a scene triangle
    normal: np.ndarray  # (N, 3) the elements' receiving sides
    offset: float
    seed: int = 0
    rows: dict = field(default_factory=dict)  # patch → (elements hit, front hits per element, rays cast)

    def __post_init__(self):
        self.bvh = build(self.blockers)
        self.rng = np.random.default_rng(self.seed)

    def cast(self, corners: np.ndarray, normals: np.ndarray, patches: np.ndarray, counts: np.ndarray) -> None:
        """Cast `counts` (k,) rays from each patch (corners (k, 3, 3), normals (k, 3)) and keep their rows."""
        for count in np.unique(counts):
            same = np.flatnonzero(counts == count)
            step = max(1, BATCH_RAYS // int(count))
            for s in range(0, len(same), step):
                chosen = same[s : s + step]
                self._cast(corners[chosen], normals[chosen], patches[chosen], int(count))

    def _cast(self, corners, normals, patches, count):
        """Cast `count` rays from each of the patches (corners (k, 3, 3), normals (k, 3)) at once."""
        k = len(patches)
        # each patch's directions by tiles of their strata: rays that travel together side by side
        local = cosine_directions(stratified(count, self.rng, k)).reshape(k, count, 3)[:, tile_order(count)]
        direction = (local @ frame(normals).transpose(0, 2, 1)).reshape(-1, 3)
        points = stratified(count, self.rng, k).reshape(k, count, 2)
        shuffle = self.rng.permuted(np.broadcast_to(np.arange(count), (k, count)), axis=1)  # whole points
        where = np.take_along_axis(points, shuffle[..., None], 1)
        origin = (triangle_points(corners[:, None], where) + self.offset * normals[:, None]).reshape(-1, 3)
        _, triangle, u, v = closest_hits(self.bvh, origin, direction, 0.0, np.inf, grouped=True)
        front = triangle >= 0
        hit = np.full(len(triangle), -1)
        hit[front] = self.locate(triangle[front], u[front], v[front])
        front[front] = np.einsum("ij,ij->i", direction[front], self.normal[hit[front]]) < 0
        size = len(self.normal)
        keys, hits = np.unique(np.repeat(np.arange(k), count)[front] * size + hit[front], return_counts=True)
        bounds = np.searchsorted(keys, np.arange(k + 1) * size)
        for i, p in enumerate(patches):
            lo, hi = bounds[i], bounds[i + 1]
            self.rows[int(p)] = ((keys[lo:hi] - i * size).astype(np.int32), hits[lo:hi].astype(np.int32), count)

    def row(self, p: int) -> tuple[np.ndarray, np.ndarray]:
        """F(p → e) from the rays cast (`cast` first): the elements reached (ascending) and their F."""
        elements, hits, count = self.rows[p]
        return elements, (hits / count).astype(np.float32)


@dataclass
class PatchRays:
    """Rows for progressive refinement by patch rays: emitters by `exact` (a RayShooter, `_row` picks
    it), the other patches by `rays` (a StochasticShooter), cast `batch` patches at a time."""

    exact: object
    rays: StochasticShooter
    emitting: np.ndarray  # (P,) bool
    counts: np.ndarray  # (P,) rays each patch casts
    batch: int = 256

    def __post_init__(self):
        self.cast = np.zeros(len(self.emitting), bool)

    def row(self, patches, p: int, power: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """F(p → e) (`StochasticShooter.row`) from the rays of p (not an emitter), cast with those of
        the patches with the most unshot `power` (P,) that have none yet."""
        if not self.cast[p]:
            waiting = np.flatnonzero(~self.emitting & ~self.cast & (power > 0))
            chosen = np.unique(np.r_[p, waiting[np.argsort(-power[waiting], kind="stable")[: self.batch]]])
            self.rays.cast(patches.corners[chosen], patches.normal[chosen], chosen, self.counts[chosen])
            self.cast[chosen] = True
        return self.rays.row(p)
