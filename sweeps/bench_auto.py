"""formulation="auto" against the truth (the exact beam, converged): actual error against its
estimate and the tolerance, and its cost against today's fixed default and against the oracle;
and the calibration of auto's strain-model estimate.

The grids are sweeps/_auto_grids.py's, disjoint in every value but the spin from t = 0 (which
both must hold) and the supports; no random draw, so no seed: the grids are the whole record.

- **validation**: both supports' spin-ups of the paper's beam (Omega_s 0.5, 4, 12 rad/s, T_s 0,
  12, 30 s, L 4, 9, 16 m: 54 scenes) and every addition a scene may carry (a hub, a tip body,
  damping, flapwise bending, a slew, a ripple, a table, a base acceleration: 60 scenes).
  Nothing of auto is fitted on it.
- **calibration** (``--calibration``): the same kinds on other values (24 + 60 scenes); the
  strain-model coefficients of sweepbeam/auto/strain_calibration.json are this mode's fit
  (``--write`` writes them).

- truth: formulation="exact", converged in its step by its own check: from its default mesh and
  step (16 elements; 32 where the beam swings beyond half its length; 32 and an eighth of the
  step for a load that starts abruptly: a spin from t = 0, a base acceleration, whose axial
  waves ring), the step is halved until the run's step error (Richardson: its distance from
  the run at twice its step, over 3, generalized-alpha being second order) is within
  TRUTH_STEP_ERROR.  The defaults are within ~5e-5 of a 4x finer mesh and step on the paper's
  spin-ups (docs/exact.md), but 2e-2 to 0.7 off on pinned beams driven by a ripple, a slew or a
  table (measured: there the mesh is converged and the step is not).  A scene whose truth
  is still outside TRUTH_STEP_ERROR at TRUTH_MAX_FRACTION of the step has no history
  converged that far (a spin from t = 0, whose axial waves ring at the highest frequencies;
  a pinned beam snapping between its buckled wells: the peak converges, the history less):
  the validation counts it apart (within the tolerance plus the truth's own error), and the
  calibration measures against it all the same (the truth's error then widens the fit: the
  safe side).  Kept in scratch/auto_truth/ between runs.  The column ``truth?`` is the
  defaults' distance from the truth, ``t.err`` the truth's own step error.
- auto: ``simulate(scene, formulation="auto", tolerance=...)`` from an empty decision cache;
  its cost is the chosen run's kernel time (the decision is printed apart);
- default: today's fixed default, ``simulate(scene, formulation="proposed")`` (the paper's
  modes, dynamic axial, RK4 at its default step);
- oracle: the cheapest of a candidate set (mode counts x steps with condensed RK4, mode counts
  with dynamic RK4 at its default step, then, if none of those meets the tolerance, the exact
  beam at a few meshes and steps) whose actual error meets the tolerance, found by running them.

Costs are kernel times (generic kernels, no compilation counted): noisy on a shared machine.
Errors are relative to the truth's peak (sweepbeam.auto.relative_error).

Calibration: each scene's strain-model error is the error against the truth of the cheapest
modal model at CALIBRATION_MODAL_TOLERANCE (auto's modal decision, the exact beam not allowed),
less that model's own modal estimate; the coefficients (all >= 0) of auto.strain_model_error
are the least-overestimating upper envelope of those errors (a linear programme).

    python sweeps/bench_auto.py                  # the 114 validation scenes
    python sweeps/bench_auto.py --quick          # every 7th of them
    python sweeps/bench_auto.py --example-1      # example 1 decided and run warm, 300 calls
    python sweeps/bench_auto.py --calibration    # the 84 calibration scenes, and the fit
    NUMBA_CACHE_DIR=$(mktemp -d) python sweeps/bench_auto.py --compile-cost
                                                 # auto.COMPILE_COST, SPECIALIZED_SAVING_PER_STEP

With --write-docs each mode replaces its own section of docs/benchmarks.md (auto-validation,
auto-example-1, auto-calibration, auto-compile-cost).
"""
import argparse
import ast
import hashlib
import os
import pathlib
import warnings

import numpy as np

from sweepbeam import (__version__, auto, exact, paper_example,
                       simulate)
import sweepbeam as sb
from sweepbeam.auto import _estimates
from sweepbeam.netcdf import write_netcdf

import _auto_grids as auto_grids
import _harness as harness

