"""Speed against accuracy on the paper's two examples: the work-precision chart.

For each example (proposed formulation), every method's probe history is compared with the
step-converged reference of the paper's model (sweepbeam.reference): the maximum |u2 - u2_ref|
over the 20 s run and the error of the peak deflection, against the wall time per scene.

- SciPy solve_ivp (RK45, DOP853, LSODA, Radau, BDF; analytic Jacobian for the implicit ones) over
  rtol 1e-2, 3e-3 (not LSODA), 1e-3 ... 1e-10, time = the solve_ivp call (solver against
  solver: sweeps/bench_whole_calls.py times the whole calls of both);
- sweepbeam RK4 and Newmark over dt, time = the compiled loop's own clock per scene;
- cheaper models: the axial modes condensed quasi-statically (RK4, Newmark, and the exponential
  RK4, which takes steps past RK4's stability limit) and fewer modes;
- the same runs with kernels compiled for the mode counts ("specialized": the same results to
  the last bit, faster steps; the one-time compilation is not in the time per scene, and
  machine_limits prints it);
- JAX + diffrax (when installed: ``pip install -e '.[peers]'``; sweeps/peers.py): Tsit5 and
  Kvaerno5 over rtol, time = one jitted solve (compiled, warm), and the same in vmapped batches
  of scenes (time per scene); without jax the peer is skipped with a message.

Timing and errors are sweeps/_harness.py's.  Writes <out>/speed_accuracy.nc (one row per run)
and <out>/speed_accuracy.png, prints the reference convergence tables, the work-precision table
and the machine-limit figures.  <out> is docs/ with --write-docs (which also replaces the
section speed_accuracy of docs/benchmarks.md), else scratch/speed_accuracy/: a trial run leaves
the published chart alone.

    python sweeps/speed_accuracy.py                 # everything (run time: docs/speed.md)
    python sweeps/speed_accuracy.py --quick         # rtol 1e-3, 1e-6, 1e-9 and fewer steps
    python sweeps/speed_accuracy.py --no-jax        # without the diffrax peer
    python sweeps/speed_accuracy.py --write-docs    # docs/speed_accuracy.*, docs/benchmarks.md
"""
import argparse
import os

import numpy as np
import xarray as xr

from sweepbeam import paper_example, simulate
from sweepbeam.baseline import SOLVERS
from sweepbeam.netcdf import write_netcdf
from sweepbeam.reference import format_rows, max_change, mode_convergence, reference_solution

import _harness as harness
import machine_limits
import peers

TARGET_ERROR = 1e-4  # m, the accuracy at which the speed target is quoted
RTOLS = [10.0**-k for k in range(3, 11)]
# And looser: Radau at rtol 1e-2 and 3e-3 also meets 1e-4 m on example 1, and is fastest there
# (sweeps/bench_whole_calls.py).  Not for LSODA, whose run at rtol 1e-2 on example 1 had not
# ended after 10 min.
LOOSE_RTOLS = [1e-2, 3e-3]
NO_LOOSE_RTOLS = ("LSODA",)
QUICK_RTOLS = [1e-3, 1e-6, 1e-9]
# Steps (s) that divide the 10 ms output interval or are multiples of it, so every run's samples
# sit on the reference's.  Dynamic RK4 is held by the axial modes (1.2 ms on example 1).
RK4_STRIDES = [9, 10, 12, 17, 24, 34]
NEWMARK_STEPS = [0.02, 0.01, 0.005, 0.0025, 0.00125, 0.000625]
# Condensed RK4 is held by the third bending mode (~67 rad/s on example 1: 42 ms).
CONDENSED_RK4_STEPS = [0.04, 0.02, 0.01, 0.005, 0.0025, 0.00125]
# The exponential RK4 is not (docs/model.md, "Exponential RK4"): steps past RK4's limit.
EXPONENTIAL_STEPS = [0.2, 0.1, 0.05, 0.02, 0.01, 0.005]
FEWER_MODES = {"cantilever": [(1, 1, 1, 1), (1, 2, 1, 2), (2, 2, 2, 2)],
               "pinned": [(1, 1, 2, 1), (1, 2, 2, 2), (2, 2, 3, 2)]}
