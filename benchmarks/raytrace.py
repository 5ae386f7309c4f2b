"""Benchmark: the NumPy ray tracer (course §10) on the course's Figure 8 scene at 640×480, depth 5,
and with its spheres at 100k triangles, against Cycles on the same Blender scene in the same run.
Each case runs in a fresh process (its own peak memory); rays are counted at the BVH.

    .venv/bin/python benchmarks/raytrace.py [--no-blender]
"""

import argparse
import json
import platform
import resource
import subprocess
import sys
import time
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FIGURE_8 = ROOT / "scenes" / "course" / "15-recursive-ray-tracing.toml"
# the three spheres at 200 × 90 segments (35 600 triangles each), the mirror and the floor: 106 804
DENSE = [(f"objects.{i}.{k}", v) for i in (2, 3, 4) for k, v in (("segments", 200), ("rings", 90))]
CASES = {"Figure 8": [], "Figure 8, 100k triangles": DENSE}


def numpy_case(name):
    import numpy as np

    from ombrage.pipeline.platform import keep_freed_memory
    from ombrage.pipeline.raster import render
    from ombrage.pipeline.raytrace import bvh, shadows, trace
    from ombrage.pipeline.recipe import load_recipe

    keep_freed_memory()
    counted = {"rays": 0}
    closest = bvh.closest_hits

    def counting(tree, origin, *args, **kwargs):
        counted["rays"] += len(origin)
        return closest(tree, origin, *args, **kwargs)

    trace.closest_hits = shadows.closest_hits = counting
    scene = load_recipe(FIGURE_8, overrides=CASES[name])
    start = time.perf_counter()
    image = render(scene)
    seconds = time.perf_counter() - start
    assert np.isfinite(image).all()
    print(json.dumps({"seconds": seconds, "rays": counted["rays"], "width": scene.render.width,
                      "height": scene.render.height, "triangles": sum(len(o.mesh.triangles) for o in scene.objects),
                      "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))


def cycles_case(name):
    import warnings

    import bpy

    from ombrage.pipeline.blender import build
    from ombrage.pipeline.blender.render import render_image
    from ombrage.pipeline.recipe import load_recipe

    bpy.ops.wm.read_factory_settings(use_empty=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bscene = build.build_scene(load_recipe(FIGURE_8, overrides=CASES[name]))
    start = time.perf_counter()
    render_image(bscene, "cycles")
    print(json.dumps({"seconds": time.perf_counter() - start}))


def _run(kind, name):
    out = subprocess.run([sys.executable, __file__, f"--{kind}", name], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--numpy", help=argparse.SUPPRESS)
    p.add_argument("--cycles", help=argparse.SUPPRESS)
    p.add_argument("--no-blender", action="store_true", help="skip the Cycles timings")
    args = p.parse_args()
    if args.numpy:
        return numpy_case(args.numpy)
    if args.cycles:
        return cycles_case(args.cycles)
    print(f"Ray tracing, {date.today()}, {platform.processor() or platform.machine()}, Python {platform.python_version()}")
    print("Cycles: CPU, 1 sample at each pixel centre, max bounces 5, no Russian roulette; the scene's own shadows "
          "via the Raycast node where Blender has it.\n")
    print("| scene | size | triangles | NumPy s | rays | rays/s | peak MB | Cycles s | NumPy / Cycles |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for name in CASES:
        n = _run("numpy", name)
        cycles = None if args.no_blender else _run("cycles", name)["seconds"]
        ratio = f"{n['seconds'] / cycles:.0f}×" if cycles else "–"
        print(f"| {name} | {n['width']}×{n['height']} | {n['triangles']:,} | {n['seconds']:.2f} | {n['rays']:,} | "
              f"{n['rays'] / n['seconds']:,.0f} | {n['peak_mb']:.0f} | "
              f"{'–' if cycles is None else f'{cycles:.2f}'} | {ratio} |")


if __name__ == "__main__":
    main()
