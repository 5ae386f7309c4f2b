"""The ray tracer's hierarchy against brute force: every ray tested against every triangle by a
Möller–Trumbore written here, on scattered triangles (no shared edges, so no ties), a large floor
and coherent as well as scattered rays; the conservative coverage the camera rays start from; the
cones of soft shadows it leaves untraced; the light views shadow rays to point lights use."""

import dataclasses

import numpy as np
import pytest

from ombrage.pipeline.meshes.primitives import plane, uv_sphere
from ombrage.pipeline.raster.camera import pixel_rays
from ombrage.pipeline.raster.geometry import build_soup
from ombrage.pipeline.raster.render import covering_triangles
from ombrage.pipeline.raytrace import dense, lightview
from ombrage.pipeline.raytrace.bvh import all_hits, build, closest_hits, disc_may_meet
from ombrage.pipeline.raytrace.dense import DENSE
from ombrage.pipeline.raytrace.lightview import light_view, shadow_hits
from ombrage.pipeline.recipe import look_at
from ombrage.pipeline.scene import Camera, Mesh, Object

from scene_helpers import make_scene, translate


def brute_force(corners, origin, direction, barycentrics=False):
    """(n, T) distances of every ray to every triangle, inf where it misses (and u, v (n, T))."""
    v0, e1, e2 = corners[:, 0], corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    p = np.cross(direction[:, None], e2[None])
    det = (e1[None] * p).sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        s = origin[:, None] - v0[None]
        u = (s * p).sum(-1) * inv
        q = np.cross(s, e1[None])
        v = (direction[:, None] * q).sum(-1) * inv
        t = (e2[None] * q).sum(-1) * inv
        hit = (np.abs(det) > 1e-12) & (u >= 0) & (v >= 0) & (u + v <= 1)
    t = np.where(hit, t, np.inf)
    return (t, u, v) if barycentrics else t


def scattered(rng, n=1500, size=0.15):
    """Small triangles scattered in [−2, 2]³ over a floor of two large ones at z = −2.5."""
    centres = rng.uniform(-2, 2, (n, 1, 3))
    small = centres + rng.normal(0, size, (n, 3, 3))
    floor = np.array([[[-9, -9, -2.5], [9, -9, -2.5], [9, 9, -2.5]], [[-9, -9, -2.5], [9, 9, -2.5], [-9, 9, -2.5]]])
    return np.concatenate([small, floor])


