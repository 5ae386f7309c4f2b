"""Benchmark: the tracer's two paths on few triangles (`raytrace/dense.py` against the hierarchy of
`raytrace/bvh.py`), the measurement that sets DENSE. The Cornell box's walls (scenes/cornell-box.toml)
cut into T triangles; 262,144 rays of two kinds: leaving the walls (cosine-distributed from points on
them, as the radiosity solver casts them) and from inside the room (uniform directions): closed
scenes, where every ray meets a wall (DENSE is set for such rooms; in open scenes most rays meet
nothing, which the hierarchy finds sooner). In-process `closest_hits` only (a component, not an
engine: no process to start), one BLAS thread as the command line runs, the two paths alternated
--runs times in this one run (each run the other one first), medians. Prints a Markdown table.

    .venv/bin/python benchmarks/dense.py [--runs 5]
"""

import argparse
import dataclasses
import statistics
import time
from pathlib import Path

from ombrage.pipeline.platform import one_blas_thread

one_blas_thread()  # before NumPy loads

import numpy as np  # noqa: E402
from timing import header, positive  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SIZES = (100.0, 4.0, 3.0)  # element sizes cutting the walls into 32, 62 and 118 triangles
RAYS = 1 << 18


def walls(size):
    from ombrage.pipeline.radiosity.elements import scene_elements
    from ombrage.pipeline.recipe import load_recipe

    scene = load_recipe(ROOT / "scenes" / "cornell-box.toml", size=(64, 64))
    return scene_elements(scene, dataclasses.replace(scene.radiosity, patch_size=size, element_size=size))


def rays(elements, rng):
    """{kind: (origins, directions)}: rays leaving the walls, rays from inside the room."""
    from ombrage.pipeline.radiosity.hemicube import frame
    from ombrage.pipeline.radiosity.rays import triangle_points
    from ombrage.pipeline.radiosity.stochastic import cosine_directions

    at = rng.integers(0, len(elements.area), RAYS)
    leaving = (cosine_directions(rng.random((RAYS, 2)))[:, None] @ frame(elements.normal[at]).transpose(0, 2, 1))[:, 0]
    start = triangle_points(elements.corners[at], rng.random((RAYS, 2))) + 1e-5 * elements.normal[at]
    lo, hi = elements.corners.reshape(-1, 3).min(0), elements.corners.reshape(-1, 3).max(0)
    inside = rng.normal(size=(RAYS, 3))
    return {
        "leaving the walls": (start, leaving),
        "from inside the room": (
            rng.uniform(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo), (RAYS, 3)),
            inside / np.linalg.norm(inside, axis=1, keepdims=True),
        ),
    }


def main():
    from ombrage.pipeline.raytrace import bvh
    from ombrage.pipeline.raytrace.dense import triangle_planes

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=positive, default=5)
    args = p.parse_args()
    rng = np.random.default_rng(0)
    rows = []
    for size in SIZES:
        elements = walls(size)
        corners = elements.corners
        tree = dataclasses.replace(bvh.build(corners), dense=None)  # the hierarchy, traversed
        v0 = corners[:, 0]
        dense = dataclasses.replace(tree, dense=triangle_planes(v0, corners[:, 1] - v0, corners[:, 2] - v0))
        for kind, (origin, direction) in rays(elements, rng).items():
            seconds = {"dense": [], "hierarchy": []}
            for run in range(args.runs):
                for name, b in (("dense", dense), ("hierarchy", tree))[:: 1 if run % 2 else -1]:
                    start = time.perf_counter()
                    bvh.closest_hits(b, origin, direction, 0.0, np.inf)
                    seconds[name].append(time.perf_counter() - start)
            d, h = (statistics.median(seconds[k]) for k in ("dense", "hierarchy"))
            rows.append((len(corners), kind, d, h))
    print(header(f"The tracer's dense path, {RAYS:,} rays, medians of {args.runs} alternated") + "\n")
    print("| triangles | rays | dense s | hierarchy s | hierarchy / dense |")
    print("|---:|---|---:|---:|---:|")
    for count, kind, d, h in rows:
        print(f"| {count} | {kind} | {d:.3f} | {h:.3f} | {h / d:.2f}× |")


if __name__ == "__main__":
    main()
