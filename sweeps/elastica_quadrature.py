"""The elastica's quadrature error beside its mode truncation, by mode count and Gauss points
(docs/elastica.md, "Quadrature": the default quadrature's evidence).

    python sweeps/elastica_quadrature.py      # ~2 min on 2 busy cores

For each scene and mode count n (default step, unspecialized): the history difference
(sweepbeam.auto.history_error, a fraction of the reference's peak) of the run at G points
against the same modes and step at REFERENCE_POINTS points (the quadrature's own error), and of
the run at REFERENCE_POINTS against TRUNCATION_MODES modes at the same step (what the truncation
to n modes leaves, a lower bound of the run's error against the exact beam).  The scenes span
the swings the elastica runs: the paper's example 1 (0.06 L), auto's large swing (0.58 L) and
the validity grid's largest swings (up to 0.82 L).
"""
import argparse

import numpy as np

import sweepbeam as sb
from sweepbeam.accuracy import history_error

MATERIAL = sb.scenes.PAPER_MATERIAL
SCENES = {
    "example 1, 30 s": sb.paper_example(1, t_end=30.0),
    "L = 14 m, 4 rad/s in 5 s, 15 s": sb.Scene(sb.Beam(L=14.0, **MATERIAL), "cantilever",
                                               sb.SpinUp(4.0, 5.0), 15.0),
    "L = 14 m, 8 rad/s in 5 s, 20 s": sb.Scene(sb.Beam(L=14.0, **MATERIAL), "cantilever",
                                               sb.SpinUp(8.0, 5.0), 20.0),
    "L = 14 m, 8 rad/s in 15 s, 20 s": sb.Scene(sb.Beam(L=14.0, **MATERIAL), "cantilever",
                                                sb.SpinUp(8.0, 15.0), 20.0),
}
MODES = (4, 6, 8, 10)
EXTRA = (2, 3, 4)  # G = n + extra
REFERENCE_POINTS = 40
TRUNCATION_MODES = 14


def main(argv=None):
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args(argv)
    for label, scene in SCENES.items():
        length = scene.beam.L
        print(f"\n{label}")
        print(f"{'modes':>5s} " + " ".join(f"{f'G=n+{e}':>9s}" for e in EXTRA)
              + f" {'truncation':>11s} {'swing (L)':>9s}")
        for n in MODES:
            reference = sb.simulate(scene, "elastica", modes=n, quadrature=REFERENCE_POINTS,
                                    specialize=False)
            step = reference.attrs["dt"]
            gaps = [history_error(sb.simulate(scene, "elastica", modes=n, quadrature=n + e,
                                              dt=step, specialize=False), reference, length)
                    for e in EXTRA]
            truth = sb.simulate(scene, "elastica", modes=TRUNCATION_MODES,
                                quadrature=REFERENCE_POINTS, dt=step, specialize=False)
            swing = float(np.max(np.abs(truth.u2_probe.values))) / length
            print(f"{n:5d} " + " ".join(f"{g:9.1e}" for g in gaps)
                  + f" {history_error(reference, truth, length):11.1e} {swing:9.3f}")


if __name__ == "__main__":
    main()
