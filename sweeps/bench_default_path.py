"""The default path as a user meets it: ``formulation="auto"`` (the default of simulate and of a
sweep) against the fixed models it ends with and against SciPy's best setting, side by side in
one run, one worker.

- **Sweeps of distinct scenes** (the whole ``sweepbeam.sweep`` call per scene, warm):
  (a) 64 scenes around example 1 (Omega_s 5-7 rad/s x T_s 12-18 s, L 10 m, t_end 30 s);
  (b) a 6 m aluminium blade (rho 2.7 kg/m, E 70 GPa, A 1e-3 m^2, I 2e-7 m^4; Omega_s 1-15 rad/s x
  T_s 2-30 s, 8 x 8, t_end 20 s); (c) 4096 scenes of example 1's beam (Omega_s 3-9 rad/s in 64 x
  T_s 10-27.5 s in 8 x L 9-10.75 m in 8, t_end 30 s).  The auto sweep's cost is set against the
  sweep of the models it ended with, those models fixed: each model's fixed sweep over the
  grid, per scene, weighted by the share of the grid's scenes that ended with it (the models
  run at the same cost on every scene of a grid to within their steps, which a model fixes).
- **One call**: ``simulate(scene)`` warm (its kernels compiled) on scenes it has not seen
  before, against a second call of its chosen model (a warm call of that fixed model).
- **SciPy's best**: Radau at rtol 1e-2 with the analytic Jacobian (the fastest setting within
  1e-4 m on example 1 over 30 s, docs/benchmarks.md "whole calls"), the whole solve_scene call
  on a scene of each grid.

    python sweeps/bench_default_path.py                 # (a), (b), (c), one call; ~20 min idle
    python sweeps/bench_default_path.py --quick         # (a) and one call only
    python sweeps/bench_default_path.py --write-docs    # and its section of docs/benchmarks.md
"""
import argparse
import re
import warnings

import numpy as np

import sweepbeam as sb
from sweepbeam.scenes import PAPER_MATERIAL

import _harness as harness

GRIDS = {
    "(a) 64 scenes around example 1": dict(
        support="cantilever", t_end=30.0, material=PAPER_MATERIAL,
        grid=dict(omega_s=list(np.linspace(5.0, 7.0, 8)), T_s=list(np.linspace(12.0, 18.0, 8)),
                  L=10.0)),
    "(b) a 6 m aluminium blade, 8 x 8": dict(
        support="cantilever", t_end=20.0, material=harness.BLADE,
        grid=dict(omega_s=list(np.linspace(1.0, 15.0, 8)), T_s=list(np.linspace(2.0, 30.0, 8)),
                  L=6.0)),
    "(c) 4096 distinct scenes of example 1's beam": dict(
        support="cantilever", t_end=30.0, material=PAPER_MATERIAL,
        grid=dict(omega_s=list(np.linspace(3.0, 9.0, 64)), T_s=list(np.linspace(10.0, 27.5, 8)),
                  L=list(np.linspace(9.0, 10.75, 8)))),
}
SCIPY_BEST = dict(method="Radau", rtol=1e-2)
# Scenes of one call: not seen before by the process (distinct dimensionless numbers).
NEW_SCENES = [(10.0, 5.7, 14.3), (8.0, 3.1, 9.7), (12.0, 2.2, 21.0), (6.0, 9.5, 6.5)]
MODEL = re.compile(r"(?P<formulation>\w+) modes=(?P<modes>[\d,]+) axial=(?P<axial>\w+) "
                   r"(?P<integrator>\w+) dt=(?P<dt>[\d.e+-]+)")
EXACT = re.compile(r"exact elements=(?P<elements>\d+) generalized_alpha dt=(?P<dt>[\d.e+-]+)")
ELASTICA = re.compile(r"elastica modes=(?P<modes>\d+) quadrature=(?P<quadrature>\d+) etdab3 "
                      r"dt=(?P<dt>[\d.e+-]+)")


def _step(text):
    """A model name's step (6 digits) as the step it was: a divisor or a multiple of the output
    interval (sweepbeam.steps: the default steps are fitted to it)."""
    dt, interval = float(text), sb.steps.DEFAULT_OUTPUT_INTERVAL
    return interval / round(interval / dt) if dt < interval else interval * round(dt / interval)


