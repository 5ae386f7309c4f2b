"""`ombrage compare` and `ombrage gallery`: render scenes with several engines as one batch, then
measure every pair of engines and write DIR/metrics.json and DIR/report.html."""

import json
import os
import time
from collections.abc import Iterable, Sequence
from pathlib import Path

from ..batch.jobs import Job, check_engines, ombrage_version
from ..batch.run import run
from ..figures.entry import figure_entry
from ..files import check_writable, write_text
from ..recipe import RecipeError, load_recipe, read_recipe
from ..scene import ENGINES
from .measures import Measures
from .report import write_report


def scene_names(paths: Iterable[Path | str]) -> dict[str, tuple[str, dict]]:
    """{name: (recipe path, its TOML data)}: recipes read once and built (a bad one fails the
    command now, before any render)."""
    names = {}
    for path in paths:
        if Path(path).suffix != ".toml":
            raise RecipeError(f"{path}: not a scene recipe (.toml)")
        data = read_recipe(path)
        load_recipe(path, data=data)
        name = Path(path).stem
        if name in names:
            raise RecipeError(f"{path}: a second scene named {name!r} (first: {names[name][0]})")
        names[name] = (str(Path(path).resolve()), data)
    return names


def scene_engines(recipe: str, data: dict, engines: Sequence[str]) -> list[str]:
    """The engines of `engines` a scene's recipe lets compare it (its [compare] engines)."""
    wanted = data.get("compare", {}).get("engines", ENGINES)
    check_engines(wanted, f"{recipe}: compare.engines")
    return [e for e in engines if e in wanted]


def _status(entry):
    if any(r["error"] for r in entry["engines"].values()):
        return "error"
    if len(entry["engines"]) < len(entry["expected"]):
        return "incomplete"
    return "pass" if all(m["passed"] for m in entry["pairs"].values()) else "fail"


def _entries(names, engines, records, images, measures):
    by_name = {}
    for job, record in records.items():
        by_name.setdefault(job.name, {})[job.engine] = {**record, "png": f"images/{job.stem}.png"}
    entries = []
    for name, (recipe, data) in names.items():
        if name not in by_name:
            continue  # interrupted before any of its renders finished
        expected = scene_engines(recipe, data, engines)
        entry = {
            "scene": name,
            "recipe": recipe,
            "expected": expected,
            "not_compared": [e for e in engines if e not in expected],
            "engines": {e: by_name[name][e] for e in expected if e in by_name[name]},
        }
        entry["pairs"] = measures.of(entry)
        entry["status"] = _status(entry)
        entry["figure"] = figure_entry(entry, data, images)
        for record in entry["engines"].values():
            record.pop("residuals", None)  # plotted if the figure asks; up to max_iterations values
        entries.append(entry)
    return entries


def _summary_table(entries):
    lines = [f"{'scene':<28} {'pair':<14} {'max/255':>8} {'over %':>8} {'FLIP':>7}  status"]
    for e in entries:
        for pair, m in e["pairs"].items():
            lines.append(
                f"{e['scene']:<28} {pair:<14} {m['max_display']:8.2f} {100 * m['over']:8.3f} "
                f"{m['flip']:7.4f}  {'ok' if m['passed'] else 'BEYOND THRESHOLD'}"
            )
        for engine, r in e["engines"].items():
            if r["error"]:
                lines.append(f"{e['scene']:<28} {engine:<14} failed: {r['error']}")
    return "\n".join(lines)


def compare(
    paths: Iterable[Path | str],
    engines: Sequence[str],
    out: Path | str,
    n_jobs: int | None = None,
    scheduler: str | None = None,
    title: str = "Ombrage comparison",
) -> tuple[list[dict], bool]:
    """Render, measure, report; returns (entries, interrupted)."""
    check_engines(engines)
    names = scene_names(paths)
    out = Path(out)
    check_writable(out)
    log_dir = None if scheduler else str(out / "logs")
    expected = {name: scene_engines(recipe, data, engines) for name, (recipe, data) in names.items()}
    jobs = [Job(names[name][0], e, name, log_dir=log_dir) for name, wanted in expected.items() for e in wanted]
    started = time.time()
    datas = {name: data for name, (_, data) in names.items()}
    with Measures(expected, datas, out / "images", n_jobs or os.cpu_count() or 1) as measures:
        records, interrupted = run(jobs, out / "images", n_jobs, scheduler, desc="compare", on_record=measures.add)
        entries = _entries(names, engines, records, out / "images", measures)
    failures = sum(e["status"] != "pass" for e in entries)
    summary = (
        f"{len(entries)} scenes × {', '.join(engines)} · {failures} not passing · "
        f"{time.time() - started:.0f} s · Ombrage {ombrage_version()}"
        + (" · INTERRUPTED: only what finished is shown" if interrupted else "")
    )
    write_text(
        out / "metrics.json",
        json.dumps({"summary": summary, "engines": engines, "scenes": entries}, indent=1, default=str),
    )
    write_report(out / "report.html", title, entries, summary)
    print(_summary_table(entries))
    print(f"report -> {out / 'report.html'}, metrics -> {out / 'metrics.json'}")
    return entries, interrupted
