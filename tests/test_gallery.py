"""The course gallery (scenes/course): every recipe cites sections the course has and renders; the
plots' data against hand computation (the Mach staircase, UV stretch, shading error as facets multiply)."""

import re

import numpy as np
import pytest

from ombrage.pipeline.figures.course import SECTIONS
from ombrage.pipeline.figures.figure import figure_of
from ombrage.pipeline.figures.profile import scanline
from ombrage.pipeline.figures.stretch import stretch_maps
from ombrage.pipeline.figures.tessellation import SEGMENTS, SIZE, figure_sun, tessellation_errors, true_sphere
from ombrage.pipeline.raster import render
from ombrage.pipeline.recipe import load_recipe, read_recipe

from pipeline_helpers import COURSE, ROOT, ombrage

COURSE_TEXT = ROOT.parent / "shared" / "course" / "000_67220bf41a359517.txt"
RECIPES = sorted(COURSE.glob("*.toml"))


def course_headings():
    """{number: title} of the course text's headings ("#### 9.8 Aliasing et MIP-Mapping"); skips where
    the course text is not beside the checkout (a fresh clone alone: figures.course.SECTIONS stands
    for it there)."""
    if not COURSE_TEXT.is_file():
        pytest.skip(f"the course text is not at {COURSE_TEXT}: checked against figures.course.SECTIONS only")
    found = re.findall(r"^#+\s+(\d+(?:\.\d+)?)\s+(.+?)\s*$", COURSE_TEXT.read_text(), re.M)
    return dict(found)


def test_the_section_table_is_the_courses():
    assert SECTIONS == course_headings()


def test_every_plot_a_recipe_may_ask_for_is_drawn():
    from ombrage.pipeline.figures.figure import PLOTS
    from ombrage.pipeline.figures.plots import DRAWERS

    assert tuple(DRAWERS) == PLOTS


@pytest.mark.parametrize("path", RECIPES, ids=lambda p: p.stem)
def test_every_figure_cites_the_course_and_renders(path):
    """Each recipe has a [figure] with a caption and sections the course text has, and the NumPy
    engine renders it (small) to an image that shows something besides the background."""
    data = read_recipe(path)
    figure = figure_of(data)
    assert figure is not None and figure.caption, f"{path.name}: no [figure] section and caption"
    assert all(n in SECTIONS for n in figure.numbers), figure.section  # the course's own (test above)
    scene = load_recipe(path, size=(64, 40))
    image = render(scene)
    background = np.asarray(scene.render.background, np.float32)
    shown = np.abs(image[..., :3] - background).max(-1) > 0.02
    assert shown.mean() > 0.05, f"{shown.mean():.1%} of the pixels differ from the background"
    assert image[shown, :3].std() > 0.01, "a surface of one flat colour"


def test_the_mach_staircase_is_each_facets_flat_intensity():
    """§6.1 by hand: the 16-sided prism seen orthographically, facet k between the vertices at angles
    2πk/16 and 2π(k+1)/16 with normal at (k + ½)·2π/16, lit by the sun of direction (1, 0.7, −0.2):
    I = p_a·I_a + p_d·max(0, N·L) = 0.8·0.1 + 0.8·max(0, N·L), constant across each facet."""
    scene = load_recipe(COURSE / "19-mach-staircase.toml")
    y, x, intensity = scanline(render(scene), 0.5)
    assert y == 60
    world_x = (x - 160) * 2.4 / 320
    inside = np.abs(world_x) < 1
    angle = 2 * np.pi - np.arccos(np.clip(world_x, -1, 1))  # the front of the prism faces −Y: angles in (π, 2π)
    facet = np.floor(angle / (2 * np.pi / 16))
    normal = (facet + 0.5) * 2 * np.pi / 16
    L = -np.array([1.0, 0.7, -0.2]) / np.linalg.norm([1.0, 0.7, -0.2])
    expected = 0.08 + 0.8 * np.maximum(0.0, np.cos(normal) * L[0] + np.sin(normal) * L[1])
    edges = np.cos(2 * np.pi * np.arange(16) / 16)
    away = np.abs(world_x[:, None] - edges[None]).min(1) > 2 * 2.4 / 320  # two pixels off any facet edge
    keep = inside & away
    assert keep.sum() > 200
    np.testing.assert_allclose(intensity[keep], expected[keep], atol=2e-6)
    assert len(np.unique(np.round(intensity[keep], 5))) == 7  # 8 facets face the camera, 2 of them unlit


