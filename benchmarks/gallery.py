"""Benchmark: the course gallery as whole `ombrage gallery` processes, from an empty output folder:
with every core (what `make demo` runs) and with one worker (one Blender at a time), alternated
`--runs` times in one run; medians, every run, and each engine's render seconds over its figures
(from the gallery's own metrics.json, the median over the runs).

    .venv/bin/python benchmarks/gallery.py [--runs N]"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from statistics import median

from timing import OMBRAGE, alternate, header, positive


def gallery(jobs):
    """(wall seconds, {engine: [(render seconds, scene)]}) of one `ombrage gallery --jobs JOBS` into
    an empty folder; its summary line printed."""
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        run = subprocess.run(
            [str(OMBRAGE), "gallery", "--out", out, "--jobs", str(jobs)], capture_output=True, text=True
        )
        seconds = time.perf_counter() - start
        if not (Path(out) / "metrics.json").is_file():
            raise RuntimeError(f"ombrage gallery --jobs {jobs} failed: {run.stderr.strip()[-2000:]}")
        metrics = json.loads((Path(out) / "metrics.json").read_text())
    print(f"--jobs {jobs}: {seconds:.1f} s, exit status {run.returncode}; {metrics['summary']}", flush=True)
    totals = {}
    for entry in metrics["scenes"]:
        for engine, r in entry["engines"].items():
            if not r["error"]:
                totals.setdefault(engine, []).append((r["seconds"], entry["scene"]))
    return seconds, totals


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--runs", type=positive, default=3)
    args = p.parse_args()
    print(header("The course gallery"))
    settings = {"every core (make demo)": os.cpu_count() or 1, "one worker": 1}
    results = alternate(settings, args.runs, lambda name: gallery(settings[name]))
    walls = {name: [wall for wall, _ in runs] for name, runs in results.items()}
    fastest = min(median(w) for w in walls.values())
    print("\n| `ombrage gallery` | workers | whole process s (median) | every run s | median / fastest median |")
    print("|---|---:|---:|---|---:|")
    for name, jobs in settings.items():
        w = walls[name]
        print(
            f"| {name} | {jobs} | {median(w):.1f} | {' / '.join(f'{x:.1f}' for x in w)} | {median(w) / fastest:.2f}× |"
        )
    for name, jobs in settings.items():
        print(f"\n{name} ({jobs} workers), each engine's renders, medians over the runs:\n")
        print("| engine | renders | total render s | slowest render (of any run) |")
        print("|---|---:|---:|---|")
        for engine in {e: None for _, totals in results[name] for e in totals}:
            runs = [totals.get(engine, []) for _, totals in results[name]]
            total = median(sum(t for t, _ in times) for times in runs)
            slowest = max(max(times, default=(0.0, "-")) for times in runs)
            print(f"| {engine} | {len(runs[0])} | {total:.2f} | {slowest[1]} {slowest[0]:.2f} s |")


if __name__ == "__main__":
    sys.exit(main())
