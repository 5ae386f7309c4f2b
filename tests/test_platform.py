"""Process-level tuning (pipeline/platform.py): the allocator settings the CLI asks glibc for."""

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
