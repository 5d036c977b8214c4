"""A formulation named without options, against its other settings: which is as accurate as
the dynamic axial modes on every scene, and how much faster?

For each scene (the paper's two examples, a slow spin-up, a spin already turning at t = 0 on
both supports), the whole warm ``simulate(scene, formulation="proposed", **setting)`` call of:

- the dynamic axial modes, RK4 at its default step (half the stability limit of the axial
  modes' frequency), generic kernel;
- the default: the axial model per scene (sweepbeam.condensation: condensed where the bound
  below is <= 1e-4, dynamic elsewhere);
- condensed axial modes (the step is then set by the bending modes alone), RK4 at its default step;
- the same compiled for the mode counts (specialize=True);
- condensed with the exponential RK4 at its default step;

each with its error against the exact beam (formulation="exact" at its defaults) relative to the
exact peak (the harness's relative_error), and the condensation bound auto reads before any run
(sweepbeam.auto.axial_condensation_error).  The figures say where a faster default would do and
where it would be wrong: a load that starts abruptly sets axial waves ringing that condensed modes
cannot carry, and no setting fixed before the scene is seen can know that; auto, the default
formulation, makes that choice per scene from the bound.

    python sweeps/bench_fixed_defaults.py               # about 2 min
    python sweeps/bench_fixed_defaults.py --write-docs  # and its section of docs/benchmarks.md
"""
import argparse
import warnings

import sweepbeam as sb
from sweepbeam import auto

import _harness as harness

T_END = 10.0
REPEATS = 5
SETTINGS = {
    "dynamic, rk4": dict(axial="dynamic"),
    "default (axial per scene), rk4": {},
    "condensed, rk4": dict(axial="condensed"),
    "condensed, rk4, specialized": dict(axial="condensed", specialize=True),
    "condensed, etdrk4": dict(axial="condensed", integrator="etdrk4"),
}


def scenes():
    """(label, Scene): smooth spin-ups, which condensation serves, and abrupt starts, which it
    does not."""
    ex1 = sb.paper_example(1, t_end=T_END)
    beam = ex1.beam
    return [
        ("example 1 (spin-up, 15 s)", ex1),
        ("example 2 (pinned, spin-up)", sb.paper_example(2, t_end=T_END)),
        ("cantilever, slow spin-up 30 s", sb.Scene(beam, "cantilever",
                                                   sb.SpinUp(omega_s=3.0, T_s=30.0), t_end=T_END)),
        ("cantilever, constant 4 rad/s", sb.Scene(beam, "cantilever", sb.ConstantSpin(4.0),
                                                  t_end=T_END)),
        ("pinned, constant 4 rad/s", sb.Scene(beam, "pinned", sb.ConstantSpin(4.0), t_end=T_END)),
    ]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    harness.add_docs_flag(parser)
    args = parser.parse_args(argv)
    report = harness.Report("fixed_defaults", "A named formulation's default against its faster "
                            "settings", script=__file__, argv=argv)
    report.line(f"formulation='proposed' (the paper's modes), t_end {T_END:g} s; the whole warm "
                f"simulate call, best of {REPEATS}; error: max |u2 - u2_exact| / max |u2_exact| "
                f"against formulation='exact' at its defaults.")
    table = report.table(["scene", "bound", "setting", "dt (s)", "call (ms)", "x dynamic",
                          "error"], widths=[30, 8, 31, 9, 9, 9, 8])
    warnings.simplefilter("ignore")
    for name, scene in scenes():
        truth = sb.simulate(scene, formulation="exact")
        bound = auto.axial_condensation_error(scene)
        dynamic_call = None
        for setting_name, setting in SETTINGS.items():
            timing = harness.timed(lambda: sb.simulate(scene, formulation="proposed", **setting),
                                   REPEATS, warm=True)
            ds = timing.best_result
            dynamic_call = dynamic_call or timing.best
            error = harness.relative_error(ds, truth, scene.beam.L)
            table.row(name, f"{bound:.1e}", setting_name, f"{ds.attrs['dt']:.3g}",
                      f"{timing.best * 1e3:.2f}", f"{dynamic_call / timing.best:.1f}",
                      f"{error:.1e}")
    report.line("bound: the condensation error bound before any run; where a load starts "
                "abruptly it is 1 (all of the motion), and the condensed runs' error says so.")
    report.write(args.write_docs)


if __name__ == "__main__":
    main()