SPECIALIZED = ("sweepbeam RK4", "sweepbeam RK4, axial condensed",
               "sweepbeam Newmark, axial condensed", "sweepbeam exponential RK4, axial condensed")
# Best of a few runs, to see past the machine's noise (on this 2-core VM the same loop runs at
# one of two speeds from one moment to the next).  sweepbeam runs take milliseconds; SciPy runs
# are repeated too while they are short (under SCIPY_REPEAT_BUDGET s in all).
REPEATS = 7
SCIPY_REPEATS = 3
SCIPY_REPEAT_BUDGET = 2.0
# diffrax: rtols, and scenes per vmapped batch.  The explicit Tsit5 is held by the axial modes'
# stability at any rtol (its cost hardly moves with it); the implicit Kvaerno5 costs more in
# a vmapped batch than alone (issue 13), so its batches are small.
# Tsit5 at rtol 1e-3 drifts unstable and runs out of steps (sweeps/peers.py), which costs minutes
# in a batch; Kvaerno5 at 1e-7 takes a minute a scene.
DIFFRAX_RTOLS = {"Tsit5": [1e-4, 1e-5, 1e-7], "Kvaerno5": [1e-3, 1e-4, 1e-6]}
QUICK_DIFFRAX_RTOLS = [1e-3, 1e-6]
DIFFRAX_BATCH = {"Tsit5": 64, "Kvaerno5": 4}
QUICK_DIFFRAX_BATCH = {"Tsit5": 8, "Kvaerno5": 2}


def errors(ds, ref):
    """(max |u2 - u2_ref|, |peak - peak_ref|) in m on the run's samples; inf if it diverged."""
    if harness.failed(ds):
        return np.inf, np.inf
    return history_errors(ds.time.values, ds.u2_probe.values, ref)


def history_errors(times, u2, ref):
    """:func:`errors` of a probe history u2 at ``times``."""
    return harness.history_error(times, u2, ref), harness.peak_error(u2, ref)


def sweepbeam_run(scene, **kwargs):
    """Best per-scene kernel time of REPEATS runs (one if it diverges), and the dataset."""
    runs = harness.timed(lambda: simulate(scene, "proposed", **kwargs), REPEATS,
                         clock=harness.kernel_time, until=harness.failed)
    return runs.best, runs.result


def scipy_run(scene, solver, rtol):
    """Best solve_ivp time of up to SCIPY_REPEATS runs (while they stay short), and the
    dataset."""
    runs = harness.time_baseline(scene, method=solver, rtol=rtol, repeats=SCIPY_REPEATS,
                                 budget=SCIPY_REPEAT_BUDGET, clock=harness.solver_time)
    return runs.best, runs.result


def sweepbeam_plan(support, quick):
    """(method label, parameter name, parameter value, simulate kwargs) of every sweepbeam run."""
    pick = (lambda xs: xs[::2]) if quick else (lambda xs: xs)
    plan = [("sweepbeam RK4", "dt", 0.01 / s, dict(dt=0.01 / s, output_interval=0.01))
            for s in pick(RK4_STRIDES)]
    plan += [("sweepbeam Newmark", "dt", dt, dict(integrator="newmark", dt=dt))
             for dt in pick(NEWMARK_STEPS)]
    plan += [("sweepbeam RK4, axial condensed", "dt", dt, dict(dt=dt, axial="condensed"))
             for dt in pick(CONDENSED_RK4_STEPS)]
    plan += [("sweepbeam Newmark, axial condensed", "dt", dt,
              dict(integrator="newmark", dt=dt, axial="condensed")) for dt in pick(NEWMARK_STEPS)]
    plan += [("sweepbeam exponential RK4, axial condensed", "dt", dt,
              dict(integrator="etdrk4", dt=dt, axial="condensed"))
             for dt in pick(EXPONENTIAL_STEPS)]
    for modes in FEWER_MODES[support]:
        plan += [(f"sweepbeam RK4, condensed, modes {modes}", "dt", dt,
                  dict(dt=dt, axial="condensed", modes=modes)) for dt in (0.02, 0.01)]
    specialized = [(f"{label}, specialized", name, value, dict(kwargs, specialize=True))
                   for label, name, value, kwargs in plan if label in SPECIALIZED]
    return plan + specialized


