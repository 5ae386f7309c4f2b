"""Run a batch of jobs on Dask and gather the results into the output folder as they arrive.

By default a local cluster of `jobs` worker processes with one thread each (one Blender per
process); with `scheduler` ("tcp://host:port") an existing cluster whose workers have Ombrage
installed and see the scene files at the same paths. A worker that dies has its renders
rescheduled by Dask (up to `distributed.scheduler.allowed-failures` times); outputs already
written stay; jobs whose outputs are up to date (same hash) are not submitted again."""

from __future__ import annotations

import json
import logging
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from ..files import write_text
from ..imageio import write_exr, write_png
from ..recipe import RecipeError, load_recipe, read_recipe
from .jobs import Job, job_hash, ombrage_version
from .work import failed, render_jobs

if TYPE_CHECKING:  # imported when a batch runs (they take a while to import)
    from dask.distributed import Client
    from tqdm import tqdm


def sidecar(out: Path | str, job: Job) -> Path:
    return Path(out) / f"{job.stem}.json"


def _stored(out, job, digest):
    """The recorded result of `job` when its EXR, PNG and sidecar are there with this hash."""
    path = sidecar(out, job)
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    complete = all((Path(out) / f"{job.stem}.{ext}").is_file() for ext in ("exr", "png"))
    return {**record, "skipped": True} if complete and record.get("hash") == digest and not record["error"] else None


def _store(out, job, digest, result):
    """Write the image (EXR then PNG) and, last, the sidecar that marks them complete."""
    image = result.pop("image")
    if image is not None:
        write_exr(Path(out) / f"{job.stem}.exr", image)
        write_png(Path(out) / f"{job.stem}.png", image)
    record = {
        "name": job.name,
        "engine": job.engine,
        "overrides": [list(o) for o in job.overrides],
        "hash": digest,
        **result,
        "skipped": False,
    }
    write_text(sidecar(out, job), json.dumps(record, indent=1))
    return record


def tasks(jobs: Sequence[Job]) -> list[tuple[Job, ...]]:
    """The jobs as worker tasks, each task's jobs sharing work in one worker: the Blender engines of
    one scene (`Job.scene`: recipe, overrides, size), which build it once; the NumPy renders of one
    radiosity solution (the same box seen by several figures or cameras), which solve it once, one
    after the other. Any other job is a task of its own."""
    grouped = {}
    for job in jobs:
        grouped.setdefault(_shared_work(job) or job, []).append(job)
    return [tuple(group) for group in grouped.values()]


def _shared_work(job):
    """The key of the work `job` can share with others, or None."""
    if job.engine != "numpy":
        return ("build", job.scene)
    try:
        if read_recipe(job.recipe, job.overrides).get("render", {}).get("method") != "radiosity":
            return None
        from ..radiosity.display import solution_key

        return ("solve", solution_key(load_recipe(job.recipe, size=job.size, overrides=job.overrides)))
    except Exception:  # whatever it is, the job reports it when it runs
        return None


@contextmanager
def client(jobs: int | None = None, scheduler: str | None = None) -> Iterator[Client]:
    """A Dask client: on `scheduler`, or on a local cluster of `jobs` single-threaded processes."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        try:
            c = Client(scheduler, timeout="10s")
        except OSError as e:
            raise OSError(f"--scheduler {scheduler}: cannot connect: {e}") from None
        with c:
            yield c
        return
    with (
        LocalCluster(
            n_workers=jobs or os.cpu_count(),
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster) as c,
    ):
        yield c


def progress_bar(total: int, done: int = 0, desc: str = "render") -> tqdm:
    """A progress bar on stderr, shown on a terminal only."""
    from tqdm import tqdm

    return tqdm(total=total, initial=done, desc=desc, unit="render", file=sys.stderr, disable=None, dynamic_ncols=True)


def run(
    jobs: Sequence[Job],
    out: Path | str,
    n_jobs: int | None = None,
    scheduler: str | None = None,
    desc: str = "render",
    on_record: Callable[[Job, dict], None] | None = None,
) -> tuple[dict[Job, dict], bool]:
    """{job: record} for every job (rendered now, or up to date), and whether Ctrl-C stopped the
    batch (what finished before it is kept and returned). `on_record(job, record)` is called for
    each record as it is known."""
    from dask.distributed import as_completed

    records, digests = {}, {}

    def keep(job, record):
        records[job] = record
        if on_record is not None:
            on_record(job, record)

    release = ombrage_version()
    for job in jobs:
        try:
            digests[job] = job_hash(job, release)
        except RecipeError as e:  # a variant the schema refuses: reported, the others go on
            keep(job, _store(out, job, None, failed(str(e), "input")))
            continue
        if (record := _stored(out, job, digests[job])) is not None:
            keep(job, record)
    todo = [job for job in jobs if job not in records]
    interrupted = False
    with progress_bar(len(jobs), len(records), desc) as bar:
        if not todo:
            return records, interrupted
        with client(n_jobs, scheduler) as c:

            def submit(task):
                key = "+".join(f"{j.stem}-{digests[j][:12]}" for j in task)
                return c.submit(render_jobs, task, key=key, pure=False)

            futures = {submit(task): task for task in tasks(todo)}
            arriving = as_completed(futures)
            try:
                for future in arriving:
                    task = futures.pop(future)
                    try:
                        results = future.result()
                    except Exception as e:  # the task's workers kept dying (KilledWorker)
                        if len(task) > 1:  # which job killed them? each goes on alone
                            for job in task:
                                futures[alone := submit((job,))] = (job,)
                                arriving.add(alone)
                            continue
                        results = [failed(f"lost its worker: {e}", "engine")]
                    for job, result in zip(task, results, strict=True):
                        keep(job, _store(out, job, digests[job], result))
                        bar.set_postfix_str(job.stem)
                        bar.update()
            except KeyboardInterrupt:
                interrupted = True
                c.cancel(list(futures))
    return records, interrupted
