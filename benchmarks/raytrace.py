"""Benchmark: the NumPy ray tracer (course §10) against Cycles, whole `ombrage render` processes,
on Figure 8 (640×480, depth 5), Figure 8 with its spheres at 100k triangles, and the soft shadows.

    .venv/bin/python benchmarks/raytrace.py [--runs 3] [--no-blender]

Headline: each engine of the recipe's [compare] list (EEVEE does not trace the course's rays),
whole processes at the command's own settings, the median of --runs runs alternated engine after
engine in this one run, and the ratio from these medians. Beside it: in-process first and warm
frames (medians of --runs processes, alternated the same way); the rays traced in the first frame
(camera, secondary and shadow rays, each once) per second of that frame; the shadow rays the image
needs (every soft-shadow sample, traced or resolved with its point's whole cone) per second spent
on shadows; the NumPy process's peak memory."""

import argparse
import sys
import tempfile
import tomllib

from scene import raytrace_cases
from timing import alternated, alternated_frames, header, positive, ratio


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--runs", type=positive, default=3)
    p.add_argument("--no-blender", action="store_true", help="the NumPy engine only")
    args = p.parse_args()
    print(header("Ray tracing (course §10)"))
    print(
        f"Whole `ombrage render` processes, median of {args.runs} runs alternated engine by engine; "
        "first / warm: in-process frames, medians of as many processes; Mrays/s: rays traced in the first "
        "frame per second of it; shadow Mrays/s: shadow rays (every sample) per second spent on shadows.\n"
    )
    head = (
        "| scene | size | triangles | NumPy s | Cycles s | Cycles / NumPy | NumPy first / warm s "
        "| Cycles first / warm s | rays | Mrays/s | shadow rays | shadow Mrays/s | NumPy peak MB |"
    )
    print(head)
    print("|" + "|".join(["---"] * 2 + ["---:"] * (head.count("|") - 3)) + "|", flush=True)
    with tempfile.TemporaryDirectory() as folder:
        for name, recipe in raytrace_cases(folder):
            data = tomllib.loads(recipe.read_text())
            engines = ["numpy"] if args.no_blender else data.get("compare", {}).get("engines", ["numpy", "cycles"])
            whole = alternated(recipe, engines, args.runs)
            frame = alternated_frames(recipe, engines, args.runs, counted_engines=("numpy",))
            n, r = whole["numpy"][0], frame["numpy"]
            cycles = f"{whole['cycles'][0]:.2f}" if "cycles" in whole else "–"
            cycles_frames = "–"
            if "cycles" in frame:
                cycles_frames = f"{frame['cycles']['first']:.2f} / {frame['cycles']['warm']:.2f}"
            print(
                f"| {name} | {data['render']['width']}×{data['render']['height']} | {_triangles(recipe):,} | "
                f"{n:.2f} | {cycles} | {ratio(whole['cycles'][0], n) if 'cycles' in whole else '–'} | "
                f"{r['first']:.2f} / {r['warm']:.2f} | {cycles_frames} | {r['rays']:,} | "
                f"{r['rays'] / r['first'] / 1e6:.2f} | {r['shadow_rays']:,} | "
                f"{r['shadow_rays'] / max(r['shadow_seconds'], 1e-9) / 1e6:.2f} | {whole['numpy'][2]:.0f} |",
                flush=True,
            )


def _triangles(recipe):
    from ombrage.pipeline.recipe import load_recipe

    return sum(len(o.mesh.triangles) for o in load_recipe(recipe).objects)


if __name__ == "__main__":
    sys.exit(main())
