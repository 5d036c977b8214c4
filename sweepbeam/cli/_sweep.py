"""``sweepbeam sweep CONFIG.toml``: a grid of scenes to one netCDF file, resumable."""
import os
import sys
import time

from ..engine import SweepFailed, quiet_cancellation_for_good, resolve_config, sweep
from .._options import add_flags, given_flags
from ._help import HelpFormatter

# sweep's own options (sweepbeam/_options.py, "How a sweep runs"), as flags; client is Python's.
FLAGS = ("address", "scheduler", "workers", "batch_size", "restart", "max_steps", "progress",
         "executor")


def add_parser(sub):
    p = sub.add_parser(
        "sweep", formatter_class=HelpFormatter,
        help="run a grid of scenes (TOML config) into one netCDF dataset; resumable",
        description="Run every scene of the grid described by CONFIG (TOML; see sweeps/*.toml "
                    "and docs/sweep.md): any scalar of a scene as a [grid] axis, e.g. omega_s "
                    "(rad/s), T_s (s; 0 = constant spin), L (m), the material, hub_radius (m), "
                    "tip_mass (kg), damping_ratio, as lists or {start, stop, num|step} ranges, "
                    "crossed with the formulations, for one support; [scene] fixes scalars, the "
                    "spin history and the bending plane. Writes one compressed netCDF4 file "
                    "with dims (formulation, omega_s, T_s, L, then the other axes in the "
                    "config's order). Finished batches are checkpointed in OUT.partial/: "
                    "running the same command again after an interruption computes only the "
                    "missing scenes.")
    p.add_argument("config", metavar="CONFIG", help="TOML file describing the sweep")
    p.add_argument("--out", "-o", default=None,
                   help="netCDF file to write; default CONFIG's name with .nc, in the current "
                        "directory")
    add_flags(p, FLAGS)
    p.set_defaults(func=run)


def run(args):
    config = resolve_config(args.config)  # every config error before any work
    quiet = args.progress is False
    out = args.out or os.path.splitext(os.path.basename(args.config))[0] + ".nc"
    started = time.perf_counter()
    # The command ends with the sweep: the cancellation noise of a Ctrl-C stays hidden to the
    # end, even what the event loop thread logs after the sweep has returned.
    quiet_cancellation_for_good()
    try:
        ds = sweep(config.canonical(), out, **given_flags(args, FLAGS))
    except SweepFailed as err:
        print(f"sweepbeam sweep: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"\nsweepbeam sweep: interrupted; finished batches are kept in {out}.partial/: "
              f"run the same command again to resume", file=sys.stderr)
        return 130
    if not quiet:
        counts = {name: int((ds.status == code).sum())
                  for code, name in zip(ds.status.attrs["flag_values"],
                                        ds.status.attrs["flag_meanings"].split())}
        shown = ", ".join(f"{n} {name}" for name, n in counts.items() if n)
        # A dataset read back from the file (the sweep was finished already) keeps its source.
        how = ("reused, nothing computed" if ds.encoding.get("source")
               else f"in {time.perf_counter() - started:.1f} s")
        print(f"{config.n_scenes} scenes ({shown}) {how} -> {out}")
    return 0
