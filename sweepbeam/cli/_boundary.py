"""``sweepbeam boundary CONFIG.toml``: trace where a status sets in along one axis (netCDF)."""
import os
import time

import numpy as np

from .._validation import output_path
from ..boundaries import BOUNDARY_STATUS_NAMES, TRACED, trace_boundaries
from ..engine._config import GRID_AXES, GRID_UNITS
from ..netcdf import write_netcdf
from ._help import HelpFormatter


def add_parser(sub):
    p = sub.add_parser(
        "boundary", formatter_class=HelpFormatter,
        help="trace where a status (diverged, buckled, unstable) sets in along one grid axis",
        description="For each formulation of CONFIG (a sweep config, TOML) and each value of the "
                    "two grid axes other than ALONG, scan ALONG over the config's values, bracket "
                    "the first change of status and bisect it down to RESOLUTION (rad/s for "
                    "omega_s, s for T_s, m for L). Every round integrates all lines' midpoints in "
                    "one batch. For a sharp divergence or buckling boundary use constant spin "
                    "(T_s = 0), a small --perturbation (m) and a long t_end. Writes a netCDF file "
                    "with the boundary, the bracket width, the scenes used and the status below "
                    "and above.")
    p.add_argument("config", metavar="CONFIG", help="TOML sweep config (see sweeps/*.toml)")
    p.add_argument("--along", choices=GRID_AXES, default="omega_s", help="the axis to bisect")
    p.add_argument("--status", choices=TRACED, default="diverged",
                   help="diverged, buckled (|u2| of the probe beyond --deflection) from the "
                        "integration; unstable from the linearized analysis at constant spin")
    p.add_argument("--resolution", type=float, default=1e-3,
                   help="widest accepted bracket, in the units of ALONG")
    p.add_argument("--perturbation", type=float, default=0.0,
                   help="initial lateral deflection of the probe (m), along the first bending mode")
    p.add_argument("--deflection", type=float, default=None,
                   help="for --status buckled: probe deflection (m) that counts as buckled; "
                        "default 100 x perturbation")
    p.add_argument("--workers", type=int, default=None,
                   help="threads that share each round's batch; default all usable cores")
    p.add_argument("--out", "-o", default=None,
                   help="netCDF file to write; default CONFIG's name with -boundary.nc")
    p.set_defaults(func=run)


def run(args):
    started = time.perf_counter()
    # Where the result goes is checked before the trace runs (it would be lost after it).
    out = output_path("--out", args.out or
                      os.path.splitext(os.path.basename(args.config))[0] + "-boundary.nc")
    ds = trace_boundaries(args.config, along=args.along, status=args.status,
                    resolution=args.resolution, perturbation=args.perturbation,
                    deflection=args.deflection, workers=args.workers)
    write_netcdf(ds, out)
    unit = GRID_UNITS[args.along]
    others = [a for a in ds.boundary.dims if a != "formulation"]
    for f in ds.formulation.values:
        line = ds.sel(formulation=f)
        print(f"{f}: {args.status} boundary in {args.along} ({unit})")
        for index in np.ndindex(*line.boundary.shape):
            where = ", ".join(f"{a} = {line[a].values[i]:g}" for a, i in zip(others, index))
            value = float(line.boundary.values[index])
            below = BOUNDARY_STATUS_NAMES[int(line.status_below.values[index])]
            above = BOUNDARY_STATUS_NAMES[int(line.status_above.values[index])]
            text = (f"{value:.6g} +- {0.5 * float(line.bracket_width.values[index]):.2g} "
                    f"({below} below, {above} above)" if np.isfinite(value) else f"none ({below} throughout)")
            print(f"  {where}: {text}, {int(line.scenes.values[index])} scenes")
    print(f"{int(ds.scenes.sum())} scenes in {ds.attrs['rounds']} rounds, "
          f"{time.perf_counter() - started:.1f} s -> {out}")
    return 0
