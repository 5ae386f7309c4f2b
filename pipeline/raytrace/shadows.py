"""Course §10.2 shadow rays: the RGB visibility of each light from shaded points. A blocker of
alpha t and transmission k_t lets (1 − t) + t·k_t through (unbent: shadow rays do not refract).
Opaque blockers and the others have a hierarchy each: any opaque hit ends a shadow ray, and
only the rays it leaves walk through the see-through surfaces one by one.
An extended light (radius > 0) is a disc facing the point, sampled in strata (soft shadows);
its visibility is the mean over the samples, deterministic for a given seed."""

from dataclasses import dataclass

import numpy as np

from .. import models
from ..meshes.normals import unit
from ..ops import numpy_ops
from .bvh import build, closest_hits


@dataclass
class Occluders:
    opaque: object  # BVH of the triangles that let nothing through
    clear: object  # BVH of the others
    passing: np.ndarray  # (len(clear triangles), 3) what each of those lets through


def occluders(corners, passing):
    """The two hierarchies of shadow rays, from all triangles and what each lets through."""
    see_through = passing.max(1) > 0
    return Occluders(build(corners[~see_through]), build(corners[see_through]), passing[see_through])


def transmittance(occ, origin, direction, t_max, max_layers):
    """RGB fraction of light reaching `origin` along `direction` from distance t_max."""
    n = len(origin)
    through = np.ones((n, 3))
    _, tri, _, _ = closest_hits(occ.opaque, origin, direction, np.zeros(n), t_max, any_hit=True)
    through[tri >= 0] = 0.0
    todo = np.flatnonzero(tri < 0) if len(occ.passing) else np.zeros(0, int)
    t_min = np.zeros(n)
    for _ in range(max_layers):
        t, tri, _, _ = closest_hits(occ.clear, origin[todo], direction[todo], t_min[todo], t_max[todo])
        blocked = tri >= 0
        todo = todo[blocked]
        t_min[todo] = t[blocked]  # the next search starts past this surface
        through[todo] *= occ.passing[tri[blocked]]
        todo = todo[through[todo].max(1) > 0]
        if not len(todo):
            break
    return through


def _disc(light, P, samples, rng):
    """Stratified points on the light's disc of radius R facing each point P: a grid of
    rings × sectors strata (rings · sectors ≤ samples, as square as can be) over (ρ²/R², θ/2π),
    one jittered point in each: (strata, n, 3)."""
    w = unit(P - light.position)
    helper = np.where((np.abs(w[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    a = unit(np.cross(w, helper))
    b = np.cross(w, a)
    rings = int(np.sqrt(samples))
    sectors = samples // rings
    ring, sector = np.divmod(np.arange(rings * sectors), sectors)
    xi = rng.random((2, rings * sectors, len(P)))
    rho = light.radius * np.sqrt((ring[:, None] + xi[0]) / rings)
    theta = 2 * np.pi * (sector[:, None] + xi[1]) / sectors
    return light.position + (rho * np.cos(theta))[..., None] * a + (rho * np.sin(theta))[..., None] * b


def visibility(scene, occ, P, max_layers):
    """Per light, the (n, 3) RGB visibility of the light from points P (already off their surface)."""
    rng = np.random.default_rng(scene.render.seed)
    out = []
    for light in scene.lights:
        if light.radius > 0:
            targets = _disc(light, P, light.shadow_samples, rng)
        else:
            targets = np.asarray(light.position, float)[None, None]
        total = np.zeros((len(P), 3))
        for target in np.broadcast_to(targets, (len(targets), len(P), 3)):
            direction, length = models.shadow_ray(numpy_ops, light.type, P, target, np.asarray(light.direction, float))
            total += transmittance(occ, P, np.broadcast_to(direction, P.shape), np.broadcast_to(length, len(P)),
                                   max_layers)
        out.append(total / len(targets))
    return out
