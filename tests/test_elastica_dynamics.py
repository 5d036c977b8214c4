"""The elastica in motion: convergence in its modes, Gauss points and step, agreement with the
proposed method where the swing is small and with the exact beam where it is not, with a hub,
a tip body, flapwise bending under gravity, damping, and the other spin histories."""
import numpy as np
import pytest

import sweepbeam as sb

MATERIAL = sb.scenes.PAPER_MATERIAL


def scene(length, omega_s, t_s, t_end, **body):
    return sb.Scene(sb.Beam(L=length, **MATERIAL), "cantilever", sb.SpinUp(omega_s, t_s), t_end,
                    **body)


# A 0.3 L swing: far past the von Karman strain (the proposed method is ~10 % off there).
SWING = scene(12.0, 4.0, 5.0, 6.0)


def history_gap(a, b, peak):
    return float(np.max(np.abs(a.u2_probe.values - b.u2_probe.values))) / peak


def test_converges_in_modes():
    runs = {n: sb.simulate(SWING, formulation="elastica", modes=n, specialize=False, dt=0.0025)
            for n in (4, 6, 8, 12)}
    peak = float(np.max(np.abs(runs[12].u2_probe.values)))
    gaps = np.array([history_gap(runs[n], runs[12], peak) for n in (4, 6, 8)])
    # Measured 2.1e-4, 3.1e-5, 6.9e-6 of the peak against 12 modes: order ~5 in the modes, as
    # the statics (the basis' phi'''(0) = 0 against the distributed inertia load).  Falling,
    # with an order above 4 from 4 to 8 modes, and 6 modes within 1e-4.
    assert np.all(np.diff(gaps) < 0), gaps
    assert np.log2(gaps[0] / gaps[2]) > 4.0, gaps
    assert gaps[1] < 1e-4


def test_converges_spectrally_in_gauss_points():
    runs = {g: sb.simulate(SWING, formulation="elastica", modes=6, quadrature=g,
                           specialize=False, dt=0.0025) for g in (8, 10, 12, 40)}
    peak = float(np.max(np.abs(runs[40].u2_probe.values)))
    gaps = [history_gap(runs[g], runs[40], peak) for g in (8, 10, 12)]
    # Measured 6.9e-7, 7.3e-8, 6.8e-9: a decade every two points (the interpolating polynomial
    # of a smooth integrand).  The default n + 4 = 10 is four decades below the modes' error.
    assert gaps[1] < 1e-6 and gaps[2] < 1e-7, gaps
    assert gaps[0] / gaps[2] > 30.0, gaps


def test_step_converges_at_the_exponential_schemes_order():
    runs = {dt: sb.simulate(SWING, formulation="elastica", specialize=False, dt=dt)
            for dt in (0.01, 0.005, 0.0025)}
    peak = float(np.max(np.abs(runs[0.0025].u2_probe.values)))
    coarse = history_gap(runs[0.01], runs[0.005], peak)
    fine = history_gap(runs[0.005], runs[0.0025], peak)
    # The exponential Adams-Bashforth scheme is of order 3: halving the step divides the change
    # by 8 (measured 8.9, 3e-6 of the peak at the default 10 ms); 2^2.5 and 2^3.7 exclude the
    # neighbouring orders.  The step's error is then two decades below the modes'.
    assert 2**2.5 < coarse / fine < 2**3.7, (coarse, fine)
    assert coarse < 1e-5


def test_agrees_with_the_proposed_method_at_small_swing():
    small = scene(8.0, 1.5, 10.0, 12.0)
    ours = sb.simulate(small, formulation="elastica")
    theirs = sb.simulate(small, formulation="proposed", modes=(6, 8, 6, 8), axial="condensed")
    peak = float(np.max(np.abs(theirs.u2_probe.values)))
    swing = peak / small.beam.L
    assert swing < 0.02
    # The von Karman strain drops terms of the second order in the slopes: the two differ by
    # ~(swing / L)^2 of the peak (measured 1.0-1.05 times it, 1e-4 here, and 2.7e-4 at a swing
    # of 1.6 %), while the neglected stretch is 6e-6.  Three times (swing / L)^2 is the bound;
    # a wrong Coriolis or Euler term is off by percents.
    assert history_gap(ours, theirs, peak) < 3.0 * swing**2


# (scene, measured history error against the exact beam / its peak)
AGAINST_EXACT = {
    "hub and tip body": (scene(10.0, 4.0, 5.0, 8.0, hub_radius=1.0, tip_mass=2.0,
                               tip_inertia=0.5), 4.3e-4),
    "slew": (sb.Scene(sb.Beam(L=10.0, **MATERIAL), "cantilever", sb.Slew(3.0, 3.0, 1.0), 8.0),
             3.5e-4),
    "tabulated spin, translating base": (
        sb.Scene(sb.Beam(L=10.0, **MATERIAL), "cantilever",
                 sb.TabulatedSpin([0, 1, 2, 3, 4, 8], [0, 0.5, 1.5, 2.5, 3.0, 3.0]), 8.0,
                 base=sb.BaseAcceleration(ax=2.0, frequency=1.5)), 1.0e-3),
    "flapwise under gravity, damped": pytest.param(
        (sb.Scene(sb.Beam(L=10.0, **MATERIAL), "cantilever", sb.SpinUp(3.0, 5.0), 8.0,
                  bending="flapwise", damping_ratio=0.02, base=sb.BaseAcceleration(az=-9.81)),
         5.6e-4), marks=pytest.mark.compile_heavy),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", AGAINST_EXACT.values(), ids=AGAINST_EXACT.keys())
def test_agrees_with_the_exact_beam_at_large_swing(case):
    large, measured = case
    exact = sb.simulate(large, formulation="exact")
    ours = sb.simulate(large, formulation="elastica")
    peak = float(np.max(np.abs(exact.u2_probe.values)))
    assert peak > 0.1 * large.beam.L  # swings of 0.12-0.25 L: 10-20 degrees at the tip
    # What the elastica leaves out is the stretch: its frequencies are O(2 Omega^2 / c_a) ~ 1e-4
    # off the exact beam's, whose phase then drifts by ~1e-3 rad over these 8 s; the 6 modes
    # add ~3e-5 and the exact beam's 16 elements ~5e-5.  Measured 3.5e-4 to 1.0e-3 of the peak;
    # three times that is the bound, while a missing hub or tip term is off by several percent.
    assert history_gap(ours, exact, peak) < 3.0 * measured
    # u1: the tip's foreshortening and, to first order, the stretch the motion's tension makes
    # (measured 2e-4 to 1.1e-3 of the largest |u1|).
    u1_peak = float(np.max(np.abs(exact.u1_probe.values)))
    assert np.max(np.abs(ours.u1_probe.values - exact.u1_probe.values)) < 3e-3 * u1_peak
