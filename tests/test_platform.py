"""Process-level tuning (pipeline/platform.py): the allocator settings the CLI and batch workers ask glibc for."""

import os
import subprocess
import sys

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
import ctypes, numpy as np
from ombrage.pipeline.batch.jobs import Job
from ombrage.pipeline.batch.work import render_job

class Info(ctypes.Structure):  # glibc's struct mallinfo2
    names = "arena ordblks smblks hblks hblkhd usmblks fsmblks uordblks fordblks keepcost"
    _fields_ = [(name, ctypes.c_size_t) for name in names.split()]

libc = ctypes.CDLL("libc.so.6")
libc.mallinfo2.restype = Info
assert render_job(Job(RECIPE, "numpy", "tiny", size=(8, 8)))["error"] is None
block = np.ones(64 << 17)  # 64 MiB: glibc's default maps a block this large apart from the heap
print(libc.mallinfo2().hblkhd >= block.nbytes)
"""


def test_a_batch_worker_tunes_the_allocator_as_the_cli_does():
    """A worker's render (`render_job`) leaves glibc serving large blocks from the heap: a 64 MiB
    array afterwards is not a mapping of its own (mallinfo2's hblkhd), while by default it is."""
    if not sys.platform.startswith("linux"):
        return
    from pipeline_helpers import ROOT

    code = WORKER.replace("RECIPE", repr(str(ROOT / "scenes" / "course" / "01-ambient.toml")))
    tuned = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert tuned.stdout.split()[-1] == "False"
    env = dict(os.environ, OMBRAGE_DEFAULT_MALLOC="1")
    left = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    assert left.stdout.split()[-1] == "True"