def fixed_options(name):
    """The sweep options that fix the model ``name`` (auto's ``model`` string)."""
    found = MODEL.fullmatch(name)
    if found:
        return dict(formulations=[found["formulation"]],
                    modes=[int(m) for m in found["modes"].split(",")], axial=found["axial"],
                    integrator=found["integrator"], dt=_step(found["dt"]))
    found = EXACT.fullmatch(name)
    if found:
        return dict(formulations=["exact"], elements=int(found["elements"]),
                    dt=_step(found["dt"]))
    found = ELASTICA.fullmatch(name)
    if found:  # its default integrator, etdab3
        return dict(formulations=["elastica"], elastica_modes=int(found["modes"]),
                    quadrature=int(found["quadrature"]), dt=_step(found["dt"]))
    raise ValueError(f"not a model name: {name!r}")


def fixed_cost(config, models):
    """Per scene: the sweep of each model the auto sweep ended with, over the grid, weighted
    by its share of the scenes; and the models with their shares."""
    names, counts = np.unique(models, return_counts=True)
    total, shares = 0.0, []
    for name, count in zip(names, counts):
        share = count / models.size
        timing = harness.time_sweep(config, **fixed_options(str(name)))
        total += share * timing.per_scene
        shares.append((str(name), share, timing.per_scene))
    return total, shares


def scipy_cost(config):
    """SciPy's best setting, the whole call, on the grid's middle scene."""
    grid = config["grid"]
    middle = lambda values: values[len(values) // 2] if isinstance(values, list) else values  # noqa: E731
    beam = sb.Beam(L=middle(grid["L"]), **config["material"])
    scene = sb.Scene(beam, config["support"], sb.SpinUp(middle(grid["omega_s"]),
                                                        middle(grid["T_s"])), config["t_end"])
    return harness.time_baseline(scene, **SCIPY_BEST).best


def sweeps(report, names):
    table = report.table(["grid", "auto sweep (ms a scene)", "the models it ended with, fixed "
                          "(ms a scene)", "auto / fixed", "SciPy's best (ms a scene)",
                          "SciPy / auto", "models (share)"])
    for name in names:
        config = GRIDS[name]
        auto = harness.time_sweep(config, repeats=2)  # the second run warm: no compilation
        models = auto.dataset.model.values.ravel().astype(str)
        fixed, shares = fixed_cost(config, models)
        scipy = scipy_cost(config)
        listed = "; ".join(f"{m} ({s:.0%}, {c * 1e3:.2f} ms)" for m, s, c in shares)
        table.row(name, f"{auto.per_scene * 1e3:.2f}", f"{fixed * 1e3:.2f}",
                  f"{auto.per_scene / fixed:.2f}", f"{scipy * 1e3:.0f}",
                  f"{scipy / auto.per_scene:.0f}", listed)


def one_call(report):
    table = report.table(["scene (L, Omega_s, T_s)", "auto, a scene not seen before (ms)",
                          "its chosen model, fixed (ms)", "auto / chosen", "model"])
    sb.simulate(sb.paper_example(1))  # the kernels and the atlas loaded
    for length, omega, t_s in NEW_SCENES:
        scene = sb.Scene(sb.Beam(L=length, **PAPER_MATERIAL), "cantilever",
                         sb.SpinUp(omega, t_s), t_s + 10.0)
        first = harness.timed(lambda: sb.simulate(scene))
        ds = first.result
        options = fixed_options(ds.attrs["model"])
        if options["formulations"] == ["exact"]:
            fixed = dict(formulation="exact", elements=options["elements"], dt=options["dt"])
        else:
            fixed = dict(formulation=options["formulations"][0], modes=options["modes"],
                         axial=options["axial"], integrator=options["integrator"],
                         dt=options["dt"])
        chosen = harness.timed(lambda: sb.simulate(scene, **fixed), 5, warm=True)
        table.row(f"{length:g} m, {omega:g} rad/s, {t_s:g} s", f"{first.best * 1e3:.1f}",
                  f"{chosen.best * 1e3:.1f}", f"{first.best / chosen.best:.2f}",
                  ds.attrs["model"])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="grid (a) and one call only")
    harness.add_docs_flag(parser)
    args = parser.parse_args(argv)
    report = harness.Report("default-path", "The default path: auto against the models it "
                            "ends with and SciPy's best", script=__file__, argv=argv)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        sweeps(report, list(GRIDS)[:1] if args.quick else list(GRIDS))
        one_call(report)
    report.write(args.write_docs)


if __name__ == "__main__":
    main()
