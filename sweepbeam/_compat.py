"""Every use of another package's private API, in one place, each with the versions it is known
to work on and what happens where it moves.  tests/test_compat.py exercises each on the
installed versions, so an upgrade that moves one fails there, by name, rather than somewhere deep.

- Numba's cache locators (``numba.core.caching``): kernels/accelerate.py adds the kernel-sources
  digest to every cache key.  That patch must run when the kernels are imported and the kernels
  may not import sweepbeam (the layers of docs/design.md), so it stays there;
  :data:`NUMBA_CACHE_LOCATOR` re-exports its lookup for the tests.  Numba 0.60-0.61 name the
  locators with a leading underscore, 0.62 on without; both are looked up.
- Numba's cache index (``Dispatcher._cache._cache_file._load_index``): whether a loop is
  compiled on disk without compiling it (:func:`cached_signatures`); where it moves, the answer
  is "not known to be compiled", which costs a compilation, never a wrong result.
- xarray's fast constructors (``Dataset._construct_direct``, ``Variable(fastpath=True)``,
  ``PandasIndex(fastpath=True)``, ``PandasIndexingAdapter``): a history Dataset built without
  xarray's checks, a tenth of a warm simulate call (sweepbeam/_variables.py, which falls back to
  the public constructors where these are missing).
"""
import threading

import numpy as np
import pandas as pd
import xarray as xr

from .kernels.accelerate import _numba_locator as NUMBA_CACHE_LOCATOR  # noqa: F401

try:  # xarray >= 2024.1 (the floor in pyproject.toml) to the newest tried, 2026.9
    from xarray.core.indexes import PandasIndex
    from xarray.core.indexing import PandasIndexingAdapter
except ImportError:  # moved: direct_history_dataset raises, and its caller falls back
    PandasIndex = PandasIndexingAdapter = None

# What direct_history_dataset raises where xarray's private route has moved: the caller then
# builds the Dataset with the public constructor.
XARRAY_MOVED = (AttributeError, TypeError)


def cached_signatures(dispatcher):
    """The signatures a Numba dispatcher has compiled in this process or finds in its disk cache
    (the argument types of each, as a tuple), without compiling anything; those of this process
    only where Numba's cache index has moved."""
    signatures = list(dispatcher.overloads)
    try:
        signatures += [key[0] for key in dispatcher._cache._cache_file._load_index()]
    except Exception:  # a Numba internal moved: what this process compiled is still known
        pass
    return signatures


def direct_history_dataset(histories, times, time_attrs, attrs):
    """A Dataset over ``time`` of ``histories`` (name -> (data, variable attrs), the data already
    arrays of their final dtype) and the coordinate ``times`` (its attrs ``time_attrs``), made
    without xarray's alignment and checks: each variable with ``fastpath``, the index from
    :func:`time_index`, the Dataset by ``Dataset._construct_direct``.  Raises one of
    :data:`XARRAY_MOVED` where xarray's private route has moved."""
    if PandasIndex is None:
        raise AttributeError("xarray.core.indexes.PandasIndex has moved")
    dims = ("time",)
    index, data = time_index(times)
    variables = {name: xr.Variable(dims, values, var_attrs, fastpath=True)
                 for name, (values, var_attrs) in histories.items()}
    variables["time"] = xr.IndexVariable(dims, data, time_attrs, fastpath=True)
    return xr.Dataset._construct_direct(variables, {"time"}, {"time": len(index.index)},
                                        dict(attrs or {}), {"time": index})


# The time indexes of the last few histories, by (samples, last time).  pandas and xarray
# treat an index as immutable (its values read back read-only, as make_dataset's do), so
# Datasets may share one: a warm simulate of a scene seen before makes no index.  Only
# indexes up to CACHED_SAMPLES long are kept, so the cache holds at most a few MB.
TIME_INDEXES = {}
_TIME_INDEXES_LOCK = threading.Lock()
CACHED_INDEXES = 8
CACHED_SAMPLES = 100_000


def time_index(times):
    """(PandasIndex over ``time``, the IndexVariable's data) of ``times``; a remembered index
    is used only when its values equal ``times`` exactly (checked on every use, but for the
    read-only array it was made from: a remembered simulate plan's)."""
    key = (times.shape[0], float(times[-1]) if times.shape[0] else 0.0)
    hit = TIME_INDEXES.get(key)
    if hit is not None and ((hit[2] is times and not times.flags.writeable)
                            or np.array_equal(hit[0].index.values, times)):
        return hit[:2]
    # An index of its own, read-only whatever pandas' copy rules: Datasets share it.
    values = times.copy()
    values.flags.writeable = False
    index = PandasIndex(pd.Index(values, name="time", copy=False), "time",
                        coord_dtype=times.dtype, fastpath=True)
    made = index, PandasIndexingAdapter(index.index, dtype=times.dtype)
    if times.shape[0] <= CACHED_SAMPLES:
        with _TIME_INDEXES_LOCK:  # simulate may run on several threads
            while len(TIME_INDEXES) >= CACHED_INDEXES:
                del TIME_INDEXES[next(iter(TIME_INDEXES))]  # the oldest
            TIME_INDEXES[key] = made + (times,)
    return made