ROOF = """v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 1 1.5 0.8660254037844386
v 0 1.5 0.8660254037844386
f 1 2 3 4
f 4 3 5 6
"""


def test_uv_stretch_of_a_roof_by_hand(tmp_path):
    """§9.6 by hand: a unit square flat and a unit square tilted 60° up from its far edge, projected
    along Z. The footprint is 1 × 1.5, so u = x and v = y/1.5. Flat face: ∂p/∂u = 1, ∂p/∂v = 1.5;
    tilted: ∂p/∂v = 1/(0.5/1.5) = 3. Surface 2, UV area 2/3 + 1/3 = 1: scale √(1/2). Sander's L2 =
    √((Γ² + γ²)/2)·√(1/2): flat √(3.25/2)/√2 = 0.9014, tilted √5/√2 = 1.5811; L∞ = 3/√2."""
    (tmp_path / "roof.obj").write_text(ROOF)
    recipe = tmp_path / "roof.toml"
    recipe.write_text('[[objects]]\nname = "roof"\nmesh = "roof.obj"\nuv = "planar"\nscale = [1.0, 1.0, 1.0]\n')
    (roof,) = stretch_maps(load_recipe(recipe))
    np.testing.assert_allclose(roof.stretch, [np.sqrt(1.625) / np.sqrt(2)] * 2 + [np.sqrt(5) / np.sqrt(2)] * 2)
    assert roof.linf == pytest.approx(3 / np.sqrt(2))
    assert roof.l2 == pytest.approx(np.sqrt((2 * 1.625 / 2 + 2 * 5 / 2) / 2 * 0.5 / 1))


def test_uv_stretch_is_measured_on_the_placed_surface(tmp_path):
    """A plane's planar map is an isometry up to scale (stretch 1); scaled 3× along X by its object,
    the 6 × 2 rectangle over the unit UV square is not: Γ = 6, γ = 2, scaled by √(1/12), so L2 =
    √((36 + 4)/2)·√(1/12) = √(5/3) on every triangle."""
    recipe = tmp_path / "plane.toml"
    recipe.write_text(
        '[[objects]]\nname = "square"\nmesh = "plane"\nuv = "planar"\n'
        '[[objects]]\nname = "wide"\nmesh = "plane"\nuv = "planar"\nscale = [3.0, 1.0, 1.0]\n'
    )
    square, wide = stretch_maps(load_recipe(recipe))
    np.testing.assert_allclose(square.stretch, 1.0)
    np.testing.assert_allclose(wide.stretch, np.sqrt(5 / 3))


