"""``sweepbeam plot RESULT.nc``: classify a sweep and draw its stability maps (PNG)."""
import os
import warnings

from .._options import add_flags, given_flags
from .._validation import output_path
from ..classify import (
    DEFAULT_PEAK_TOLERANCE,
    cached_reference,
    check_peak_tolerance,
    classify,
    open_sweep,
)
from ..maps import map_view, plot_maps
from ..netcdf import write_netcdf
from ._help import HelpFormatter

# The options of the reference sweep (sweepbeam/_options.py).
REFERENCE_FLAGS = ("workers", "scheduler", "executor")


def add_parser(sub):
    p = sub.add_parser(
        "plot", formatter_class=HelpFormatter,
        help="stability maps (PNG) of a sweep result, after classifying its scenes",
        description="Classify every scene of a sweep (ok, diverged, inaccurate: its probe "
                    "history departs from a reference by more than PEAK_TOLERANCE of the "
                    "reference's peak; unstable_step: RK4, not the physics, blew up; "
                    "unverified: the reference itself diverged) and draw "
                    "maps over (Omega_s in rad/s, T_s in s) for each L and over (Omega_s, L in m) "
                    "for each T_s, one panel per formulation, with contours of the peak "
                    "deflection (m) and of the error, and the linear critical speed overlaid. "
                    "Any sweep: auto rows (each scene judged on the model it ran), fixed values "
                    "in [scene] (a one-value axis), other dims (drawn at --select DIM=VALUE). "
                    "A grid with a single T_s and a single L is drawn as the peak deflection "
                    "over Omega_s (PREFIX-omega_s.png). The exact beam's reference sweep is kept "
                    "next to RESULT (RESULT.reference-exact.nc) and reused while it holds the "
                    "same scenes.")
    p.add_argument("result", metavar="RESULT.nc", help="netCDF file written by 'sweepbeam sweep'")
    p.add_argument("--out", "-o", default=None,
                   help="path prefix of the PNG files (PREFIX-L<L>.png, PREFIX-Ts<T_s>.png); "
                        "default RESULT without .nc")
    p.add_argument("--reference", default=None, metavar="FORMULATION|FILE.nc",
                   help="what the error is measured against: a formulation of the sweep, or "
                        "another sweep's netCDF file over the same scenes; default: the exact "
                        "beam (formulation 'exact', converged) swept over RESULT's scenes, kept "
                        "in --reference-file")
    p.add_argument("--reference-file", default=None, metavar="FILE.nc",
                   help="where the exact beam's reference sweep is kept and reused from; "
                        "default RESULT.reference-exact.nc next to RESULT")
    p.add_argument("--recompute-reference", action="store_true",
                   help="sweep the exact beam again even if --reference-file holds these scenes")
    p.add_argument("--peak-tolerance", type=float, default=None,
                   help=f"largest accepted departure from the reference, as a fraction of the "
                        f"reference's peak deflection (default {DEFAULT_PEAK_TOLERANCE:g}); not "
                        f"auto's --tolerance of a sweep, the error of the history it aims at")
    p.add_argument("--tolerance", type=float, default=None, dest="old_tolerance",
                   metavar="PEAK_TOLERANCE",
                   help="deprecated name of --peak-tolerance")
    p.add_argument("--select", action="append", default=[], metavar="DIM=VALUE",
                   help="the value of a dim beyond (omega_s, T_s, L) to draw, e.g. "
                        "--select tip_mass=1.0; repeat for several dims")
    p.add_argument("--no-classify", action="store_true",
                   help="draw the statuses as stored (a classified file, or ok/diverged only)")
    p.add_argument("--save", default=None, metavar="FILE.nc",
                   help="also write the classified dataset to this netCDF file")
    add_flags(p, REFERENCE_FLAGS, {name: "the reference sweep: " for name in REFERENCE_FLAGS})
    p.set_defaults(func=run)


def _selection(items):
    """--select DIM=VALUE items as {dim: value}."""
    selected = {}
    for item in items:
        dim, sep, value = item.partition("=")
        try:
            number = float(value)
        except ValueError:
            number = None
        if not sep or not dim.strip() or number is None:
            raise ValueError(f"--select must be DIM=VALUE with a number, e.g. tip_mass=1.0; got "
                             f"{item!r}")
        if dim.strip() in selected:
            raise ValueError(f"--select gives {dim.strip()} twice")
        selected[dim.strip()] = number
    return selected


