"""Axial modes condensed quasi-statically (simulate(..., axial="condensed")).

The condensed model drops the axial inertia m11 q1'': q1 solves the axial equation at every
evaluation and q1' is the time derivative of that solution.  It should agree with the dynamic
model to the size of the dropped inertia, and let RK4 take steps set by the bending alone.
"""
import numpy as np
import pytest

from sweepbeam import ConstantSpin, build_model, paper_example, simulate
from sweepbeam.baseline import ModalEquations
from sweepbeam.kernels.batch import RK4
from sweepbeam.kernels.motion import condensed_state_derivative
from sweepbeam.kernels.spin import spin_rate
from sweepbeam.kernels.trajectory import integrate_trajectory
from sweepbeam.reference import max_change, peak, reference_solution

C_AXIAL, C_BENDING = 2.8e7 / 1.2 / 10**2, 1.4e4 / 1.2 / 10**4
CASES = [
    ("cantilever", "proposed", (2, 3, 2, 3)),
    ("cantilever", "hdv", (2, 3, 2, 3)),
    ("pinned", "naive", (2, 3, 3, 3)),
    ("pinned", "proposed", (3, 4, 4, 4)),
]


def _derivative(model, y, t, omega_s=6.0, t_s=15.0):
    n1, n2, nu = model.m11.shape[0], model.m22.shape[0], model.g.shape[0]
    buffers = (np.empty(nu), np.empty((nu, n2)), np.empty(n1), np.empty(n2), np.empty(n1),
               np.empty(n2))
    dy = np.empty_like(y)
    w, wd = spin_rate(t, omega_s, t_s)
    condensed_state_derivative(model, y, w, wd, C_AXIAL, C_BENDING, *buffers, dy)
    return dy


@pytest.mark.parametrize("support, formulation, modes", CASES)
def test_condensed_state_solves_the_static_axial_equation(support, formulation, modes):
    """At the condensed (q1, q1') the full equations give zero axial acceleration, and the
    condensed lateral acceleration is the full model's at that state."""
    dynamic = build_model(support, formulation, *modes)
    condensed = build_model(support, formulation, *modes, axial="condensed")
    rng = np.random.default_rng(3)
    n = modes[0] + modes[1]
    y = np.concatenate([0.03 * rng.normal(size=n), 0.3 * rng.normal(size=n)])
    dy = _derivative(condensed, y, 7.0)  # fills the algebraic slots of y
    n1 = modes[0]
    full = ModalEquations(dynamic, C_AXIAL, C_BENDING, 6.0, 15.0)(7.0, y)
    scale = np.abs(full[n + n1:]).max()
    np.testing.assert_allclose(full[n:n + n1], 0.0, atol=1e-12 * scale)
    np.testing.assert_allclose(dy[n + n1:], full[n + n1:], rtol=0, atol=1e-13 * scale)
    np.testing.assert_array_equal(dy[n:n + n1], 0.0)


def test_condensed_axial_rate_is_the_time_derivative_of_q1():
    """q1' in the algebraic slots equals d/dt of the condensed q1 along a trajectory.

    At constant spin the only approximation in q1' is the single fixed-point pass over the
    Coriolis coupling: q2'' is taken at q1' = 0, which leaves q1' off by the relative factor
    4 omega^2 m21 A^-1 m12 / m22 ~ 4 omega^2 / omega_axial^2 = 2.5e-4 here (it enters the lateral
    equation only at the square of that); central differences of q1 over dt = 1e-4 s add
    (omega dt)^2 / 6 ~ 1e-7 for the ~10 rad/s bending motion.  Allowed: 1e-3 of max |q1'|.
    """
    model = build_model("cantilever", "proposed", 2, 3, 2, 3, axial="condensed")
    y0 = np.zeros(10)
    y0[2], y0[7] = 0.02, 0.1  # a deflected, moving first bending mode
    dt, n_steps = 1e-4, 4000
    states = integrate_trajectory(model, RK4, C_AXIAL, C_BENDING, 6.0, 0.0, dt, n_steps, 1, y0)
    q1, v1 = states[:, :2], states[:, 5:7]
    rate = (q1[2:] - q1[:-2]) / (2 * dt)
    np.testing.assert_allclose(v1[1:-1], rate, rtol=0, atol=1e-3 * np.abs(v1).max())


