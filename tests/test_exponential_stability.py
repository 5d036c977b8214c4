"""The exponential RK4's step check (sweepbeam/exponential_stability.py): its amplification
reduces to the exact flow and to classical RK4 where it must, it flags the scenes of example 1's
neighbourhood that diverge at dt = 0.1 s, simulate warns of them and says unstable_step, a sweep
says unstable_step, and auto never runs the scheme past it (issue 25, item 6)."""
import math
import warnings

import numpy as np
import pytest
from scipy.linalg import expm

import sweepbeam as sb
from sweepbeam.exponential import propagators_of
from sweepbeam.exponential_stability import GROWTH_LIMIT, amplification, step_growth
from sweepbeam.scenes import PAPER_MATERIAL

# Two scenes of the 16 x 16 grid of sweeps/etdrk4_stability.py (Omega_s 3-9 rad/s, L 9-10.75 m,
# T_s = 15 s, t_end = 20 s, dt = 0.1 s, condensed, etdrk4): one that diverges (growth 7.0
# e-folds) and example 1 itself, which does not (0.13).
DIVERGING = (6.2, 9.0 + 14 * 1.75 / 15)
DT = 0.1
ETD = dict(integrator="etdrk4", axial="condensed")


def scene(omega_s, length):
    return sb.Scene(sb.Beam(L=length, **PAPER_MATERIAL), "cantilever", sb.SpinUp(omega_s, 15.0),
                    20.0)


def test_the_amplification_is_the_exact_flow_without_a_remainder_and_rk4_without_a_linear_part():
    """B = 0: R = e^{hA} (the scheme integrates the linear part exactly); A = 0: the scheme is
    classical RK4, whose amplification is the Taylor polynomial of e^{hB} to fourth order.
    Both to round-off (1e-12 of matrices of norm ~1)."""
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(6, 6)), rng.normal(size=(6, 6))
    h = 0.3
    exact = amplification(propagators_of(a, h), np.zeros((1, 6, 6)))[0]
    assert np.allclose(exact, expm(h * a), atol=1e-12)
    rk4 = amplification(propagators_of(np.zeros((6, 6)), h), b[None])[0]
    hb = h * b
    taylor = sum(np.linalg.matrix_power(hb, k) / math.factorial(k) for k in range(5))
    assert np.allclose(rk4, taylor, atol=1e-12)


def test_the_check_flags_the_diverging_scene_and_passes_example_1():
    flagged = step_growth(scene(*DIVERGING), "proposed", (2, 3, 2, 3), True, DT)
    example = step_growth(sb.paper_example(1), "proposed", (2, 3, 2, 3), True, DT)
    # measured 6.96 and 0.13 e-folds: the limit of 1 separates them with room on both sides
    assert flagged > 5 * GROWTH_LIMIT and example < 0.5 * GROWTH_LIMIT


def test_simulate_warns_and_says_unstable_step():
    with pytest.warns(RuntimeWarning, match=r"dt = 0.1 s is past the exponential RK4's "
                                            r"stability limit on this scene: .* e\^6\.9"):
        ds = sb.simulate(scene(*DIVERGING), "proposed", dt=DT, **ETD)
    assert ds.attrs["status"] == "unstable_step" and ds.attrs["step_growth"] > GROWTH_LIMIT
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        ok = sb.simulate(sb.paper_example(1), "proposed", dt=DT, **ETD)
    assert ok.attrs["status"] == "ok" and ok.attrs["step_growth"] < GROWTH_LIMIT


def test_a_sweep_says_unstable_step_for_the_scenes_the_check_flags():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = sb.sweep({"support": "cantilever", "formulations": ["proposed"], "t_end": 20.0,
                       "dt": DT, **ETD,
                       "grid": {"omega_s": [6.0, DIVERGING[0]], "T_s": [15.0],
                                "L": [10.0, DIVERGING[1]]}}, progress=False)
    status = ds.status.sel(formulation="proposed", T_s=15.0)
    assert int(status.sel(omega_s=DIVERGING[0], L=DIVERGING[1])) == sb.Status.UNSTABLE_STEP
    assert int(status.sel(omega_s=6.0, L=10.0)) == sb.Status.OK
    # classify keeps the sweep's flag (no RK4 step limit applies to the exponential RK4)
    classified = sb.classify(ds, reference="proposed")
    assert int(classified.status.sel(formulation="proposed", T_s=15.0, omega_s=DIVERGING[0],
                                     L=DIVERGING[1])) == sb.Status.UNSTABLE_STEP


def test_auto_never_runs_the_exponential_rk4_past_its_check():
    """With samples 25 ms apart auto's ladder reaches 0.1 s, where this scene's exponential
    RK4 gains 7 e-folds: auto takes a shorter step (or RK4), one its check passes."""
    target = scene(*DIVERGING)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = sb.simulate(target, output_interval=0.025)
    assert ds.attrs["status"] == "ok"
    # measured: the exponential RK4 at 0.05 s (so the check below is exercised, not skipped)
    assert ds.attrs["integrator"] == "etdrk4" and ds.attrs["dt"] < DT
    assert step_growth(target, "proposed", tuple(ds.attrs["modes"]), True,
                       ds.attrs["dt"]) <= GROWTH_LIMIT