def rays(rng, n=3000):
    """Half of them coherent (from one eye through a grid), half scattered."""
    eye = np.array([0.3, -7.0, 1.0])
    gx, gy = np.meshgrid(np.linspace(-0.5, 0.5, 40), np.linspace(-0.4, 0.4, n // 80))
    coherent = np.stack([gx.ravel(), np.ones(gx.size), gy.ravel()], 1)
    origin = np.concatenate([np.broadcast_to(eye, coherent.shape), rng.uniform(-3, 3, (n - len(coherent), 3))])
    direction = np.concatenate([coherent, rng.normal(size=(n - len(coherent), 3))])
    return origin, direction / np.linalg.norm(direction, axis=1, keepdims=True)


@pytest.mark.parametrize("seed", [0, 1])
def test_nearest_hits_equal_brute_force(seed):
    rng = np.random.default_rng(seed)
    corners = scattered(rng)
    origin, direction = rays(rng)
    t_min, t_max = rng.uniform(0, 0.5, len(origin)), rng.uniform(4, 30, len(origin))
    expected = brute_force(corners, origin, direction)
    expected[(expected <= t_min[:, None]) | (expected >= t_max[:, None])] = np.inf
    t, tri, _, _ = closest_hits(build(corners), origin, direction, t_min, t_max)
    nearest = expected.argmin(1)
    hit = np.isfinite(expected.min(1))
    assert hit.sum() > 500 and (~hit).sum() > 500
    assert np.array_equal(tri >= 0, hit)
    assert np.array_equal(tri[hit], nearest[hit])
    np.testing.assert_allclose(t[hit], expected.min(1)[hit], rtol=1e-12)


def test_any_and_all_hits_equal_brute_force():
    rng = np.random.default_rng(2)
    corners = scattered(rng)
    origin, direction = rays(rng)
    t_max = rng.uniform(2, 12, len(origin))
    expected = brute_force(corners, origin, direction)
    inside = (expected > 0) & (expected < t_max[:, None])
    bvh = build(corners)
    _, tri, _, _ = closest_hits(bvh, origin, direction, np.zeros(len(origin)), t_max, any_hit=True)
    assert np.array_equal(tri >= 0, inside.any(1)) and inside.any(1).sum() > 500
    assert np.all(inside[np.flatnonzero(tri >= 0), tri[tri >= 0]])  # the hit reported is a hit
    ray, t, hit_tri = all_hits(bvh, origin, direction, np.zeros(len(origin)), t_max)
    assert sorted(zip(ray.tolist(), hit_tri.tolist(), strict=True)) == sorted(zip(*np.nonzero(inside), strict=True))


@pytest.mark.parametrize("far", [0, 100])
def test_rays_leaving_their_surface_skip_it_and_still_find_blockers(far):
    """Shadow rays from just above a floor: the floor is never hit (with the hierarchy: its leaf is
    left out, they move away from its plane), a blocker above is still found, one below the floor
    never is. far = 100 tiny triangles out of the rays' way: more than DENSE, the hierarchy traced."""
    floor = np.array([[[-5, -5, 0], [5, -5, 0], [5, 5, 0]], [[-5, -5, 0], [5, 5, 0], [-5, 5, 0]]], float)
    above = np.array([[[-1, -1, 2], [1, -1, 2], [0, 1, 2]]], float)
    below = above - [0, 0, 4]
    rng = np.random.default_rng(3)
    away = rng.uniform(-1, 1, (far, 3, 3)) * 0.01 + [0, 0, -50]
    origin = np.c_[rng.uniform(-3, 3, (4000, 2)), np.full(4000, 1e-6)]
    light = np.array([0.0, 0.0, 5.0])
    direction = light - origin
    length = np.linalg.norm(direction, axis=1)
    direction /= length[:, None]
    corners = np.concatenate([floor, above, below, away])
    bvh = build(corners)
    assert (bvh.dense is None) == (len(corners) > DENSE)
    _, tri, _, _ = closest_hits(bvh, origin, direction, np.zeros(len(origin)), length, any_hit=True)
    expected = brute_force(corners, origin, direction)
    blocked = ((expected > 0) & (expected < length[:, None])).any(1)
    assert np.array_equal(tri >= 0, blocked) and 100 < blocked.sum() < 3900
    assert set(tri[tri >= 0].tolist()) == {2}


def _cube_corners(offset=0.0):
    """The 12 triangles of the cube [−1, 1]³ + offset, walls facing any way."""
    cube = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1]])
    cube = np.concatenate([cube, [[2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]])
    vertices = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    return vertices[cube] + offset


@pytest.mark.parametrize("tests", [None, 100])
def test_few_triangles_meet_every_ray_as_brute_force_finds(tests, monkeypatch):
    """Up to DENSE triangles the hierarchy is not traversed (`dense`): rays from the inside walls of
    a closed cube with a tilted blocker in it, and scattered rays with ranges, meet the nearest
    triangle brute force finds, at its distance and barycentrics; in one block of rays, and in
    blocks of 7 (`tests` = 100 ray-triangle tests at a time)."""
    if tests is not None:
        monkeypatch.setattr(dense, "TESTS", tests)
    blocker = np.array([[[-0.5, -0.4, -0.2], [0.6, -0.3, 0.3], [0.1, 0.5, -0.1]]])
    corners = np.concatenate([_cube_corners(), blocker])
    rng = np.random.default_rng(4)
    wall = rng.integers(0, 12, 3000)
    on_wall = corners[wall].mean(1) * 0.999  # just inside: the walls face any way, the rays leave them
    origin = np.concatenate([on_wall, rng.uniform(-0.9, 0.9, (1000, 3))])
    direction = rng.normal(size=(4000, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    t_min = np.r_[np.zeros(3000), rng.uniform(0, 0.3, 1000)]
    t_max = np.r_[np.full(3000, np.inf), rng.uniform(0.5, 3, 1000)]
    bvh = build(corners)
    assert bvh.dense is not None
    t, tri, u, v = closest_hits(bvh, origin, direction, t_min, t_max)
    expected, eu, ev = brute_force(corners, origin, direction, barycentrics=True)
    expected[(expected <= t_min[:, None]) | (expected >= t_max[:, None])] = np.inf
    hit, nearest = np.isfinite(expected.min(1)), expected.argmin(1)
    assert hit[:3000].all() and 100 < hit[3000:].sum() < 990
    assert np.array_equal(tri >= 0, hit) and np.array_equal(tri[hit], nearest[hit])
    rows = np.flatnonzero(hit)
    np.testing.assert_allclose(t[hit], expected[rows, nearest[hit]], rtol=1e-12)
    np.testing.assert_allclose(u[hit], eu[rows, nearest[hit]], atol=1e-12)
    np.testing.assert_allclose(v[hit], ev[rows, nearest[hit]], atol=1e-12)


def test_few_triangles_through_shared_edges_grazing_and_open_ranges():
    """The dense path where its planes are least precise: rays aimed at the cube's shared edges
    1,000 units from the origin meet what the hierarchy meets (the same Möller–Trumbore test, so
    the same distances to the bit; a tie may go to either triangle); rays within 1e-12 to 1e-7 of
    parallel to a wall, and rays whose range is open below (t_min = −inf or −5, which only the
    dense path takes), meet what brute force finds."""
    rng = np.random.default_rng(5)
    corners = _cube_corners(1000.0)
    bvh = build(corners)
    assert bvh.dense is not None
    edges = corners[:, [0, 1, 2]] + corners[:, [1, 2, 0]]
    target = edges[rng.integers(0, 12, 3000), rng.integers(0, 3, 3000)] / 2  # the edges' midpoints
    origin = 1000.0 + rng.uniform(-0.9, 0.9, (3000, 3))
    direction = (target - origin) / np.linalg.norm(target - origin, axis=1, keepdims=True)
    t, tri, _, _ = closest_hits(bvh, origin, direction, 0.0, np.inf)
    ht, htri, _, _ = closest_hits(dataclasses.replace(bvh, dense=None), origin, direction, 0.0, np.inf)
    np.testing.assert_array_equal(tri >= 0, htri >= 0)
    np.testing.assert_array_equal(t, ht)
    assert (tri >= 0).mean() > 0.9

    slope = 10.0 ** rng.uniform(-12, -7, 1000)  # grazing the floor z = 999 from just above it
    graze_origin = np.c_[rng.uniform(999.2, 999.5, (1000, 2)), 999 + slope * 1.2]
    graze = np.c_[np.ones(1000), np.zeros(1000), -slope] / np.sqrt(1 + slope**2)[:, None]
    inside = 1000.0 + rng.uniform(-0.9, 0.9, (2000, 3))
    scattered = rng.normal(size=(2000, 3))
    origin = np.concatenate([graze_origin, inside])
    direction = np.concatenate([graze, scattered / np.linalg.norm(scattered, axis=1, keepdims=True)])
    t_min = np.r_[np.zeros(1000), np.full(1000, -np.inf), np.full(1000, -5.0)]
    t, tri, _, _ = closest_hits(bvh, origin, direction, t_min, np.inf)
    expected = brute_force(corners, origin, direction)
    expected[expected <= t_min[:, None]] = np.inf
    np.testing.assert_array_equal(tri, expected.argmin(1))  # every one of them meets a wall
    np.testing.assert_allclose(t, expected.min(1), rtol=1e-12)
    assert (t[1000:] < 0).mean() > 0.9  # open below: the nearest wall is behind


def test_camera_rays_meet_only_triangles_the_conservative_coverage_lists():
    """Every triangle a pixel's view ray meets (brute force) is among the rasterizer's candidates."""
    objects = [
        Object("ball", uv_sphere(24, 12, 0.7), translate(0.4, 0.5, 0.1)),
        Object("floor", plane(8.0), translate(0, 0, -0.6)),
        Object(
            "wall",
            plane(1.5),
            translate(-0.9, 0.2, 0.3) @ np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1.0]]),
        ),
    ]
    camera = Camera(matrix=look_at(np.array([0.5, -4.0, 1.6]), np.zeros(3), np.array([0.0, 0, 1])))
    scene = make_scene(objects, [], 64, 48, camera)
    soup = build_soup(scene, facing=False)
    origin, direction, per_depth = pixel_rays(camera, 64, 48, np.arange(64 * 48))
    t = brute_force(soup.positions, np.array(origin, float), direction)
    t[(t <= (camera.clip_start * per_depth)[:, None]) | (t >= (camera.clip_end * per_depth)[:, None])] = np.inf
    pixel, tri = covering_triangles(soup, camera, 64, 48, 1e-3)
    listed = np.zeros(t.shape, bool)
    listed[pixel, tri] = True
    assert np.isfinite(t).sum() > 3000
    assert listed[np.isfinite(t)].all()