@pytest.mark.parametrize("example, expected", [(1, 1.4e-4), (2, 2.9e-5)])
def test_condensed_agrees_with_dynamic_on_the_paper_examples(example, expected):
    """Condensation error against the step-converged dynamic solution.

    The dropped axial inertia is of relative size (omega_lateral / omega_axial)^2: the first axial
    frequency is 759 rad/s (cantilever, 10 m) and the lateral motion after spin-up is near
    10 rad/s, so (10 / 759)^2 = 1.7e-4 of the 0.58 m peak, 1e-4 m: measured 1.4e-4 m on example
    1 and 2.9e-5 m on example 2 (0.15 m peak, axial modes at 2 x 535 rad/s).  The test allows
    twice the measured figure, so a regression of the model (e.g. dropping q1' from the Coriolis
    force, 8e-3 m) fails, while step-size noise (below 1e-8 m at dt = 5 ms) does not.
    """
    reference, _ = reference_solution(example)
    condensed = simulate(paper_example(example), "proposed", axial="condensed", dt=0.005)
    assert condensed.attrs["status"] == "ok"
    error = max_change(condensed.u2_probe, reference.u2_probe)
    assert error < 2 * expected
    assert abs(peak(condensed.u2_probe) - peak(reference.u2_probe)) < 2 * expected


def test_condensation_allows_a_much_larger_rk4_step():
    scene = paper_example(1)
    dynamic = simulate(scene, "proposed")
    condensed = simulate(scene, "proposed", axial="condensed")
    # The default steps: dynamic is held by the 2277 rad/s axial mode, condensed by the bending.
    assert condensed.attrs["dt"] >= 10 * dynamic.attrs["dt"]
    # At the 10 ms output interval as the step, the dynamic model blows up and the condensed
    # one stays within its model error of the converged dynamic solution.
    assert simulate(scene, "proposed", dt=0.01).attrs["status"] == "diverged"
    fast = simulate(scene, "proposed", axial="condensed", dt=0.01)
    assert fast.attrs["status"] == "ok"
    assert max_change(fast.u2_probe, dynamic.u2_probe) < 3e-4


def test_newmark_and_rk4_solve_the_same_condensed_model():
    """Both integrators converge to one condensed solution (Newmark is second order: at 1 ms
    its error on this scene is ~1e-6 m, see the speed chart)."""
    scene = paper_example(1, t_end=8.0)
    rk4 = simulate(scene, "proposed", axial="condensed", dt=0.0025)
    newmark = simulate(scene, "proposed", integrator="newmark", axial="condensed", dt=0.001)
    assert max_change(rk4.u2_probe, newmark.u2_probe) < 1e-5
    assert max_change(rk4.u1_probe, newmark.u1_probe) < 1e-6


def test_dynamic_is_the_default_and_bad_values_are_named():
    scene = paper_example(1, t_end=1.0)
    a = simulate(scene)
    b = simulate(scene, axial="dynamic")
    np.testing.assert_array_equal(a.u2_probe, b.u2_probe)
    assert b.attrs["axial"] == "dynamic"
    with pytest.raises(ValueError, match="axial"):
        simulate(scene, axial="static")
    with pytest.raises(ValueError, match="axial"):
        build_model("cantilever", "proposed", 2, 3, 2, 3, axial="quasi")


def test_condensed_constant_spin_starts_from_the_static_stretch():
    """At constant spin from rest the condensed beam starts with its centrifugal stretch (no
    axial vibration to excite), so the probe's u1 at t = 0 is already the static value."""
    scene = paper_example(1, t_end=0.5)
    scene = type(scene)(scene.beam, scene.support, ConstantSpin(3.0), 0.5)
    ds = simulate(scene, "proposed", axial="condensed")
    assert ds.u1_probe[0] > 0  # stretched outward
    np.testing.assert_allclose(ds.u1_probe[0], ds.u1_probe[1], rtol=1e-2)
