"""The radiosity solver against Cycles' path tracer on the Cornell box (scenes/cornell-box.toml):
Cycles renders the same geometry as Diffuse BSDF and Emission surfaces (pipeline/blender/reference.py)
with 128 samples over a box-filtered pixel and the same 12 bounces; each surface's mean over its
interior pixels agrees within 3 %, and the colour bleeding the course's global model is about shows
on the blocks in both images (docs/radiosity.md has the figure, tools/cornell_validation.py)."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from ombrage.pipeline.blender.reference import ReferenceError, build_reference, render_reference
from ombrage.pipeline.radiosity.validation import interior, object_ids, surface_means
from ombrage.pipeline.raster import render
from ombrage.pipeline.raster.render import gbuffer
from ombrage.pipeline.recipe import load_recipe
from ombrage.pipeline.scene import Light, Scene

from blender_helpers import bpy  # noqa: F401 (skips without bpy)

pytestmark = pytest.mark.bpy
CORNELL = Path(__file__).resolve().parents[1] / "scenes" / "cornell-box.toml"
SIZE, SAMPLES, BOUNCES = 96, 128, 12


def cornell(size=SIZE, bounces=BOUNCES, **settings):
    model = load_recipe(CORNELL)
    return dataclasses.replace(
        model,
        render=dataclasses.replace(model.render, width=size, height=size),
        radiosity=dataclasses.replace(model.radiosity, bounces=bounces, **settings),
    )


@pytest.fixture(scope="module")
def cycles_cornell():
    """Cycles' path-traced Cornell box, rendered once for the form-factor methods compared with it."""
    return render_reference(build_reference(cornell()), SAMPLES, BOUNCES)


def _red_over_green(image, mask):
    mean = image[interior(mask), :3].mean(0)
    return mean[0] / mean[1]


@pytest.mark.parametrize(
    "settings",
    [{}, {"form_factors": "stochastic", "patch_size": 0.5, "element_size": 0.5}],
    ids=["hemicube", "stochastic"],
)
def test_cornell_box_radiosity_matches_cycles_surface_by_surface(cycles_cornell, settings):
    model = cornell(**settings)
    ours = render(model)
    reference = cycles_cornell
    ids = object_ids(model)
    names = [o.name for o in model.objects]
    a, pixels = surface_means(ours, ids, len(names))
    b, _ = surface_means(reference, ids, len(names))
    assert (pixels >= 14).all(), dict(zip(names, pixels, strict=True))
    relative = np.abs(a / b - 1)
    assert relative.max() < 0.03, {n: r.round(4).tolist() for n, r in zip(names, relative, strict=True)}
    # colour bleeding: a block's side facing the red wall (−x) is far redder than its front (−y),
    # the short block's side facing the green wall (+x) greener than red, in both images
    g = gbuffer(model, SIZE, SIZE)
    normal = np.zeros((SIZE * SIZE, 3))
    normal[g.hit] = g.soup.facet_normals_of(g.tri)
    normal = normal.reshape(SIZE, SIZE, 3)
    tall, short = ids == names.index("tall_block"), ids == names.index("short_block")
    for image in (ours, reference):
        assert _red_over_green(image, tall & (normal[..., 0] < -0.9)) > 5 * _red_over_green(
            image, tall & (normal[..., 1] < -0.9)
        )
        assert (
            _red_over_green(image, short & (normal[..., 0] > 0.9))
            < 1.0
            < _red_over_green(image, short & (normal[..., 1] < -0.9))
        )


def test_cycles_and_eevee_refuse_a_radiosity_recipe_in_one_line(tmp_path):
    """Blender has no radiosity solver: rendering or exporting a radiosity recipe through it says so."""
    from pipeline_helpers import ombrage

    for args in (
        ["render", CORNELL, "--engine", "numpy", "--engine", "eevee", "--size", "8x8", "--out", tmp_path],
        ["export", CORNELL, "--usd", tmp_path / "box.usda"],
    ):
        run = ombrage(*args)
        assert run.returncode == 2 and run.stderr == (
            f"ombrage: error: {CORNELL}: render.method: 'radiosity' is drawn by the NumPy engine only (Blender has no "
            "radiosity solver): render it with --engine numpy, or bake it (ombrage bake) and render the baked recipe "
            "with Cycles or EEVEE\n"
        ), run.stderr
    assert not list(tmp_path.glob("*.png")) and not (tmp_path / "box.usda").exists()


def test_the_reference_refuses_the_course_lights():
    model = Scene(lights=[Light(type="spot")])
    with pytest.raises(ReferenceError, match="spot lights have no physical equivalent"):
        build_reference(model)
