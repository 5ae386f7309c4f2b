"""Process-level tuning for long headless runs (the CLI and the benchmarks call it; the library
never does so behind a caller's back)."""

import ctypes
import os
import sys

M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3


def keep_freed_memory():
    """Ask glibc to serve large NumPy temporaries from the heap and keep freed ones there.

    By default glibc maps every block over 32 MB fresh from the kernel and returns it on free, so a
    renderer that allocates the same large temporaries each frame pays a page fault per 4 KiB each
    time (about a third of a 1M-triangle frame here). No-op where glibc is not the allocator."""
    if not sys.platform.startswith("linux") or os.environ.get("OMBRAGE_DEFAULT_MALLOC"):
        return False
    try:
        libc = ctypes.CDLL("libc.so.6")
        return bool(libc.mallopt(M_MMAP_THRESHOLD, 1 << 30) and libc.mallopt(M_TRIM_THRESHOLD, 1 << 31))
    except (OSError, AttributeError):
        return False
