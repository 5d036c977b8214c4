"""``sweepbeam plot RESULT.nc``: classify a sweep and draw its stability maps (PNG)."""
import argparse
import os

import xarray as xr

from ..classify import DEFAULT_TOLERANCE, classify
from ..maps import plot_maps
from ..netcdf import write_netcdf
from ..engine import EXECUTORS


def add_parser(sub):
    p = sub.add_parser(
        "plot", formatter_class=argparse.ArgumentDefaultsHelpFormatter,
        help="stability maps (PNG) of a sweep result, after classifying its scenes",
        description="Classify every scene of a sweep (ok, diverged, inaccurate: its probe "
                    "history departs from a reference by more than TOLERANCE of the reference's "
                    "peak; unstable_step: the integrator, not the physics, blew up) and draw "
                    "maps over (Omega_s in rad/s, T_s in s) for each L and over (Omega_s, L in m) "
                    "for each T_s, one panel per formulation, with contours of the peak "
                    "deflection (m) and of the error, and the linear critical speed overlaid.")
    p.add_argument("result", metavar="RESULT.nc", help="netCDF file written by 'sweepbeam sweep'")
    p.add_argument("--out", "-o", default=None,
                   help="path prefix of the PNG files (PREFIX-L<L>.png, PREFIX-Ts<T_s>.png); "
                        "default RESULT without .nc")
    p.add_argument("--reference", default=None, metavar="FORMULATION|FILE.nc",
                   help="what the error is measured against: a formulation of the sweep, or "
                        "another sweep's netCDF file on the same grid; default: sweep the "
                        "exact beam (formulation 'exact', converged) now")
    p.add_argument("--tolerance", type=float, default=DEFAULT_TOLERANCE,
                   help="largest accepted error, as a fraction of the reference's peak deflection")
    p.add_argument("--no-classify", action="store_true",
                   help="draw the statuses as stored (a classified file, or ok/diverged only)")
    p.add_argument("--save", default=None, metavar="FILE.nc",
                   help="also write the classified dataset to this netCDF file")
    p.add_argument("--workers", type=int, default=None,
                   help="worker threads of the reference sweep; default all usable cores")
    p.add_argument("--executor", choices=EXECUTORS, default="auto",
                   help="execution of the reference sweep")
    p.set_defaults(func=run)


def _open(path):
    if not os.path.exists(path):
        raise ValueError(f"{path} does not exist")
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            return ds.load()
    except OSError as err:
        raise ValueError(f"{path} cannot be read as netCDF: {err}") from None


def run(args):
    ds = _open(args.result)
    if "status" not in ds or "formulation" not in ds.dims:
        raise ValueError(f"{args.result} is not a sweep result (no status over formulation)")
    if not args.no_classify:
        reference = args.reference
        if reference is not None and reference.endswith(".nc"):
            reference = _open(reference)
        # progress=None: a bar for the reference sweep when stderr is a terminal.
        ds = classify(ds, reference=reference, tolerance=args.tolerance, workers=args.workers,
                      executor=args.executor, progress=None)
        if args.save:
            write_netcdf(ds, args.save)
            print(f"classified dataset -> {args.save}")
    prefix = args.out or os.path.splitext(args.result)[0]
    for path in plot_maps(ds, prefix):
        print(f"map -> {path}")
