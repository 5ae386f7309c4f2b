"""The radiosity solver (course §6, global models) against references independent of it: the
analytic form factors of two parallel squares, two perpendicular squares sharing an edge and a
differential area facing a disc; the closed furnace, B = E / (1 − ρ) (and its partial sums when the
bounces are limited); the energy balance; the course's direct light; the subdivision's geometry."""

import dataclasses

import numpy as np
import pytest

from ombrage.pipeline.meshes.primitives import cube
from ombrage.pipeline.radiosity import solve as radiosity_solve
from ombrage.pipeline.radiosity.elements import RadiosityError, scene_elements
from ombrage.pipeline.radiosity.hemicube import HemicubeShooter, delta_form_factors
from ombrage.pipeline.radiosity.locate import ElementLocator
from ombrage.pipeline.radiosity.rays import RayShooter
from ombrage.pipeline.radiosity.solve import solve
from ombrage.pipeline.radiosity.stochastic import StochasticShooter, cosine_directions, stratified
from ombrage.pipeline.radiosity.subdivide import subdivide
from ombrage.pipeline.raytrace.bvh import build, closest_hits
from ombrage.pipeline.scene import (
    Ambient,
    Camera,
    Light,
    Material,
    Mesh,
    Object,
    Radiosity,
    RenderSettings,
    Scene,
    TextureMap,
)


def parallel_squares(a, b, c):
    """Two directly opposed parallel rectangles a × b at distance c (Howell's catalogue, C-11)."""
    X, Y = a / c, b / c
    return (
        2
        / (np.pi * X * Y)
        * (
            np.log(np.sqrt((1 + X * X) * (1 + Y * Y) / (1 + X * X + Y * Y)))
            + X * np.sqrt(1 + Y * Y) * np.arctan(X / np.sqrt(1 + Y * Y))
            + Y * np.sqrt(1 + X * X) * np.arctan(Y / np.sqrt(1 + X * X))
            - X * np.arctan(X)
            - Y * np.arctan(Y)
        )
    )


def perpendicular_rectangles(l, w, h):
    """From a rectangle l × w to a perpendicular one l × h sharing the edge l (Howell's catalogue, C-14)."""
    H, W = h / l, w / l
    A = (1 + W * W) * (1 + H * H) / (1 + W * W + H * H)
    B = (W * W * (1 + W * W + H * H) / ((1 + W * W) * (W * W + H * H))) ** (W * W)
    C = (H * H * (1 + H * H + W * W) / ((1 + H * H) * (H * H + W * W))) ** (H * H)
    return (
        W * np.arctan(1 / W)
        + H * np.arctan(1 / H)
        - np.sqrt(H * H + W * W) * np.arctan(1 / np.sqrt(H * H + W * W))
        + 0.25 * np.log(A * B * C)
    ) / (np.pi * W)


def quad(origin, u, v):
    """A parallelogram mesh origin + s·u + t·v, facing u × v."""
    o, u, v = (np.asarray(x, float) for x in (origin, u, v))
    return Mesh([o, o + u, o + u + v, o + v], [[0, 1, 2], [0, 2, 3]])


def disc(centre, radius, segments, facing_down=True):
    angles = 2 * np.pi * np.arange(segments) / segments
    ring = np.stack([radius * np.cos(angles), radius * np.sin(angles), np.zeros(segments)], 1) + centre
    fan = np.stack([np.full(segments, segments), np.arange(segments), (np.arange(segments) + 1) % segments], 1)
    return Mesh(np.vstack([ring, [centre]]), fan[:, ::-1] if facing_down else fan)