def run_example(example, rtols, solvers, quick):
    scene = paper_example(example)
    ref, rows = reference_solution(example)
    print(f"\n== example {example}: {scene.support}, L = {scene.beam.L} m; reference: RK4, "
          f"paper modes, step halved until the history moves < 1e-7 m")
    print(format_rows(rows))
    records = []
    for label, pname, value, kwargs in sweepbeam_plan(scene.support, quick):
        seconds, ds = sweepbeam_run(scene, **kwargs)
        records.append((example, label, pname, value, seconds, *errors(ds, ref),
                        ds.attrs["status"], ds.attrs["steps"]))
        print(f"  {label:44s} dt={value:9.3e}  {seconds * 1e3:9.2f} ms  "
              f"max err {records[-1][5]:9.2e}  {ds.attrs['status']}", flush=True)
    for solver in solvers:
        loose = [] if quick or solver in NO_LOOSE_RTOLS else LOOSE_RTOLS
        for rtol in loose + rtols:
            seconds, ds = scipy_run(scene, solver, rtol)
            records.append((example, f"SciPy {solver}", "rtol", rtol, seconds,
                            *errors(ds, ref), ds.attrs["status"], ds.attrs["nfev"]))
            print(f"  {'SciPy ' + solver:44s} rtol={rtol:7.0e}  {seconds:9.3f} s   "
                  f"max err {records[-1][5]:9.2e}  nfev {ds.attrs['nfev']}", flush=True)
    return records


def diffrax_runs(example, ref, rtols, batch):
    """Records of the diffrax peer on ``example`` against ``ref``: each solver of sweeps/peers.py
    at each of ``rtols``, one scene ("diffrax <solver>") and vmapped batches of ``batch`` scenes
    ("diffrax <solver>, vmapped xN", time per scene; ``rtols`` and ``batch`` a list and an int,
    or dicts by solver); [] without jax."""
    libs = peers.load()
    if libs is None:
        return []
    scene = paper_example(example)
    times = ref.time.values
    records = []
    for name in peers.SOLVERS:
        size = batch[name] if isinstance(batch, dict) else batch
        for rtol in (rtols[name] if isinstance(rtols, dict) else rtols):
            out = peers.run(libs, scene, times, name, rtol, size)
            runs = [(f"diffrax {name}", out["one"], out["u2"])]
            if out["batched"] is not None:
                runs.append((f"diffrax {name}, vmapped x{size}", out["batched"],
                             out["u2_batched"]))
            for label, seconds, u2 in runs:
                errs = history_errors(times, u2, ref)
                records.append((example, label, "rtol", rtol, seconds, *errs,
                                "ok" if np.isfinite(errs[0]) else "diverged", out["steps"]))
                print(f"  {label:44s} rtol={rtol:7.0e}  {seconds:9.3f} s   "
                      f"max err {errs[0]:9.2e}  steps {out['steps']}", flush=True)
    return records


def as_dataset(records, limits):
    cols = list(zip(*records))
    ds = xr.Dataset(
        {
            "example": ("run", np.array(cols[0], np.int32), {"long_name": "paper example"}),
            "method": ("run", np.array(cols[1], dtype=str), {"long_name": "method (curve)"}),
            "parameter_name": ("run", np.array(cols[2], dtype=str)),
            "parameter": ("run", np.array(cols[3], float),
                          {"long_name": "step dt (s) or solve_ivp rtol"}),
            "time_per_scene": ("run", np.array(cols[4], float),
                               {"units": "s", "long_name": "wall time per scene"}),
            "max_error": ("run", np.array(cols[5], float), {
                "units": "m", "long_name": "max |u2 - u2_ref| of the probe over the run"}),
            "peak_error": ("run", np.array(cols[6], float), {
                "units": "m", "long_name": "|peak u2 - peak u2_ref| (peak = largest |u2|)"}),
            "status": ("run", np.array(cols[7], dtype=str)),
            "work": ("run", np.array(cols[8], np.int64),
                     {"long_name": "steps (sweepbeam, diffrax) or RHS evaluations (SciPy)"}),
        },
        attrs={"title": "sweepbeam speed-accuracy benchmark, paper examples 1 and 2",
               "reference": "RK4, proposed, paper modes, step-converged to 1e-7 m",
               **{k: float(v) for k, v in limits.items()}},
    )
    return ds


