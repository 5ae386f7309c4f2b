"""What every benchmark shares: whole `ombrage render` processes timed engine after engine in one
run (median of the runs), in-process first and warm frames (medians of as many processes), and the
header naming the run."""

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from datetime import date
from pathlib import Path
from statistics import median, median_low

HERE = Path(__file__).resolve().parent
OMBRAGE = Path(sys.executable).with_name("ombrage")


def positive(text: str) -> int:
    """argparse's type for --runs and --jobs: a whole number from 1 (argparse exits 2 on anything else)."""
    if text.isascii() and text.isdigit() and int(text) > 0:
        return int(text)
    raise argparse.ArgumentTypeError(f"expected a whole number from 1, got {text!r}")


def whole_process(recipe, engine):
    """(wall seconds, peak resident MB) of `ombrage render RECIPE --engine ENGINE`: process start,
    recipe, meshes, render and the EXR + PNG, as a user runs it."""
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        proc = subprocess.Popen(
            [str(OMBRAGE), "render", str(recipe), "--engine", engine, "--out", out],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
        )
        _, status, usage = os.wait4(proc.pid, 0)
        seconds = time.perf_counter() - start
        proc.returncode = os.waitstatus_to_exitcode(status)
        stderr = proc.stderr.read().decode()
        proc.stderr.close()
        if proc.returncode:
            raise RuntimeError(f"ombrage render {recipe} --engine {engine} failed: {stderr.strip()}")
    return seconds, usage.ru_maxrss / 1024


def alternate(cases, runs, measure):
    """{case: [measure(case) of each run]}: the cases one after the other, `runs` times (the machine's
    load falls on every case alike)."""
    samples = {c: [] for c in cases}
    for _ in range(runs):
        for case in cases:
            samples[case].append(measure(case))
    return samples


def alternated(recipe, engines, runs):
    """{engine: (median seconds, all seconds, peak MB)}: the engines one after the other, `runs` times."""
    samples = alternate(engines, runs, lambda engine: whole_process(recipe, engine))
    times = {e: [seconds for seconds, _ in samples[e]] for e in engines}
    return {e: (median(times[e]), times[e], max(peak for _, peak in samples[e])) for e in engines}


def alternated_frames(recipe, engines, runs, counted_engines=()):
    """{engine: `frames`'s figures, each the median of `runs` processes}: the engines one after the
    other, `runs` times (one process is as noisy as the machine's minute); the rays of
    `counted_engines` counted."""
    samples = alternate(engines, runs, lambda engine: frames(recipe, engine, count_rays=engine in counted_engines))
    return {e: _medians(samples[e]) for e in engines}


def _medians(samples):
    """Each figure's median over samples (dicts of the same keys); counts take the lower median, so
    they stay whole."""
    return {k: (median_low if isinstance(v, int) else median)([s[k] for s in samples]) for k, v in samples[0].items()}


def frames(recipe, engine, count_rays=False):
    """In-process first and warm (second) frame of a recipe, in a process of its own (benchmarks/frames.py)."""
    argv = [sys.executable, str(HERE / "frames.py"), engine, str(recipe)] + (["--rays"] if count_rays else [])
    out = subprocess.run(argv, capture_output=True, text=True)
    if out.returncode:
        raise RuntimeError(f"frames.py {engine} {recipe} failed: {out.stderr.strip()[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def header(title):
    """Date, machine, commit and versions of the run."""
    import numpy

    commit = (
        subprocess.run(
            ["git", "-C", str(HERE), "rev-parse", "--short", "HEAD"], capture_output=True, text=True
        ).stdout.strip()
        or "?"
    )
    dirty = subprocess.run(
        ["git", "-C", str(HERE), "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True
    ).stdout.strip()
    cpu = next(
        (
            line.split(":", 1)[1].strip()
            for line in Path("/proc/cpuinfo").read_text().splitlines()
            if line.startswith("model name")
        ),
        platform.processor() or platform.machine(),
    )
    return (
        f"{title} — {date.today()}, commit {commit}{' (modified)' if dirty else ''}, {os.cpu_count()} × {cpu}, "
        f"Python {platform.python_version()}, NumPy {numpy.__version__}, {_bpy_version()}"
    )


def _bpy_version():
    out = subprocess.run(
        [sys.executable, "-c", "import bpy; print(bpy.app.version_string)"], capture_output=True, text=True
    )
    return f"bpy {out.stdout.strip()}" if out.returncode == 0 else "no bpy"


def ratio(other, numpy_seconds):
    """How many times the NumPy engine is faster (> 1) or slower (< 1) than `other`."""
    return f"{other / numpy_seconds:.2f}×"
