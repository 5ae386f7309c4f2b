"""Course §10: Whitted ray tracing. Rays from the eye through each pixel centre; at the first
intersection, the same local model as the rasterizer (pipeline.models via raster.shade) with
V = −D and each light's term multiplied by its shadow rays' visibility (§10.2); then the
secondary rays (§10.3): a transparent surface (alpha t) lets 1 − t through unbent, as the
rasterizer's compositing does; reflection R = D − 2(N·D)N weighted by k_r; refraction by
Snell–Descartes weighted by k_t (under total internal reflection, k_t goes along R). Recursion
stops after max_depth bounces or when a ray's weight falls below min_weight. Halos add their
light along every ray segment, weighted like the ray."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import NamedTuple

import numpy as np

from .. import models
from ..meshes.normals import unit
from ..ops import numpy_ops
from ..raster.camera import pixel_rays
from ..raster.composite import halo_light, halo_sources
from ..raster.geometry import build_soup
from ..raster.rasterize import corner_max
from ..raster.render import covering_triangles
from ..raster.shade import RayHits, shade, surface
from ..scene import Scene
from .bvh import build, closest_hits, intersect_triangles
from .optics import mirror, refract
from .shadows import occluders, visibility

MAX_LAYERS = 16  # transparent surfaces a ray passes through unbent (Cycles' transparent bounces)
CAMERA_MARGIN = 1e-3  # pixels: far beyond the rasterizer's snapping (1/8192) and a ray's rounding


@dataclass
class Rays:
    """A batch of rays, each adding `weight` × what it sees to its pixel."""

    pixel: np.ndarray
    origin: np.ndarray
    direction: np.ndarray
    weight: np.ndarray  # (n, 3)
    t_min: np.ndarray
    t_max: np.ndarray
    depth: np.ndarray  # reflection and refraction bounces so far
    layers: np.ndarray  # transparent surfaces passed unbent so far
    camera: np.ndarray  # still a camera ray (transparency passed only): it decides the pixel's alpha

    def take(self, index: np.ndarray) -> Rays:
        return Rays(*(getattr(self, f.name)[index] for f in fields(self)))


@dataclass
class Tracer:
    scene: object
    soup: object
    bvh: object
    width: int
    height: int
    eps: float  # how far secondary rays start off their surface
    occluders: object  # what shadow rays test (shadows.Occluders)
    material: dict  # per-material arrays: alpha, reflection, transmission, ior


def _camera_rays(scene, width, height):
    pixels = np.arange(width * height)
    origin, direction, per_depth = pixel_rays(scene.camera, width, height, pixels)
    n, cam = len(pixels), scene.camera
    return Rays(
        pixels,
        np.array(origin, float),
        direction,
        np.ones((n, 3)),
        cam.clip_start * per_depth,
        cam.clip_end * per_depth,
        np.zeros(n, int),
        np.zeros(n, int),
        np.ones(n, bool),
    )


def _camera_hits(tracer, rays):
    """(distance, triangle, u, v) of the camera rays' first hits, as `closest_hits` finds them: the
    nearest Möller–Trumbore hit in (t_min, t_max) among the triangles the rasterizer finds within
    CAMERA_MARGIN pixels of each sample's centre (every triangle the ray can meet), no hierarchy
    walked. Ties at the very same distance go to either triangle, as in the hierarchy."""
    pixel, tri = covering_triangles(tracer.soup, tracer.scene.camera, tracer.width, tracer.height, CAMERA_MARGIN)
    t, u, v = intersect_triangles(tracer.bvh, tri, rays.origin[pixel], rays.direction[pixel])
    valid = np.flatnonzero((t > rays.t_min[pixel]) & (t < rays.t_max[pixel]))
    pixel, tri, t, u, v = pixel[valid], tri[valid], t[valid], u[valid], v[valid]
    n = len(rays.pixel)
    best_t, best_tri, best_u, best_v = rays.t_max.astype(float), np.full(n, -1), np.zeros(n), np.zeros(n)
    np.minimum.at(best_t, pixel, t)
    won = t == best_t[pixel]
    best_tri[pixel[won]], best_u[pixel[won]], best_v[pixel[won]] = tri[won], u[won], v[won]
    return best_t, best_tri, best_u, best_v


def _footprint(tracer, rays, tri, h=1e-3):
    """Barycentric derivatives along x and y (per pixel) of the first hits of camera rays, by
    central differences of the rays through pixel ± h on the same triangle's plane (textures pick
    their MIP level from them); zero for the other rays, which read the base level."""
    dbary = (np.zeros((len(tri), 3)), np.zeros((len(tri), 3)))
    first = np.flatnonzero(rays.camera & (rays.layers == 0))
    for axis, offsets in ((0, ((h, 0.0), (-h, 0.0))), (1, ((0.0, h), (0.0, -h)))):
        bary = []
        for offset in offsets:
            o, d, _ = pixel_rays(tracer.scene.camera, tracer.width, tracer.height, rays.pixel[first], offset)
            _, u, v = intersect_triangles(tracer.bvh, tri[first], np.array(o, float), d)
            bary.append(np.stack([1 - u - v, u, v], 1))
        dbary[axis][first] = (bary[0] - bary[1]) / (2 * h)
    return dbary


class Spawn(NamedTuple):
    """Rays spawned at some hits of a batch: those hits, the rays' origins, directions and weights,
    and whether they are a bounce (a reflection or refraction, counted against max_depth) rather than
    a transparent surface passed unbent (counted against MAX_LAYERS)."""

    hits: np.ndarray
    origin: np.ndarray
    direction: np.ndarray
    weight: np.ndarray
    bounce: bool


def _spawned(rays: Rays, spawns: list[Spawn]) -> Rays:
    """The rays of `spawns` at hits of `rays`, spawn after spawn, in one batch."""
    index = np.concatenate([s.hits for s in spawns])
    bounce = np.concatenate([np.full(len(s.hits), s.bounce) for s in spawns])
    n = len(index)
    return Rays(
        rays.pixel[index],
        *(np.concatenate([getattr(s, name) for s in spawns]) for name in ("origin", "direction", "weight")),
        np.zeros(n),
        np.full(n, np.inf),
        rays.depth[index] + bounce,
        rays.layers[index] + ~bounce,
        rays.camera[index] & ~bounce,
    )


def _deposit(image, pixel, value):
    """Add each ray's value, (n,) or (n, 3), to its pixel of image, (P,) or (P, 3): summed per pixel
    by np.bincount, channel by channel (several times faster than np.add.at on rows)."""
    channels = image.reshape(len(image), -1)  # a view of the same data
    values = value.reshape(len(value), channels.shape[1])
    for k in range(channels.shape[1]):
        channels[:, k] += np.bincount(pixel, values[:, k], len(image))


def _at_hits(tracer, rays, t, tri, u, v, rgb, alpha):
    """Shade the hits of `rays` and return the rays they spawn."""
    scene, soup, r = tracer.scene, tracer.soup, tracer.scene.render
    bary = np.stack([1 - u - v, u, v], 1)
    D = rays.direction
    meet = rays.origin + t[:, None] * D  # where the ray meets the triangle (the secondary rays' start)
    N_g = unit(soup.geometric_of(tri))
    side = models.viewer_side(numpy_ops, N_g, -D)  # +1: the ray arrives on the side the normals point to
    front, back = meet + tracer.eps * (N_g * side[:, None]), meet - tracer.eps * (N_g * side[:, None])
    P, N = surface(soup, tri, bary, side)  # the local model's
    lights = None
    if r.shadows and scene.lights:
        lights = visibility(scene, tracer.occluders, front, MAX_LAYERS, _can_light(tracer, tri, P, N))
    dbary = _footprint(tracer, rays, tri) if any(m.textures for m in soup.materials) else None
    local = shade(scene, soup, tri, bary, dbary, RayHits(-D, P, N, lights))
    m = soup.material[tri]
    a = tracer.material["alpha"][m][:, None]
    _deposit(rgb, rays.pixel, rays.weight * a * local)
    _deposit(alpha, rays.pixel[rays.camera], rays.weight[rays.camera, 0] * a[rays.camera, 0])
    return _secondary_rays(tracer, rays, m, a, side, N, front, back)


def _secondary_rays(tracer, rays, m, a, side, N, front, back):
    """The rays spawned at hits of `rays` (materials m, alphas a, on `side` with normals N, points
    just in front of and behind the surface), §10.3: passing a transparent surface unbent while
    alpha < 1 and fewer than MAX_LAYERS have been passed; reflected and refracted while the depth is
    below max_depth and the weight reaches min_weight."""
    r, D = tracer.scene.render, rays.direction
    k_r, k_t = tracer.material["reflection"][m], tracer.material["transmission"][m]
    may_bounce, least = rays.depth < r.max_depth, max(r.min_weight, 1e-12)
    T, total = np.zeros_like(D), np.zeros(len(D), bool)
    bends = np.flatnonzero(may_bounce & (corner_max(k_t) > 0))  # elsewhere neither T nor total is read
    ior = tracer.material["ior"][m[bends]]
    T[bends], total[bends] = refract(D[bends], N[bends], np.where(side[bends] > 0, 1.0 / ior, ior))
    w_r = rays.weight * a * (k_r + np.where(total[:, None], k_t, 0.0))
    w_t = rays.weight * a * np.where(total[:, None], 0.0, k_t)
    passes = np.flatnonzero((a[:, 0] < 1) & (rays.layers < MAX_LAYERS))
    reflects = np.flatnonzero(may_bounce & (corner_max(w_r) >= least))
    refracts = np.flatnonzero(may_bounce & (corner_max(w_t) >= least))
    return _spawned(
        rays,
        [
            Spawn(passes, back[passes], D[passes], rays.weight[passes] * (1 - a[passes]), False),
            Spawn(reflects, front[reflects], mirror(D[reflects], N[reflects]), w_r[reflects], True),
            Spawn(refracts, back[refracts], unit(T[refracts]), w_t[refracts], True),
        ],
    )


def _can_light(tracer, tri, P, N):
    """Per light, at which hits on triangles `tri` its term can be anything but 0: where the
    material has a diffuse or a specular term and, unless a normal or bump map tilts its normal,
    where N·L > 0 and F·S > 0 as the local model computes them (with its P and N, `surface`).
    Elsewhere the term is 0 whatever the light's visibility: no shadow ray is needed."""
    soup = tracer.soup

    def per_material(f):
        return np.array([f(m) for m in soup.materials] or [False])[soup.material[tri]]

    lit = per_material(lambda m: m.active_terms.diffuse or m.active_terms.specular)
    tilted = per_material(lambda m: "normal" in m.textures or "bump" in m.textures)
    needed = []
    for light in tracer.scene.lights:
        inputs = {k: v for k, v in models.light_inputs(numpy_ops, light).items() if k != "I_l"}
        L, factor = models.incidence(numpy_ops, light.type, P, **inputs)
        needed.append(lit & (tilted | ((numpy_ops.dot(N, L) > 0.0) & (np.asarray(factor) > 0.0))))
    return needed