ORACLE_COUNTS = [(1, 2), (2, 2), (2, 3), (3, 3), (4, 3), (3, 4), (4, 5), (5, 6), (6, 7)]
ORACLE_STEPS = [0.04, 0.02, 0.01, 0.005, 0.0025]
# (elements, fraction of the default step) of the exact beam, cheapest first
ORACLE_EXACT = [(16, 1), (16, 2), (32, 2), (32, 4), (32, 8)]
OPTIMISM = 3.0
CALIBRATION_MODAL_TOLERANCE = 1e-3
# The truth of a load that starts abruptly: 32 elements at an eighth of the default step.
STEP_LOAD_TRUTH = (32, 8)
# The truth's step error (Richardson) it is halved to: a tenth of the validation's tolerance,
# so that the truth's own error moves a scene's actual error by at most 10 %.
TRUTH_STEP_ERROR = 1e-3
TRUTH_MAX_FRACTION = 32
# In the truths' keys: a truth made by another rule is not reused.
TRUTH_RULE = f"step converged to {TRUTH_STEP_ERROR:g}, at most 1/{TRUTH_MAX_FRACTION}"
# The truths are kept here between runs (the calibration's and the validation's scenes are the
# same on every run: sweeps/_auto_grids.py), keyed by the scene, the exact beam's kernels'
# digest (EXACT_KERNELS_DIGEST) and the rule (TRUTH_RULE).
TRUTHS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scratch", "auto_truth")


def scenes(grid, quick=False):
    """The Scenes of the "validation" or "calibration" grid (sweeps/_auto_grids.py)."""
    return [scene for _, scene in auto_grids.scenes(grid, quick)]


run_cost = harness.kernel_time


def exact_run(scene, elements, fraction):
    dt, stride = exact.step_and_stride(None, scene.beam, scene.support, exact.string_speed(scene))
    return simulate(scene, formulation="exact", elements=elements, dt=dt / fraction,
                    output_interval=dt * stride)


KERNELS = pathlib.Path(sb.kernels.__path__[0])


