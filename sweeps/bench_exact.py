"""Speed and accuracy of the exact beam on the paper's example 1 (t_end = 30 s): the whole call.

    python sweeps/bench_exact.py               # ~1 min on an idle machine (the reference run)
    python sweeps/bench_exact.py --repeat 5

For each discretization (the default, and coarser ones), prints the wall time of the whole
``sweepbeam.simulate`` call (warm: the kernels are compiled or loaded before timing; best of
--repeat), the Newton iterations per step, and the error of the peak tip deflection and of the
whole sampled history against a much finer run (4x the elements of the finest setting timed,
a quarter of its step).  The goal of issue 11 is <= 1e-4 relative in <= 1 s on one core (a
Numba kernel runs on one thread); it is quoted, not asserted: other work on the machine moves
these times.  The proposed method at its default settings is timed in the same run for scale.
"""
import argparse
import time

import numpy as np

import sweepbeam as sb

# (elements, dt in s); None is the default.  The coarser settings show what the goal needs.
SETTINGS = [(None, None), (16, 5e-3), (8, 5e-3), (8, 1e-2)]
T_END = 30.0


def timed(repeat, **options):
    scene = sb.paper_example(1, t_end=T_END)
    sb.simulate(scene, **options)  # compile or load the kernels
    best, ds = np.inf, None
    for _ in range(repeat):
        started = time.perf_counter()
        ds = sb.simulate(scene, **options)
        best = min(best, time.perf_counter() - started)
    return best, ds


def peak(ds):
    return float(np.nanmax(np.abs(ds.u2_probe.values)))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="timed runs per setting (best)")
    args = parser.parse_args()
    scene = sb.paper_example(1, t_end=T_END)
    default = sb.simulate(scene, "exact")
    fine_elements, fine_dt = 4 * 16, default.dt / 4
    # Samples every 10 ms in every run, so histories compare sample by sample.
    reference = sb.simulate(scene, "exact", elements=fine_elements, dt=fine_dt,
                            output_interval=fine_dt * round(0.01 / fine_dt))
    ref_peak = peak(reference)
    print(f"example 1, t_end = {T_END:g} s; reference: {fine_elements} elements, dt = "
          f"{fine_dt * 1e3:.4g} ms, peak |u2| = {ref_peak:.7f} m")
    print(f"{'elements':>8} {'dt (ms)':>8} {'wall (s)':>9} {'newton/step':>11} "
          f"{'peak rel. err':>13} {'history err / peak':>18}")
    for elements, dt in SETTINGS:
        wall, ds = timed(args.repeat, formulation="exact", elements=elements, dt=dt)
        err_peak = abs(peak(ds) - ref_peak) / ref_peak
        err_hist = np.max(np.abs(ds.u2_probe.values - reference.u2_probe.values)) / ref_peak
        print(f"{ds.elements:>8} {ds.dt * 1e3:>8.3f} {wall:>9.3f} "
              f"{ds.newton_iterations / ds.steps:>11.2f} {err_peak:>13.2e} {err_hist:>18.2e}")
    wall, ds = timed(args.repeat, formulation="proposed")
    err_peak = abs(peak(ds) - ref_peak) / ref_peak
    print(f"proposed (paper modes, RK4 default step): wall {wall:.3f} s, peak off the exact "
          f"beam by {err_peak:.2e} (its model error)")


if __name__ == "__main__":
    main()
