"""The elastica's whole simulate call beside the proposed method's and the exact beam's, in one
run, warm (docs/elastica.md, "Speed").

    python sweeps/bench_elastica.py                # ~2 min on an idle machine
    python sweeps/bench_elastica.py --rounds 9
    python sweeps/bench_elastica.py --write-docs   # and its section of docs/benchmarks.md

Two scenes: the paper's example 1 over 30 s (a swing of 0.06 L) and a large swing (L = 14 m
spun to 4 rad/s in 5 s, 30 s: about 0.58 L, where the proposed method diverges).  Each call is
the whole ``sweepbeam.simulate`` a user waits for: the elastica at its defaults, the proposed
method condensed and specialized at its default step, the exact beam at its defaults.  The calls
are warmed first (compiled or loaded, plans remembered), then timed in alternating rounds (a
burst of other work lands on one round, not on one formulation); the best of each is reported
with the ratios issue 24 sets (the elastica at most 10x the proposed method's call, at least
100x cheaper than the exact beam's), and each run's error against the exact beam: the peak and
the whole history (sweepbeam.auto.history_error), fractions of the exact peak.  The exact beam
at its default mesh is the reference here; its own error is docs/exact.md's.  The load average
is recorded: on a shared machine the times are noisy.
"""
import argparse

import numpy as np

import sweepbeam as sb
from sweepbeam.accuracy import peak_deflection

import _harness as harness

SCENES = {
    "example 1, 30 s": sb.paper_example(1, t_end=30.0),
    "L = 14 m, 4 rad/s in 5 s, 30 s": sb.Scene(sb.Beam(L=14.0, **sb.scenes.PAPER_MATERIAL),
                                               "cantilever", sb.SpinUp(4.0, 5.0), 30.0),
}
ELASTICA = "elastica"
PROPOSED = "proposed (condensed, specialized)"
EXACT = "exact"
CALLS = {
    ELASTICA: dict(formulation="elastica"),
    PROPOSED: dict(formulation="proposed", axial="condensed", specialize=True),
    EXACT: dict(formulation="exact"),
}
# Calls a round: the exact beam's take seconds, one is enough; the others' milliseconds.
PER_ROUND = {ELASTICA: 3, PROPOSED: 3, EXACT: 1}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5, help="timed rounds (default 5)")
    harness.add_docs_flag(parser)
    args = parser.parse_args(argv)
    report = harness.Report("elastica", "The elastica's whole call beside the proposed "
                            "method's and the exact beam's", script=__file__, argv=argv)
    report.line(f"The whole `simulate` call, warm, best of {args.rounds} alternating rounds; "
                f"errors against the exact beam at its defaults, fractions of its peak.  "
                f"Targets (issue 24): at most 10x the proposed method's call, at least 100x "
                f"cheaper than the exact beam's.")
    for label, scene in SCENES.items():
        calls = {name: (lambda options=options: sb.simulate(scene, **options))
                 for name, options in CALLS.items()}
        for call in calls.values():
            call()  # warm: compiled or loaded, plans remembered
        best, runs = {name: np.inf for name in CALLS}, {}
        for _ in range(args.rounds):  # one round of each formulation at a time
            for name, call in calls.items():
                timing = harness.timed(call, PER_ROUND[name])
                best[name] = min(best[name], timing.best)
                runs[name] = timing.result
        exact = runs[EXACT]
        exact_peak = peak_deflection(exact)
        report.line(f"\n{label}: exact peak |u2| {exact_peak:.4g} m "
                    f"({exact_peak / scene.beam.L:.3f} L)")
        table = report.table(["formulation", "whole call (ms)", "steps", "status",
                              "peak error", "history error"], widths=[36, 16, 8, 14, 11, 14])
        for name, run in runs.items():
            ok = not harness.failed(run)
            peak_error = abs(peak_deflection(run) / exact_peak - 1.0) if ok else np.nan
            history = harness.relative_error(run, exact, scene.beam.L) if ok else np.nan
            table.row(name, f"{1e3 * best[name]:.2f}", f"{run.attrs['steps']}",
                      run.attrs["status"], f"{peak_error:.1e}", f"{history:.1e}")
        report.line(f"elastica: {best[ELASTICA] / best[PROPOSED]:.1f}x the proposed method's "
                    f"call (target <= 10x), {best[EXACT] / best[ELASTICA]:.0f}x cheaper than "
                    f"the exact beam's (target >= 100x)")
    report.write(args.write_docs)


if __name__ == "__main__":
    main()
