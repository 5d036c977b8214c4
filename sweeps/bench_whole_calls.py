"""Throughput as a user meets it: whole calls and whole sweeps, one core against one core.

Example 1 of the paper (proposed formulation, paper modes) with t_end = 30 s, every method at a max
error of the probe history <= 1e-4 m against the step-converged RK4 reference of the same model
(sweepbeam.reference.step_converged: the step halved until the history moves < 1e-7 m):

- sweepbeam: the whole ``simulate`` call (model, plan, kernel and Dataset), warm, best of several;
  the fastest of a few settings that meets the target (the exponential RK4 past RK4's stability
  limit, and RK4 below it); and the overhead outside the kernel
  (the call's time minus the kernel's own clock), split into its parts, each timed alone: the
  model (``build_model``), the plan (step frequencies and step), the Dataset (the omega history,
  the attrs and the Dataset itself) and the rest (validation, arrays, the kernel's dispatch);
- the RK4 step's cost against the arithmetic bounds (and the exponential step's against RK4's):
  the floating-point instructions of the compiled loop (counted in its machine code with
  objdump, sweeps/_harness.rk4_step_flops; scalar, no FMA: the kernels are compiled without
  fastmath) at the machine's measured scalar rate (sweeps/_harness.scalar_rates), and at that
  rate times the doubles a vector register holds (what scenes in SIMD lanes could reach at
  best: issue 13 item 1);
- SciPy: the whole ``solve_scene`` call (``solve_ivp`` with the analytic Jacobian), the fastest
  solver and rtol that meets the target, tried from loose tolerances down;
- JAX + diffrax (when installed: ``pip install -e '.[peers]'``): Tsit5 (explicit) and Kvaerno5
  (implicit) over rtol, one scene (compiled, warm) and vmapped batches (256 scenes for Tsit5,
  16 for Kvaerno5), time per scene; what a Python user who wants batched ODE sweeps would reach for;
- a whole ``sweep`` of 4096 scenes around example 1 (Omega_s x T_s, 64 x 64) with one worker, time
  per scene including the cluster's start, for RK4 in SIMD lanes and for the exponential RK4;
  then with two workers, reported separately (the two vCPUs of this machine share one physical
  core).

JAX is held to one thread (sweeps/peers.py) so that every peer uses one core.  Timing, errors,
the flop count and the sweep timer are sweeps/_harness.py's.

    python sweeps/bench_whole_calls.py               # about 10 min (diffrax's stiff runs dominate)
    python sweeps/bench_whole_calls.py --no-jax      # sweepbeam and SciPy only
    python sweeps/bench_whole_calls.py --write-docs  # and its section of docs/benchmarks.md
"""
import argparse
from dataclasses import replace

import numpy as np

import sweepbeam as sb
from sweepbeam._variables import dataset_attrs, history_dataset
from sweepbeam.reference import step_converged

import _harness as harness
import machine_limits
import peers

T_END = 30.0
TARGET = 1e-4  # m
REPEATS = 7
ROUNDS = 5  # of sweepbeam's whole calls over its settings
# Candidate sweepbeam settings, cheapest first: condensed axial modes (the step is then held by the
# bending modes), kernels compiled for the mode counts.  The exponential RK4 takes steps past
# RK4's stability limit (39 ms here: 2.785 / omega_max); RK4's steps are multiples of the
# reference's 10 ms samples, 30 ms the longest below its limit.  Every step samples the history.
CONDENSED = dict(formulation="proposed", axial="condensed", specialize=True)
SWEEPBEAM_SETTINGS = [
    dict(CONDENSED, integrator="etdrk4", dt=0.2),
    dict(CONDENSED, integrator="etdrk4", dt=0.15),
    dict(CONDENSED, integrator="etdrk4", dt=0.1),
    dict(CONDENSED, integrator="etdrk4", dt=0.05),
    dict(CONDENSED, dt=0.04),
    dict(CONDENSED, dt=0.03),
    dict(CONDENSED, dt=0.02),
    dict(CONDENSED, dt=0.01),
    dict(formulation="proposed", specialize=True),
]
# From loose to tight: the loosest tolerance that still meets the target is each solver's
# fastest (Radau at rtol 1e-2 and 3e-3 meets 1e-4 m on example 1; 3e-2 does not).  BDF and
# LSODA stay 50-100x slower than Radau at every rtol tried (BDF at 1e-3: 32 s), so one setting
# each is timed.
SCIPY_SETTINGS = [("Radau", 3e-2), ("Radau", 1e-2), ("Radau", 3e-3), ("Radau", 1e-3),
                  ("Radau", 1e-4), ("BDF", 1e-4), ("LSODA", 1e-5)]
