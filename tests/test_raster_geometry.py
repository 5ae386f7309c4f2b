"""Coverage, interpolation and clipping against analytic references."""

from itertools import permutations

import numpy as np
import pytest
from test_raster_shading import pixel_rays

from ombrage.pipeline.meshes import primitives
from ombrage.pipeline.raster import render
from ombrage.pipeline.raster.camera import to_clip
from ombrage.pipeline.raster.composite import chord
from ombrage.pipeline.raster.rasterize import rasterize
from ombrage.pipeline.raster.render import gbuffer
from ombrage.pipeline.recipe import look_at
from ombrage.pipeline.scene import Camera, Halo, Light, Material, Mesh, Object, SceneError
from ombrage.pipeline.validate import validate_scene

from scene_helpers import emissive, make_scene, translate

TOP = np.array([0.0, 0, 1])


def _ortho_camera(scale=2.0):
    return Camera(
        matrix=look_at(np.array([0.0, 0, 5]), np.zeros(3), np.array([0.0, 1, 0])),
        projection="orthographic",
        ortho_scale=scale,
    )


def _coverage_counts(mesh, width, height, camera):
    clip = to_clip(camera, width, height, mesh.positions[mesh.triangles].reshape(-1, 3)).reshape(-1, 3, 4)
    frags = rasterize(clip, width, height)
    return np.bincount(frags.pixel, minlength=width * height).reshape(height, width)


def test_shared_edges_have_no_cracks_and_no_double_coverage():
    # A fan of 12 triangles around an off-grid centre, plus edges through pixel centres exactly.
    rng = np.random.default_rng(1)
    angles = np.sort(rng.uniform(0, 2 * np.pi, 12))
    rim = np.stack([np.cos(angles), np.sin(angles), np.zeros(12)], 1) * 0.9
    positions = np.vstack([[[0.013, -0.021, 0]], rim])
    tris = [[0, 1 + k, 1 + (k + 1) % 12] for k in range(12)]
    counts = _coverage_counts(Mesh(positions, tris), 64, 64, _ortho_camera())
    assert counts.max() == 1
    # Every pixel centre strictly inside the rim polygon is covered exactly once.
    j, i = np.mgrid[0:64, 0:64]
    p = np.stack([(i + 0.5) / 32 - 1, 1 - (j + 0.5) / 32], -1)
    a, b = rim[:, :2], np.roll(rim[:, :2], -1, 0)
    cross = (b - a)[:, 0] * (p[..., None, 1] - a[:, 1]) - (b - a)[:, 1] * (p[..., None, 0] - a[:, 0])
    assert (counts[(cross > 1e-6).all(-1)] == 1).all()
    # Pixel-aligned quad: its diagonal and edges run through pixel centres.
    quad = Mesh([[-0.5, -0.5, 0], [0.5, -0.5, 0], [0.5, 0.5, 0], [-0.5, 0.5, 0]], [[0, 1, 2], [0, 2, 3]])
    counts = _coverage_counts(quad, 8, 8, _ortho_camera())
    assert counts.max() == 1 and counts.sum() == 16


def test_large_triangles_cover_the_pixel_centres_inside_them():
    """Triangles of up to 300 pixels, partly off screen, in either winding: each covers exactly the
    pixel centres strictly inside it (found here centre by centre from the corners' barycentrics;
    centres within 1e-3 pixel of an edge, where the fill rule decides, are left out)."""
    rng = np.random.default_rng(11)
    width, height, n = 200, 150, 60
    screen = rng.uniform(-40, 240, (n, 1, 2)) + rng.normal(0, 120, (n, 3, 2))
    clip = np.concatenate([screen[..., :1] / width * 2 - 1, 1 - screen[..., 1:] / height * 2, np.ones((n, 3, 2))], -1)
    frags = rasterize(clip, width, height)
    covered = set(zip(frags.tri.tolist(), frags.pixel.tolist(), strict=True))
    jj, ii = np.mgrid[0:height, 0:width]
    centre = np.stack([ii.ravel() + 0.5, jj.ravel() + 0.5], -1)
    checked = 0

    def cross(u, v):
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    for t, (a, b, c) in enumerate(screen):
        area = cross(b - a, c - a)
        if abs(area) < 1.0:
            continue
        edges = [cross(q - p, centre - p) / np.linalg.norm(q - p) * np.sign(area) for p, q in ((a, b), (b, c), (c, a))]
        inside, clear = np.all([e > 0 for e in edges], 0), np.all([np.abs(e) > 1e-3 for e in edges], 0)
        for pixel in np.flatnonzero(clear):
            assert ((t, int(pixel)) in covered) == bool(inside[pixel])
        checked += int(inside.sum())
    assert checked > 100_000


