"""Speed and accuracy of the exact beam on the paper's example 1 (t_end = 30 s): the whole call.

    python sweeps/bench_exact.py               # ~1 min on an idle machine (the reference run)
    python sweeps/bench_exact.py --repeat 5
    python sweeps/bench_exact.py --write-docs  # and its section of docs/benchmarks.md

For each discretization (the default, and coarser ones), prints the wall time of the whole
``sweepbeam.simulate`` call (warm: the kernels are compiled or loaded before timing; best of
--repeat), the Newton iterations per step, and the error of the peak tip deflection and of the
whole sampled history (sweepbeam.auto.history_error: relative to the peak) against a much finer
run (4x the elements of the finest setting timed, a quarter of its step).  The goal of issue 11
is <= 1e-4 relative in <= 1 s on one core (a Numba kernel runs on one thread); it is quoted, not
asserted: other work on the machine moves these times.  The proposed method at its default
settings is timed in the same run for scale.
"""
import argparse

import numpy as np

import sweepbeam as sb

import _harness as harness

# (elements, dt in s); None is the default.  The coarser settings show what the goal needs.
SETTINGS = [(None, None), (16, 5e-3), (8, 5e-3), (8, 1e-2)]
T_END = 30.0


def timed(repeat, **options):
    """(best wall time of ``repeat`` warm whole simulate calls of example 1, the last Dataset)."""
    scene = sb.paper_example(1, t_end=T_END)
    run = harness.timed(lambda: sb.simulate(scene, **options), repeat, warm=True)
    return run.best, run.result


def peak(ds):
    return float(np.nanmax(np.abs(ds.u2_probe.values)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="timed runs per setting (best)")
    harness.add_docs_flag(parser)
    args = parser.parse_args(argv)
    report = harness.Report("exact", "The exact beam: speed and accuracy on example 1",
                            script=__file__, argv=argv)
    scene = sb.paper_example(1, t_end=T_END)
    default = sb.simulate(scene, "exact")
    fine_elements, fine_dt = 4 * 16, default.dt / 4
    # Samples every 10 ms in every run, so histories compare sample by sample.
    reference = sb.simulate(scene, "exact", elements=fine_elements, dt=fine_dt,
                            output_interval=fine_dt * round(0.01 / fine_dt))
    ref_peak = peak(reference)
    length = scene.beam.L
    report.line(f"Example 1, t_end = {T_END:g} s; the whole `simulate` call, warm, best of "
                f"{args.repeat}; reference: {fine_elements} elements, dt = "
                f"{fine_dt * 1e3:.4g} ms, peak |u2| = {ref_peak:.7f} m.  Goal (issue 11): "
                f"<= 1e-4 relative in <= 1 s.")
    table = report.table(["elements", "dt (ms)", "wall (s)", "newton/step", "peak rel. err",
                          "history err / peak"])
    for elements, dt in SETTINGS:
        wall, ds = timed(args.repeat, formulation="exact", elements=elements, dt=dt)
        err_peak = abs(peak(ds) - ref_peak) / ref_peak
        err_hist = harness.relative_error(ds, reference, length)
        table.row(ds.elements, f"{ds.dt * 1e3:.3f}", f"{wall:.3f}",
                  f"{ds.newton_iterations / ds.steps:.2f}", f"{err_peak:.2e}", f"{err_hist:.2e}")
    wall, ds = timed(args.repeat, formulation="proposed")
    err_peak = abs(peak(ds) - ref_peak) / ref_peak
    report.line(f"Proposed (paper modes, RK4 default step): wall {wall:.3f} s, peak off the exact "
                f"beam by {err_peak:.2e} (its model error).")
    report.write(args.write_docs)


if __name__ == "__main__":
    main()
