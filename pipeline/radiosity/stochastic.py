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
from .rays import triangle_points

BATCH_RAYS = 1 << 18  # rays cast per call of the tracer
MAX_KEPT_HITS = 1 << 28  # elements × rays per element: the rows kept (8 bytes a hit) stay under 2 GiB


def stratified(count: int, rng: np.random.Generator) -> np.ndarray:
    """`count` points (count, 2) of the unit square, one per cell of a √count × √count jittered grid
    (the rest, if count is not a square, uniform)."""
    side = int(np.sqrt(count))
    i, j = np.divmod(np.arange(side * side), side)
    grid = (np.stack([i, j], 1) + rng.random((side * side, 2))) / side
    return np.vstack([grid, rng.random((count - side * side, 2))])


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
        ends = np.cumsum(counts)
        first = 0
        while first < len(patches):
            last = max(first + 1, int(np.searchsorted(ends, ends[first] - counts[first] + BATCH_RAYS, "right")))
            chosen = slice(first, last)
            self._cast(corners[chosen], normals[chosen], patches[chosen], counts[chosen])
            first = last

    def _cast(self, corners, normals, patches, counts):
        k = len(patches)
        frames = np.repeat(np.stack([frame(m) for m in normals]), counts, 0)  # (n, 3, 3), columns u, v, normal
        local = np.concatenate([cosine_directions(stratified(c, self.rng)) for c in counts])
        direction = np.einsum("nij,nj->ni", frames, local)
        where = np.concatenate([stratified(c, self.rng)[self.rng.permutation(c)] for c in counts])
        origin = triangle_points(np.repeat(corners, counts, 0), where) + self.offset * np.repeat(normals, counts, 0)
        _, triangle, u, v = closest_hits(self.bvh, origin, direction, 0.0, np.inf)
        front = triangle >= 0
        hit = np.full(len(triangle), -1)
        hit[front] = self.locate(triangle[front], u[front], v[front])
        front[front] = np.einsum("ij,ij->i", direction[front], self.normal[hit[front]]) < 0
        size = len(self.normal)
        keys, hits = np.unique(np.repeat(np.arange(k), counts)[front] * size + hit[front], return_counts=True)
        bounds = np.searchsorted(keys, np.arange(k + 1) * size)
        for i, p in enumerate(patches):
            lo, hi = bounds[i], bounds[i + 1]
            self.rows[int(p)] = ((keys[lo:hi] - i * size).astype(np.int32), hits[lo:hi].astype(np.int32), counts[i])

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