# (solver, rtol, scenes per vmapped batch): the implicit solver's batches are kept small, since a
# batch of 256 did not finish in 4 minutes here.
DIFFRAX_SETTINGS = [("Tsit5", 1e-4, 256), ("Tsit5", 1e-6, 256), ("Kvaerno5", 1e-4, 16)]
SWEEP_SIDE = 64
# The sweep's settings: RK4's fastest above that meets the target, run 4 scenes at a time in SIMD
# lanes (30 ms holds dt omega_max <= 2.2 for every scene of the grid: omega_max rises 1 % from
# Omega_s 6 to 6.5 rad/s, inside the limit 2.785), and the exponential RK4's, a scene at a time.
SWEEP_SETTINGS = {"RK4 in lanes": dict(integrator="rk4", dt=0.03),
                  "exponential RK4": dict(integrator="etdrk4", dt=0.15)}
# The setting whose whole call is split into its parts (issue 13: <= 0.1 ms outside the kernel).
SPLIT_SETTING = dict(CONDENSED, integrator="etdrk4", dt=0.15)


def scene():
    return sb.paper_example(1, t_end=T_END)


def label(setting):
    """A setting as a table cell: "etdrk4, condensed, specialized, dt 0.15 s"."""
    parts = [setting.get("integrator", "rk4")]
    if setting.get("axial") == "condensed":
        parts.append("condensed")
    if setting.get("specialize"):
        parts.append("specialized")
    parts.append(f"dt {setting['dt']:g} s" if setting.get("dt") else "default dt")
    return ", ".join(parts)


# The parts of a warm simulate call, each timed alone by overhead_split ("dataset": the omega
# history's copy, the attrs and the Dataset), and what a scene not seen before costs outside the
# kernel ("new_scene": its plan too: model, step frequencies, step, drive, spin history).
SPLIT_PARTS = ("dataset", "kernel", "new_scene")


def outside_kernel(timing):
    """The least of a Timing's whole calls less their own kernel clocks (s)."""
    return min(s - harness.kernel_time(ds) for s, ds in zip(timing.seconds, timing.results))


def whole_calls(sc, setting, repeats=REPEATS):
    """Warm ``simulate(sc, **setting)`` calls (after one that compiles or loads the kernels and
    fills the caches): the best whole call, the best kernel clock, the best of whole call less
    its own kernel clock (s; each a best of ``repeats``) and the last Dataset."""
    calls = harness.timed(lambda: sb.simulate(sc, **setting), repeats, warm=True)
    kernel = min(harness.kernel_time(ds) for ds in calls.results)
    return calls.best, kernel, outside_kernel(calls), calls.result


