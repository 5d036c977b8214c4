"""A wall clock readable from inside a compiled loop (per-scene timings of a batch).

Numba has no clock in nopython mode; a tiny object-mode block takes the GIL only for the call
of ``time.perf_counter`` and hands it back, so batches on other threads keep running.
"""
import time
import warnings

import numba

from .accelerate import jit

# Numba warns, when it compiles, that an object-mode block cannot run in parallel; this one only
# reads the clock (its message starts with terminal colour codes, hence the leading .*).
warnings.filterwarnings("ignore", message=r".*Code running in object mode won't allow parallel",
                        category=numba.NumbaWarning)


@jit
def wall_clock():
    with numba.objmode(now="float64"):
        now = time.perf_counter()
    return now
