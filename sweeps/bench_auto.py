"""formulation="auto" on a validation grid: actual error against its estimate and the tolerance,
and its cost against today's fixed default and against the oracle.

Grid (not used to set any of auto's rules, which come from RK4's phase error, its stability
limit and the paper's two examples): both supports, Omega_s in {0.5, 4, 12} rad/s, T_s in
{0, 12, 30} s, L in {4, 9, 16} m, t_end = T_s + 10 s, paper material.

- reference: the proposed method with (8, 9) modes, or two more of each than auto chose if that
  is more (nu as the support needs), RK4 at its
  default (stability-limited) step; dynamic axial modes for T_s = 0 (a spin started at t = 0
  sets them vibrating: condensed modes miss that motion entirely), condensed ones for T_s > 0,
  where their error is checked separately against dynamic axial modes on the shortest beams
  (where (omega_b/omega_a)^2 is largest), since a dynamic reference with 8 axial modes and a
  smooth spin-up costs minutes per scene;
- auto: ``simulate(scene, formulation="auto", tolerance=...)`` from an empty decision cache;
  its cost is the decision (the runs that are not the result) plus the chosen run;
- default: today's ``simulate(scene)`` (paper's modes, dynamic axial, RK4 default step);
- oracle: the cheapest of a small candidate set (mode counts x steps with condensed RK4, and
  mode counts with dynamic RK4 at its default step) whose actual error meets the tolerance,
  found by running them all.

Costs are the compiled loop's wall time per run (generic kernels everywhere, so no compilation
is counted): noisy on a shared machine.  Errors are relative to the reference's peak
(sweepbeam.auto.relative_error).  The strain-model error is not measured (no exact beam yet).

    python sweeps/bench_auto.py                  # 54 scenes, a few minutes
    python sweeps/bench_auto.py --quick          # 8 scenes
    python sweeps/bench_auto.py --calibration    # the 24 scenes auto's constants are set on
"""
import argparse
import time

import numpy as np

from sweepbeam import Beam, ConstantSpin, Scene, SpinUp, auto, paper_example, simulate
from sweepbeam.scenes import PAPER_MATERIAL

OMEGAS = (0.5, 4.0, 12.0)
T_SS = (0.0, 12.0, 30.0)
LENGTHS = (4.0, 9.0, 16.0)
# A grid of other values to set auto's constants on (--calibration), never the validation one.
CALIBRATION = dict(omegas=(2.0, 7.0), t_ss=(0.0, 6.0, 20.0), lengths=(6.0, 12.0))
AFTER_SPIN_UP = 10.0
REFERENCE_COUNTS = (8, 9)
ORACLE_COUNTS = [(1, 2), (2, 2), (2, 3), (3, 3), (4, 3), (3, 4), (4, 5), (5, 6), (6, 7)]
ORACLE_STEPS = [0.04, 0.02, 0.01, 0.005, 0.0025]
OPTIMISM = 3.0


def scenes(quick, calibration=False):
    supports = ("cantilever", "pinned")
    omegas, t_ss, lengths = ((CALIBRATION["omegas"], CALIBRATION["t_ss"], CALIBRATION["lengths"])
                             if calibration else (OMEGAS, T_SS, LENGTHS))
    grid = [(s, w, t, length) for s in supports for w in omegas for t in t_ss for length in lengths]
    if quick:
        grid = grid[::7]
    for support, omega, t_s, length in grid:
        spin = SpinUp(omega, t_s) if t_s > 0 else ConstantSpin(omega)
        yield Scene(Beam(L=length, **PAPER_MATERIAL), support, spin, t_s + AFTER_SPIN_UP)


def run_cost(ds):
    return ds.attrs["kernel_time"]


def oracle(scene, reference, tolerance):
    best = None

    def consider(ds, label):
        nonlocal best
        if auto.history_error(ds, reference, scene.beam.L) > tolerance:
            return False
        if best is None or run_cost(ds) < best[1]:
            best = (label, run_cost(ds))
        return True

    for counts in ORACLE_COUNTS:
        modes = auto.mode_set(scene.support, *counts)
        for dt in ORACLE_STEPS:
            ds = simulate(scene, modes=modes, axial="condensed", dt=dt,
                          output_every=max(1, int(round(0.01 / dt))))
            if consider(ds, f"{modes} cond dt={dt}"):
                break  # smaller steps of these modes only cost more
        if scene.spin.T_s == 0:  # a dynamic run costs 20-100x a condensed one: only here
            consider(simulate(scene, modes=modes), f"{modes} dyn")
    return best


def example_1_warm(repeats=20):
    """Example 1 (t_end 30 s) decided and run by auto, warm: the decision cached and the chosen
    model's specialized loop compiled (once, then on disk: its cost is printed); best and
    median wall time of the whole simulate call."""
    scene = paper_example(1, t_end=30.0)
    started = time.perf_counter()
    simulate(scene, formulation="auto", specialize=True)
    print(f"\nexample 1: first call (decision, and the compilation if not on disk yet) "
          f"{time.perf_counter() - started:.1f} s")
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        ds = simulate(scene, formulation="auto")
        times.append(time.perf_counter() - started)
    return ds, min(times), float(np.median(times))


