"""Course §10.2 shadow rays: the RGB visibility of each light from shaded points. A blocker of
alpha t and transmission k_t lets (1 − t) + t·k_t through (unbent: shadow rays do not refract).
Any opaque hit ends a shadow ray; otherwise the see-through surfaces it passes are taken nearest
first, up to `max_layers` of them.
Shadow rays to a point or spot light are cast through the light's own view (`lightview`), those to
a sun through the hierarchy. An extended light (radius > 0) is a disc facing the point, sampled in
strata (soft shadows); its visibility is the mean over the samples, deterministic for a given seed.
The samples of a point are traced together through the hierarchy; no sample is traced from a point
whose whole cone to the disc meets nothing."""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import models
from ..meshes.normals import unit
from ..ops import numpy_ops
from ..raster.geometry import Soup
from ..scene import Scene
from .bvh import BVH, all_hits, closest_hits, disc_may_meet
from .lightview import light_view, shadow_hits

POINTS = 1 << 12  # shaded points whose soft-shadow samples are traced together
VIEW_RAYS = 8  # shadow rays per triangle from which a light's view pays (else the hierarchy)


@dataclass
class Occluders:
    soup: object  # the scene's triangles
    bvh: object  # their hierarchy
    passing: np.ndarray  # (T, 3) what each triangle lets through (0 for opaque ones)
    clear: np.ndarray  # (T,) whether it lets anything through
    any_clear: bool  # whether any triangle does
    views: dict  # light index -> its LightView, made when its shadow rays are first cast


def occluders(soup: Soup, bvh: BVH, passing: np.ndarray) -> Occluders:
    """What shadow rays test: the hierarchy of all triangles and what each lets through."""
    clear = passing.max(1) > 0
    return Occluders(soup, bvh, passing, clear, bool(clear.any()), {})


def transmittance(
    occ: Occluders, origin: np.ndarray, direction: np.ndarray, t_max: np.ndarray, max_layers: int, grouped: bool = False
) -> np.ndarray:
    """RGB fraction of light reaching `origin` along `direction` from distance t_max: 0 behind any
    opaque hit, else the product of what the nearest `max_layers` see-through surfaces let pass."""
    n = len(origin)
    if not occ.any_clear:
        through = np.ones((n, 3))
        _, tri, _, _ = closest_hits(occ.bvh, origin, direction, np.zeros(n), t_max, any_hit=True, grouped=grouped)
        through[tri >= 0] = 0.0
        return through
    return _through(occ, n, *all_hits(occ.bvh, origin, direction, np.zeros(n), t_max, grouped), max_layers)


def _through(occ, n, ray, t, tri, max_layers):
    """`transmittance` from every hit (ray, distance, triangle) of n rays."""
    through = np.ones((n, 3))
    clear = np.take(occ.clear, tri)
    through[ray[~clear]] = 0.0
    ray, t, tri = ray[clear], t[clear], tri[clear]
    order = np.lexsort((t, ray))
    ray, t, tri = ray[order], t[order], tri[order]
    # a surface met again at the same distance (an edge shared by two triangles) counts once
    once = np.ones(len(ray), bool)
    once[1:] = (ray[1:] != ray[:-1]) | (t[1:] != t[:-1])
    ray, tri = ray[once], tri[once]
    first = np.ones(len(ray), bool)
    first[1:] = ray[1:] != ray[:-1]
    rank = np.arange(len(ray)) - np.maximum.accumulate(np.where(first, np.arange(len(ray)), 0))
    for layer in range(min(max_layers, rank.max() + 1 if len(rank) else 0)):  # nearest first
        at = rank == layer
        through[ray[at]] *= occ.passing[tri[at]]
    return through


def _strata(samples):
    """rings × sectors strata (rings · sectors ≤ samples, as square as can be): (ring, sector) of each."""
    rings = int(np.sqrt(samples))
    sectors = samples // rings
    return rings, sectors, np.divmod(np.arange(rings * sectors), sectors)