def test_cones_left_untraced_meet_nothing():
    """Points whose cone to a disc light `disc_may_meet` rules out: no segment to a point of the disc
    (sampled densely: its centre and rings at 1/4 .. 4/4 of its radius) meets a triangle; and every
    point whose segment to the disc's centre meets one is kept."""
    rng = np.random.default_rng(4)
    corners = scattered(rng, n=60, size=0.3) * [0.3, 0.3, 0.3]  # a cluster in [−0.6, 0.6]³, the floor at −0.75
    wall = [[0.8, -0.5, 2.0], [0.8, 0.5, 2.0], [0.8, 0.0, 3.0]]  # beside the disc's centre: cones cross its plane
    corners = np.concatenate([corners, [wall]])
    bvh = build(corners)
    P = np.c_[rng.uniform(-2, 2, (400, 2)), np.full(400, -0.7)]  # in and around the cluster's shadow
    C, R = np.array([0.5, 0.0, 4.0]), 0.6
    maybe = disc_may_meet(bvh, P, C, R)
    assert 20 < (~maybe).sum() < 380
    to_centre = C - P
    t = brute_force(corners, P, to_centre / np.linalg.norm(to_centre, axis=1, keepdims=True))
    assert maybe[((t > 0) & (t < np.linalg.norm(to_centre, axis=1)[:, None])).any(1)].all()
    angles = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    for p in P[~maybe]:
        w = (p - C) / np.linalg.norm(p - C)
        a = np.cross(w, [1.0, 0, 0])
        a /= np.linalg.norm(a)
        b = np.cross(w, a)
        ring = np.outer(np.cos(angles), a) + np.outer(np.sin(angles), b)
        disc = C + R * np.concatenate([[[0, 0, 0]]] + [f * ring for f in (0.25, 0.5, 0.75, 1.0)])
        d = disc - p
        length = np.linalg.norm(d, axis=1)
        t = brute_force(corners, np.broadcast_to(p, d.shape), d / length[:, None])
        assert not ((t > 0) & (t < length[:, None])).any()


