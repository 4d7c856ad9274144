"""The C heap kept from step to step (glibc's malloc).

A step allocates its work arrays afresh and frees them (the PCG's vectors and its coarse
operator, the neighbour search's cell lists, each pass's outputs: numba's allocations and
numpy's). glibc hands the top of its heap back to the system whenever more than its trim
threshold lies free there, and the next step page-faults the same memory in again: on the
wall's d/80 rung of ``benchmarks/speed.py --ladder`` (204,520 particles) 14,600 minor faults
a step, about 57 MB, against 46 at d/20. ``keep_heap`` serves blocks up to 32 MiB (glibc's
own ceiling for reusing freed blocks) from the heap and never trims it: the d/80 rung ran
2.08 against 2.33 us per particle-step, 81,000 faults in all against 386,000, the same peak
memory (652 MB), every result the same. Where the C library has no ``mallopt`` (not glibc)
nothing changes. The process keeps freed memory for reuse, up to what a run has needed.
"""
from __future__ import annotations

import ctypes

M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3  # glibc's <malloc.h>
_kept = []


def keep_heap() -> bool:
    """Set glibc's malloc as above, once a process; False where it cannot."""
    if not _kept:
        try:
            mallopt = ctypes.CDLL(None).mallopt
        except (OSError, AttributeError):
            _kept.append(False)
        else:
            _kept.append(bool(mallopt(M_MMAP_THRESHOLD, 32 << 20) and mallopt(M_TRIM_THRESHOLD, 2**31 - 1)))
    return _kept[0]