def _strata_jitter(samples, n, rng):
    """The jitter of each stratum's point, (2, strata, n), drawn at once for all n points."""
    rings, sectors, _ = _strata(samples)
    return rng.random((2, rings * sectors, n))


def _disc(light, P, samples, xi):
    """Stratified points on the light's disc of radius R facing each point P: a grid of
    rings × sectors strata over (ρ²/R², θ/2π), one point in each, jittered by xi: (strata, n, 3)."""
    w = unit(P - light.position)
    helper = np.where((np.abs(w[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    a = unit(np.cross(w, helper))
    b = np.cross(w, a)
    rings, sectors, (ring, sector) = _strata(samples)
    rho = light.radius * np.sqrt((ring[:, None] + xi[0]) / rings)
    theta = 2 * np.pi * (sector[:, None] + xi[1]) / sectors
    return light.position + (rho * np.cos(theta))[..., None] * a + (rho * np.sin(theta))[..., None] * b


def visibility(
    scene: Scene, occ: Occluders, P: np.ndarray, max_layers: int, needed: Sequence[np.ndarray] | None = None
) -> list[np.ndarray]:
    """Per light, the (n, 3) RGB visibility of the light from points P (already off their surface);
    only where `needed` (per light, (n,) bool) says its term can light the point, 1 elsewhere."""
    rng = np.random.default_rng(scene.render.seed)
    out = []
    for i, light in enumerate(scene.lights):
        seen = np.ones((len(P), 3))
        at = np.arange(len(P)) if needed is None else np.flatnonzero(needed[i])
        if light.radius > 0:
            xi = _strata_jitter(light.shadow_samples, len(P), rng)  # drawn for every point: the same samples
            seen[at] = _soft_visibility(light, occ, P[at], xi[:, :, at], max_layers)
        elif len(at):
            points = np.take(P, at, axis=0)
            direction, length = models.shadow_ray(
                numpy_ops, light.type, points, np.asarray(light.position, float), np.asarray(light.direction, float)
            )
            direction, length = np.broadcast_to(direction, (len(at), 3)), np.broadcast_to(length, len(at))
            if light.type != "sun" and i not in occ.views and len(at) >= VIEW_RAYS * len(occ.soup.positions):
                occ.views[i] = light_view(occ.soup, light.position)  # worth its making for this many rays
            if i in occ.views:  # towards a point: through the light's view
                hits = shadow_hits(occ.views[i], occ.bvh, points, direction, length)
                seen[at] = _through(occ, len(at), *hits, max_layers)
            else:
                seen[at] = transmittance(occ, points, direction, length, max_layers)
        out.append(seen)
    return out


def _soft_visibility(light, occ, P, xi, max_layers):
    """The mean visibility of the light's disc samples (jittered by xi) from P, the samples of
    POINTS points at a time; no sample is traced from a point whose whole cone of rays to the
    light's disc provably meets no triangle (`bvh.disc_may_meet`): all its samples see the light."""
    total = np.full((len(P), 3), float(xi.shape[1]))  # the sum of that many 1s
    shadowed = np.flatnonzero(disc_may_meet(occ.bvh, P, light.position, light.radius))
    P, xi = P[shadowed], xi[:, :, shadowed]
    for s in range(0, len(P), POINTS):
        points = P[s : s + POINTS]
        targets = _disc(light, points, light.shadow_samples, xi[:, :, s : s + POINTS]).transpose(1, 0, 2)
        origin = np.repeat(points, targets.shape[1], axis=0)
        direction, length = models.shadow_ray(
            numpy_ops, light.type, origin, targets.reshape(-1, 3), np.asarray(light.direction, float)
        )
        seen = transmittance(occ, origin, direction, length, max_layers, grouped=True).reshape(len(points), -1, 3)
        total[shadowed[s : s + POINTS]] = np.cumsum(seen, axis=1)[:, -1]  # summed sample after sample
    return total / xi.shape[1]
