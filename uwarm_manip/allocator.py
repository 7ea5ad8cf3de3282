"""Process set-up for batch evaluation: keep freed memory for reuse (glibc `mallopt`).

A batch evaluation allocates and frees many large numpy temporaries (a 1000-sample batch of the
6-joint arm peaks at tens of MB). With glibc's defaults (blocks above 128 kB are mmap'ed, and
free memory at the top of the heap is trimmed back to the OS) every call faults those pages in
again: about 2,000 minor page faults per 1000-sample batch here, 10-20 % of its time. Raising the
mmap and trim thresholds keeps the memory in the process instead; the numbers do not change.

The library never calls this on import (it changes process-wide allocator settings); the
command-line tools, the node, the replay workers and the benchmarks do, at start-up.
"""
import ctypes
import ctypes.util

_M_TRIM_THRESHOLD = -1       # glibc malloc.h
_M_MMAP_THRESHOLD = -3
MMAP_THRESHOLD = 64 << 20    # bytes: blocks below this come from the heap, so they are reused
TRIM_THRESHOLD = 256 << 20   # bytes of free heap top kept before returning memory to the OS


def keep_freed_memory():
    """Raise glibc's mmap and trim thresholds for this process; True if applied, False where the
    C library has no mallopt (not glibc)."""
    name = ctypes.util.find_library('c')
    try:
        mallopt = ctypes.CDLL(name).mallopt
    except (OSError, AttributeError, TypeError):
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    return bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and \
        bool(mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD))