def overhead_split(sc, setting, repeats=REPEATS):
    """Best times (s) of a warm ``simulate(sc, **setting)``: "whole", its "kernel" (the loop's
    own clock), "outside" the kernel (the whole call less its kernel's clock, per call), the
    "dataset" part of it timed alone (the omega history's copy, the attrs and the Dataset;
    "rest" is what "outside" holds beyond it: the checks, the remembered plan's lookup, the
    kernel's arrays and its dispatch), and "new_scene": outside the kernel for a scene not seen
    before (L changed by 1e-9 relative for each call: its plan and step frequencies are made
    afresh, as in a user's loop over scenes)."""
    whole, kernel, outside, ds = whole_calls(sc, setting, repeats)
    times = ds.time.values.copy()
    u2, u1, omega = ds.u2_probe.values, ds.u1_probe.values, ds.omega.values

    def dataset():
        return history_dataset({"u2_probe": u2, "u1_probe": u1, "omega": omega.copy()}, times,
                               dataset_attrs("title", "action"))

    others = iter([replace(sc, beam=replace(sc.beam, L=sc.beam.L * (1 + k * 1e-9)))
                   for k in range(1, repeats + 1)])
    new_scene = outside_kernel(harness.timed(lambda: sb.simulate(next(others), **setting),
                                             repeats))
    parts = dict(dataset=harness.timed(dataset, repeats).best)
    return dict(parts, kernel=kernel, whole=whole, outside=outside, new_scene=new_scene,
                rest=outside - sum(parts.values()))


def measured_step(sc, setting, repeats=REPEATS):
    """One step's cost (s): the kernel's clock per step of ``simulate(sc, **setting)``, best of
    ``repeats``."""
    return harness.timed(lambda: sb.simulate(sc, **setting), repeats,
                         clock=harness.step_time).best


def step_bounds(sc, setting, flops, scalar_rate, repeats=REPEATS):
    """One step's measured cost (s, the kernel's clock per step, best of ``repeats``) against
    ``flops`` at ``scalar_rate`` (flop/s) and at that rate on every lane of a vector register
    (the same instructions issue at the same rate on full registers on AVX2 and AVX-512
    machines; lanes work, issue 13 item 1, keeps the arithmetic and its order, so no FMA)."""
    step = measured_step(sc, setting, repeats)
    lanes = harness.vector_lanes()
    scalar_bound = flops / scalar_rate
    return dict(step=step, flops=flops, lanes=lanes, scalar_bound=scalar_bound,
                vector_bound=scalar_bound / lanes, scalar_ratio=step / scalar_bound,
                vector_ratio=step * lanes / scalar_bound)


def time_sweepbeam(report, ref):
    report.line(f"sweepbeam: the whole `simulate()` call, warm, best of {ROUNDS} rounds of "
                f"{5 * REPEATS} calls over the settings (rounds, so that a burst of the host's "
                f"noise does not land on one setting's whole sample).")
    # Rounds over all the settings, each setting's best of all: a burst of the host's noise
    # (tens of ms) would otherwise land on one setting's whole sample of sub-millisecond calls.
    best = {}
    for _ in range(ROUNDS):
        for k, setting in enumerate(SWEEPBEAM_SETTINGS):
            seconds, _, overhead, ds = whole_calls(scene(), setting, 5 * REPEATS)
            old = best.get(k, (np.inf, np.inf, None))
            best[k] = (min(old[0], seconds), min(old[1], overhead), ds)
    table = report.table(["setting", "whole call (ms)", "max error (m)",
                          "outside the kernel (ms)"], widths=[44])
    rows = []
    for k, setting in enumerate(SWEEPBEAM_SETTINGS):
        seconds, overhead, ds = best[k]
        err = harness.history_error(ds.time.values, ds.u2_probe.values, ref)
        rows.append((setting, seconds, err, overhead))
        table.row(label(setting), f"{seconds * 1e3:.3f}", f"{err:.1e}", f"{overhead * 1e3:.3f}")
    return rows


def print_split(report, setting):
    split = overhead_split(scene(), setting, repeats=5 * REPEATS)
    report.line(f"Where the whole `simulate` call of {label(setting)} goes (best of "
                f"{5 * REPEATS} each):")
    table = report.table(["part", "ms"])
    for part in ("dataset", "rest", "kernel", "whole"):
        table.row(part, f"{split[part] * 1e3:.3f}")
    report.line(f"Outside the kernel {split['outside'] * 1e3:.3f} ms (target <= 0.1 ms); for a "
                f"scene not seen before {split['new_scene'] * 1e3:.3f} ms.")


