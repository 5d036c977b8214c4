"""``sweepbeam plot RESULT.nc``: classify a sweep and draw its stability maps (PNG)."""
import os

import numpy as np

from ..classify import DEFAULT_TOLERANCE, classify, require_classic
from ..maps import STATUS_COLOURS, plot_maps
from ..plots import new_figure
from ..netcdf import open_dataset, write_netcdf
from ..status import STATUS_NAMES
from .._options import add_flags, given_flags
from .._validation import output_path
from ._help import HelpFormatter


# The options of the reference sweep (sweepbeam/_options.py).
REFERENCE_FLAGS = ("workers", "scheduler", "executor")


def add_parser(sub):
    p = sub.add_parser(
        "plot", formatter_class=HelpFormatter,
        help="stability maps (PNG) of a sweep result, after classifying its scenes",
        description="Classify every scene of a sweep (ok, diverged, inaccurate: its probe "
                    "history departs from a reference by more than TOLERANCE of the reference's "
                    "peak; unstable_step: the integrator, not the physics, blew up; "
                    "unverified: the reference itself diverged) and draw "
                    "maps over (Omega_s in rad/s, T_s in s) for each L and over (Omega_s, L in m) "
                    "for each T_s, one panel per formulation, with contours of the peak "
                    "deflection (m) and of the error, and the linear critical speed overlaid. "
                    "A grid with a single T_s and a single L is drawn as the peak deflection "
                    "over Omega_s (PREFIX-omega_s.png).")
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
    add_flags(p, REFERENCE_FLAGS, {name: "the reference sweep: " for name in REFERENCE_FLAGS})
    p.set_defaults(func=run)


def _open(path):
    if not os.path.exists(path):
        raise ValueError(f"{path} does not exist")
    try:
        with open_dataset(path) as ds:
            return ds.load()
    except OSError as err:
        raise ValueError(f"{path} cannot be read as netCDF: {err}") from None


def plot_line(ds, path):
    """The peak deflection of each formulation over Omega_s, marked by status: the map of a
    grid with a single T_s and a single L."""
    fig, ax = new_figure()
    sub = ds.isel(T_s=0, L=0)
    peak = np.maximum(abs(sub.u2_min), abs(sub.u2_max))
    omega = sub.omega_s.values
    for f in sub.formulation.values:
        values = peak.sel(formulation=f).values
        line, = ax.plot(omega, values, lw=1.2, label=str(f))
        fill = np.array([STATUS_COLOURS[int(code)] for code in sub.status.sel(formulation=f).values])
        finite = np.isfinite(values)
        ax.scatter(omega[finite], values[finite], c=fill[finite], edgecolors=line.get_color(),
                   zorder=3, s=36)
        # A run that blew up has no peak: marked on the top edge, not at a made-up value.
        ax.scatter(omega[~finite], np.full((~finite).sum(), 0.97), c=fill[~finite], marker="X",
                   edgecolors=line.get_color(), zorder=3, s=60, transform=ax.get_xaxis_transform())
    for code, name in enumerate(STATUS_NAMES):
        ax.scatter([], [], c=STATUS_COLOURS[code], edgecolors="0.3", label=name)
    ax.set_xlabel("final spin speed Omega_s (rad/s)")
    ax.set_ylabel("peak |u2| of the probe (m); X on top: blew up")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    t_s = float(sub.T_s)
    spin = f"T_s = {t_s:g} s" if t_s > 0 else "constant spin"
    ax.set_title(f"{ds.attrs.get('support', '')} beam, L = {float(sub.L):g} m, {spin}")
    fig.savefig(path, dpi=100)
    return path


def run(args):
    ds = _open(args.result)
    if "status" not in ds or "formulation" not in ds.dims:
        raise ValueError(f"{args.result} is not a sweep result (no status over formulation)")
    require_classic(ds, f"sweepbeam plot ({args.result})")
    # Where the maps and the classified file go is checked before the reference sweep runs.
    prefix = args.out or os.path.splitext(args.result)[0]
    output_path("--out", prefix + ".png")
    if args.save:
        output_path("--save", args.save)
    if not args.no_classify:
        reference = args.reference
        if reference is not None and reference.endswith(".nc"):
            reference = _open(reference)
        # progress=None: a bar for the reference sweep on a terminal, lines in a log.
        ds = classify(ds, reference=reference, tolerance=args.tolerance, progress=None,
                      label="reference sweep", **given_flags(args, REFERENCE_FLAGS))
        if args.save:
            write_netcdf(ds, args.save)
            print(f"classified dataset -> {args.save}")
    if ds.T_s.size == 1 and ds.L.size == 1:
        os.makedirs(os.path.dirname(os.path.abspath(prefix)), exist_ok=True)
        paths = [plot_line(ds, f"{prefix}-omega_s.png")]
    else:
        paths = plot_maps(ds, prefix)
    for path in paths:
        print(f"map -> {path}")
