"""What auto's elastica rung reads (sweepbeam/auto/_flow.elastica_flow): on large-swing
cantilever spin-ups, the elastica's error against the exact beam converged, by mode count,
beside the estimates the rung makes of it (docs/elastica.md, "In auto").

    python sweeps/elastica_convergence.py              # ~5 min on 2 busy cores (the exact runs)
    python sweeps/elastica_convergence.py --held-out   # only HELD_OUT: another material

For each scene and mode count n: the error of the elastica at n modes (default quadrature and
step) against the exact beam at REFERENCE_ELEMENTS elements and a quarter of its default step
(sweepbeam.auto.history_error: the whole history, a fraction of the exact peak); the shadow
difference (n against n - 2 modes at n's step, each with its default quadrature); the step
difference (n at twice its step against n, where twice the step samples on the run's grid) and
the error the step alone makes (n against n at a quarter of its step).  "stiff error" is the
same elastica run against the exact beam made STIFF_AXIAL times stiffer axially (EI and rho as
they are): what of the error is the stretch the elastica neglects; "stretch est." auto's
estimate of it (sweepbeam.auto.stretch_error at the run's peak and oscillating share), an
envelope fitted on SCENES.
HELD_OUT are scenes of another beam that no constant was set on (issue 23's 6 m aluminium
blade, spun up in 2 s), where the stretch's share is ten times the paper's beam's.  The exact
beam's own error at this mesh is docs/exact.md's (~1e-5 at 32 elements).
"""
import argparse

import numpy as np

import sweepbeam as sb
from sweepbeam.accuracy import history_error, peak_deflection

import _harness as harness

REFERENCE_ELEMENTS = 32
MATERIAL = sb.scenes.PAPER_MATERIAL
SCENES = {
    "L = 14 m, 4 rad/s in 5 s": sb.Scene(sb.Beam(L=14.0, **MATERIAL), "cantilever",
                                         sb.SpinUp(4.0, 5.0), 15.0),
    "L = 10 m, 6 rad/s in 5 s": sb.Scene(sb.Beam(L=10.0, **MATERIAL), "cantilever",
                                         sb.SpinUp(6.0, 5.0), 15.0),
    "L = 12 m, 2.5 rad/s in 5 s": sb.Scene(sb.Beam(L=12.0, **MATERIAL), "cantilever",
                                           sb.SpinUp(2.5, 5.0), 15.0),
}
HELD_OUT = {
    f"6 m blade, {omega:g} rad/s in 2 s": sb.Scene(sb.Beam(L=6.0, **harness.BLADE),
                                                  "cantilever", sb.SpinUp(omega, 2.0), 20.0)
    for omega in (11.0, 13.0, 15.0)
}
MODES = (4, 6, 8, 10)
STIFF_AXIAL = 4.0  # EA x 4 with EI and rho as they are: E / 4, A x 16, I x 4


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--held-out", action="store_true", help="only the HELD_OUT scenes")
    args = parser.parse_args(argv)
    scenes = HELD_OUT if args.held_out else {**SCENES, **HELD_OUT}
    for label, scene in scenes.items():
        default = sb.simulate(scene, "exact")
        dt = default.attrs["dt"] / 4
        exact = sb.simulate(scene, "exact", elements=REFERENCE_ELEMENTS, dt=dt,
                            output_interval=dt * round(0.01 / dt))
        # The same beam STIFF_AXIAL times stiffer axially (A larger, rho and EI the same): the
        # elastica's u2 does not change, the exact beam's stretch shrinks as much.
        beam = scene.beam
        stiff = sb.Scene(sb.Beam(L=beam.L, rho=beam.rho, E=beam.E / STIFF_AXIAL,
                                 A=beam.A * STIFF_AXIAL**2, I=beam.I * STIFF_AXIAL),
                         scene.support, scene.spin, scene.t_end)
        exact_stiff = sb.simulate(stiff, "exact", elements=REFERENCE_ELEMENTS, dt=dt,
                                  output_interval=dt * round(0.01 / dt))
        length = scene.beam.L
        swing = float(np.max(np.abs(exact.u2_probe.values))) / length
        print(f"\n{label}, t_end {scene.t_end:g} s: exact swing {swing:.3f} L, axial strain "
              f"scale {sb.auto.axial_strain_scale(scene):.2e}")
        print(f"{'modes':>5s} {'error':>9s} {'stiff error':>12s} {'shadow diff':>12s} "
              f"{'2dt diff':>9s} {'step error':>11s} {'dt (ms)':>8s} {'stretch est.':>12s}")
        for n in MODES:
            run = sb.simulate(scene, "elastica", modes=n, specialize=False)
            step = run.attrs["dt"]
            shadow = sb.simulate(scene, "elastica", modes=n - 2, dt=step, specialize=False)
            # twice the step samples on the run's grid where it divides the interval (or is it)
            coarse = (sb.simulate(scene, "elastica", modes=n, dt=2 * step, specialize=False,
                                  output_interval=max(0.01, 2 * step))
                      if abs(0.01 / (2 * step) - round(0.01 / (2 * step))) < 1e-9
                      or 2 * step > 0.01 * (1 - 1e-9) else None)
            fine = sb.simulate(scene, "elastica", modes=n, dt=step / 4, specialize=False)
            error = history_error(run, exact, length)
            shadow_diff = history_error(shadow, run, length)
            coarse_diff = (np.nan if coarse is None else history_error(coarse, run, length)
                           if coarse.attrs["status"] == "ok" else np.inf)
            stiff_error = history_error(run, exact_stiff, length)
            print(f"{n:5d} {error:9.1e} {stiff_error:12.1e} {shadow_diff:12.1e} {coarse_diff:9.1e} "
                  f"{history_error(run, fine, length):11.1e} {1e3 * step:8.3g} "
                  f"{stretch_estimate(scene, run):12.1e}")


def stretch_estimate(scene, run):
    """auto's stretch estimate of an elastica run (its peak and oscillating share)."""
    interval = run.attrs["dt"] * run.attrs["output_every"]
    return sb.auto.stretch_error(scene, peak_deflection(run),
                                 sb.auto.oscillating_share(scene, run.u2_probe.values, interval))


if __name__ == "__main__":
    main()