def test_zero_area_triangles_are_skipped_and_an_empty_scene_is_background():
    flat = Mesh([[0, 0, 0], [1, 1, 0], [2, 2, 0]], [[0, 1, 2]])
    img = render(
        make_scene(
            [Object("line", flat, materials=[emissive([1, 1, 1])])],
            [],
            16,
            16,
            camera=_ortho_camera(),
            background=(0.1, 0.2, 0.3),
        )
    )
    np.testing.assert_allclose(img[..., :3], np.broadcast_to([0.1, 0.2, 0.3], (16, 16, 3)), atol=1e-7)
    empty = render(make_scene([], [], 8, 4, background=(0.5, 0.25, 0.0)))
    np.testing.assert_allclose(empty.reshape(-1, 4), [[0.5, 0.25, 0.0, 1.0]] * 32, atol=1e-7)


def _tilted_quad(interpolation):
    # The quad x ∈ [−1, 1], y ∈ [0, 8] on z = 0, with u = (x+1)/2, v = y/8, seen at a grazing angle.
    pos = np.array([[-1, 0, 0], [1, 0, 0], [1, 8, 0], [-1, 8, 0.0]])
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    mesh = Mesh(pos, tris, uvs=uv[tris])
    return Object("quad", mesh, materials=[emissive([1, 1, 1])], interpolation=interpolation)


@pytest.mark.parametrize("interpolation", ["perspective", "affine"])
def test_perspective_correct_uvs_equal_the_ray_plane_uvs(interpolation):
    w, h, fov = 64, 64, np.radians(50)
    cam_pos = np.array([0.0, -1.5, 1.2])
    obj = _tilted_quad(interpolation)
    scene = make_scene([obj], [], w, h, camera=Camera(matrix=look_at(cam_pos, np.array([0.0, 3, 0]), TOP), fov=fov))
    g = gbuffer(scene, w, h)
    uv = np.einsum("ni,nik->nk", g.bary, obj.mesh.uvs[g.tri])
    origin, D = pixel_rays(w, h, fov, cam_pos, (0, 3, 0))
    D = D.reshape(-1, 3)[g.hit]
    P = origin + (-origin[2] / D[:, 2])[:, None] * D
    analytic = np.stack([(P[:, 0] + 1) / 2, P[:, 1] / 8], 1)
    error = np.abs(uv - analytic).max()
    if interpolation == "perspective":
        assert error < 1e-4
    else:
        assert error > 0.05  # the course's split-quad artefact


def test_triangles_crossing_the_near_plane_render_like_the_ray_plane_intersection():
    # A floor reaching far behind the camera, which stands 0.5 above it looking forward.
    w, h, fov = 48, 36, np.radians(70)
    cam_pos = np.array([0.0, 0.0, 0.5])
    cam = Camera(matrix=look_at(cam_pos, np.array([0.0, 10, 0.0]), TOP), fov=fov, clip_start=0.1, clip_end=1000)
    floor = Mesh([[-50, -50, 0], [50, -50, 0], [50, 50, 0], [-50, 50, 0]], [[0, 1, 2], [0, 2, 3]])
    mat = Material(model="diffuse", diffuse=np.ones(3))
    light = Light(position=np.array([0.0, 2.0, 1.0]), attenuation=(0.0, 0.0, 1.0))
    img = render(make_scene([Object("floor", floor, materials=[mat])], [light], w, h, camera=cam, transparent=True))
    origin, D = pixel_rays(w, h, fov, cam_pos, (0, 10, 0))
    t = -origin[2] / D[..., 2]
    P = origin + t[..., None] * D
    hit = (D[..., 2] < 0) & (np.abs(P[..., :2]) < 50).all(-1)
    np.testing.assert_array_equal(img[..., 3] > 0, hit)
    to_l = light.position - P
    d = np.linalg.norm(to_l, axis=-1)
    ref = np.minimum(1, 1 / d**2) * np.maximum(to_l[..., 2] / d, 0)
    np.testing.assert_allclose(img[..., 0][hit], ref[hit], atol=1e-4)