def axial_check(tolerance, quick):
    """The condensation estimate against dynamic axial modes on the shortest beams."""
    rows = []
    for support in ("cantilever", "pinned"):
        for omega in (OMEGAS[1:2] if quick else OMEGAS[1:]):
            scene = Scene(Beam(L=LENGTHS[0], **PAPER_MATERIAL), support, SpinUp(omega, 12.0), 14.0)
            modes = auto.mode_set(support, 3, 4)
            dynamic = simulate(scene, modes=modes, axial="dynamic")
            condensed = simulate(scene, modes=modes, axial="condensed", dt=dynamic.attrs["dt"],
                                 output_every=dynamic.attrs["output_every"])
            actual = auto.history_error(condensed, dynamic, scene.beam.L)
            rows.append((support, omega, actual, auto.axial_condensation_error(scene)))
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--tolerance", type=float, default=auto.DEFAULT_TOLERANCE)
    parser.add_argument("--calibration", action="store_true",
                        help="the calibration grid (Omega_s 2, 7; T_s 0, 6, 20; L 6, 12)")
    parser.add_argument("--first-mode-ratio", type=float, default=None,
                        help="try another auto.FIRST_MODE_RATIO (calibration only)")
    args = parser.parse_args()
    if args.first_mode_ratio is not None:
        auto.FIRST_MODE_RATIO = args.first_mode_ratio
    tol = args.tolerance
    rows = []
    print(f"{'scene':>34} {'auto model':>44} {'actual':>8} {'estim.':>8} {'strain':>8} "
          f"{'auto ms':>8} {'dec. ms':>8} {'dflt ms':>8} {'dflt err':>8} {'oracle':>24} "
          f"{'orc ms':>7}")
    for scene in scenes(args.quick, args.calibration):
        auto.clear_decisions()
        ds = simulate(scene, formulation="auto", tolerance=tol, specialize=False)
        counts = [min(max(r, int(c) + 2), 15) for r, c in zip(REFERENCE_COUNTS, ds.attrs["modes"])]
        reference = simulate(scene, modes=auto.mode_set(scene.support, *counts),
                             axial="dynamic" if scene.spin.T_s == 0 else "condensed")
        actual = auto.history_error(ds, reference, scene.beam.L)
        default = simulate(scene)
        default_error = auto.history_error(default, reference, scene.beam.L)
        best = oracle(scene, reference, tol)
        label = (f"{scene.support[:4]} W={scene.spin.omega_s:g} Ts={scene.spin.T_s:g} "
                 f"L={scene.beam.L:g}")
        row = dict(actual=actual, estimate=ds.attrs["error_estimate_modal"],
                   claimed=ds.attrs["within_tolerance"],
                   strain=ds.attrs["error_estimate_strain"], run=run_cost(ds),
                   decision=ds.attrs["decision_cost"], default=run_cost(default),
                   default_error=default_error, oracle=best[1] if best else np.nan)
        rows.append(row)
        model = ds.attrs["model"].replace("proposed ", "")
        model = model.replace("axial=condensed", "cond").replace("axial=dynamic", "dyn")
        print(f"{label:>34} {model:>44} {actual:8.1e} {row['estimate']:8.1e} {row['strain']:8.1e} "
              f"{row['run'] * 1e3:8.2f} {row['decision'] * 1e3:8.1f} {row['default'] * 1e3:8.2f} "
              f"{default_error:8.1e} {best[0] if best else 'none':>24} "
              f"{row['oracle'] * 1e3 if best else np.nan:7.2f}", flush=True)
    col = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    n = len(rows)
    within = np.mean(col["actual"] <= tol)
    honest = np.mean(col["actual"] <= OPTIMISM * col["estimate"])
    ratio = col["actual"] / col["estimate"]
    has_oracle = np.isfinite(col["oracle"])
    print(f"\n{n} scenes, tolerance {tol:g}")
    print(f"within tolerance of the reference: {within:.0%} (target >= 95 %)")
    print(f"estimate not optimistic by > {OPTIMISM:g}x: {honest:.0%}; actual/estimate median "
          f"{np.median(ratio):.2f}, max {ratio.max():.2f}")
    silent = (col["actual"] > tol) & (col["claimed"] == 1)
    print(f"outside tolerance yet claimed within (within_tolerance = 1): {silent.sum()} of "
          f"{(col['actual'] > tol).sum()} outside")
    print(f"default model within tolerance: {np.mean(col['default_error'] <= tol):.0%}")
    print(f"auto run cost / oracle (scenes with an oracle, {has_oracle.sum()}): total "
          f"{col['run'][has_oracle].sum() / col['oracle'][has_oracle].sum():.2f}x, median "
          f"{np.median(col['run'][has_oracle] / col['oracle'][has_oracle]):.2f}x (target <= 1.5x)")
    print(f"auto run cost / default: total {col['run'].sum() / col['default'].sum():.3f}x; "
          f"decision cost / auto run cost: total {col['decision'].sum() / col['run'].sum():.1f}x, "
          f"median {np.median(col['decision'] / col['run']):.1f}x")
    print(f"strain estimate (uncalibrated) above tolerance: {np.mean(col['strain'] > tol):.0%} "
          f"of scenes")
    print("\naxial condensation against dynamic axial modes, L = 4 m, modes (3, 4):")
    for support, omega, actual, estimate in axial_check(tol, args.quick):
        print(f"  {support:10s} W={omega:4g}  actual {actual:.2e}  estimate {estimate:.2e}")
    ds, best, median = example_1_warm()
    print(f"\nexample 1 (t_end 30 s), auto warm: {best * 1e3:.2f} ms best, {median * 1e3:.2f} ms "
          f"median per simulate call (target <= 1 ms); model {ds.attrs['model']}, specialized "
          f"{ds.attrs['specialize']}")


if __name__ == "__main__":
    main()