def print_bounds(report, setting):
    sc = scene()
    counted = machine_limits.counted_rk4_step(sc, setting.get("modes"), axial="condensed")
    if counted is None:
        report.line("Step bounds: no cached condensed loop or no objdump; skipped.")
        return None
    flops, counts = counted
    scalar_rate, _ = harness.scalar_rates()
    b = step_bounds(sc, setting, flops, scalar_rate)
    report.line(f"The {label(setting)} RK4 step against the arithmetic bounds: "
                f"{flops} flops in the compiled loop, four derivatives "
                f"({', '.join(f'{k} {v}' for k, v in counts.items())}); measured step "
                f"{b['step'] * 1e9:.0f} ns; scalar bound {b['scalar_bound'] * 1e9:.0f} ns at "
                f"{scalar_rate / 1e9:.2f} Gflop/s ({b['scalar_ratio']:.2f}x); vector bound "
                f"{b['vector_bound'] * 1e9:.0f} ns on {b['lanes']} lanes "
                f"({b['vector_ratio']:.1f}x).")
    return b["step"]


def print_exponential_step(report, setting, rk4_step):
    """The exponential RK4 step's cost against RK4's (the same four derivatives, and 13 small
    matrix products on the lateral block; LLVM keeps or unrolls its stage loop as it does
    RK4's, so its flops are not counted apart)."""
    step = measured_step(scene(), setting)
    ratio = f" ({step / rk4_step:.2f}x RK4's)" if rk4_step else ""
    report.line(f"The {label(setting)} exponential RK4 step: {step * 1e9:.0f} ns{ratio}.")


def time_scipy(report, ref):
    report.line("SciPy `solve_ivp`: the whole `solve_scene()` call, analytic Jacobian, best of 2.")
    table = report.table(["solver", "rtol", "whole call (s)", "max error (m)"])
    rows = []
    for method, rtol in SCIPY_SETTINGS:
        run = harness.time_baseline(scene(), method=method, rtol=rtol)
        err = harness.run_error(run.result, ref)
        rows.append(((method, rtol), run.best, err))
        table.row(method, f"{rtol:.0e}", f"{run.best:.3f}", f"{err:.1e}")
    return rows


def sweep_config(side, setting=SWEEP_SETTINGS["RK4 in lanes"]):
    """The sweep of side x side scenes around example 1 (Omega_s 5.5-6.5, T_s 14-16 s;
    condensed, specialized, ``setting``: integrator and dt); sweeps/bench_lanes.py times it
    too."""
    return dict(support="cantilever", formulations=["proposed"], t_end=T_END,
                axial="condensed", specialize=True, **setting,
                grid=dict(omega_s=dict(start=5.5, stop=6.5, num=side),
                          T_s=dict(start=14.0, stop=16.0, num=side), L=10.0))


def time_sweeps(report):
    report.line(f"A whole sweep of {SWEEP_SIDE} x {SWEEP_SIDE} scenes around example 1 "
                f"(condensed, specialized), after a warm sweep of {harness.WARM_SCENES} of them; "
                f"time per scene including the local cluster's start.")
    table = report.table(["scheme", "workers", "scenes", "whole sweep (s)", "ms a scene", "ok"],
                         widths=[16])
    per_scene = {}
    for name, setting in SWEEP_SETTINGS.items():
        for workers in (1, 2):
            run = harness.time_sweep(sweep_config(SWEEP_SIDE, setting), workers=workers)
            per_scene[name, workers] = run.per_scene
            table.row(f"{name} ({label(setting)})", workers, run.scenes, f"{run.seconds:.2f}",
                      f"{run.per_scene * 1e3:.3f}", run.ok)
    return per_scene


def fastest(rows):
    ok = [r for r in rows if r[2] <= TARGET]
    return min(ok, key=lambda r: r[1]) if ok else None