def fastest_within(ds, example, method=None, prefix=None, target=TARGET_ERROR):
    """The fastest run of one method (or of all methods starting with prefix) that reaches
    max_error <= target; None if none does."""
    chosen = ds.method == method if prefix is None else ds.method.str.startswith(prefix)
    sel = ds.where((ds.example == example) & chosen & (ds.max_error <= target), drop=True)
    if sel.sizes["run"] == 0:
        return None
    return sel.isel(run=int(np.argmin(sel.time_per_scene.values)))


def table(report, ds):
    """The work-precision table: each method's fastest run within TARGET_ERROR."""
    rows = report.table(["example", "method", f"fastest <= {TARGET_ERROR:g} m (s)", "setting",
                         "max err (m)", "best max err (m)"], widths=[7, 44, 18, 12, 11, 12])
    for example in np.unique(ds.example.values):
        for method in dict.fromkeys(ds.method.values[ds.example.values == example]):
            best = fastest_within(ds, example, method)
            runs = ds.where((ds.example == example) & (ds.method == method), drop=True)
            floor = f"{float(runs.max_error.min()):.2e}"
            if best is None:
                rows.row(example, method, "not reached", "", "", floor)
            else:
                rows.row(example, method, f"{float(best.time_per_scene):.4f}",
                         f"{str(best.parameter_name.values)}={float(best.parameter):.1e}",
                         f"{float(best.max_error):.2e}", floor)


def speedup_line(ds, example=1):
    fast = fastest_within(ds, example, prefix="sweepbeam")
    slow = fastest_within(ds, example, prefix="SciPy")
    if fast is None or slow is None:
        return f"example {example}: no pair of runs reaches {TARGET_ERROR} m on both sides"
    ratio = float(slow.time_per_scene) / float(fast.time_per_scene)
    return (f"example {example} at max error <= {TARGET_ERROR:g} m: fastest sweepbeam "
            f"{fast.method.values} ({float(fast.time_per_scene) * 1e3:.2f} ms) vs fastest SciPy "
            f"{slow.method.values} rtol {float(slow.parameter):.0e} "
            f"({float(slow.time_per_scene):.3f} s): {ratio:.0f}x (target >= 1000x)")


def head_to_head(ds, example=1, rounds=5):
    """The speed target's pair (fastest sweepbeam and fastest SciPy run at <= TARGET_ERROR)
    timed again in alternation, round after round, so that both see the same state of the
    machine: (per-round ratios, best sweepbeam time, best SciPy time), or None."""
    fast = fastest_within(ds, example, prefix="sweepbeam")
    slow = fastest_within(ds, example, prefix="SciPy")
    if fast is None or slow is None:
        return None
    scene = paper_example(example)
    kwargs = next(kw for label, _, value, kw in sweepbeam_plan(scene.support, quick=False)
                  if label == str(fast.method.values) and value == float(fast.parameter))
    solver, rtol = str(slow.method.values).split()[1], float(slow.parameter)
    ratios, fast_times, slow_times = [], [], []
    for _ in range(rounds):
        fast_times.append(sweepbeam_run(scene, **kwargs)[0])
        slow_times.append(harness.time_baseline(scene, method=solver, rtol=rtol, repeats=1,
                                                clock=harness.solver_time).best)
        ratios.append(slow_times[-1] / fast_times[-1])
    return ratios, min(fast_times), min(slow_times)


def record_pair(ds, example, result):
    ratios, fast, slow = result
    ds.attrs.update({f"head_to_head_example_{example}_median_ratio": float(np.median(ratios)),
                     f"head_to_head_example_{example}_best_ratio": slow / fast,
                     f"head_to_head_example_{example}_rounds": len(ratios)})


