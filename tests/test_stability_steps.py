"""The integrators' step limits: RK4's measured on the modal model, Newmark bounded past it,
and the classification that tells an integrator blow-up from a physical one."""
import math

import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam.classify import DIVERGED, OK, RK4_STEP_LIMIT, UNSTABLE_STEP, classify, step_limit


def test_rk4_step_limit_is_reproduced_on_a_sweep_over_dt():
    limit, omega_max = step_limit(steps=20000)
    # Undamped modes sit on the imaginary axis, where RK4 is stable up to 2 sqrt(2) = 2.8284;
    # the 2.785 often quoted is the negative real axis.  With 20000 steps a growth of x1e4 is
    # seen from 1.8e-4 above the limit on, and the bisection stops at 1e-4: 1e-3 covers both.
    assert limit == pytest.approx(2.0 * math.sqrt(2.0), abs=1e-3)
    assert limit > 2.785 + 0.03
    assert RK4_STEP_LIMIT == pytest.approx(limit, abs=1e-3)
    assert omega_max > 2000.0  # the second axial mode of the 10 m beam sets it, not bending


def test_newmark_stays_bounded_past_the_rk4_limit():
    limit, omega_max = step_limit(integrator="newmark", high=50.0, steps=5000)
    assert math.isnan(limit)  # no divergence up to dt * omega_max = 50
    b = sb.Beam(L=10.0, rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7)
    y0 = np.zeros(10)
    y0[:5] = 1e-2
    for ratio in (3.0, 10.0):
        dt = ratio / omega_max
        scene = sb.Scene(b, "cantilever", sb.ConstantSpin(0.0), 5000 * dt)
        run = sb.simulate(scene, "linear", integrator="newmark", dt=dt, output_interval=10 * dt,
                          initial_state=y0)
        assert run.attrs["status"] == "ok"
        # The trapezoidal rule conserves each mode's energy on a linear system: the probe stays
        # within the sum of the modal amplitudes (a few times one coordinate), never growing.
        assert float(abs(run.u1_probe).max()) < 5 * 1e-2


@pytest.fixture(scope="module")
def fixed_step_sweeps():
    """A fixed 0.8 ms step over L: dt * omega_max = 18.2 m / L crosses the RK4 limit at 6.4 m."""
    # output_interval 0.04 s is 50 steps: t_end is a whole number of samples (0.05 s would be
    # 62.5 steps, which the sweep refuses rather than rounding).
    common = dict(support="cantilever", formulations=["proposed", "linear"], dt=8e-4, t_end=6.0,
                  output_interval=0.04, grid=dict(omega_s=[2.0, 8.0], T_s=[5.0], L=[4.0, 6.0, 8.0]))
    return {name: sb.sweep(dict(common, integrator=name), scheduler="threads", workers=2,
                           progress=False) for name in ("rk4", "newmark")}


def test_classification_flags_rk4_blow_up_as_unstable_step(fixed_step_sweeps):
    rk4 = classify(fixed_step_sweeps["rk4"], reference="proposed")
    ratio = rk4.dt_omega_max.sel(formulation="proposed", omega_s=2.0)
    np.testing.assert_allclose(ratio * rk4.L, 8e-4 * 2276.3 * 10.0, rtol=1e-3)  # ~ 1/L
    beyond = (rk4.dt_omega_max > RK4_STEP_LIMIT).broadcast_like(rk4.status)
    assert (rk4.status.where(beyond) == UNSTABLE_STEP).sum() == beyond.sum() > 0
    # Where the step is within the limit the proposed beam runs fine; the linear model at
    # 8 rad/s is far above its critical speed on L = 8 m (5.9 rad/s): a physical divergence.
    inside = rk4.sel(L=8.0)
    assert int(inside.status.sel(formulation="proposed").max()) == OK
    assert int(inside.status.sel(formulation="linear", omega_s=8.0).item()) == DIVERGED


def test_newmark_runs_the_same_grid_without_blowing_up(fixed_step_sweeps):
    newmark = fixed_step_sweeps["newmark"].sel(formulation="proposed")
    assert int(newmark.status.max()) == OK
    assert float(np.maximum(abs(newmark.u2_min), abs(newmark.u2_max)).max()) < 1.0
