"""Sweep throughput: 1 and 2 workers, threads against processes, and the sweep's overhead.

    python sweeps/bench_scaling.py                  # ~1 min
    python sweeps/bench_scaling.py --scenes 800 --repeat 3
    python sweeps/bench_scaling.py --write-docs     # and its section of docs/benchmarks.md

Prints, for one grid of scenes (proposed cantilever, RK4 at its default step, no divergence so
that every scene costs about the same):
- a bare loop: the same scenes through one integrate_batch call in this process (the floor);
- ``sweepbeam.sweep`` end to end (local cluster start, planning, dask tasks, the dataset) with
  1 and 2 workers, the 2/1 throughput ratio (target >= 1.8) and the ratio of time per scene in
  the 1-worker sweep to the bare loop (target <= 1.10);
- the same 2-worker sweep on processes instead of threads (the default scheduler is the faster).
Targets are quoted, not asserted: other work on the machine moves these numbers.  Every sweep
is sweeps/_harness.time_sweep's: the whole call, after a warm sweep of a few scenes.
"""
import argparse

from sweepbeam.engine import resolve_config
from sweepbeam.engine._batch import integrate_job, warm_job
from sweepbeam.engine._executor import local_cores
from sweepbeam.engine._plan import ScenePlan

import _harness as harness


def grid_config(n_scenes, t_end):
    # 4 lengths x 2 spin-up times x enough speeds below the critical speed of the longest beam.
    n_omega = max(1, round(n_scenes / 8))
    return dict(support="cantilever", formulations=["proposed"], t_end=t_end,
                grid=dict(omega_s={"start": 0.2, "stop": 2.0, "num": n_omega}, T_s=[2.0, 4.0],
                          L=[8.0, 9.0, 10.0, 11.0]))


def bare_loop(config, repeats=1):
    """All scenes through one integrate_batch call, on this thread: no dask, no dataset; the
    best of ``repeats`` (s)."""
    plan = ScenePlan(resolve_config(config))
    job = plan.job(0, plan.n_scenes)
    warm_job(job)
    return harness.timed(lambda: integrate_job(job), repeats).best


SWEEPS = {"sweep, 1 worker, threads": dict(workers=1, scheduler="threads"),
          "sweep, 2 workers, threads": dict(workers=2, scheduler="threads"),
          "sweep, 2 workers, processes": dict(workers=2, scheduler="processes")}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenes", type=int, default=400, help="scenes in the grid (about)")
    parser.add_argument("--t-end", type=float, default=10.0, help="end time of each scene (s)")
    parser.add_argument("--repeat", type=int, default=1, help="keep the best of this many runs")
    harness.add_docs_flag(parser)
    args = parser.parse_args(argv)
    report = harness.Report("scaling", "Sweep throughput: 1 and 2 workers, threads and "
                            "processes, the sweep's overhead", script=__file__, argv=argv)
    config = grid_config(args.scenes, args.t_end)
    n = resolve_config(config).n_scenes
    report.line(f"{n} scenes: cantilever, proposed, RK4 at the default step, t_end "
                f"{args.t_end:g} s, no divergence; {local_cores()} usable cores; best of "
                f"{args.repeat}.")
    table = report.table(["run", "s", "scenes/s", "ms a scene", "in the kernel (ms a scene)"],
                         widths=[27, 8, 8, 10])
    bare = bare_loop(config, args.repeat)
    table.row("bare integrate_batch loop", f"{bare:.2f}", f"{n / bare:.1f}",
              f"{bare / n * 1e3:.2f}", "")
    rows, kernels = {}, {}
    for label, options in SWEEPS.items():
        run = harness.time_sweep(config, repeats=args.repeat, **options)
        assert run.ok == run.scenes, "the benchmark grid should not diverge"
        rows[label], kernels[label] = run.seconds, run.kernel
        table.row(label, f"{run.seconds:.2f}", f"{n / run.seconds:.1f}",
                  f"{run.per_scene * 1e3:.2f}", f"{run.kernel / n * 1e3:.2f}")
    one, two = rows["sweep, 1 worker, threads"], rows["sweep, 2 workers, threads"]
    procs = rows["sweep, 2 workers, processes"]
    report.line(f"- throughput 2 workers / 1 worker: **{one / two:.2f}x** (target >= 1.8x)")
    report.line(f"- time per scene, 1-worker sweep / bare loop: **{one / bare:.3f}** "
                f"(target <= 1.10)")
    report.line(f"- throughput threads / processes (2 workers): {procs / two:.2f}x "
                f"({'threads' if two <= procs else 'processes'} faster here)")
    # Load-robust overhead: the 1-worker sweep's wall time against the kernel time it measured
    # itself, so that other jobs slowing the machine between the two runs do not count.
    own = one / kernels["sweep, 1 worker, threads"]
    report.line(f"- 1-worker sweep wall / its kernel time: {own:.3f} (the sweep's own overhead, "
                f"whatever the machine's load)")
    report.write(args.write_docs)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