def head_to_head_line(example, result):
    ratios, fast, slow = result
    return (f"example {example}, the same pair timed in {len(ratios)} alternating rounds: "
            f"ratio per round {', '.join(f'{r:.0f}x' for r in ratios)}; median "
            f"{np.median(ratios):.0f}x; best against best {slow / fast:.0f}x "
            f"({fast * 1e3:.3f} ms vs {slow:.3f} s)")


def chart(ds, path, truncation):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    examples = np.unique(ds.example.values)
    fig, axes = plt.subplots(len(examples), 2, figsize=(16, 5.2 * len(examples)), squeeze=False)
    methods = list(dict.fromkeys(ds.method.values))
    # sweepbeam and SciPy share one palette in the order they ran; the diffrax peer gets a dark
    # colour a solver (never one of the 18 others), its vmapped batches hollow triangles.
    palette = list(plt.get_cmap("tab10").colors) + list(plt.get_cmap("Dark2").colors)
    peer_colors = {"Tsit5": "black", "Kvaerno5": "saddlebrown"}
    others = [m for m in methods if not m.startswith("diffrax")]
    color_of = {m: palette[i % len(palette)] for i, m in enumerate(others)}
    color_of.update({m: peer_colors.get(m.split()[1].rstrip(","), "dimgrey")
                     for m in methods if m.startswith("diffrax")})
    colors = [color_of[m] for m in methods]
    for row, example in enumerate(examples):
        for col, (var, title) in enumerate((("max_error", "max |u2 - u2_ref| over the run"),
                                            ("peak_error", "error of the peak deflection"))):
            ax = axes[row, col]
            for color, method in zip(colors, methods):
                runs = ds.where((ds.example == example) & (ds.method == method), drop=True)
                ok = np.isfinite(runs[var].values) & (runs[var].values > 0)
                if not ok.any():
                    continue
                order = np.argsort(runs.time_per_scene.values[ok])
                style = ("o-" if method.startswith("sweepbeam") else
                         "^:" if method.startswith("diffrax") else "s--")
                hollow = method.startswith("diffrax") and "vmapped" in method
                ax.loglog(runs.time_per_scene.values[ok][order],
                          np.maximum(runs[var].values[ok][order], 1e-15), style, color=color,
                          label=method, ms=5 if hollow else 4, lw=1.2,
                          mfc="white" if hollow else color)
            ax.axhline(TARGET_ERROR, color="k", lw=0.8, ls=":")
            if example in truncation:
                ax.axhline(truncation[example], color="grey", lw=0.8, ls="-.")
                ax.text(0.01, truncation[example] * 1.3, "mode truncation of the paper's modes",
                        fontsize=7, color="grey", transform=ax.get_yaxis_transform())
            ax.set_xlabel("wall time per scene (s)")
            ax.set_ylabel(f"{var.replace('_', ' ')} (m)")
            ax.set_title(f"example {example}: {title}", fontsize=10)
            ax.grid(True, which="both", alpha=0.25)
    for row in range(len(examples)):
        # Outside the axes: inside, the legend of ~20 curves hides the slow (SciPy, diffrax) end.
        axes[row, 1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), ncol=1)
    fig.suptitle("sweepbeam vs SciPy solve_ivp and diffrax: error against the converged reference "
                 "(proposed formulation, paper modes unless noted)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer rtols and steps")
    parser.add_argument("--examples", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--solvers", nargs="+", default=list(SOLVERS), choices=SOLVERS)
    parser.add_argument("--out", help="folder for speed_accuracy.nc and .png (default: docs/ "
                        "with --write-docs, else scratch/speed_accuracy/)")
    parser.add_argument("--no-limits", action="store_true",
                        help="skip the machine-limit figures (scalar rate, first scene, memory)")
    parser.add_argument("--no-jax", action="store_true", help="skip the JAX + diffrax peer")
    parser.add_argument("--no-modes", action="store_true",
                        help="skip the mode-convergence table")
    parser.add_argument("--replot", metavar="NC", help="redraw the chart and table of a "
                        "speed_accuracy.nc instead of running anything")
    parser.add_argument("--pair", metavar="NC", help="only time the speed target's pair of a "
                        "speed_accuracy.nc again, in alternating rounds, and record it there")
    harness.add_docs_flag(parser)
    args = parser.parse_args(argv)
    if args.write_docs and (args.replot or args.pair):
        parser.error("--write-docs takes a measuring run: a file's old figures carry no commit "
                     "or machine of their own")
    report = harness.Report("speed_accuracy", "Speed against accuracy: the work-precision "
                            "chart of the paper's examples", script=__file__, argv=argv)
    if args.pair:
        ds = xr.load_dataset(args.pair)
        for example in args.examples:
            result = head_to_head(ds, example)
            if result is not None:
                record_pair(ds, example, result)
                print(head_to_head_line(example, result))
        write_netcdf(ds, args.pair)
        return
    if args.replot:
        ds = xr.load_dataset(args.replot)
        truncation = {int(k.rsplit("_", 1)[1]): float(v) for k, v in ds.attrs.items()
                      if k.startswith("mode_truncation_example_")}
        chart(ds, os.path.splitext(args.replot)[0] + ".png", truncation)
        table(report, ds)
        for example in np.unique(ds.example.values):
            print(speedup_line(ds, example))
        return
    out = args.out or os.path.join(harness.ROOT, "docs" if args.write_docs else
                                   os.path.join("scratch", "speed_accuracy"))
    rtols = QUICK_RTOLS if args.quick else RTOLS
    records, truncation = [], {}
    for example in args.examples:
        if not args.no_modes:
            rows = mode_convergence(example)
            print(f"\n== example {example}: mode convergence (proposed, RK4 at its default step; "
                  f"change = against the previous row)")
            print(format_rows(rows))
            paper = reference_solution(example)[0].u2_probe.values
            richest = simulate(paper_example(example), "proposed", modes=rows[-1].modes)
            truncation[example] = max_change(paper, richest.u2_probe.values)
            print(f"paper modes against {rows[-1].modes}: {truncation[example]:.2e} m")
        records += run_example(example, rtols, args.solvers, args.quick)
        if not args.no_jax:
            records += diffrax_runs(example, reference_solution(example)[0],
                                    QUICK_DIFFRAX_RTOLS if args.quick else DIFFRAX_RTOLS,
                                    QUICK_DIFFRAX_BATCH if args.quick else DIFFRAX_BATCH)
    limits = {}
    limit_lines = []
    if not args.no_limits:
        limit_lines, limits = machine_limits.report()
    ds = as_dataset(records, limits)
    pairs = {}
    for example in args.examples:
        result = head_to_head(ds, example)
        if result is not None:
            pairs[example] = result
            record_pair(ds, example, result)
    ds.attrs.update({f"mode_truncation_example_{k}": v for k, v in truncation.items()})
    os.makedirs(out, exist_ok=True)
    write_netcdf(ds, os.path.join(out, "speed_accuracy.nc"))
    chart(ds, os.path.join(out, "speed_accuracy.png"), truncation)
    print(f"-> {os.path.join(out, 'speed_accuracy.nc')}, speed_accuracy.png")
    report.line("Each method's fastest run (time per scene: the compiled loop's clock for "
                "sweepbeam, the solve_ivp call for SciPy, one jitted solve for diffrax) whose "
                "max |u2 - u2_ref| over the 20 s run is within the target, against the "
                "step-converged reference; 'best max err' is the smallest error the method "
                f"reached.  Chart and data: {harness.shown(out)}/speed_accuracy.png, .nc.")
    table(report, ds)
    for example in args.examples:
        report.line(f"- {speedup_line(ds, example)}")
        if example in pairs:
            report.line(f"- {head_to_head_line(example, pairs[example])}")
        if example in truncation:
            report.line(f"- example {example}: the paper's modes against the richest set of the "
                        f"mode-convergence table differ by {truncation[example]:.2e} m (the "
                        f"truncation no step removes)")
    for line in limit_lines:
        report.line(f"- {line}")
    report.write(args.write_docs)


if __name__ == "__main__":
    main()
