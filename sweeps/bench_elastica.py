"""The elastica's whole simulate call beside the proposed method's and the exact beam's, in one
run, warm (docs/elastica.md, "Speed").

    python sweeps/bench_elastica.py               # ~2 min
    python sweeps/bench_elastica.py --rounds 9

Two scenes: the paper's example 1 over 30 s (a swing of 0.06 L) and a large swing (L = 14 m
spun to 4 rad/s in 5 s, 30 s: 0.58 L, where the proposed method diverges).  Each call is the
whole ``sweepbeam.simulate`` a user waits for: the elastica at its defaults, the proposed
method condensed and specialized at its default step, the exact beam at its defaults.  The
calls are warmed first, then timed in alternating rounds (a burst of other work lands on one
round, not on one formulation); the best round of each is reported with its ratio to the
others, and each run's error against the exact beam (peak and history, fractions of its peak).
The machine's load is printed: on a shared machine the figures are noisy.
"""
import argparse
import os
import time

import numpy as np

import sweepbeam as sb

SCENES = {
    "example 1, 30 s": sb.paper_example(1, t_end=30.0),
    "L = 14 m, 4 rad/s in 5 s, 30 s": sb.Scene(sb.Beam(L=14.0, **sb.scenes.PAPER_MATERIAL),
                                               "cantilever", sb.SpinUp(4.0, 5.0), 30.0),
}
CALLS = {
    "elastica": dict(formulation="elastica"),
    "proposed (condensed, specialized)": dict(formulation="proposed", axial="condensed",
                                              specialize=True),
    "exact": dict(formulation="exact"),
}


def timed(scene, options, rounds):
    """(best whole-call time in s, the last run) over ``rounds`` calls."""
    best, run = np.inf, None
    for _ in range(rounds):
        started = time.perf_counter()
        run = sb.simulate(scene, **options)
        best = min(best, time.perf_counter() - started)
    return best, run


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5, help="timed rounds (default 5)")
    args = parser.parse_args(argv)
    print(f"load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())} "
          f"on {os.cpu_count()} cores")
    for label, scene in SCENES.items():
        runs = {name: sb.simulate(scene, **options) for name, options in CALLS.items()}  # warm
        best = {name: np.inf for name in CALLS}
        for _ in range(args.rounds):  # alternating: one round of each formulation at a time
            for name, options in CALLS.items():
                seconds, runs[name] = timed(scene, options, 1 if name == "exact" else 3)
                best[name] = min(best[name], seconds)
        exact = runs["exact"].u2_probe.values
        peak = float(np.max(np.abs(exact)))
        print(f"\n{label}: exact peak |u2| {peak:.4g} m ({peak / scene.beam.L:.3f} L)")
        print(f"{'':36s} {'whole call':>11s} {'steps':>7s} {'status':>14s} {'peak error':>11s}"
              f" {'history error':>14s}")
        for name, run in runs.items():
            u2 = run.u2_probe.values
            ok = run.attrs["status"] == "ok"
            peak_error = abs(np.max(np.abs(u2)) / peak - 1.0) if ok else np.nan
            history = np.max(np.abs(u2 - exact)) / peak if ok else np.nan
            print(f"{name:36s} {1e3 * best[name]:9.2f} ms {run.attrs['steps']:7d} "
                  f"{run.attrs['status']:>14s} {peak_error:11.1e} {history:14.1e}")
        ratio_proposed = best["elastica"] / best["proposed (condensed, specialized)"]
        ratio_exact = best["exact"] / best["elastica"]
        print(f"elastica: {ratio_proposed:.1f}x the proposed method's call (target <= 10x), "
              f"{ratio_exact:.0f}x cheaper than the exact beam's (target >= 100x)")
    print(f"\nload average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