def test_geometry_behind_the_camera_or_past_clip_end_is_not_drawn():
    cam = Camera(matrix=look_at(np.zeros(3), np.array([0.0, 1, 0]), TOP), clip_end=10.0)
    behind = Object("behind", primitives.cube(1.0), matrix=translate(0, -3, 0), materials=[emissive([1, 0, 0])])
    far = Object("far", primitives.cube(1.0), matrix=translate(0, 12, 0), materials=[emissive([0, 1, 0])])
    img = render(make_scene([behind, far], [], 16, 16, camera=cam, transparent=True))
    assert img[..., 3].max() == 0
    # Standing inside a cube: all six faces cross the near plane or surround the camera.
    inside = Object("room", primitives.cube(4.0), materials=[emissive([0.5, 0.5, 0.5])])
    img = render(make_scene([inside], [], 16, 16, camera=cam, transparent=True))
    assert img[..., 3].min() == 1 and np.allclose(img[..., :3], 0.5)


def _layers(order, opaque_at=None):
    quads = [(1.0, [1, 0, 0], 0.5), (2.0, [0, 1, 0], 0.25), (3.0, [0, 0, 1], 0.75)]  # (y, colour, t)
    objects = [
        Object(f"q{y}", primitives.plane(), matrix=translate(0, y, 0) @ _face_camera(), materials=[emissive(c, t)])
        for y, c, t in quads
    ]
    if opaque_at is not None:
        objects.append(
            Object(
                "wall",
                primitives.plane(),
                matrix=translate(0, opaque_at, 0) @ _face_camera(),
                materials=[emissive([1, 1, 1])],
            )
        )
    return [objects[i] for i in order] + objects[3:]


def _face_camera():
    m = np.eye(4)
    m[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]  # the plane's +Z towards −Y (the camera)
    return m


@pytest.mark.parametrize("order", list(permutations(range(3))))
def test_transparency_in_every_submission_order(order):
    bg = np.array([0.2, 0.2, 0.2])
    img = render(make_scene(_layers(order), [], 9, 9, background=bg))[4, 4, :3]
    behind = bg
    for color, t in [([0, 0, 1], 0.75), ([0, 1, 0], 0.25), ([1, 0, 0], 0.5)]:  # back to front
        behind = t * np.array(color) + (1 - t) * behind
    np.testing.assert_allclose(img, behind, atol=1e-6)
    walled = render(make_scene(_layers(order, opaque_at=2.5), [], 9, 9, background=bg))[4, 4, :3]
    behind = np.ones(3)
    for color, t in [([0, 1, 0], 0.25), ([1, 0, 0], 0.5)]:
        behind = t * np.array(color) + (1 - t) * behind
    np.testing.assert_allclose(walled, behind, atol=1e-6)


def test_transparent_film_alpha_accumulates_the_layers():
    img = render(make_scene(_layers((0, 1, 2)), [], 9, 9, transparent=True))[4, 4]
    assert img[3] == pytest.approx(1 - 0.5 * 0.75 * 0.25)


def test_chord_formula_by_hand():
    o = np.zeros((3, 3))
    d = np.array([[0, 1.0, 0]] * 3)
    c = np.array([0.0, 5.0, 0.6])  # passes at b = 0.6 from the centre
    np.testing.assert_allclose(
        chord(o, d, c, 1.0, np.zeros(3), np.array([np.inf, 5.0, 4.0])), [1.6, 0.8, 0.0]
    )  # 2√(1−0.36); cut at the centre; surface in front


