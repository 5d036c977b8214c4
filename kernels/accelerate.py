"""The one place where the jit options of every kernel are decided.

``cache=True`` writes compiled machine code next to the sources (or to ``NUMBA_CACHE_DIR``), so a
new process loads instead of compiling.  ``nogil=True`` lets a thread pool run batches of scenes on
all cores at once.  ``error_model="numpy"`` makes a division by zero give inf/nan (which the
integrators detect and flag as divergence) instead of raising inside the loop, and avoids the
per-division zero check.  ``fastmath`` stays off: results must be bit-identical whatever the batch
size, worker count or scheduler, and reassociation would make them depend on vector widths.
"""
import numba

JIT_OPTIONS = dict(cache=True, nogil=True, error_model="numpy", fastmath=False, boundscheck=False)


def jit(func=None, **overrides):
    """``numba.njit`` with the project's options; usable as ``@jit`` or ``@jit(inline="always")``."""
    options = {**JIT_OPTIONS, **overrides}
    if func is None:
        return lambda f: numba.njit(**options)(f)
    return numba.njit(**options)(func)
