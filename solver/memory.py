"""Keep freed memory in the process between steps (glibc's malloc).

A step allocates its temporaries afresh (the neighbour search's cell lists, the PCG's
vectors, numpy's intermediates: 0.1-1 MB each at paper fidelity). glibc serves blocks
above its mmap threshold (128 KiB at start) from fresh pages and trims freed memory at
the top of the heap back to the OS, so each step page-faults its temporaries in again:
~1,000 minor faults a step on the paper curtain (4,600 before ``assemble_ppe`` kept its
work arrays), which numba's threads take one at a time. With the thresholds raised the
pages stay in the process: ~3 faults a step (``benchmarks/speed.py``)."""
import ctypes
import ctypes.util

M_TRIM_THRESHOLD = -1
M_MMAP_THRESHOLD = -3
MMAP_THRESHOLD = 32 << 20  # glibc's ceiling for it on 64-bit
TRIM_THRESHOLD = 256 << 20


def keep_freed_memory() -> bool:
    """Raise glibc's mmap and trim thresholds for this process; False where the C library
    is not glibc (the step then runs as before, only slower)."""
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name)
        mallopt = libc.mallopt
    except (OSError, AttributeError, TypeError):
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    return bool(mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and bool(mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD))