def test_halo_gains_strength_times_intensity_times_chord_over_2r():
    light = Light(
        position=np.zeros(3), color=np.array([1.0, 0.5, 0.25]), intensity=2.0, halo=Halo(radius=1.0, strength=0.5)
    )
    w = h = 33
    fov = Camera().fov
    img = render(make_scene([], [light], w, h))
    origin, D = pixel_rays(w, h, fov, (0, -6, 0), (0, 0, 0))
    along = -(D @ origin)
    b2 = origin @ origin - along**2
    c = 2 * np.sqrt(np.maximum(1 - b2, 0))
    np.testing.assert_allclose(img[..., :3], 0.5 * 2 * light.color * (c / 2)[..., None], atol=1e-6)
    # An opaque black wall through the light's centre cuts every chord at the wall.
    wall = Object("wall", primitives.plane(10.0), matrix=_face_camera(), materials=[emissive([0, 0, 0])])
    cut = render(make_scene([wall], [light], w, h))
    np.testing.assert_allclose(cut[16, 16, :3], 0.5 * light.color, atol=1e-6)  # chord R of 2R
    # A wall in front of the halo hides it.
    front = Object(
        "front", primitives.plane(10.0), matrix=translate(0, -2, 0) @ _face_camera(), materials=[emissive([0, 0, 0])]
    )
    assert render(make_scene([front], [light], w, h))[..., :3].max() == 0


def test_a_luminous_object_halo_glows_with_its_emission():
    """§5.9 around a luminous object: a small emitting sphere of e = (0.8, 0.4, 0.2) with a halo of
    R = 1.5, strength 0.6 about its origin. A ray missing the object gains 0.6·e·c/(2R) over its
    chord c = 2√(R² − b²); one meeting it gains that up to the surface, plus the surface's own e."""
    e = np.array([0.8, 0.4, 0.2])
    ball = Object(
        "ball", primitives.uv_sphere(24, 12, radius=0.3), materials=[emissive(e)], halo=Halo(radius=1.5, strength=0.6)
    )
    w = h = 33
    img = render(make_scene([ball], [], w, h))
    origin, D = pixel_rays(w, h, Camera().fov, (0, -6, 0), (0, 0, 0))
    along = -(D @ origin)
    b2 = origin @ origin - along**2
    c = 2 * np.sqrt(np.maximum(1.5**2 - b2, 0))
    missed = b2 > 0.32**2  # clear of the tessellated ball's silhouette
    expected = 0.6 * e * (c / 3.0)[..., None]
    np.testing.assert_allclose(img[..., :3][missed], expected[missed], atol=1e-6)
    assert np.all(img[..., :3][~missed] > e - 1e-9)  # the ball itself, brighter for the halo in front
    with pytest.raises(SceneError, match="its first material's emission is 0"):
        validate_scene(make_scene([Object("dark", primitives.cube(), halo=Halo())], [], 8, 8))


def test_supersampling_box_filters_a_half_covered_column():
    # A white half-plane x > 0 on black: the edge runs through the middle of a pixel column.
    half = Mesh([[0, -1, 0], [1, -1, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    cam = _ortho_camera(scale=2.0)
    obj = Object("half", half, materials=[emissive([1, 1, 1])])
    img = render(make_scene([obj], [], 5, 5, camera=cam, supersample=4))
    np.testing.assert_allclose(img[2, :, 0], [0, 0, 0.5, 1, 1])


@pytest.mark.parametrize("size", [(160, 90), (90, 160)])
def test_large_images_render_in_bands_equal_to_the_whole(size, monkeypatch):
    """Past the sample budget the rasterizer renders bands of rows (columns for a tall image), the
    camera shifted onto each: the image is the same as rendered whole."""
    import sys

    from ombrage.pipeline.recipe import load_recipe

    model = load_recipe("scenes/textures.toml", size=size)
    model.render.supersample = 2
    whole = render(model)
    monkeypatch.setattr(sys.modules["ombrage.pipeline.raster.render"], "SAMPLE_BUDGET", 3000)  # ~10 bands
    assert np.abs(render(model) - whole).max() <= 1e-6