def form_factor(meshes, method, patch_size, element_size, **options):
    """F from object 0 to object 1: Σ over object 0's patches (area-weighted) of the rows' sums over
    object 1's elements."""
    scene = Scene(
        objects=[Object(f"o{i}", m) for i, m in enumerate(meshes)],
        radiosity=Radiosity(patch_size=patch_size, element_size=element_size),
    )
    e = scene_elements(scene, scene.radiosity)
    object_of = np.repeat(np.arange(len(meshes)), [len(m.triangles) for m in meshes])[e.origin]
    patch_object = np.zeros(len(e.patches.area), int)
    patch_object[e.patch] = object_of
    shooters = np.flatnonzero(patch_object == 0)
    if method == "hemicube":
        shooter = HemicubeShooter(e.corners, options.get("resolution", 128), near=1e-6, far=100.0)
        rows = [shooter.row(e.patches.centroid[p], e.patches.normal[p]) for p in shooters]
    elif method == "stochastic":
        locate = ElementLocator(e.origin, e.bary, len(e.soup.positions))
        shooter = StochasticShooter(e.soup.positions, locate, e.normal, offset=1e-6)
        counts = np.full(len(shooters), options.get("rays", 4096))
        shooter.cast(e.patches.corners[shooters], e.patches.normal[shooters], shooters, counts)
        rows = [np.bincount(at, F, minlength=len(e.area)) for at, F in map(shooter.row, shooters)]
    else:
        shooter = RayShooter(e.centroid, e.normal, e.area, e.soup.positions, 1, offset=1e-6)
        rows = [shooter.row(e.patches.corners[p], e.patches.normal[p], e.patches.area[p]) for p in shooters]
    weights = e.patches.area[shooters] / e.patches.area[shooters].sum()
    return float((weights[:, None] * np.array(rows)[:, object_of == 1]).sum())


FLOOR = quad([0, 0, 0], [1, 0, 0], [0, 1, 0])  # facing +z
CEILING = quad([0, 0, 1], [0, 1, 0], [1, 0, 0])  # one unit above, facing −z
WALL = quad([0, 0, 0], [0, 1, 0], [0, 0, 1])  # x = 0, facing +x, sharing the floor's edge along y


@pytest.mark.parametrize("method, tolerance", [("hemicube", 0.004), ("rays", 0.001), ("stochastic", 0.005)])
def test_two_parallel_unit_squares(method, tolerance):
    exact = parallel_squares(1.0, 1.0, 1.0)  # 0.19982
    assert abs(exact - 0.19982) < 1e-5
    assert form_factor([FLOOR, CEILING], method, 0.25, 0.0625) == pytest.approx(exact, rel=tolerance)


@pytest.mark.parametrize("method, tolerance", [("hemicube", 0.002), ("rays", 0.001), ("stochastic", 0.005)])
def test_two_perpendicular_squares_sharing_an_edge(method, tolerance):
    exact = perpendicular_rectangles(1.0, 1.0, 1.0)  # 0.20004
    assert abs(exact - 0.20004) < 1e-5
    assert form_factor([FLOOR, WALL], method, 0.25, 0.0625) == pytest.approx(exact, rel=tolerance)


def test_perpendicular_rectangles_of_other_proportions():
    """A 1 × 2 floor towards a 1 × 0.5 wall on its long edge (the catalogue's W = 2, H = 0.5)."""
    floor, wall = quad([0, 0, 0], [2, 0, 0], [0, 1, 0]), quad([0, 0, 0], [0, 1, 0], [0, 0, 0.5])
    exact = perpendicular_rectangles(1.0, 2.0, 0.5)
    assert form_factor([floor, wall], "hemicube", 0.25, 0.0625) == pytest.approx(exact, rel=0.005)
    assert form_factor([floor, wall], "rays", 0.25, 0.0625) == pytest.approx(exact, rel=0.002)


@pytest.mark.parametrize("method", ["hemicube", "rays"])
@pytest.mark.parametrize("radius, height", [(1.0, 1.0), (0.5, 2.0)])
def test_differential_area_to_a_coaxial_disc(method, radius, height):
    """F(dA → disc) = R² / (R² + h²) for a disc of radius R at height h right above dA."""
    tiny = quad([-5e-4, -5e-4, 0], [1e-3, 0, 0], [0, 1e-3, 0])
    above = disc(np.array([0.0, 0.0, height]), radius, 256)
    exact = radius**2 / (radius**2 + height**2)
    assert form_factor([tiny, above], method, 1.0, radius / 8, resolution=256) == pytest.approx(exact, rel=0.005)


