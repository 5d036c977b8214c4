"""netCDF4 output: compressed, and written atomically (a temporary file, then a rename)."""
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
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".nc", dir=folder)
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
