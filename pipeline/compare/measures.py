"""The pairs of engines of each scene, measured while the batch renders: a scene's as soon as its
last render is in, in processes of their own at a lower priority (FLIP holds the GIL; the renders
come first), so that the measuring fills the cores the batch leaves idle."""

import multiprocessing
import os
import signal
import threading
from concurrent.futures import BrokenExecutor, ProcessPoolExecutor
from contextlib import contextmanager
from itertools import combinations
from pathlib import Path

from ..batch.jobs import Job
from ..imageio import read_image, write_uint8
from .metrics import measure, thresholds

NICENESS = 10  # added to the measuring processes' nice value


def pairs(entry: dict, data: dict, images: Path) -> dict:
    """{"a/b": metrics} for each pair of engines of a scene entry that both rendered; maps written
    beside the renders."""
    done = [e for e, r in entry["engines"].items() if not r["error"]]
    measured = {}
    for a, b in combinations(done, 2):
        ia, ib = (read_image(images / f"{entry['scene']}.{e}.exr") for e in (a, b))
        metrics, maps = measure(ia, ib, thresholds(data, f"{a}_{b}"))
        for kind, pixels in maps.items():
            rel = f"images/{entry['scene']}.{a}-{b}.{kind}.png"
            write_uint8(images.parent / rel, pixels)
            metrics[f"{kind}_png"] = rel
        measured[f"{a}/{b}"] = metrics
    return measured


def _measuring_process():
    os.nice(NICENESS)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the batch's to handle


@contextmanager
def _ctrl_c_after_spawning():
    """Ctrl-C held while the pool may start a measuring process, then raised: a KeyboardInterrupt
    between starting the child and writing its start data left the child a traceback (EOFError)."""
    # only the main thread gets KeyboardInterrupt; a handler Python did not install cannot be put back
    if threading.current_thread() is not threading.main_thread() or signal.getsignal(signal.SIGINT) is None:
        yield
        return
    caught = []
    previous = signal.signal(signal.SIGINT, lambda *_: caught.append(True))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


class Measures:
    """Scenes measured as their renders come in (`add`), read back by `of`. `expected` is each
    scene's engines in the report's order, `datas` its recipe data."""

    def __init__(self, expected: dict[str, list[str]], datas: dict[str, dict], images: Path, processes: int):
        self._expected, self._datas, self._images = expected, datas, Path(images)
        self._renders, self._futures = {}, {}
        context = multiprocessing.get_context("spawn")  # the client's Dask threads make fork unsafe
        self._pool = ProcessPoolExecutor(processes, mp_context=context, initializer=_measuring_process)

    def __enter__(self) -> "Measures":
        return self

    def __exit__(self, *exc) -> None:
        self._pool.shutdown(cancel_futures=True)

    def add(self, job: Job, record: dict) -> None:
        """A render's record is in: measure its scene once every engine it expects has rendered."""
        renders = self._renders.setdefault(job.name, {})
        renders[job.engine] = record
        expected = self._expected[job.name]
        if all(e in renders for e in expected):
            entry = {"scene": job.name, "engines": {e: renders[e] for e in expected}}
            try:
                with _ctrl_c_after_spawning():
                    self._futures[job.name] = self._pool.submit(pairs, entry, self._datas[job.name], self._images)
            except BrokenExecutor:  # a measuring process died: `of` measures the scene here
                pass

    def of(self, entry: dict) -> dict:
        """The pairs of a scene entry: as measured while rendering, or measured now (a scene an
        interrupted batch left incomplete)."""
        future = self._futures.get(entry["scene"])
        if future is not None:
            try:
                return future.result()
            except BrokenExecutor:  # the pool went down: measure here instead
                pass
        return pairs(entry, self._datas[entry["scene"]], self._images)