def test_patch_rays_are_cosine_distributed():
    """Malley's directions: unit, above the patch, E[cos θ] = 2/3 and E[cos² θ] = 1/2 (for a density
    cos θ / π over the hemisphere), the azimuth uniform."""
    d = cosine_directions(stratified(1 << 16, np.random.default_rng(1)))
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-12)
    assert d[:, 2].min() >= 0
    assert d[:, 2].mean() == pytest.approx(2 / 3, abs=1e-3) and (d[:, 2] ** 2).mean() == pytest.approx(0.5, abs=1e-3)
    quadrants = np.bincount((d[:, 0] > 0) * 2 + (d[:, 1] > 0), minlength=4) / len(d)
    np.testing.assert_allclose(quadrants, 0.25, atol=2e-3)


def test_delta_form_factors_are_the_hemicube_formulas():
    """The top-face centre pixel's ΔF is ΔA/π (x = y = 0 up to half a pixel); all sum to 1."""
    faces = delta_form_factors(64)
    assert sum(f.sum() for f in faces) == pytest.approx(1.0, abs=1e-12)
    raw_sum = 0.0  # the unnormalized sum: 1 − O(1/R²) (Cohen & Greenberg)
    r, area = 64, (2 / 64) ** 2
    x = -1 + 2 * (np.arange(r) + 0.5) / r
    X, Y = np.meshgrid(x, x)
    raw_sum += (area / (np.pi * (X * X + Y * Y + 1) ** 2)).sum()
    Z = 1 - (np.arange(r // 2) + 0.5) / (r // 2)
    H, Z = np.meshgrid(x, Z)
    raw_sum += 4 * (Z * area / (np.pi * (H * H + Z * Z + 1) ** 2)).sum()
    assert raw_sum == pytest.approx(1.0, abs=2e-3)
    assert faces[0].reshape(r, r)[r // 2, r // 2] * raw_sum == pytest.approx(area / np.pi, rel=1e-3)


def inside_out_cube(size=2.0):
    """A closed box whose faces look inwards."""
    box = cube(size)
    return Mesh(box.positions, box.triangles[:, ::-1], polygons=box.polygons)


def furnace(rho, emission, **settings):
    material = Material(model="ambient_diffuse", diffuse=np.full(3, rho), emission=np.full(3, emission))
    return Scene(
        objects=[Object("furnace", inside_out_cube(), materials=[material])],
        radiosity=Radiosity(patch_size=1.5, element_size=0.5, threshold=1e-5, hemicube=64, rays=1, **settings),
    )


def test_closed_furnace_radiosity_is_emission_over_one_minus_reflectance():
    """Every surface emits E and reflects ρ: B = E + ρB everywhere, B = E / (1 − ρ). With rays, every
    element's form factors to the patches sum to 1 (the contour integral is exact), so every element
    has it; the hemicube's aliasing moves single elements by up to 2.5 %, its energy stays exact."""
    for method, per_element in (("rays", 1e-5), ("hemicube", 0.025)):
        scene = furnace(0.6, 1.0, form_factors=method)
        solution = solve(scene, scene.radiosity)
        B, area = solution.radiosity, solution.elements.area
        assert solution.residuals[-1] <= 1e-5
        assert (B * area[:, None]).sum(0) / area.sum() == pytest.approx(np.full(3, 2.5), rel=3e-5)
        np.testing.assert_allclose(B, 2.5, rtol=per_element)


@pytest.mark.parametrize("kept", [0, 4096])
def test_furnace_with_rows_not_kept_is_emission_over_one_minus_reflectance(kept, monkeypatch):
    """Rows of form factors not kept (`kept` bytes for them: none, some) are computed again at
    each shot of their patch and their irradiance added at once: B = E / (1 − ρ) still."""
    monkeypatch.setattr(radiosity_solve, "MAX_ROW_BYTES", kept)
    scene = furnace(0.5, 1.0, form_factors="rays")
    np.testing.assert_allclose(solve(scene, scene.radiosity).radiosity, 2.0, rtol=1e-4)


@pytest.mark.parametrize("kept", [None, 0, 4096])
@pytest.mark.parametrize("bounces", [0, 1, 3])
def test_furnace_with_limited_bounces_is_the_partial_sum(bounces, kept, monkeypatch):
    """Light reflected at most bounces + 1 times: B = E (1 + ρ + … + ρ^(bounces + 1)); what would be
    reflected once more is set aside: ρ^(bounces + 1) E on every square unit of the six faces. With
    every row kept, none (`kept` = 0 bytes: each shot's irradiance added at once) and some."""
    if kept is not None:
        monkeypatch.setattr(radiosity_solve, "MAX_ROW_BYTES", kept)
    scene = furnace(0.5, 1.0, bounces=bounces, form_factors="rays")
    solution = solve(scene, scene.radiosity)
    np.testing.assert_allclose(solution.radiosity, sum(0.5**k for k in range(bounces + 2)), rtol=1e-4)
    assert solution.beyond == pytest.approx(0.5 ** (bounces + 1) * 6 * 4.0, rel=2e-4)


@pytest.mark.parametrize("method", ["hemicube", "rays", "stochastic"])
def test_energy_emitted_is_absorbed_plus_what_is_left_to_shoot(method):
    """A closed box with one emitting face and a block inside: the power put in equals what the
    surfaces absorbed, Σ A (1 − ρ) (B − E) / ρ, plus what is still unshot (the residual); none
    leaves the box but the hemicube's pixels that see an element's back."""
    box = inside_out_cube(4.0)
    lamp = Material(diffuse=np.full(3, 0.5), emission=np.array([4.0, 3.0, 2.0]))
    wall = Material(diffuse=np.array([0.7, 0.4, 0.2]))
    mesh = Mesh(box.positions, box.triangles, polygons=box.polygons, material=(box.polygons == 1).astype(int))
    block = Object("block", cube(1.0), materials=[Material(diffuse=np.full(3, 0.8))])
    scene = Scene(
        objects=[Object("room", mesh, materials=[wall, lamp]), block],
        radiosity=Radiosity(patch_size=2.0, element_size=1.0, threshold=1e-3, hemicube=64, form_factors=method),
    )
    s = solve(scene, scene.radiosity)
    e = s.elements
    emitted = (e.area * e.emission.mean(1)).sum()
    assert s.emitted == pytest.approx(emitted)
    absorbed = (e.area[:, None] * (1 - e.reflectance) * (s.radiosity - e.emission) / e.reflectance).mean(1).sum()
    assert s.residuals[-1] <= 1e-3 and s.unshot / emitted == pytest.approx(s.residuals[-1])
    if method == "hemicube":  # each shot's power lands in its hemicube: exact, what left included
        assert (absorbed + s.unshot + s.escaped) / emitted == pytest.approx(1.0, abs=1e-8)
        assert s.escaped / emitted < 1e-3
    else:  # the receivers' form factors to a patch need not add up to the patch's 1 exactly
        assert (absorbed + s.unshot) / emitted == pytest.approx(1.0, abs=0.01)


def test_point_light_gives_the_course_diffuse_irradiance_and_shadows():
    """A floor under a point light: H = I_l · max(0, N·L) · F (§5.7), averaged over each element's
    shadow-ray points; a block between them leaves its shadow at H = 0."""
    light = Light(type="point", position=np.array([0.0, 0.0, 2.0]), intensity=3.0, attenuation=(1.0, 0.0, 1.0))
    floor = Object("floor", quad([-2, -2, 0], [4, 0, 0], [0, 4, 0]))
    scene = Scene(lights=[light], objects=[floor], radiosity=Radiosity(patch_size=1.0, element_size=0.25, bounces=0))
    s = solve(scene, scene.radiosity)
    e = s.elements
    from ombrage.pipeline.radiosity.elements import sample_bary
    from ombrage.pipeline.radiosity.lights import SAMPLES_PER_SIDE

    points = np.einsum("sk,nkj->nsj", sample_bary(SAMPLES_PER_SIDE), e.corners)
    d = np.linalg.norm(light.position - points, axis=-1)
    expected = (3.0 * (2.0 / d) * np.minimum(1.0, 1.0 / (1.0 + d * d))).mean(1)
    np.testing.assert_allclose(s.light_irradiance[:, 0], expected, rtol=1e-9)
    blocker = Object("blocker", quad([-0.5, -0.5, 1.0], [1, 0, 0], [0, 1, 0]))
    shadowed = solve(dataclasses.replace(scene, objects=[floor, blocker]), scene.radiosity)
    on_floor = shadowed.elements.origin < 2
    under = on_floor & (np.abs(shadowed.elements.centroid[:, :2]).max(1) < 0.75)  # the shadow: |x|, |y| < 1
    assert (shadowed.light_irradiance[under] == 0).all()
    outside = on_floor & (np.abs(shadowed.elements.centroid[:, :2]).max(1) > 1.3)
    assert (shadowed.light_irradiance[outside] > 0).all()


def test_subdivision_is_conforming_and_keeps_the_surface():
    """Every edge has at most two triangles and an inner edge exactly two (no T-junction), no edge is
    longer than the size, the area is kept and each corner's barycentrics give its position."""
    mesh = cube(2.0)
    corners = mesh.positions[mesh.triangles]
    out = subdivide(mesh.positions, mesh.triangles, 0.4, 10_000)
    tri = out.triangles
    edges = np.sort(np.stack([tri, np.roll(tri, -1, 1)], -1).reshape(-1, 2), 1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert (counts == 2).all()  # a closed cube stays closed
    lengths = np.linalg.norm(out.positions[edges[:, 0]] - out.positions[edges[:, 1]], axis=1)
    assert lengths.max() <= 0.4
    p = out.positions[tri]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    assert area.sum() == pytest.approx(24.0)
    np.testing.assert_allclose(np.einsum("nij,njk->nik", out.bary, corners[out.origin]), p, atol=1e-12)
    normals = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    parent = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])[out.origin]
    assert (np.einsum("ij,ij->i", normals, parent) > 0).all()  # the winding is kept


def test_element_locator_finds_the_element_a_point_was_drawn_in():
    """Points drawn strictly inside known elements of a subdivided cube (uneven sizes per face), given
    as their scene triangle and (u, v) there, are found in those elements; and a ray's hit on the
    scene's triangles lands in the element that the ray meets when traced against the elements."""
    mesh = cube(2.0)
    size = np.where(np.arange(len(mesh.triangles)) % 3 == 0, 0.15, 0.5)
    out = subdivide(mesh.positions, mesh.triangles, size, 100_000)
    locate = ElementLocator(out.origin, out.bary, len(mesh.triangles))
    rng = np.random.default_rng(3)
    element = rng.integers(0, len(out.origin), 20_000)
    weights = rng.dirichlet([2.0, 2.0, 2.0], len(element))  # inside, clear of the edges
    point = np.einsum("nk,nkj->nj", weights, out.bary[element])  # barycentrics in the scene triangle
    assert (locate(out.origin[element], point[:, 1], point[:, 2]) == element).all()
    corners = mesh.positions[mesh.triangles]
    origin = rng.uniform(-0.9, 0.9, (20_000, 3))
    direction = rng.normal(size=(20_000, 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    _, fine, _, _ = closest_hits(build(out.positions[out.triangles]), origin, direction, 0.0, np.inf)
    _, coarse, u, v = closest_hits(build(corners), origin, direction, 0.0, np.inf)
    assert (coarse >= 0).all()  # inside a closed cube every ray hits
    assert (locate(coarse, u, v) == fine).mean() > 0.999  # the rest: on an edge between two elements


def test_elements_carry_the_mean_of_the_diffuse_map():
    """ρ = p_d × the mean of the diffuse map over each element: a map of two halves, 0.2 and 1.0, on
    a plane: elements on one side get 0.2 p_d, on the other p_d."""
    from ombrage.pipeline.texture import Sampler, Texture

    pixels = np.ones((2, 2, 3), np.float32)
    pixels[:, 0] = 0.2  # u < ½
    texture_map = TextureMap(
        Texture(pixels),
        Sampler(wrap_s="clamp_to_edge", wrap_t="clamp_to_edge", min_filter="nearest", mag_filter="nearest"),
    )
    plane = quad([0, 0, 0], [1, 0, 0], [0, 1, 0])
    plane.uvs = np.array([[[0, 0], [1, 0], [1, 1]], [[0, 0], [1, 1], [0, 1]]], float)
    material = Material(diffuse=np.array([0.5, 0.6, 0.7]), textures={"diffuse": texture_map})
    scene = Scene(
        objects=[Object("plane", plane, materials=[material])], radiosity=Radiosity(patch_size=0.5, element_size=0.125)
    )
    e = scene_elements(scene, scene.radiosity)
    left, right = e.corners[..., 0].max(1) <= 0.5, e.corners[..., 0].min(1) >= 0.5
    p_d = np.array([0.5, 0.6, 0.7])
    assert left.sum() + right.sum() == len(e.area)
    np.testing.assert_allclose(e.reflectance[left], np.broadcast_to(0.2 * p_d, (left.sum(), 3)), rtol=1e-6)
    np.testing.assert_allclose(e.reflectance[right], np.broadcast_to(p_d, (right.sum(), 3)), rtol=1e-6)


def _seen_from_inside(scene, position, target, size=48):
    from ombrage.pipeline.recipe import look_at

    camera = Camera(
        matrix=look_at(np.asarray(position, float), np.asarray(target, float), np.array([0, 0, 1.0])),
        fov=np.radians(70),
        clip_start=0.01,
    )
    render = RenderSettings(size, size, np.zeros(3), method="radiosity")
    return dataclasses.replace(scene, camera=camera, render=render)


def test_the_furnace_looks_uniform_from_every_camera_and_is_solved_once(monkeypatch):
    """The solution is view-independent: B = 2.5 on every pixel, from two cameras, with one solve."""
    from ombrage.pipeline.radiosity import display
    from ombrage.pipeline.raster import render

    calls = []
    monkeypatch.setattr(display, "solve", lambda scene, settings: calls.append(1) or solve(scene, settings))
    display._SOLVED.clear()
    scene = furnace(0.6, 1.0, form_factors="rays")
    for position, target in (((0.3, -0.5, 0.2), (-0.5, 1, -0.3)), ((-0.6, 0.6, -0.5), (1, -1, 1))):
        image = render(_seen_from_inside(scene, position, target))
        assert (image[..., 3] == 1).all()
        np.testing.assert_allclose(image[..., :3], 2.5, rtol=1e-4)
    assert len(calls) == 1


def test_combined_display_is_the_local_model_plus_the_indirect_light():
    """One lit plane and nothing else: nothing reflects light onto it, so the combined display is
    the local model's image (its ambient term off); a second plane facing it adds ρ·H > 0 only."""
    from ombrage.pipeline.raster import render

    light = Light(type="point", position=np.array([0.0, -1.0, 2.0]), intensity=2.0)
    floor = Object(
        "floor",
        quad([-2, -2, 0], [4, 0, 0], [0, 4, 0]),
        materials=[Material(model="ambient_diffuse", diffuse=np.array([0.6, 0.5, 0.4]))],
    )
    scene = Scene(
        lights=[light],
        objects=[floor],
        ambient=Ambient(intensity=0.3),
        radiosity=Radiosity(patch_size=1.0, element_size=0.5, display="combined"),
    )
    scene = _seen_from_inside(scene, (0, -5, 3), (0, 0, 0))
    local = render(
        dataclasses.replace(
            scene, render=dataclasses.replace(scene.render, method="raster"), ambient=Ambient(intensity=0.0)
        )
    )
    assert np.abs(render(scene) - local).max() < 1e-6
    wall = Object("wall", quad([-2, 2, 0], [4, 0, 0], [0, 0, 2]), materials=[Material(diffuse=np.full(3, 0.9))])
    lit = render(dataclasses.replace(scene, objects=[floor, wall]))
    plain = render(
        dataclasses.replace(
            scene,
            objects=[floor, wall],
            render=dataclasses.replace(scene.render, method="raster"),
            ambient=Ambient(intensity=0.0),
        )
    )
    assert (lit[..., :3] >= plain[..., :3] - 1e-6).all() and (lit - plain).max() > 1e-3


def test_element_rays_out_of_bounds_are_refused_naming_the_setting(tmp_path):
    """Too few rays is a recipe error; too many to keep for the scene's patches is refused before
    any ray is cast (both one line naming radiosity.element_rays)."""
    from ombrage.pipeline.errors import InputError
    from ombrage.pipeline.recipe import load_recipe

    recipe = tmp_path / "s.toml"
    recipe.write_text('[radiosity]\nform_factors = "stochastic"\nelement_rays = 8\n[[objects]]\nmesh = "cube"\n')
    with pytest.raises(InputError, match=r"s.toml: radiosity: element_rays: must be an integer from 16 to 65536"):
        load_recipe(recipe)
    scene = furnace(0.5, 1.0, form_factors="stochastic", element_rays=1 << 16)
    fine = dataclasses.replace(scene.radiosity, patch_size=0.5, element_size=0.1)
    with pytest.raises(InputError, match=r"radiosity\.element_rays: 65,536 rays for each of .* elements are more than"):
        solve(scene, fine)


@pytest.mark.parametrize(
    "settings, message",
    [
        (
            {"patch_size": 0.01},
            r"radiosity\.element_size: 0\.0025 \(the patch size 0\.01 / 4\) cuts the scene's surface into more",
        ),
        ({"patch_size": 0.05, "element_size": 0.05}, r"radiosity\.patch_size: 0\.05 cuts the scene's surface"),
        (
            {"patch_size": 1.0, "element_size": 0.02, "form_factors": "stochastic"},
            r"radiosity\.element_size: 0\.02 \(stochastic form factors: every element is a patch\) cuts .* "
            r"\(at most 20,000\): give a larger element size",
        ),
    ],
)
def test_sizes_cutting_too_many_patches_name_the_setting_to_change(settings, message):
    """A size that cuts a 2-unit cube (24 units² of surface) into more elements or patches than the
    solver takes is refused naming the setting the artist can change and where the size came from:
    with stochastic form factors the patches are the elements, so the element size."""
    scene = Scene(objects=[Object("cube", cube(2.0))], radiosity=Radiosity(**settings))
    with pytest.raises(RadiosityError, match=message):
        scene_elements(scene, scene.radiosity)


def test_stochastic_elements_may_be_larger_than_the_unused_patch_size():
    """With stochastic form factors every element is a patch, so an element size over the patch size
    is no contradiction (the patch size only sets the default element size); otherwise it is refused."""
    from ombrage.pipeline.validate import SceneError, validate_radiosity

    validate_radiosity(Radiosity(patch_size=0.5, element_size=1.0, form_factors="stochastic"))
    with pytest.raises(SceneError, match="radiosity: element_size: must not exceed the patch size 0.5"):
        validate_radiosity(Radiosity(patch_size=0.5, element_size=1.0))


def test_the_hemicube_item_buffer_keeps_the_nearest_fragment_and_the_lowest_triangle_of_equals():
    """The item buffer against a pixel-by-pixel search: at each covered pixel the nearest fragment,
    and of fragments at the same depth the lowest triangle's, in whatever order they come; pixels
    in ascending order."""
    from types import SimpleNamespace

    from ombrage.pipeline.radiosity.hemicube import _item_buffer

    rng = np.random.default_rng(7)
    pixel = rng.integers(0, 50, 400)
    depth = rng.integers(1, 6, 400).astype(float)  # few depths: many ties
    tri = rng.permutation(400)  # one fragment per triangle and pixel, triangles in no order
    got_pixel, got_fragment = _item_buffer(SimpleNamespace(pixel=pixel, depth=depth, tri=tri), 64)
    expected = []
    for p in sorted(set(pixel.tolist())):
        at = [i for i in range(len(pixel)) if pixel[i] == p]
        expected.append(min(at, key=lambda i: (depth[i], tri[i])))
    assert got_pixel.tolist() == sorted(set(pixel.tolist()))
    assert got_fragment.tolist() == expected