def test_tessellation_errors_fall_at_the_orders_the_course_implies():
    """Flat shading's normal is off by up to half a facet, π/n: its error falls as 1/n. Gouraud and
    Phong interpolate between vertex normals, off by O(1/n²): they fall at least as 1/n^1.5 (the
    kink of max(0, N·L) at the terminator keeps them from a clean 1/n²). The true sphere's centre
    pixels are p_a·I_a + p_d·I_l·max(0, N·L) by hand, N the sphere's normal there."""
    scene = load_recipe(COURSE / "06-flat-mach-bands.toml")
    errors = tessellation_errors(scene)
    slope = {m: np.polyfit(np.log(SEGMENTS), np.log(errors[m]), 1)[0] for m in ("flat", "gouraud", "phong")}
    assert -1.15 < slope["flat"] < -0.85, slope
    assert slope["gouraud"] < -1.5 and slope["phong"] < -1.5, slope
    assert all(errors["phong"][i] < errors["gouraud"][i] < errors["flat"][i] for i in range(len(SEGMENTS)))
    # the figure's light at (-4, -6, 6) seen from its first sphere at (-2.6, 0, 0), made a sun
    L = np.array([-4 + 2.6, -6.0, 6.0]) / np.linalg.norm([-4 + 2.6, -6.0, 6.0])
    truth = true_sphere(scene, figure_sun(scene))
    offset = (0.5 + SIZE // 2) / SIZE * 2.2 - 1.1  # the pixel right of and below the view's centre
    N = np.array([offset, -np.sqrt(1 - 2 * offset**2), -offset])
    np.testing.assert_allclose(truth[SIZE // 2, SIZE // 2], 0.8 * 0.1 + 0.8 * max(0.0, N @ L), atol=1e-12)
    assert np.isnan(truth[0, 0]).all()


def test_relief_builtins_are_one_field_of_domes():
    """builtin:dome_normals is the normal of builtin:domes' surface standing DOME_HEIGHT cell widths
    tall: at a texel on a dome, the decoded normal equals the normalized (−∂z/∂x, −∂z/∂y, 1) of the
    height map's finite differences (z = DOME_HEIGHT·h, in cell widths), and, by hand, of
    z = H·(1 − r²/R²)², whose gradient is −4H·(1 − r²/R²)·(x, y)/R²."""
    from ombrage.pipeline.texture.images import DOME_HEIGHT as H
    from ombrage.pipeline.texture.images import DOME_RADIUS as R
    from ombrage.pipeline.texture.images import dome_normals, domes

    size, cells = 256, 8
    z = domes(size, cells)[..., 0].astype(float) * H
    normal = dome_normals(size, cells) * 2 - 1
    step = cells / size  # one texel in cell widths
    row, col = 20, 13  # a texel of the first dome, off its centre
    x, y = (col + 0.5) * step - 0.5, (row + 0.5) * step - 0.5
    f = 1 - (x * x + y * y) / R**2
    by_hand = np.array([4 * H * f * x / R**2, 4 * H * f * y / R**2, 1.0])
    np.testing.assert_allclose(normal[row, col], by_hand / np.linalg.norm(by_hand), atol=1e-6)
    dz_dx = (z[row, col + 1] - z[row, col - 1]) / (2 * step)
    dz_dy = (z[row + 1, col] - z[row - 1, col]) / (2 * step)
    differences = np.array([-dz_dx, -dz_dy, 1.0])
    np.testing.assert_allclose(normal[row, col], differences / np.linalg.norm(differences), atol=5e-3)
    np.testing.assert_allclose(normal[0, 0], [0.0, 0.0, 1.0])  # a corner, between domes


def test_light_pool_is_a_point_lights_irradiance():
    """E = I·cos θ/d² = I·h/d³ on the floor below a point light at height h, 1 under the light."""
    from ombrage.pipeline.texture.images import light_pool

    pool = light_pool(128, height=0.35)[..., 0]
    x, y = (100.5 / 128 - 0.5), (40.5 / 128 - 0.5)  # texel (row 40, column 100)
    d = np.sqrt(x * x + y * y + 0.35**2)
    assert pool[40, 100] == pytest.approx(0.35 / d**3 * 0.35**2, rel=1e-6)
    assert pool.max() == pytest.approx(1.0, abs=2e-3)


def test_the_gallery_report_cites_each_section_and_shows_its_plot(tmp_path):
    """`ombrage compare` on figures with plots: the report names each figure's course section and
    caption and shows its plot, and metrics.json records the plotted numbers."""
    import json

    scenes = [COURSE / "19-mach-staircase.toml", COURSE / "26-uv-projections.toml"]
    run = ombrage("compare", *scenes, "--engines", "numpy", "--jobs", "1", "--out", tmp_path, timeout=300)
    assert run.returncode == 0, run.stderr
    page = (tmp_path / "report.html").read_text()
    assert "§6.1 Ombrage de Lambert (Plat / Constant)" in page
    assert "§9.4, 9.6 Fonction de Plaquage (Mapping) · Problèmes et Limites" in page
    assert "Flat shading&#x27;s staircase" in page
    metrics = {s["scene"]: s for s in json.loads((tmp_path / "metrics.json").read_text())["scenes"]}
    for name in ("19-mach-staircase", "26-uv-projections"):
        plot = metrics[name]["figure"]["plot"]
        assert f'src="{plot["png"]}"' in page and (tmp_path / plot["png"]).stat().st_size > 10_000
    assert metrics["19-mach-staircase"]["figure"]["plot"]["data"]["row"] == 60
    assert set(metrics["26-uv-projections"]["figure"]["plot"]["data"]) == {
        "planar",
        "cylindrical",
        "spherical",
        "xatlas",
    }


def test_docs_gallery_table_is_current():
    """docs/gallery.md lists every figure with its section, caption, engines and thresholds
    (`python tests/gallery_doc.py` rewrites it)."""
    from gallery_doc import BEGIN, DOC, END, table

    text = DOC.read_text()
    assert text[text.index(BEGIN) + len(BEGIN) : text.index(END)] == table()


def test_the_baked_cornell_box_is_the_combined_one_read_from_its_light_maps(tmp_path):
    """Figure 33 (light maps baked from figure 32, committed) drawn by the rasterizer equals figure 32's
    live composition, within the light maps' texel resolution; and the residual plot of figure 31 falls
    from the light's first shot to the recipe's threshold."""
    from ombrage.pipeline.figures.plots import draw_residual

    combined = render(load_recipe(COURSE / "32-cornell-combined.toml", size=(96, 96)))
    baked = render(load_recipe(COURSE / "33-cornell-baked.toml", size=(96, 96)))
    difference = np.abs(combined[..., :3] - baked[..., :3])
    assert difference.mean() < 0.5 / 255 and np.quantile(difference, 0.999) < 4 / 255
    radiosity = load_recipe(COURSE / "31-cornell-radiosity.toml", size=(8, 8))
    data = draw_residual(radiosity, tmp_path / "residual.png")
    assert data["first"] > 0.3 and data["last"] <= radiosity.radiosity.threshold < data["first"]
    assert (tmp_path / "residual.png").stat().st_size > 10_000


def test_a_radiosity_render_in_the_batch_reports_its_solve_for_the_plot(tmp_path, monkeypatch):
    """A batch worker's NumPy render of a radiosity scene returns the residuals of its solve (the
    solver's own, run here apart, to 6 digits), and figure 31's entry plots them without solving
    again in the client."""
    from ombrage.pipeline.batch.jobs import Job
    from ombrage.pipeline.batch.work import render_job
    from ombrage.pipeline.figures.entry import figure_entry
    from ombrage.pipeline.radiosity import display
    from ombrage.pipeline.radiosity.solve import solve

    recipe = COURSE / "31-cornell-radiosity.toml"
    scene = load_recipe(recipe, size=(8, 8))
    expected = solve(scene, scene.radiosity).residuals
    result = render_job(Job(str(recipe), "numpy", "31", size=(8, 8)))
    assert result["error"] is None and len(result["residuals"]) == len(expected) > 10
    assert np.allclose(result["residuals"], expected, rtol=1e-5, atol=0)
    assert render_job(Job(str(COURSE / "02-diffuse.toml"), "numpy", "02", size=(8, 8)))["residuals"] is None
    monkeypatch.setattr(display, "solution_of", None)  # any solve in the plot would fail
    entry = {"scene": "31", "recipe": str(recipe), "engines": {"numpy": {**result, "image": None}}}
    figure = figure_entry(entry, read_recipe(recipe), tmp_path / "images")
    data = figure["plot"]["data"]
    assert data["shots"] == len(expected) - 1 and data["first"] == pytest.approx(expected[0], rel=1e-5)
    assert (tmp_path / figure["plot"]["png"]).stat().st_size > 10_000
