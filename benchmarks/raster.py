"""Benchmark: the NumPy rasterizer against EEVEE and Cycles on the same geometry, same machine,
same run. Each NumPy case runs in a fresh process so its peak memory (max RSS) is its own.

    .venv/bin/python benchmarks/raster.py [--no-blender]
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

HERE = Path(__file__).resolve().parent


def numpy_case(size, width, height):
    """Render the case twice in this process: first frame (cold caches) and a second frame."""
    sys.path.insert(0, str(HERE))
    import numpy as np

    from ombrage.pipeline.platform import keep_freed_memory
    from ombrage.pipeline.raster import render
    from ombrage.pipeline.raster.render import gbuffer
    from scene import benchmark_scene

    keep_freed_memory()
    scene = benchmark_scene(size, width, height)
    start = time.perf_counter()
    image = render(scene)
    first = time.perf_counter() - start
    start = time.perf_counter()
    render(scene)
    frame = time.perf_counter() - start
    shaded = int(len(gbuffer(scene, width, height).hit))
    assert np.isfinite(image).all() and image[..., 3].max() == 1.0
    print(json.dumps({"first": first, "frame": frame, "shaded": shaded,
                      "triangles": int(len(scene.objects[0].mesh.triangles)),
                      "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))


def run_numpy(size, width, height):
    out = subprocess.run([sys.executable, __file__, "--case", size, str(width), str(height)],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def run_blender():
    proc = subprocess.run([sys.executable, str(HERE / "blender_times.py")], capture_output=True, text=True, check=True)
    rows = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    return {(r["size"], r["width"], r["height"], r["engine"]): r["seconds"] for r in rows}


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--case", nargs=3, help=argparse.SUPPRESS)
    p.add_argument("--no-blender", action="store_true", help="skip the EEVEE / Cycles timings")
    args = p.parse_args()
    if args.case:
        size, w, h = args.case
        return numpy_case(size, int(w), int(h))
    sys.path.insert(0, str(HERE))
    from scene import RESOLUTIONS, SIZES

    blender = {} if args.no_blender else run_blender()
    print(f"NumPy rasterizer, Phong shading, 1 point light — {date.today()}, {platform.machine()}, "
          f"{platform.processor() or 'cpu'}, Python {platform.python_version()}")
    head = ("| mesh | triangles | image | first frame s | frame s | Mtri/s | Mpix/s shaded | peak MB "
            "| EEVEE s | Cycles s | EEVEE / NumPy | Cycles / NumPy |")
    print(head)
    print("|" + "|".join(["---"] * (head.count("|") - 1)) + "|")
    for size in SIZES:
        for w, h in RESOLUTIONS:
            r = run_numpy(size, w, h)
            ee, cy = blender.get((size, w, h, "eevee")), blender.get((size, w, h, "cycles"))
            ratio = lambda t: f"{t / r['frame']:.1f}×" if t else "–"
            fmt = lambda t: f"{t:.2f}" if t else "–"
            print(f"| {size} | {r['triangles']:,} | {w}×{h} | {r['first']:.2f} | {r['frame']:.2f} | "
                  f"{r['triangles'] / r['frame'] / 1e6:.2f} | {r['shaded'] / r['frame'] / 1e6:.2f} | "
                  f"{r['peak_mb']:.0f} | {fmt(ee)} | {fmt(cy)} | {ratio(ee)} | {ratio(cy)} |", flush=True)


if __name__ == "__main__":
    main()