def _kernel_closure(module, seen=None):
    """The kernel source files ``module`` (a file name in kernels/) imports, itself included,
    transitively: what a run of its kernels depends on."""
    seen = set() if seen is None else seen
    if module in seen:
        return seen
    seen.add(module)
    tree = ast.parse(pathlib.Path(KERNELS, module).read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
            _kernel_closure(f"{node.module}.py", seen)
    return seen


# The truths are keyed on the exact beam's kernels only: another kernel's change (the
# elastica's, the modal loops') leaves them as they are.
EXACT_KERNELS_DIGEST = hashlib.sha256(b"".join(
    pathlib.Path(KERNELS, name).read_bytes()
    for name in sorted(_kernel_closure("exact_integrator.py")))).hexdigest()[:16]


def truth(scene):
    """(truth, the exact beam at its defaults), kept on disk between runs (TRUTHS); the truth's
    attrs ``truth_step_error`` holds its own step error (Richardson)."""
    key = hashlib.sha256(f"{scene!r} {EXACT_KERNELS_DIGEST} {TRUTH_RULE}".encode()).hexdigest()[:20]
    paths = [os.path.join(TRUTHS, f"{key}-{name}.nc") for name in ("truth", "default")]
    if all(os.path.exists(p) for p in paths):
        return tuple(sb.open_dataset(p).load() for p in paths)
    default = simulate(scene, formulation="exact")
    if auto.step_load_share(scene) > 0.5:
        elements, fraction = STEP_LOAD_TRUTH
    elif not auto._peak(default) / scene.beam.L <= auto.EXACT_LARGE_SWING:
        elements, fraction = auto.EXACT_LARGE_SWING_ELEMENTS, 1
    else:
        elements, fraction = exact.DEFAULT_ELEMENTS, 1
    if (elements, fraction) == (exact.DEFAULT_ELEMENTS, 1):
        coarse = default
    else:
        coarse = exact_run(scene, elements, fraction)
    while True:
        fine = exact_run(scene, elements, 2 * fraction)
        # second order: the coarse run is 4 times as far off, their difference 3 times the fine's
        step_error = harness.relative_error(coarse, fine, scene.beam.L) / 3
        fraction *= 2
        if step_error <= TRUTH_STEP_ERROR or fraction >= TRUTH_MAX_FRACTION:
            break
        coarse = fine
    fine.attrs["truth_step_error"] = step_error
    fine.attrs["truth_rule"] = f"{elements} elements, 1/{fraction} of the default step"
    os.makedirs(TRUTHS, exist_ok=True)
    for ds, path in zip((fine, default), paths):
        write_netcdf(ds, path)
    return fine, default


def converged(reference):
    """Whether a truth's history is converged in its step (TRUTH_STEP_ERROR)."""
    return reference.attrs["truth_step_error"] <= TRUTH_STEP_ERROR


def oracle(scene, reference, tolerance):
    """(label, kernel time) of the cheapest candidate within tolerance of the truth, or None."""
    # Candidates past RK4's stability limit warn (and are not chosen: they blow up); the brute
    # force means to try them.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return _oracle(scene, reference, tolerance)


def _oracle(scene, reference, tolerance):
    best = None

    def consider(ds, label):
        nonlocal best
        if harness.relative_error(ds, reference, scene.beam.L) > tolerance:
            return False
        if best is None or run_cost(ds) < best[1]:
            best = (label, run_cost(ds))
        return True

    for counts in ORACLE_COUNTS:
        modes = auto.mode_set(scene.support, *counts)
        for dt in ORACLE_STEPS:
            ds = simulate(scene, formulation="proposed", modes=modes, axial="condensed", dt=dt,
                          output_interval=dt * max(1, round(0.01 / dt)))
            if consider(ds, f"{','.join(map(str, modes))} cond dt={dt}"):
                break  # smaller steps of these modes only cost more
        if scene.spin.T_s == 0:  # a dynamic run costs 20-100x a condensed one: only here
            consider(simulate(scene, formulation="proposed", modes=modes),
                     f"{','.join(map(str, modes))} dyn")
    if best is None:
        for elements, fraction in ORACLE_EXACT:
            if consider(exact_run(scene, elements, fraction), f"exact {elements} dt/{fraction}"):
                break
    return best


def example_1_warm(report, repeats=20):
    """Example 1 (t_end 30 s) decided and run by auto, warm: the decision cached and the chosen
    model's specialized loop compiled (once, then on disk: its cost is printed); the Timing of
    ``repeats`` whole simulate calls."""
    scene = paper_example(1, t_end=30.0)
    first = harness.timed(lambda: simulate(scene, formulation="auto", specialize=True))
    report.line(f"Example 1: the first call (the decision, and the compilation if not on disk "
                f"yet) {first.best:.1f} s.")
    return harness.timed(lambda: simulate(scene, formulation="auto"), repeats)


def label(scene):
    kind = auto.calibration_basis(scene).replace("extrapolated: ", "")
    kind = "" if kind == "calibrated" else f" [{kind}]"
    return (f"{scene.support[:4]} W={scene.spin.omega_max:g} Ts={scene.spin.T_s:g} "
            f"L={scene.beam.L:g}{kind}")


def calibrate(report, quick, write=False):
    """The strain-model errors of the calibration grid and the coefficients they give; with
    ``write``, the coefficients replace sweepbeam/auto/strain_calibration.json."""
    from scipy.optimize import linprog

    rows = []
    table = report.table(["scene", "modal model", "error", "modal", "slope^2", "W2 ratio",
                          "truth?", "t.err"], widths=[30, 44, 8, 8, 8, 8, 8, 8])
    calibration_scenes = list(scenes("calibration", quick))
    # The modal decisions are made on the law alone (every kind's factor 1): the factors are what
    # this fit measures.
    _estimates.STRAIN_KIND_FACTORS = {kind: 1.0 for scene in calibration_scenes
                                      for kind in auto.scene_kinds(scene)}
    for scene in calibration_scenes:
        decision, main, _ = auto.decide(scene, CALIBRATION_MODAL_TOLERANCE, allow_exact=False)
        reference, default = truth(scene)
        error = harness.relative_error(main, reference, scene.beam.L)
        modal = auto.estimate(scene, main, decision, "").modal
        slope2, ratio = auto.strain_measures(scene, auto._peak(main))
        uncertainty = harness.relative_error(default, reference, scene.beam.L)
        rows.append((max(error - modal, 0.0), slope2, ratio, scene.support == "cantilever",
                     auto.scene_kinds(scene), scene.support))
        table.row(label(scene), decision.choice.name.replace("proposed ", ""), f"{error:.1e}",
                  f"{modal:.1e}", f"{slope2:.1e}", f"{ratio:.1e}", f"{uncertainty:.1e}",
                  f"{reference.attrs['truth_step_error']:.1e}")
    kinds = [row[4] for row in rows]
    supports = [row[5] for row in rows]
    err, s2, ratio, cantilever = (np.array(c, dtype=float) for c in zip(*(r[:4] for r in rows)))
    # The features of auto.strain_model_error: C1 s^2 and C3 ratio per support, C2 s^4, FLOOR.
    features = np.column_stack([s2 * cantilever, s2 * (1 - cantilever), s2**2,
                                ratio * cantilever, ratio * (1 - cantilever), np.ones_like(s2)])
    finite = np.isfinite(err) & np.isfinite(features).all(axis=1)
    # The law is fitted on the paper's scenes (no kind), each kind's factor on its own scenes.
    bare = finite & np.array([not k for k in kinds])
    all_err, all_features = err, features
    err, features = err[bare], features[bare]
    # Minimize the summed overestimate (relative to each error, floored at 1e-4 so that scenes
    # without a measurable strain error do not dominate) with the estimate above every error.
    weight = 1 / np.maximum(err, 1e-4)
    fit = linprog(features.T @ weight, A_ub=-features, b_ub=-err,
                  bounds=[(0, None)] * features.shape[1])
    c_cant, c_pin, c2, c3_cant, c3_pin, floor = fit.x
    estimate = features @ fit.x
    # Each kind's factor: the most its scenes' errors exceed the law (at least 1).
    law = all_features @ fit.x
    factors = {}
    for i in np.flatnonzero(finite):
        for kind in kinds[i]:
            factors[kind] = max(factors.get(kind, 1.0), float(all_err[i] / law[i]))
    ratios = report.table(["kind", "scenes", "factor", "worst scene's error"])
    for kind in sorted(factors):
        members = [i for i in np.flatnonzero(finite) if kind in kinds[i]]
        worst = max(members, key=lambda i: all_err[i] / law[i])
        ratios.row(kind, str(len(members)), f"{factors[kind]:.3g}",
                   f"{all_err[worst]:.1e} ({supports[worst]})")
    report.line(f"Strain-law fit on the {err.size} calibration scenes of the paper's kind: "
                f"STRAIN_SLOPE_COEFFICIENT = "
                f"{{'cantilever': {c_cant:.3g}, 'pinned': {c_pin:.3g}}}, "
                f"STRAIN_QUARTIC_COEFFICIENT = {c2:.3g}, STRAIN_STEP_LOAD_COEFFICIENT = "
                f"{{'cantilever': {c3_cant:.3g}, 'pinned': {c3_pin:.3g}}}, STRAIN_FLOOR = "
                f"{floor:.2g}.")
    report.line(f"auto has {auto.STRAIN_SLOPE_COEFFICIENT}, "
                f"{auto.STRAIN_QUARTIC_COEFFICIENT:g}, {auto.STRAIN_STEP_LOAD_COEFFICIENT}, "
                f"{auto.STRAIN_FLOOR:g}.")
    measurable = err > 1e-4
    over = estimate[measurable] / err[measurable]
    report.line(f"Estimate / error where the error is > 1e-4: median {np.median(over):.2f}, "
                f"min {over.min():.2f}.")
    if write and not quick:
        auto.write_strain_calibration({"cantilever": float(c_cant), "pinned": float(c_pin)},
                                      float(c2), {"cantilever": float(c3_cant),
                                                  "pinned": float(c3_pin)}, float(floor),
                                      factors, dict(scenes=int(finite.sum()),
                                                    software=__version__))
        report.line(f"Wrote {_estimates.STRAIN_CALIBRATION_FILE}.")


def validate(report, tol, quick):
    rows = []
    table = report.table(["scene", "auto model", "actual", "estim.", "strain", "truth?",
                          "t.err", "auto ms", "dec. ms", "dflt ms", "dflt err", "oracle",
                          "orc ms"], widths=[30, 46, 8, 8, 8, 8, 8, 8, 8, 8, 8, 24, 7])
    for scene in scenes("validation", quick):
        auto.clear_decisions()
        ds = simulate(scene, formulation="auto", tolerance=tol, specialize=False)
        reference, at_defaults = truth(scene)
        actual = harness.relative_error(ds, reference, scene.beam.L)
        default = simulate(scene, formulation="proposed")
        default_error = harness.relative_error(default, reference, scene.beam.L)
        best = oracle(scene, reference, tol)
        row = dict(actual=actual, estimate=ds.attrs["error_estimate"],
                   claimed=ds.attrs["within_tolerance"], exact=ds.attrs["formulation"] == "exact",
                   strain=ds.attrs["error_estimate_strain"], run=run_cost(ds),
                   decision=ds.attrs["decision_cost"], default=run_cost(default),
                   default_error=default_error, oracle=best[1] if best else np.nan,
                   converged=converged(reference),
                   truth_error=reference.attrs["truth_step_error"], scene=label(scene))
        rows.append(row)
        model = ds.attrs["model"].replace("proposed ", "").replace("generalized_alpha", "g-a")
        model = model.replace("axial=condensed", "cond").replace("axial=dynamic", "dyn")
        table.row(label(scene), model, f"{actual:.1e}", f"{row['estimate']:.1e}",
                  f"{row['strain']:.1e}",
                  f"{harness.relative_error(at_defaults, reference, scene.beam.L):.1e}",
                  f"{reference.attrs['truth_step_error']:.1e}", f"{row['run'] * 1e3:.2f}",
                  f"{row['decision'] * 1e3:.1f}", f"{row['default'] * 1e3:.2f}",
                  f"{default_error:.1e}",
                  best[0] if best else "none", f"{row['oracle'] * 1e3:.2f}" if best else "")
    every = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    n = len(rows)
    has_oracle = np.isfinite(every["oracle"])
    report.line(f"- {n} scenes, tolerance {tol:g}; auto ran the exact beam on "
                f"{every['exact'].sum()}")
    unconverged = ~every["converged"]
    apart = {k: v[unconverged] for k, v in every.items()}
    report.line(f"- truth not converged to {TRUTH_STEP_ERROR:g} at 1/{TRUTH_MAX_FRACTION} of the "
                f"default step (t.err), counted apart from the figures below: "
                f"{unconverged.sum()}; of them within the tolerance plus the truth's own error "
                f"{np.sum(apart['actual'] <= tol + apart['truth_error'])}, within {OPTIMISM:g}x "
                f"the estimate plus it "
                f"{np.sum(apart['actual'] <= OPTIMISM * apart['estimate'] + apart['truth_error'])}"
                + (f" ({', '.join(apart['scene'])})" if unconverged.any() else ""))
    col = {k: v[every["converged"]] for k, v in every.items()}
    report.line(f"- the {col['actual'].size} scenes whose truth is converged:")
    ratio = col["actual"] / col["estimate"]
    report.line(f"- within tolerance of the truth: **{np.mean(col['actual'] <= tol):.0%}** "
                f"(target >= 95 %)")
    report.line(f"- estimate not optimistic by > {OPTIMISM:g}x: "
                f"{np.mean(col['actual'] <= OPTIMISM * col['estimate']):.0%}; actual/estimate "
                f"median {np.median(ratio):.2f}, max {ratio.max():.2f}")
    silent = (col["actual"] > tol) & (col["claimed"] == 1)
    report.line(f"- outside tolerance yet claimed within (within_tolerance = 1): {silent.sum()} "
                f"of {(col['actual'] > tol).sum()} outside")
    report.line(f"- default model within tolerance: {np.mean(col['default_error'] <= tol):.0%}")
    cost = {k: v[has_oracle] for k, v in every.items()}
    report.line(f"- auto run cost / oracle (all scenes with an oracle, {has_oracle.sum()}): total "
                f"{cost['run'].sum() / cost['oracle'].sum():.2f}x, median "
                f"{np.median(cost['run'] / cost['oracle']):.2f}x (target <= 1.5x)")
    report.line(f"- auto run cost / default: total "
                f"{every['run'].sum() / every['default'].sum():.3f}x; decision cost / auto run "
                f"cost: total {every['decision'].sum() / every['run'].sum():.1f}x, median "
                f"{np.median(every['decision'] / every['run']):.1f}x")
    calls = example_1_warm(report)
    ds = calls.result
    report.line(f"Example 1 (t_end 30 s), auto warm: {calls.best * 1e3:.2f} ms best, "
                f"{calls.median * 1e3:.2f} ms median per simulate call (target <= 1 ms); model "
                f"{ds.attrs['model']}, specialized {ds.attrs['specialize']}.")


# The specialized loops whose compilation and saving set auto.COMPILE_COST and
# SPECIALIZED_SAVING_PER_STEP: example 1's condensed choice and a dynamic one of the same counts
# (what auto runs for a spin from t = 0), timed on a scene long enough (SAVING_T_END) that the
# kernel's clock is steps, not call overhead.
COMPILE_MODES = (3, 3, 3, 3)
FURTHER_MODES = (2, 3, 2, 3)
COMPILE_STEPS = {"condensed": 0.02, "dynamic": None}
SAVING_T_END = 300.0
SAVING_REPEATS = 5


def compile_cost(report):
    """Cold compilation of a specialized RK4 loop (condensed and dynamic), with the generic loop
    compiled first so that only the specialization is timed; then the kernel time saved per step
    by the specialized loop against the generic one (best of SAVING_REPEATS each).  Run it with
    an empty NUMBA_CACHE_DIR, or the compilations are loads from disk."""
    report.line(f"NUMBA_CACHE_DIR={os.environ.get('NUMBA_CACHE_DIR', '(default)')}")
    scene = paper_example(1, t_end=SAVING_T_END)
    short = paper_example(1, t_end=1.0)
    table = report.table(["axial", "modes", "generic first call (s)",
                          "specialized first call (s)", "steps", "generic (ms)",
                          "specialized (ms)", "saving (ns/step)"])
    for axial, dt in COMPILE_STEPS.items():
        options = dict(formulation="proposed", modes=COMPILE_MODES, axial=axial, dt=dt)
        generic_compile = harness.timed(lambda: simulate(short, specialize=False, **options))
        special_compile = harness.timed(lambda: simulate(short, specialize=True, **options))
        kernel = {spec: harness.timed(lambda: simulate(scene, specialize=spec, **options),
                                      SAVING_REPEATS, clock=run_cost)
                  for spec in (False, True)}
        steps = kernel[False].result.attrs["steps"]
        saving = (kernel[False].best - kernel[True].best) / steps
        table.row(axial, str(COMPILE_MODES), f"{generic_compile.best:.1f}",
                  f"{special_compile.best:.1f}", steps, f"{kernel[False].best * 1e3:.2f}",
                  f"{kernel[True].best * 1e3:.2f}", f"{saving * 1e9:.0f}")
    # A further mode set: what the specialized loops share is compiled by now.
    for axial, dt in COMPILE_STEPS.items():
        further = harness.timed(lambda: simulate(short, formulation="proposed",
                                                 modes=FURTHER_MODES, axial=axial, dt=dt,
                                                 specialize=True))
        report.line(f"{axial} modes {FURTHER_MODES}: specialized first call "
                    f"{further.best:.1f} s")


SECTIONS = {"example_1": ("auto-example-1", "auto on example 1, warm"),
            "compile_cost": ("auto-compile-cost", "auto's compile cost and specialized saving"),
            "calibration": ("auto-calibration", "auto's strain-model calibration"),
            "validation": ("auto-validation", "auto against the truth (the exact beam): the "
                                              "validation grid")}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--tolerance", type=float, default=auto.DEFAULT_TOLERANCE)
    parser.add_argument("--write", action="store_true",
                        help="with --calibration: write the fitted coefficients to "
                             "sweepbeam/auto/strain_calibration.json")
    parser.add_argument("--calibration", action="store_true",
                        help="the calibration grid (Omega_s 2, 7; T_s 0, 6, 20; L 6, 12) and the "
                             "strain-model fit")
    parser.add_argument("--compile-cost", action="store_true",
                        help="cold compilation and per-step saving of specialized loops "
                             "(run with an empty NUMBA_CACHE_DIR)")
    parser.add_argument("--example-1", action="store_true",
                        help="only example 1 (t_end 30 s) decided and run warm (target <= 1 ms)")
    harness.add_docs_flag(parser)
    args = parser.parse_args(argv)
    mode = ("example_1" if args.example_1 else "compile_cost" if args.compile_cost else
            "calibration" if args.calibration else "validation")
    section, title = SECTIONS[mode]
    report = harness.Report(section, title, script=__file__, argv=argv,
                            prefix="NUMBA_CACHE_DIR=$(mktemp -d)" if args.compile_cost else "")
    if args.example_1:
        calls = example_1_warm(report, repeats=300)
        ds = calls.result
        report.line(f"Example 1 (t_end 30 s), auto warm: **{calls.best * 1e3:.3f} ms** best, "
                    f"{calls.median * 1e3:.3f} ms median of {len(calls.seconds)} whole calls "
                    f"(target <= 1 ms); kernel {ds.attrs['kernel_time'] * 1e3:.3f} ms (the last "
                    f"call); model {ds.attrs['model']}.")
    elif args.compile_cost:
        compile_cost(report)
    elif args.calibration:
        calibrate(report, args.quick, args.write)
    else:
        validate(report, args.tolerance, args.quick)
    report.write(args.write_docs)


if __name__ == "__main__":
    main()
