"""Scenes in SIMD lanes (kernels/lanes.py) against the one-scene loop, one core.

A batch of 4096 scenes around example 1 (Omega_s 5.5-6.5 rad/s x T_s 14-16 s, L = 10 m, paper
modes, t_end 30 s, condensed, specialized, dt 20 ms, no histories): the kernel time per scene of
``integrate_batch`` with the one-scene loop and with lanes of 2, 4 and 8, in alternating rounds
in one process (so every variant sees the same machine), best round each; the step's cost
against the scalar and vector arithmetic bounds (the compiled loops' floating-point
instructions counted by sweeps/_harness.step_flops at the scalar rate of
sweeps/_harness.scalar_rates); and the whole ``sweepbeam.sweep`` of the same scenes with one worker
(sweeps/_harness.time_sweep), time per scene, the one-scene loop against the default lanes
(kernels/batch.LANES); and the dynamic RK4 scheme (axial inertia, dt 0.5 ms) on 64 of the
scenes, one-scene loop against 4 lanes.

    python sweeps/bench_lanes.py               # ~3 min warm (each lane width compiles ~1 min once)
    python sweeps/bench_lanes.py --quick       # 1024 scenes, 2 rounds
    python sweeps/bench_lanes.py --write-docs  # and its section of docs/benchmarks.md
"""
import argparse

import numpy as np

import sweepbeam as sb
from sweepbeam.engine._batch import kernel_inputs
from sweepbeam.kernels import batch
from sweepbeam.kernels.batch import N_SUMMARY, RK4, integrate_batch
from sweepbeam.scenes import as_modes

import _harness as harness
from bench_whole_calls import sweep_config

T_END = 30.0
DT = 0.02
STRIDE = 50  # one summary sample a second is not needed: histories are off, n_out sets the end
WIDTHS = (0, 2, 4, 8)  # 0: the one-scene loop


def scenes(side):
    ex = sb.paper_example(1, t_end=T_END)
    return [sb.Scene(ex.beam, ex.support, sb.SpinUp(w, ts), T_END)
            for w in np.linspace(5.5, 6.5, side) for ts in np.linspace(14.0, 16.0, side)]


def model(axial="condensed"):
    ex = sb.paper_example(1)
    modes = as_modes(None, ex.support)
    return sb.build_model(ex.support, "proposed", *modes.as_tuple(), True, axial=axial,
                          specialize=True)


def kernel_seconds(m, inputs, lanes, dt=DT, stride=STRIDE):
    """Wall time of one integrate_batch over the batch, and its outputs."""
    n = len(inputs["L"])
    n_out = int(round(T_END / dt)) // stride + 1
    out = [np.empty((n, 0)), np.empty((n, 0)), np.empty((n, N_SUMMARY)), np.empty(n, np.int8),
           np.empty(n, np.int64), np.empty(n)]
    run = harness.timed(lambda: integrate_batch(
        m, RK4, inputs["c_axial"], inputs["c_bending"], inputs["drive"], inputs["table"],
        np.full(n, dt), np.full(n, stride, np.int64), inputs["L"],
        np.zeros((n, 2 * (m.m11.shape[0] + m.m22.shape[0]))), n_out, *out, lanes=lanes))
    return run.best, out


def sweep_seconds(side, lanes):
    """harness.time_sweep of bench_whole_calls.sweep_config with ``lanes`` lanes (0: the
    one-scene loop), 1 worker."""
    saved = batch.LANES
    batch.LANES = lanes
    try:
        return harness.time_sweep(sweep_config(side))
    finally:
        batch.LANES = saved


def loop_name(lanes):
    return "one-scene loop" if lanes == 0 else f"{lanes} lanes"


