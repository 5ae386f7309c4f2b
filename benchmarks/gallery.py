"""Benchmark: the course gallery (`ombrage gallery`, what `make demo` runs) as a whole process,
and each engine's total render seconds over its figures, from the gallery's own metrics.json.

    .venv/bin/python benchmarks/gallery.py [--jobs N]

--jobs defaults to 1: one Blender at a time (`make demo` lets the gallery use every core)."""

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from timing import OMBRAGE, header, positive


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--jobs", type=positive, default=1)
    args = p.parse_args()
    print(header("The course gallery"))
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        run = subprocess.run(
            [str(OMBRAGE), "gallery", "--out", out, "--jobs", str(args.jobs)], capture_output=True, text=True
        )
        seconds = time.perf_counter() - start
        if not (Path(out) / "metrics.json").is_file():
            raise RuntimeError(f"ombrage gallery failed: {run.stderr.strip()[-2000:]}")
        metrics = json.loads((Path(out) / "metrics.json").read_text())
    totals = {}
    for entry in metrics["scenes"]:
        for engine, r in entry["engines"].items():
            if not r["error"]:
                totals.setdefault(engine, []).append((r["seconds"], entry["scene"]))
    print(
        f"\n`ombrage gallery --jobs {args.jobs}`: {seconds:.1f} s as a whole process (exit status "
        f"{run.returncode}); {metrics['summary']}\n"
    )
    print("| engine | renders | total render s | slowest |")
    print("|---|---:|---:|---|")
    for engine, times in totals.items():
        slowest = max(times)
        print(f"| {engine} | {len(times)} | {sum(t for t, _ in times):.2f} | {slowest[1]} {slowest[0]:.2f} s |")


if __name__ == "__main__":
    sys.exit(main())
