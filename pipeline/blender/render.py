"""Renders of a Blender scene by Cycles, EEVEE or the NumPy engine, comparable pixel by pixel
(DESIGN.md §4): one sample at the pixel centre, the Standard view, no dither, scene-linear EXR
read back."""

import tempfile
import warnings
from contextlib import nullcontext
from pathlib import Path

import bpy
import numpy as np

from ..imageio import read_image
from . import drivers, numpy_engine, properties, sync
from .lighting import unused_lighting_skipped

# EEVEE's froxel grid for halos: one slice per this many samples, at most this many froxels.
HALO_SAMPLES, MAX_FROXELS = 256, 2**25


def engine_id(engine):
    """Blender's identifier of an engine name; EEVEE is BLENDER_EEVEE_NEXT before Blender 5.0."""
    if engine == "numpy":
        return numpy_engine.ENGINE_ID
    if engine == "cycles":
        return "CYCLES"
    return "BLENDER_EEVEE" if bpy.app.version >= (5, 0, 0) else "BLENDER_EEVEE_NEXT"


def configure(bscene, engine):
    """Settings under which Cycles / EEVEE sample each pixel once at its centre, or, when the
    scene asks for N×N supersampling, take N² samples over the pixel (a box filter in Cycles)."""
    n2 = bscene.ombrage.supersample**2
    r = bscene.render
    r.engine = engine_id(engine)
    view = bscene.view_settings
    view.view_transform, view.look, view.exposure, view.gamma = "Standard", "None", 0.0, 1.0
    view.use_curve_mapping = False
    bscene.display_settings.display_device = "sRGB"
    r.dither_intensity = 0.0
    r.use_persistent_data = False
    if engine == "cycles":
        c = bscene.cycles
        c.device = "CPU"
        c.samples, c.use_adaptive_sampling, c.use_denoising, c.seed = n2, False, False, 0
        c.pixel_filter_type, c.filter_width = "BOX", 0.01 if n2 == 1 else 1.0
        c.transparent_max_bounces = 16
        # the course's recursion (§10.3): reflection and refraction bounces up to max_depth
        c.max_bounces = c.glossy_bounces = c.transmission_bounces = bscene.ombrage.max_depth
        # no Russian roulette: every path runs to its depth, deterministically (the course's recursion)
        c.min_light_bounces, c.min_transparent_bounces = c.max_bounces, c.transparent_max_bounces
    elif engine == "eevee":
        bscene.eevee.taa_render_samples = n2
        r.filter_size = 0.0 if n2 == 1 else 1.0
        r.use_high_quality_normals = True  # 16-bit GPU normals, not 10-bit: reflections need them
        _halo_froxels(bscene)


def _halo_froxels(bscene):
    """EEVEE integrates volumes in froxels (screen tiles × depth slices, 8 px and 64 slices over
    0.1–100 by default: 14 % of a halo's pixels off by more than 2/255). Fit the slices, evenly
    spaced, to the depths the halo spheres span, and make the tiles as small as MAX_FROXELS allows
    (1 px up to about 360 × 360): the test scene's halo within 2/255 of the exact chord integral."""
    halos = [(halo.owner, drivers.evaluate(halo.owner, halo.radius)) for halo in sync.halo_owners(bscene)]
    if not halos or bscene.camera is None:
        return
    camera = np.array(bscene.camera.matrix_world)
    depths = [(camera[:3, 3] - np.array(owner.matrix_world.translation)) @ camera[:3, 2] for owner, _ in halos]
    radii = [radius for _, radius in halos]
    near = min(d - r for d, r in zip(depths, radii, strict=True))
    far = max(d + r for d, r in zip(depths, radii, strict=True))
    eevee, r = bscene.eevee, bscene.render
    eevee.volumetric_start = max(near * 0.99, bscene.camera.data.clip_start)
    eevee.volumetric_end = max(far * 1.01, eevee.volumetric_start * 1.01)
    eevee.volumetric_samples, eevee.volumetric_sample_distribution = HALO_SAMPLES, 0.0
    pixels = r.resolution_x * r.resolution_y * (r.resolution_percentage / 100) ** 2
    eevee.volumetric_tile_size = next(
        (t for t in ("1", "2", "4", "8") if pixels * HALO_SAMPLES / int(t) ** 2 <= MAX_FROXELS), "16"
    )


def render_image(bscene, engine, path=None):
    """Render `bscene` with the NumPy engine, Cycles or EEVEE, as F12 does (a render depsgraph);
    the (H, W, 4) premultiplied scene-linear image, also kept at `path` (an EXR) when given."""
    properties.register()
    numpy_engine.register()
    configure(bscene, engine)
    sync.sync(bscene)  # before the lighting is judged: materials in their variants
    r = bscene.render
    settings = r.image_settings
    settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGBA"
    settings.exr_codec = "ZIP"
    with tempfile.TemporaryDirectory() as tmp:
        target = Path(path) if path is not None else Path(tmp) / "render.exr"
        target.parent.mkdir(parents=True, exist_ok=True)
        r.filepath = str(target)
        r.use_file_extension = False
        numpy_engine.FAILURES.clear()
        with unused_lighting_skipped(bscene) if engine == "eevee" else nullcontext():
            bpy.ops.render.render(write_still=True, scene=bscene.name)
        if numpy_engine.FAILURES:
            raise numpy_engine.FAILURES[0]
        for note in numpy_engine.NOTES if engine == "numpy" else ():
            warnings.warn(note, stacklevel=2)
        return read_image(target)