def dynamic_lanes(report, rounds, side=8, dt=5e-4, stride=2000):
    """The dynamic RK4 scheme (axial inertia; the step below the axial modes' limit) of the same
    model: 64 scenes, the one-scene loop against 4 lanes, alternating rounds."""
    m = model("dynamic")
    inputs = kernel_inputs(scenes(side))
    n = side * side
    for lanes in (0, 4):
        kernel_seconds(m, {k: v[:4] if k != "table" else v for k, v in inputs.items()}, lanes,
                       dt, stride)
    best = {0: np.inf, 4: np.inf}
    for r in range(rounds):
        for lanes in ((0, 4) if r % 2 == 0 else (4, 0)):
            best[lanes] = min(best[lanes], kernel_seconds(m, inputs, lanes, dt, stride)[0])
    steps = int(round(T_END / dt))
    report.line(f"The dynamic RK4 scheme, dt {dt * 1e3:g} ms ({steps} steps), {n} scenes, best "
                f"of {rounds} rounds:")
    table = report.table(["loop", "ms a scene", "ns a step", "vs one-scene loop"], widths=[15])
    for lanes in (0, 4):
        table.row(loop_name(lanes), f"{best[lanes] / n * 1e3:.3f}",
                  f"{best[lanes] / n / steps * 1e9:.1f}", f"{best[0] / best[lanes]:.2f}x")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="1024 scenes, 2 rounds")
    harness.add_docs_flag(parser)
    args = parser.parse_args(argv)
    report = harness.Report("lanes", "Scenes in SIMD lanes against the one-scene loop",
                            script=__file__, argv=argv)
    side, rounds = (32, 2) if args.quick else (64, 3)
    m = model()
    inputs = kernel_inputs(scenes(side))
    n = side * side
    steps = int(round(T_END / DT))
    print(f"{n} scenes around example 1, t_end {T_END} s, dt {DT} s ({steps} steps), condensed, "
          f"specialized; compiling (or loading) each loop ...", flush=True)
    reference = None
    for lanes in WIDTHS:
        _, out = kernel_seconds(m, {k: v[:8] if k != "table" else v for k, v in inputs.items()},
                                lanes)
    best = {lanes: np.inf for lanes in WIDTHS}
    differ = set()
    for r in range(rounds):
        for lanes in (WIDTHS if r % 2 == 0 else WIDTHS[::-1]):
            seconds, out = kernel_seconds(m, inputs, lanes)
            best[lanes] = min(best[lanes], seconds)
            if reference is None:
                reference = out
            same = all(np.array_equal(a, b, equal_nan=True) for a, b in zip(reference, out[:5]))
            if not same:
                differ.add(lanes)
            print(f"  round {r + 1}, {loop_name(lanes):15s} {seconds / n * 1e3:7.4f} ms a scene"
                  f"{'' if same else '  RESULTS DIFFER FROM THE ONE-SCENE LOOP'}", flush=True)
    scalar_rate, _ = harness.scalar_rates()
    lanes_of_register = harness.vector_lanes()
    # The one-scene loop's step, counted in its machine code (nan without objdump or the cache):
    # each lane does the same arithmetic, so it bounds a lane's step too.
    counted_step = harness.rk4_step_flops(m)
    step_flops_count = counted_step[0] if counted_step else float("nan")
    scalar_bound = step_flops_count / scalar_rate
    vector_bound = scalar_bound / lanes_of_register
    report.line(f"{n} scenes around example 1 (Omega_s 5.5-6.5 rad/s x T_s 14-16 s, L 10 m, "
                f"paper modes), t_end {T_END:g} s, dt {DT * 1e3:g} ms ({steps} steps), condensed, "
                f"specialized, no histories: the kernel time of `integrate_batch`, best of "
                f"{rounds} alternating rounds in one process.  A step: {step_flops_count} flops "
                f"(counted in the compiled loop), scalar bound {scalar_bound * 1e9:.0f} ns at "
                f"{scalar_rate / 1e9:.2f} Gflop/s, vector bound {vector_bound * 1e9:.0f} ns on "
                f"{lanes_of_register} doubles a register.")
    if differ:
        report.line(f"**Results differ from the one-scene loop** for "
                    f"{', '.join(loop_name(w) for w in sorted(differ))}.")
    table = report.table(["loop", "ms a scene", "ns a step", "vs one-scene loop",
                          "vs scalar bound", "vs vector bound", "static flops",
                          "packed instructions"], widths=[15])
    for lanes in WIDTHS:
        per_scene = best[lanes] / n
        per_step = per_scene / steps
        counted = (harness.step_flops(m) if lanes == 0 else
                   harness.step_flops(m, "rk4_condensed_lanes", module="lanes", lanes=lanes))
        packed = (f"{sum(v for k, v in counted[1].items() if k.endswith('pd'))} of "
                  f"{sum(counted[1].values())}" if counted else "")
        table.row(loop_name(lanes), f"{per_scene * 1e3:.4f}", f"{per_step * 1e9:.1f}",
                  f"{best[0] / best[lanes]:.2f}x", f"{per_step / scalar_bound:.2f}x",
                  f"{per_step / vector_bound:.2f}x", counted[0] if counted else "", packed)
    dynamic_lanes(report, rounds)
    report.line(f"The whole sweep of the {n} scenes, 1 worker (threads), time per scene:")
    table = report.table(["loop", "whole sweep (s)", "ms a scene", "ok"], widths=[15])
    rows = {}
    for lanes in (0, batch.LANES, 0, batch.LANES):
        run = sweep_seconds(side, lanes)
        rows.setdefault(lanes, []).append(run.seconds)
        table.row(loop_name(lanes), f"{run.seconds:.2f}", f"{run.per_scene * 1e3:.4f}", run.ok)
    one, lanes_best = min(rows[0]), min(rows[batch.LANES])
    report.line(f"Best against best: {one / n * 1e3:.4f} against {lanes_best / n * 1e3:.4f} ms a "
                f"scene, **{one / lanes_best:.2f}x** in lanes.")
    report.write(args.write_docs)


if __name__ == "__main__":
    main()
