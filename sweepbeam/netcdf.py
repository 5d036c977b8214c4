"""netCDF4 output: compressed, and written atomically (a temporary file, then a rename).

The temporary file is ``.NAME.tmp-PID-XXXX.nc`` beside ``NAME``: a writer killed mid-write
(kill -9) leaves it behind, and the next write of the same output removes it once no process
of that pid is alive.
"""
import glob
import os
import tempfile

COMPRESSION = dict(zlib=True, complevel=4)


def write_netcdf(ds, path):
    """Write ``ds`` to ``path`` so that a reader never sees a half-written file."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    encoding = {name: dict(COMPRESSION) for name in ds.data_vars
                if ds[name].dtype.kind in "fiu"}
    prefix = _temporary_prefix(path)
    _remove_stale_temporaries(folder, prefix)
    fd, tmp = tempfile.mkstemp(prefix=f"{prefix}{os.getpid()}-", suffix=".nc", dir=folder)
    os.close(fd)
    try:
        ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding)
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
