"""The one place where the jit options of every kernel are decided.

``cache=True`` writes compiled machine code next to the sources (or to ``NUMBA_CACHE_DIR``), so a
new process loads instead of compiling.  Numba keys a cached function on its own source file only,
but the kernels inline functions from their neighbours (``integrate_batch`` holds the whole step):
an edit to ``elastic.py`` would leave a stale ``integrate_batch`` in the cache.  The locators
below add a digest of every kernel source to the key, so any kernel edit recompiles everything
(tests/test_cache_key.py edits a kernel and watches it recompile).  ``nogil=True`` lets a thread
pool run batches of scenes on all cores at once.  ``error_model="numpy"`` makes a division by
zero give inf/nan (which the integrators detect and flag as divergence) instead of raising inside
the loop, and avoids the per-division zero check.  ``fastmath`` stays off: results must be bit-identical whatever the batch
size, worker count or scheduler, and reassociation would make them depend on vector widths.
"""
import hashlib
import os

import numba
from numba.core import caching

JIT_OPTIONS = dict(cache=True, nogil=True, error_model="numpy", fastmath=False, boundscheck=False)


def jit(func=None, **overrides):
    """``numba.njit`` with the project's options; usable as ``@jit`` or ``@jit(inline="always")``."""
    options = {**JIT_OPTIONS, **overrides}
    if func is None:
        return lambda f: numba.njit(**options)(f)
    return numba.njit(**options)(func)


_KERNEL_DIR = os.path.dirname(os.path.abspath(__file__))


def _kernel_sources_digest():
    digest = hashlib.sha256()
    for name in sorted(os.listdir(_KERNEL_DIR)):
        if name.endswith(".py"):
            with open(os.path.join(_KERNEL_DIR, name), "rb") as source:
                digest.update(name.encode() + b"\0" + source.read())
    return digest.hexdigest()


# Public: sweepbeam keys checkpoints, workers and dataset attrs on it (sweepbeam._version).
KERNEL_SOURCES_DIGEST = _kernel_sources_digest()


class _KernelSourcesStamp:
    """Locator mixin: the cache of a kernel is fresh only if no kernel source has changed."""

    @classmethod
    def from_function(cls, py_func, py_file):
        if os.path.dirname(os.path.abspath(py_file)) != _KERNEL_DIR:
            return None
        return super().from_function(py_func, py_file)

    def get_source_stamp(self):
        return (super().get_source_stamp(), KERNEL_SOURCES_DIGEST)


def _numba_locator(name):
    """One of Numba's cache locators.  They are private API: Numba 0.60 and 0.61 name them with a
    leading underscore (``_InTreeCacheLocator``), 0.62 on without; both are looked up so that the
    floor in pyproject.toml is the oldest Numba the project is tested on, not the newest."""
    found = getattr(caching, name, None) or getattr(caching, "_" + name, None)
    if found is None:
        raise ImportError(f"numba {numba.__version__} has no cache locator {name}: sweepbeam's "
                          f"kernels need numba >= 0.60")
    return found


_LOCATORS = [
    type("Kernel" + name, (_KernelSourcesStamp, _numba_locator(name)), {})
    for name in ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")
]
caching.CacheImpl._locator_classes[:0] = [
    loc for loc in _LOCATORS if loc not in caching.CacheImpl._locator_classes
]
