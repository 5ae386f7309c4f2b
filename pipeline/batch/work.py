"""What a worker does with the jobs of one scene: load the recipe, render it with each engine, and
return each image to the client (which writes it), or the error, as a plain dict. Runs in Dask
workers."""

import os
import threading
import time
import traceback
from collections.abc import Sequence

from ..errors import INPUT_ERRORS, one_line
from ..platform import keep_freed_memory
from ..recipe import load_recipe
from .jobs import Job

_BLENDER = threading.Lock()  # bpy is one Blender per process: never two renders at once
_QUIET = []


def _quiet(log_dir, name):
    """Send this worker process's output (Blender's "Saved: ..." lines, GL notes) to a log file."""
    if log_dir and not _QUIET:
        os.makedirs(log_dir, exist_ok=True)
        log = os.open(os.path.join(log_dir, f"worker-{os.getpid()}.log"), os.O_WRONLY | os.O_CREAT | os.O_APPEND)
        os.dup2(log, 1)
        os.dup2(log, 2)
        _QUIET.append(log)
    print(f"--- {name}", flush=True)


def _residuals(model):
    """The residual before each shot of the radiosity solve a NumPy render of `model` just made
    (solved once per scene content: no second solve), to 6 digits; None for other methods."""
    if model.render.method != "radiosity":
        return None
    from ..radiosity.display import solution_of

    return [float(f"{r:.6g}") for r in solution_of(model).residuals]


class _Scene:
    """What the jobs of one scene share in a worker: its recipe, loaded once, and its Blender scene,
    built once for every Blender engine (Cycles and EEVEE render a built scene alike, to the bit)."""

    def __init__(self, job):
        self.job, self.model, self.bscene = job, None, None

    def loaded(self):
        """The scene model, loaded the first time."""
        if self.model is None:
            job = self.job
            self.model = load_recipe(job.recipe, size=job.size, overrides=job.overrides)
        return self.model

    def built(self):
        """The Blender scene, built the first time (in a new Blender file)."""
        if self.bscene is None:
            from ..blender.session import built_scene

            self.bscene = built_scene(self.loaded())
        return self.bscene


def _image(job, scene):
    """(image, build seconds, render seconds, radiosity residuals or None) of a job; build seconds are
    what this job spent loading and building (none when an earlier job of its scene did)."""
    t0 = time.perf_counter()
    if job.engine == "numpy":
        from ..raster import render

        model = scene.loaded()
        t1 = time.perf_counter()
        image = render(model)
        return image, t1 - t0, time.perf_counter() - t1, _residuals(model)
    with _BLENDER:
        from ..blender.render import render_image

        bscene = scene.built()
        t1 = time.perf_counter()
        try:
            return render_image(bscene, job.engine), t1 - t0, time.perf_counter() - t1, None
        except Exception:
            scene.bscene = None  # a failed render may leave the scene half set: the next job builds anew
            raise


def render_jobs(jobs: Sequence[Job]) -> list[dict]:
    """`render_job` of each of `jobs`, one after the other in this process: each scene (`Job.scene`)
    loaded once and built once for its Blender engines in a row; a radiosity solution solved once
    for all the scenes that share it (`display.solution_of`)."""
    keep_freed_memory()  # as `ombrage render` does: a worker renders frame after frame
    scenes, results = {}, []
    for job in jobs:
        scene = scenes.setdefault(job.scene, _Scene(job))
        if job.engine != "numpy":  # one Blender file at a time: building a scene frees the others
            for other in scenes.values():
                if other is not scene:
                    other.bscene = None
        results.append(_result(job, scene))
    return results


def render_job(job: Job) -> dict:
    """{"image": (H, W, 4) float32 or None, "error": one line or None, "kind": "input" | "engine",
    "build_seconds", "seconds", "worker", "residuals": a radiosity solve's or None} for `job`;
    never raises, so one failure stops nothing."""
    return render_jobs([job])[0]


def _result(job, scene):
    """`render_job`'s result for `job`, rendered from `scene`."""
    _quiet(job.log_dir, job.stem)
    result = {**failed(None, None), "worker": f"{os.uname().nodename}:{os.getpid()}"}
    try:
        result["image"], result["build_seconds"], result["seconds"], result["residuals"] = _image(job, scene)
    except INPUT_ERRORS as e:
        result.update(error=one_line(e), kind="input")
    except Exception as e:  # an engine failing: reported with the job, the batch goes on
        traceback.print_exc()
        result.update(error=one_line(f"{job.engine} failed: {type(e).__name__}: {e}"), kind="engine")
    return result


def failed(error: str | None, kind: str | None) -> dict:
    """The result of a job that produced no image."""
    return {
        "image": None,
        "error": error,
        "kind": kind,
        "build_seconds": 0.0,
        "seconds": 0.0,
        "worker": None,
        "residuals": None,
    }
