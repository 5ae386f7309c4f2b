"""Benchmark: the radiosity solver (course §6) on the Cornell box (scenes/cornell-box.toml) by
hemicubes and by rays, at ≈7.5k patches by hemicubes and by stochastic rays, at ≈10k (10,560) by
stochastic rays; and baking a 512² light map (course §9.3). Each case is a whole process (imports
included), its runs alternated with the other cases' in this one run; the table gives medians of
--runs runs. Prints a Markdown table.

    .venv/bin/python benchmarks/radiosity.py [--runs 3] [--no-large] [--cases stochastic,bake]
"""

import argparse
import json
import platform
import resource
import statistics
import subprocess
import sys
import time
from datetime import date
from pathlib import Path

from timing import alternate, positive

ROOT = Path(__file__).resolve().parents[1]
CORNELL = ROOT / "scenes" / "cornell-box.toml"
# radiosity settings over the recipe's; "bake": the texels of the back wall at 512 × 512
CASES = {
    "Cornell box, hemicube 128": {},
    "Cornell box, rays (1 per element and patch)": {"form_factors": "rays", "rays": 1},
    "Cornell box, ≈7.5k patches, hemicube 128": {"patch_size": 0.35, "element_size": 0.35},
    "Cornell box, ≈7.5k patches, stochastic (1024 rays per element)": {
        "patch_size": 0.35,
        "element_size": 0.35,
        "form_factors": "stochastic",
    },
    "Cornell box, ≈10k patches, stochastic (1024 rays per element)": {
        "patch_size": 0.345,
        "element_size": 0.345,
        "form_factors": "stochastic",
    },
    "512² light map (back wall), bake": {"patch_size": 2.0},
}
LARGE = tuple(name for name in CASES if "k patches" in name)
BAKE = "512² light map (back wall), bake"


def solve_case(name):
    import dataclasses

    from ombrage.pipeline.radiosity.display import solution_of
    from ombrage.pipeline.raster import render
    from ombrage.pipeline.recipe import load_recipe

    scene = load_recipe(CORNELL, size=(256, 256))
    scene = dataclasses.replace(scene, radiosity=dataclasses.replace(scene.radiosity, **CASES[name]))
    start = time.perf_counter()
    render(scene)  # the first frame: solved and drawn
    first = time.perf_counter()
    render(scene)  # a warm frame: the solution is cached (by the scene's content), only drawn
    warm = time.perf_counter()
    solution = solution_of(scene)
    return {
        "seconds": sum(solution.seconds.values()),
        "first": first - start,
        "warm": warm - first,
        "patches": len(solution.elements.patches.area),
        "elements": len(solution.elements.area),
        "shots": solution.shots,
        "rows": solution.rows,
        "residual": solution.residuals[-1],
    }


def bake_case(name):
    import dataclasses

    from ombrage.pipeline.radiosity.lightmap import bake_texels, object_triangles, unwrap_object
    from ombrage.pipeline.radiosity.solve import solve
    from ombrage.pipeline.recipe import load_recipe

    scene = load_recipe(CORNELL)
    scene = dataclasses.replace(scene, radiosity=dataclasses.replace(scene.radiosity, **CASES[name]))
    solution = solve(scene, scene.radiosity)
    i, triangles = next((i, t) for i, t in object_triangles(scene) if scene.objects[i].name == "back_wall")
    obj = scene.objects[i]
    times, size = [], None
    for _ in range(2):  # first and warm (xatlas and NumPy's first calls paid)
        start = time.perf_counter()
        uvs, size = unwrap_object(obj, 513 / 5.592, 2, "back wall")  # 5.59 units wide, 2 texels of padding
        pixels = bake_texels(solution, triangles, uvs, size, 2, solution.elements.soup)
        times.append(time.perf_counter() - start)
    assert pixels.shape[:2] == (size[1], size[0]) and pixels.max() > 0
    return {
        "seconds": times[0],
        "first": times[0],
        "warm": times[1],
        "size": f"{size[0]}×{size[1]}",
        "elements": len(solution.elements.area),
    }


def _run(name):
    start = time.perf_counter()
    out = subprocess.run([sys.executable, __file__, "--case", name], capture_output=True, text=True, check=True)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    result["process"] = time.perf_counter() - start
    return result


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", help=argparse.SUPPRESS)
    p.add_argument("--runs", type=positive, default=3)
    p.add_argument("--no-large", action="store_true", help="skip the cases of thousands of patches (minutes a run)")
    p.add_argument("--cases", help="only the cases whose names contain one of these comma-separated words")
    args = p.parse_args()
    if args.case:
        result = (bake_case if args.case == BAKE else solve_case)(args.case)
        result["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        return print(json.dumps(result))
    names = [n for n in CASES if not (args.no_large and n in LARGE)]
    if args.cases:
        names = [n for n in names if any(word in n for word in args.cases.split(","))]
    runs = alternate(names, args.runs, _run)
    print(
        f"Radiosity, {date.today()}, {platform.processor() or platform.machine()}, Python "
        f"{platform.python_version()}, medians of {args.runs} runs\n"
    )
    print(
        "| case | patches / elements | process s | solve (bake) s | first frame s | warm frame s | shots | rows "
        "| residual | peak MB |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in names:
        r = runs[name]

        def med(key):
            return statistics.median(x[key] for x in r)

        size = r[0]["size"] if name == BAKE else f"{r[0]['patches']:,} / {r[0]['elements']:,}"
        shots = "–" if name == BAKE else f"{med('shots'):,.0f}"
        rows = "–" if name == BAKE else f"{med('rows'):,.0f}"
        residual = "–" if name == BAKE else f"{med('residual'):.1e}"
        print(
            f"| {name} | {size} | {med('process'):.1f} | {med('seconds'):.2f} | {med('first'):.2f} | "
            f"{med('warm'):.2f} | {shots} | {rows} | {residual} | {med('peak_mb'):.0f} |"
        )


if __name__ == "__main__":
    main()