def _tracer(scene, width, height):
    soup = build_soup(scene, facing=False)
    values = {
        name: np.array([getattr(mat, name) for mat in soup.materials] or [default], float)
        for name, default in (("alpha", 1.0), ("ior", 1.0), ("reflection", np.zeros(3)), ("transmission", np.zeros(3)))
    }
    # what a triangle lets through to shadow rays: (1 − t) + t·k_t
    passing = ((1 - values["alpha"][:, None]) + values["alpha"][:, None] * values["transmission"])[soup.material]
    extent = np.ptp(soup.positions.reshape(-1, 3), axis=0).max() if len(soup.positions) else 1.0
    bvh = build(soup.positions)
    return Tracer(
        scene, soup, bvh, width, height, 1e-7 * max(extent, 1.0), occluders(soup, bvh, passing.reshape(-1, 3)), values
    )


def trace_samples(scene: Scene, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Trace one camera ray per sample at width × height: premultiplied rgb (P, 3) and alpha (P,)."""
    r = scene.render
    tracer = _tracer(scene, width, height)
    rgb, alpha = np.zeros((width * height, 3)), np.zeros(width * height)
    halos = halo_sources(scene)
    rays = _camera_rays(scene, width, height)
    hits = _camera_hits(tracer, rays)
    while len(rays.pixel):
        t, tri, u, v = hits or closest_hits(tracer.bvh, rays.origin, rays.direction, rays.t_min, rays.t_max)
        hits = None
        if halos:
            light = halo_light(halos, (rays.origin, rays.direction), np.arange(len(t)), 0.0, t)
            _deposit(rgb, rays.pixel, rays.weight * light)
        miss = np.flatnonzero(tri < 0)
        sees_world = ~rays.camera[miss] if r.transparent else np.ones(len(miss), bool)
        _deposit(rgb, rays.pixel[miss[sees_world]], rays.weight[miss[sees_world]] * r.background)
        if not r.transparent:
            camera_miss = miss[rays.camera[miss]]
            _deposit(alpha, rays.pixel[camera_miss], rays.weight[camera_miss, 0])
        hit = np.flatnonzero(tri >= 0)
        rays = _at_hits(tracer, rays.take(hit), t[hit], tri[hit], u[hit], v[hit], rgb, alpha)
    return rgb, alpha
