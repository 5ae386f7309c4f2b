"""Benchmark: the NumPy rasterizer against Cycles and EEVEE, whole `ombrage render` processes.

    .venv/bin/python benchmarks/raster.py [--runs 3] [--no-blender]

Headline: each engine's whole process (start, recipe, mesh, render, EXR + PNG) at the command's
own settings, the median of --runs runs alternated engine after engine in this one run, and the
ratios from these medians. Beside it: in-process first and warm frames, each engine in a process
of its own, medians of --runs processes alternated the same way, and the NumPy process's peak
memory. Prints a Markdown table."""

import argparse
import sys
import tempfile

from scene import raster_cases
from timing import alternated, alternated_frames, header, positive, ratio


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--runs", type=positive, default=3)
    p.add_argument("--no-blender", action="store_true", help="the NumPy engine only")
    args = p.parse_args()
    engines = ["numpy"] if args.no_blender else ["numpy", "cycles", "eevee"]
    print(header("Rasterizer: a Phong-shaded UV sphere, 1 point light"))
    print(
        f"Whole `ombrage render` processes, median of {args.runs} runs alternated engine by engine; "
        "first / warm: in-process frames, medians of as many processes.\n"
    )
    head = (
        "| mesh | image | NumPy s | Cycles s | EEVEE s | Cycles / NumPy | EEVEE / NumPy | NumPy first / warm s "
        "| Cycles first / warm s | EEVEE first / warm s | NumPy peak MB |"
    )
    print(head)
    print("|" + "|".join(["---"] + ["---:"] * (head.count("|") - 2)) + "|", flush=True)
    with tempfile.TemporaryDirectory() as folder:
        for size, width, height, recipe in raster_cases(folder):
            whole = alternated(recipe, engines, args.runs)
            frame = alternated_frames(recipe, engines, args.runs)
            n = whole["numpy"][0]

            def cell(e):
                return f"{whole[e][0]:.2f}" if e in whole else "–"

            def pair(e):
                return f"{frame[e]['first']:.2f} / {frame[e]['warm']:.2f}" if e in frame else "–"

            def rel(e):
                return ratio(whole[e][0], n) if e in whole else "–"

            print(
                f"| {size} | {width}×{height} | {cell('numpy')} | {cell('cycles')} | {cell('eevee')} | "
                f"{rel('cycles')} | {rel('eevee')} | {pair('numpy')} | {pair('cycles')} | {pair('eevee')} | "
                f"{whole['numpy'][2]:.0f} |",
                flush=True,
            )


if __name__ == "__main__":
    sys.exit(main())
