"""``sweepbeam sweep CONFIG.toml``: a grid of scenes to one netCDF file, resumable."""
import os
import sys
import time

from ..engine import (EXECUTORS, SweepFailed, quiet_cancellation_for_good, resolve_config,
                      sweep)
from ._options import HelpFormatter, add_max_steps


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
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="address of a running dask.distributed scheduler (e.g. "
                        "tcp://host:8786); default: a local cluster on this machine")
    p.add_argument("--workers", type=int, default=None,
                   help="local worker threads (or processes); default: all usable cores")
    p.add_argument("--executor", choices=EXECUTORS, default="auto",
                   help="local execution: threads (nogil kernels, the 'auto' choice) or "
                        "processes")
    p.add_argument("--batch-size", type=int, default=None,
                   help="scenes per dask task; default 8 to 256, so that every worker thread "
                        "gets ~16 tasks (results do not depend on it)")
    p.add_argument("--restart", "--overwrite", action="store_true",
                   help="discard checkpoints of an earlier run and overwrite OUT, even if they "
                        "come from a different config")
    add_max_steps(p, "a sweep")
    p.add_argument("--quiet", "-q", action="store_true",
                   help="no progress (a bar on a terminal, else a line every 10 s to stderr) "
                        "and no summary")
    p.set_defaults(func=run)


def run(args):
    config = resolve_config(args.config)  # every config error before any work
    out = args.out or os.path.splitext(os.path.basename(args.config))[0] + ".nc"
    started = time.perf_counter()
    # The command ends with the sweep: the cancellation noise of a Ctrl-C stays hidden to the
    # end, even what the event loop thread logs after the sweep has returned.
    quiet_cancellation_for_good()
    try:
        ds = sweep(config.canonical(), out, scheduler=args.scheduler, executor=args.executor,
                   workers=args.workers, batch_size=args.batch_size,
                   progress=False if args.quiet else None, restart=args.restart,
                   max_steps=args.max_steps)
    except SweepFailed as err:
        print(f"sweepbeam sweep: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"\nsweepbeam sweep: interrupted; finished batches are kept in {out}.partial/: "
              f"run the same command again to resume", file=sys.stderr)
        return 130
    if not args.quiet:
        counts = {name: int((ds.status == code).sum())
                  for code, name in zip(ds.status.attrs["flag_values"],
                                        ds.status.attrs["flag_meanings"].split())}
        shown = ", ".join(f"{n} {name}" for name, n in counts.items() if n)
        # A dataset read back from the file (the sweep was finished already) keeps its source.
        how = ("reused, nothing computed" if ds.encoding.get("source")
               else f"in {time.perf_counter() - started:.1f} s")
        print(f"{config.n_scenes} scenes ({shown}) {how} -> {out}")
    return 0
