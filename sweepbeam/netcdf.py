"""netCDF4 files: CF-1.8 clean, compressed, and written atomically (a temporary file, a rename).

In memory ``time`` is seconds from the start of the scene (units ``s``).  CF 4.4 wants a time
coordinate in "<unit> since <epoch>", so the file says seconds since a nominal epoch, and
:func:`open_dataset` reads it back as plain seconds (``xr.open_dataset`` would decode it into
dates of 1970, which a simulation does not have).  Coordinates carry no ``_FillValue`` (CF 2.5.1:
they must not have missing values).  sweeps/cf_check.py runs the IOOS compliance checker on
both kinds of file; tests/test_schema.py checks the same rules without it.

The temporary file is ``.NAME.tmp-PID-XXXX.nc`` beside ``NAME``: a writer killed mid-write
(kill -9) leaves it behind, and the next write of the same output removes it once no process
of that pid is alive.
"""
import glob
import os
import tempfile

import xarray as xr

COMPRESSION = dict(zlib=True, complevel=4)
# The epoch is nominal: nothing in a simulation happens at a date.
TIME_UNITS_IN_FILE = "seconds since 1970-01-01 00:00:00"
TIME_COMMENT_IN_FILE = ("seconds from the start of the scene; the epoch in units is nominal "
                        "(sweepbeam.open_dataset reads time back in s)")


def _time_for_file(ds):
    if "time" not in ds.coords or ds.time.attrs.get("units") != "s":
        return ds
    return _with_time_attrs(ds, {**ds.time.attrs, "units": TIME_UNITS_IN_FILE,
                                 "comment": TIME_COMMENT_IN_FILE})


def _with_time_attrs(ds, attrs):
    time = ds.time.copy()
    time.attrs = attrs
    return ds.assign_coords(time=time)


def _encoding(ds):
    encoding = {name: {"_FillValue": None} for name in ds.coords}
    for name in ds.data_vars:
        if ds[name].dtype.kind in "fiu":
            encoding[name] = dict(COMPRESSION)
    return encoding


def write_netcdf(ds, path):
    """Write ``ds`` to ``path`` so that a reader never sees a half-written file."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    ds = _time_for_file(ds)
    prefix = _temporary_prefix(path)
    _remove_stale_temporaries(folder, prefix)
    fd, tmp = tempfile.mkstemp(prefix=f"{prefix}{os.getpid()}-", suffix=".nc", dir=folder)
    os.close(fd)
    try:
        ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=_encoding(ds))
        # mkstemp makes the file private (0600); give it the permissions a plain open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return path


def _temporary_prefix(path):
    return f".{os.path.basename(path)}.tmp-"


def _remove_stale_temporaries(folder, prefix):
    for stale in glob.glob(os.path.join(glob.escape(folder), glob.escape(prefix) + "*.nc")):
        pid = os.path.basename(stale)[len(prefix):].split("-", 1)[0]
        if pid.isdigit() and not process_alive(int(pid)):
            try:
                os.remove(stale)
            except OSError:
                pass  # another writer's cleanup got there first, or it is not ours to remove


def process_alive(pid):
    """Whether a process of this pid runs on this machine (a PermissionError means it does)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def open_dataset(path: "str | os.PathLike[str]", **options: object) -> xr.Dataset:
    """A file written by :func:`write_netcdf` as the Dataset that was written: ``time`` in s.
    Lazy like ``xr.open_dataset`` (use it in a ``with`` block, or ``.load()``)."""
    stored = xr.open_dataset(path, engine="netcdf4", decode_times=False, **options)
    if "time" not in stored.coords or stored.time.attrs.get("units") != TIME_UNITS_IN_FILE:
        return stored
    attrs = {key: value for key, value in stored.time.attrs.items() if key != "comment"}
    ds = _with_time_attrs(stored, {**attrs, "units": "s"})
    ds.set_close(stored.close)
    return ds
