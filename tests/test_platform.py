"""Process-level tuning (pipeline/platform.py): the allocator settings the CLI and batch workers ask glibc for."""

import ctypes
import os
import subprocess
import sys

import pytest

CODE = "from ombrage.pipeline.platform import keep_freed_memory; print(keep_freed_memory())"


def test_the_allocator_is_tuned_in_a_process_of_its_own_and_can_be_left_alone():
    """glibc takes the three settings (mallopt answers 1 for each) in a fresh process, and
    OMBRAGE_DEFAULT_MALLOC leaves its defaults alone."""
    tuned = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, check=True)
    assert tuned.stdout.strip() == ("True" if sys.platform.startswith("linux") else "False")
    env = dict(os.environ, OMBRAGE_DEFAULT_MALLOC="1")
    left = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, check=True, env=env)
    assert left.stdout.strip() == "False"


WORKER = """
import ctypes, threading, numpy as np
from ombrage.pipeline.batch.jobs import Job
from ombrage.pipeline.batch.work import render_job

class Info(ctypes.Structure):  # glibc's struct mallinfo2
    names = "arena ordblks smblks hblks hblkhd usmblks fsmblks uordblks fordblks keepcost"
    _fields_ = [(name, ctypes.c_size_t) for name in names.split()]

libc = ctypes.CDLL("libc.so.6")
libc.mallinfo2.restype = Info
mapped = []

def task():  # as Dask runs it: in a thread of the worker's process
    assert render_job(Job(RECIPE, "numpy", "tiny", size=(8, 8)))["error"] is None
    block = np.ones(48 << 17)  # 48 MiB: glibc's default maps it apart; a thread's arena holds up to 64
    mapped.append(libc.mallinfo2().hblkhd >= block.nbytes)

thread = threading.Thread(target=task)
thread.start()
thread.join()
print(mapped[0])
"""


def _has_mallinfo2():
    try:
        return hasattr(ctypes.CDLL("libc.so.6"), "mallinfo2")
    except OSError:
        return False


def _worker_says(code, env):
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    return run.stdout.split()[-1]


@pytest.mark.skipif(not _has_mallinfo2(), reason="glibc ≥ 2.33 only (mallinfo2)")
def test_a_batch_worker_serves_large_blocks_from_the_heap():
    """A render in a worker's thread (`render_job`, as Dask runs it) leaves glibc serving large
    blocks from the heap: a 48 MiB array afterwards is not a mapping of its own (mallinfo2's
    hblkhd); with OMBRAGE_DEFAULT_MALLOC, glibc's defaults, it is."""
    from pipeline_helpers import ROOT

    code = WORKER.replace("RECIPE", repr(str(ROOT / "scenes" / "course" / "01-ambient.toml")))
    environ = {k: v for k, v in os.environ.items() if k != "OMBRAGE_DEFAULT_MALLOC"}
    assert _worker_says(code, environ) == "False"
    assert _worker_says(code, dict(environ, OMBRAGE_DEFAULT_MALLOC="1")) == "True"
