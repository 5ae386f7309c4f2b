"""Process-level tuning for long headless runs (the CLI and the benchmarks call it; the library
never does so behind a caller's back)."""

import ctypes
import os
import sys

M_TRIM_THRESHOLD, M_TOP_PAD, M_MMAP_THRESHOLD = -1, -2, -3
TOP_PAD = 1 << 28  # the heap grows 256 MiB at a time


def one_blas_thread() -> None:
    """Keep NumPy's BLAS to one thread; call it before NumPy is imported.

    The renderers' matrix products are (n, 3) @ (3, 3): OpenBLAS's threads only wait for each other
    on them, and on 2 busy cores the first product of a process took 0.1–0.2 s instead of 5 ms."""
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def keep_freed_memory() -> bool:
    """Ask glibc to serve large NumPy temporaries from the heap and keep freed ones there.

    By default glibc maps every block over 32 MB fresh from the kernel and returns it on free, so a
    renderer that allocates the same large temporaries each frame pays a page fault per 4 KiB each
    time (about a third of a 1M-triangle frame here). Growing the heap TOP_PAD at a time lets the
    kernel back it with few, large pages: when this machine faulted slowly, the 1M-triangle process
    spent 1.8–5.3 s in the kernel without it and 0.2–0.3 s with it. No-op where glibc is not the
    allocator."""
    if not sys.platform.startswith("linux") or os.environ.get("OMBRAGE_DEFAULT_MALLOC"):
        return False
    try:
        libc = ctypes.CDLL("libc.so.6")
        return bool(
            libc.mallopt(M_MMAP_THRESHOLD, 1 << 30)
            and libc.mallopt(M_TRIM_THRESHOLD, 1 << 31)
            and libc.mallopt(M_TOP_PAD, TOP_PAD)
        )
    except (OSError, AttributeError):
        return False