def _peak_tolerance(args):
    if args.old_tolerance is None:
        return check_peak_tolerance(DEFAULT_PEAK_TOLERANCE if args.peak_tolerance is None
                                    else args.peak_tolerance, "--peak-tolerance")
    if args.peak_tolerance is not None:
        raise ValueError("give --peak-tolerance or its deprecated name --tolerance, not both")
    warnings.warn("--tolerance is now --peak-tolerance (the departure from the reference as a "
                  "fraction of its peak, not auto's tolerance of the history); --tolerance will "
                  "be removed", FutureWarning, stacklevel=2)
    return check_peak_tolerance(args.old_tolerance, "--tolerance")


def reference_file(result_path):
    """Where the exact beam's reference sweep of RESULT is kept: RESULT.reference-exact.nc."""
    return os.path.splitext(result_path)[0] + ".reference-exact.nc"


def _reference_flags(args):
    """The reference sweep's flags given on the command line."""
    return [f"--{name}" for name in REFERENCE_FLAGS if getattr(args, name, None) is not None]


def _classified(ds, args, peak_tolerance):
    """RESULT classified against --reference, or against the exact beam kept in (and reused
    from) --reference-file; says which reference judged it."""
    reference = args.reference
    if reference is None:
        path = output_path("--reference-file", args.reference_file or reference_file(args.result))
        for flag, other in (("RESULT", args.result), ("--save", args.save)):
            if other and os.path.abspath(other) == os.path.abspath(path):
                raise ValueError(f"--reference-file = {path!r} is {flag}'s path: the reference "
                                 f"sweep would overwrite it; give another file")
        # progress=None: a bar for the reference sweep on a terminal, lines in a log.
        reference, said = cached_reference(ds, path, args.recompute_reference, progress=None,
                                           label="reference sweep",
                                           **given_flags(args, REFERENCE_FLAGS))
        print(f"reference: the exact beam, {said}")
        return classify(ds, reference=reference, peak_tolerance=peak_tolerance)
    ignored = [flag for flag, value in (
        ("--reference-file", args.reference_file),
        ("--recompute-reference", args.recompute_reference)) if value] + _reference_flags(args)
    if ignored:
        raise ValueError(f"{', '.join(ignored)} set the exact beam's reference sweep; with "
                         f"--reference {reference} none runs: drop them or --reference")
    if reference.endswith(".nc"):
        print(f"reference: the sweep in {reference}")
        reference = open_sweep("--reference", reference)
    else:
        print(f"reference: RESULT's own {reference!r} row")
    return classify(ds, reference=reference, peak_tolerance=peak_tolerance)


def run(args):
    ds = open_sweep("RESULT", args.result)
    select = _selection(args.select)
    peak_tolerance = _peak_tolerance(args)
    # What cannot be drawn, and where nothing can be written, is found before the reference runs.
    map_view(ds, select)
    prefix = args.out or os.path.splitext(args.result)[0]
    if os.path.isdir(prefix):
        raise ValueError(f"--out = {prefix!r} is a folder; --out is the path prefix of the maps "
                         f"(PREFIX-L<L>.png): give one inside it, e.g. "
                         f"{os.path.join(prefix, 'map')!r}")
    output_path("--out", prefix + ".png")
    if args.save:
        output_path("--save", args.save)
    if args.no_classify:
        given = [flag for flag, value in (
            ("--reference", args.reference), ("--reference-file", args.reference_file),
            ("--recompute-reference", args.recompute_reference),
            ("--peak-tolerance", args.peak_tolerance), ("--tolerance", args.old_tolerance),
            ("--save", args.save)) if value not in (None, False)] + _reference_flags(args)
        if given:
            raise ValueError(f"{', '.join(given)} set the classification, which --no-classify "
                             f"skips: drop them or --no-classify")
    else:
        ds = _classified(ds, args, peak_tolerance)
        if args.save:
            write_netcdf(ds, args.save)
            print(f"classified dataset -> {args.save}")
    for path in plot_maps(ds, prefix, select=select):
        print(f"map -> {path}")