@pytest.mark.parametrize("light", [[0.3, -0.2, 3.5], [0.05, 0.02, 0.1]])  # above the cluster, inside it
@pytest.mark.parametrize("rays_at_once", [None, 256])  # all 3000 rays in one lookup, or in chunks
def test_light_view_finds_every_hit_of_rays_to_a_point_light(light, rays_at_once, monkeypatch):
    """Every shadow-ray hit towards a point light, from the light's view, equals brute force:
    from points on the floor and among the scattered triangles."""
    if rays_at_once:
        monkeypatch.setattr(lightview, "RAYS", rays_at_once)
    rng = np.random.default_rng(5)
    corners = scattered(rng, n=400, size=0.2)
    mesh = Mesh(corners.reshape(-1, 3), np.arange(3 * len(corners)).reshape(-1, 3))
    soup = build_soup(make_scene([Object("soup", mesh)]), facing=False)
    bvh = build(soup.positions)
    P = np.concatenate(
        [np.c_[rng.uniform(-6, 6, (1500, 2)), np.full(1500, -2.5 + 1e-6)], rng.uniform(-2, 2, (1500, 3))]
    )
    to_light = np.asarray(light) - P
    length = np.linalg.norm(to_light, axis=1)
    direction = to_light / length[:, None]
    ray, t, tri = shadow_hits(light_view(soup, np.asarray(light)), bvh, P, direction, length)
    expected = brute_force(soup.positions, P, direction)
    inside = (expected > 0) & (expected < length[:, None])
    assert inside.any(1).sum() > 300 and (~inside.any(1)).sum() > 300
    assert sorted(set(zip(ray.tolist(), tri.tolist(), strict=True))) == sorted(zip(*np.nonzero(inside), strict=True))


def test_a_thin_cone_to_a_far_disc_keeps_the_tiny_triangle_across_its_axis():
    """A disc of radius 1e-9 a thousand units away: each point's segment to its centre crosses a
    triangle of edge 2e-6 half way, so no point may be ruled out (the distance off the axis is
    taken from a cross product: sqrt(|v|² − h²) loses it there)."""
    rng = np.random.default_rng(9)
    C = np.array([0.0, 0.0, 1000.0])
    P = np.c_[rng.uniform(-50, 50, (200, 2)), rng.uniform(-5, 5, 200)]
    middle = (P + C) / 2
    w = (C - P) / np.linalg.norm(C - P, axis=1, keepdims=True)
    a = np.cross(w, [1.0, 0, 0])
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b = np.cross(w, a)
    corners = middle[:, None] + 1e-6 * np.stack([a, b - a, -a - b], 1)
    assert disc_may_meet(build(corners), P, C, 1e-9).all()
