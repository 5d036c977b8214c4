"""Sweep throughput: 1 and 2 workers, threads against processes, and the sweep's overhead.

    python sweeps/bench_scaling.py                  # figures and run time: docs/speed.md
    python sweeps/bench_scaling.py --scenes 800 --repeat 3

Prints, for one grid of scenes (proposed cantilever, RK4 at its default step, no divergence so
that every scene costs about the same):
- a bare loop: the same scenes through one integrate_batch call in this process (the floor);
- ``sweepbeam.sweep`` end to end (local cluster start, planning, dask tasks, the dataset) with
  1 and 2 workers, the 2/1 throughput ratio (target >= 1.8) and the ratio of time per scene in
  the 1-worker sweep to the bare loop (target <= 1.10);
- the same 2-worker sweep on processes instead of threads (the default scheduler is the faster).
Targets are quoted, not asserted: other work on the machine moves these numbers.
"""
import argparse
import time

import sweepbeam as sb
from sweepbeam.engine import resolve_config
from sweepbeam.engine._batch import integrate_job, warm_job
from sweepbeam.engine._executor import local_cores
from sweepbeam.engine._plan import ScenePlan


def grid_config(n_scenes, t_end):
    # 4 lengths x 2 spin-up times x enough speeds below the critical speed of the longest beam.
    n_omega = max(1, round(n_scenes / 8))
    return dict(support="cantilever", formulations=["proposed"], t_end=t_end,
                grid=dict(omega_s={"start": 0.2, "stop": 2.0, "num": n_omega}, T_s=[2.0, 4.0],
                          L=[8.0, 9.0, 10.0, 11.0]))


def bare_loop(config):
    """All scenes through one integrate_batch call, on this thread: no dask, no dataset."""
    plan = ScenePlan(resolve_config(config))
    job = plan.job(0, plan.n_scenes)
    warm_job(job)
    started = time.perf_counter()
    out = integrate_job(job)
    return time.perf_counter() - started, out["kernel_time"].sum()


def timed_sweep(config, **options):
    started = time.perf_counter()
    ds = sb.sweep(config, progress=False, **options)
    elapsed = time.perf_counter() - started
    assert int((ds.status != 0).sum()) == 0, "the benchmark grid should not diverge"
    return elapsed, float(ds.kernel_time.sum())


def best(runs, measure):
    return min((measure() for _ in range(runs)), key=lambda pair: pair[0])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenes", type=int, default=400, help="scenes in the grid (about)")
    parser.add_argument("--t-end", type=float, default=10.0, help="end time of each scene (s)")
    parser.add_argument("--repeat", type=int, default=1, help="keep the best of this many runs")
    args = parser.parse_args(argv)
    config = grid_config(args.scenes, args.t_end)
    n = resolve_config(config).n_scenes
    print(f"{n} scenes: cantilever, proposed, rk4 at the default step, t_end = {args.t_end} s; "
          f"{local_cores()} usable cores; sweepbeam {sb.__version__}")

    bare, _ = best(args.repeat, lambda: bare_loop(config))
    print(f"  bare integrate_batch loop   {bare:7.2f} s  {n / bare:7.1f} scenes/s  "
          f"{bare / n * 1e3:6.2f} ms/scene")
    rows, kernels = {}, {}
    for label, options in (("sweep, 1 worker, threads", dict(workers=1, scheduler="threads")),
                           ("sweep, 2 workers, threads", dict(workers=2, scheduler="threads")),
                           ("sweep, 2 workers, processes", dict(workers=2, scheduler="processes"))):
        elapsed, kernel = best(args.repeat, lambda: timed_sweep(config, **options))
        rows[label], kernels[label] = elapsed, kernel
        print(f"  {label:27s} {elapsed:7.2f} s  {n / elapsed:7.1f} scenes/s  "
              f"{elapsed / n * 1e3:6.2f} ms/scene  (in the kernel {kernel / n * 1e3:.2f} ms/scene)")
    one, two = rows["sweep, 1 worker, threads"], rows["sweep, 2 workers, threads"]
    procs = rows["sweep, 2 workers, processes"]
    print(f"throughput 2 workers / 1 worker:         {one / two:5.2f}x   (target >= 1.8x)")
    print(f"time per scene, 1-worker sweep / bare:   {one / bare:5.3f}    (target <= 1.10)")
    print(f"throughput threads / processes (2):      {procs / two:5.2f}x   "
          f"({'threads' if two <= procs else 'processes'} faster here)")
    # Load-robust overhead: the 1-worker sweep's wall time against the kernel time it measured
    # itself, so that other jobs slowing the machine between the two runs do not count.
    own = one / kernels["sweep, 1 worker, threads"]
    print(f"1-worker sweep wall / its kernel time:   {own:5.3f}"
          f"    (the sweep's own overhead, whatever the machine's load)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
