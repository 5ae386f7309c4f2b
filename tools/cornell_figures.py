"""The Cornell box figures of docs/radiosity.md (course §6: local against global models), NumPy only:

- docs/cornell-local-radiosity.png: the box lit by a course point light under the ceiling (k_q = 1:
  1/d² attenuation, the panel's emission off), drawn by the local model only (the rasterizer, no
  ambient term), by radiosity only (B: the light shot first with its shadows, then the
  interreflection), and both as the course composes them (direct light from the local model,
  indirect ρ·H from the radiosity solution);
- docs/cornell-residual.png: the residual (unshot power over the power put in) against the shots
  of the recipe's own solve (scenes/cornell-box.toml), on a log scale (the gallery's `residual` plot).

The lamp scenes are the gallery's figures 30–32 (scenes/course), at the recipe's fine patches.

    .venv/bin/python tools/cornell_figures.py [--size 192]
"""

import argparse
import dataclasses
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ("30-cornell-local", "31-cornell-radiosity", "32-cornell-combined")  # the gallery's, scenes/course


def lamp_scenes(size):
    """The gallery's figures 30–32 (local only, radiosity only, combined) at `size`, with the fine
    patches of scenes/cornell-box.toml (the gallery's are coarse, for speed)."""
    from ombrage.pipeline.recipe import load_recipe

    fine = load_recipe(ROOT / "scenes" / "cornell-box.toml").radiosity.patch_size
    scenes = [load_recipe(ROOT / "scenes" / "course" / f"{name}.toml", size=(size, size)) for name in FIGURES]
    return [dataclasses.replace(s, radiosity=dataclasses.replace(s.radiosity, patch_size=fine)) for s in scenes]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", type=int, default=192)
    args = p.parse_args()
    from ombrage.pipeline.batch.sheet import contact_sheet
    from ombrage.pipeline.figures.plots import draw_residual
    from ombrage.pipeline.imageio import write_uint8
    from ombrage.pipeline.raster import render
    from ombrage.pipeline.recipe import load_recipe

    images = [render(scene) for scene in lamp_scenes(args.size)]
    write_uint8(
        ROOT / "docs" / "cornell-local-radiosity.png",
        contact_sheet(
            "The Cornell box under a point light (course §6)",
            ["local model only", "radiosity only", "local direct + radiosity indirect"],
            [""],
            [images],
            (args.size, args.size),
        ),
    )
    data = draw_residual(
        load_recipe(ROOT / "scenes" / "cornell-box.toml", size=(8, 8)), ROOT / "docs" / "cornell-residual.png"
    )
    print(f"residual {data['first']:.3g} -> {data['last']:.3g} in {data['shots']:,} shots")


if __name__ == "__main__":
    main()