def summary(report, ours, scipy, diffrax, per_scene):
    best_ours, best_scipy = fastest(ours), fastest(scipy)
    report.line(f"At max error <= {TARGET:g} m, example 1, t_end {T_END:g} s, one core each:")
    if best_ours is None or best_scipy is None:
        report.line("- a side did not reach the target")
        return
    report.line(f"- sweepbeam `simulate`, {label(best_ours[0])}: {best_ours[1] * 1e3:.3f} ms "
                f"(error {best_ours[2]:.1e} m; {best_ours[3] * 1e3:.3f} ms outside the kernel)")
    report.line(f"- SciPy {best_scipy[0][0]} at rtol {best_scipy[0][1]:.0e}: "
                f"{best_scipy[1]:.3f} s (error {best_scipy[2]:.1e} m)")
    report.line(f"- whole simulate call against SciPy's best: "
                f"**{best_scipy[1] / best_ours[1]:.0f}x** (target >= 1000x)")
    for name in SWEEP_SETTINGS:
        one, two = per_scene[name, 1], per_scene[name, 2]
        report.line(f"- sweep, {name}, 1 worker: {one * 1e3:.3f} ms a scene, "
                    f"**{best_scipy[1] / one:.0f}x** SciPy's best (target >= 1000x, stretch "
                    f"3000x); 2 workers: {two * 1e3:.3f} ms a scene ({one / two:.2f}x one "
                    f"worker)")
    per_scene_1 = min(per_scene[name, 1] for name in SWEEP_SETTINGS)
    best_peer = fastest(diffrax)
    if best_peer is not None:
        report.line(f"- diffrax {best_peer[0][0]} at rtol {best_peer[0][1]:.0e}: "
                    f"{best_peer[1] * 1e3:.1f} ms a scene (error {best_peer[2]:.1e} m): "
                    f"sweepbeam's sweep is {best_peer[1] / per_scene_1:.0f}x faster per scene")
    elif diffrax:
        report.line("- diffrax: no setting reached the target")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--no-jax", action="store_true", help="skip the JAX + diffrax peer")
    harness.add_docs_flag(parser)
    args = parser.parse_args(argv)
    report = harness.Report("whole_calls", "Whole calls and whole sweeps against SciPy "
                            "(example 1, one core against one core)", script=__file__,
                            argv=argv)
    print(f"reference: example 1, t_end {T_END} s, RK4 step-converged to 1e-7 m ...", flush=True)
    ref, _ = step_converged(scene())
    report.line(f"Example 1 of the paper (proposed formulation, paper modes), t_end {T_END:g} s; "
                f"every error is the max |u2 - u2_ref| of the probe against RK4 step-converged "
                f"to 1e-7 m (sweepbeam.reference.step_converged).")
    ours = time_sweepbeam(report, ref)
    print_split(report, SPLIT_SETTING)
    print_exponential_step(report, SPLIT_SETTING, print_bounds(report, dict(CONDENSED, dt=0.02)))
    scipy = time_scipy(report, ref)
    diffrax = [] if args.no_jax else time_diffrax(report, ref)
    per_scene = time_sweeps(report)
    summary(report, ours, scipy, diffrax, per_scene)
    report.write(args.write_docs)


def time_diffrax(report, ref):
    """Tsit5 and Kvaerno5 on the same modal model, one scene and vmapped batches."""
    libs = peers.load()
    if libs is None:
        report.line("JAX + diffrax not installed (`pip install -e '.[peers]'`): peer skipped.")
        return []
    report.line("JAX + diffrax: one scene (compiled, warm) and vmapped batches.")
    table = report.table(["solver", "rtol", "one scene (s)", "vmapped batch", "ms a scene",
                          "max error (m)"])
    rows = []
    times = ref.time.values
    for name, rtol, batch in DIFFRAX_SETTINGS:
        out = peers.run(libs, scene(), times, name, rtol, batch)
        err = harness.history_error(times, out["u2"], ref)
        err_batched = harness.history_error(times, out["u2_batched"], ref)
        rows.append(((name, rtol), out["batched"], max(err, err_batched)))
        table.row(name, f"{rtol:.0e}", f"{out['one']:.3f}", f"x{batch}",
                  f"{out['batched'] * 1e3:.2f}", f"{err:.1e}")
    return rows


if __name__ == "__main__":
    main()
