"""Axial modes condensed quasi-statically (simulate(..., axial="condensed")).

The condensed model keeps the axial inertia only to first order: q1 solves the axial equation
with the inertia of the foreshortening at every evaluation, and q1' is the time derivative of
the static solution.  It should agree with the dynamic model to the size of what is dropped,
and let RK4 take steps set by the bending alone.
"""
import numpy as np
import pytest

from sweepbeam import ConstantSpin, build_model, paper_example, simulate
from sweepbeam.baseline import ModalEquations
from sweepbeam.kernels.batch import RK4
from sweepbeam.kernels.motion import condensed_state_derivative
from sweepbeam.kernels.spin import spin_rate
from sweepbeam.drive import EMPTY_TABLE, spin_up_rows
from sweepbeam.kernels.trajectory import integrate_trajectory
from sweepbeam.kernels.workspace import make_workspace
from sweepbeam.reference import max_change, peak, reference_solution

C_AXIAL, C_BENDING = 2.8e7 / 1.2 / 10**2, 1.4e4 / 1.2 / 10**4
CASES = [
    ("cantilever", "proposed", (2, 3, 2, 3)),
    ("cantilever", "hdv", (2, 3, 2, 3)),
    ("pinned", "naive", (2, 3, 3, 3)),
    ("pinned", "proposed", (3, 4, 4, 4)),
]


def _derivative(model, y, t, omega_s=6.0, t_s=15.0):
    dy = np.empty_like(y)
    w, wd = spin_rate(t, omega_s, t_s)
    condensed_state_derivative(model, y, w, wd, C_AXIAL, C_BENDING, make_workspace(model), dy)
    return dy


@pytest.mark.parametrize("support, formulation, modes", CASES)
def test_condensed_state_carries_the_axial_inertia_of_the_foreshortening(support, formulation,
                                                                          modes):
    """At the condensed (q1, q1') the full equations give the axial acceleration of the
    foreshortening, and the condensed lateral acceleration is the full model's at that state.

    Rebuilt here with dense solves (not the kernel's axial eigenvectors): q1s solves the static
    axial equation A q1s = F, q2''_s is the full lateral acceleration at (q1s, q2, 0, q2'), and
    w = h(q2', q2') + h(q2, q2''_s).  The condensed q1 is q1s + A^-1 m11 A^-1 c_a g^T w, so the
    full model's axial acceleration there is m11^-1 (F - A q1) = -A^-1 c_a g^T w.  Both hold to
    round-off of the solves (1e-12 of the terms).
    """
    dynamic = build_model(support, formulation, *modes)
    condensed = build_model(support, formulation, *modes, axial="condensed")
    rng = np.random.default_rng(3)
    n, n1 = modes[0] + modes[1], modes[0]
    y = np.concatenate([0.03 * rng.normal(size=n), 0.3 * rng.normal(size=n)])
    dy = _derivative(condensed, y, 7.0)  # fills the algebraic slots of y
    full = ModalEquations(dynamic, C_AXIAL, C_BENDING, 6.0, 15.0)
    omega, _ = spin_rate(7.0, 6.0, 15.0)
    g = dynamic.g
    stiffness = C_AXIAL * (dynamic.k1 + g.T @ g) - omega**2 * dynamic.m11
    unloaded = y.copy()
    unloaded[:n1], unloaded[n:n + n1] = 0.0, 0.0
    static = unloaded.copy()
    static[:n1] = np.linalg.solve(stiffness, dynamic.m11 @ full(7.0, unloaded)[n:n + n1])
    q2, v2, a2 = y[n1:n], y[n + n1:], full(7.0, static)[n + n1:]
    w = np.einsum("kjm,j,m->k", dynamic.h, v2, v2) + np.einsum("kjm,m,j->k", dynamic.h, q2, a2)
    load = np.linalg.solve(stiffness, C_AXIAL * g.T @ w)
    np.testing.assert_allclose(y[:n1], static[:n1] + np.linalg.solve(stiffness, dynamic.m11 @ load),
                               rtol=0, atol=1e-12 * np.abs(y[:n1]).max())
    at_condensed = full(7.0, y)
    # Round-off against the axial terms that cancel at the static solution.
    axial_scale = np.abs(full(7.0, unloaded)[n:n + n1]).max()
    np.testing.assert_allclose(at_condensed[n:n + n1], -load, rtol=0, atol=1e-12 * axial_scale)
    scale = np.abs(at_condensed[n + n1:]).max()
    np.testing.assert_allclose(dy[n + n1:], at_condensed[n + n1:], rtol=0, atol=1e-13 * scale)
    np.testing.assert_array_equal(dy[n:n + n1], 0.0)


@pytest.mark.compile_heavy  # the only user of the condensed RK4 integrate_trajectory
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
    states = integrate_trajectory(model, RK4, C_AXIAL, C_BENDING, spin_up_rows(6.0, 0.0),
                                  EMPTY_TABLE, dt, n_steps, 1, y0)
    q1, v1 = states[:, :2], states[:, 5:7]
    rate = (q1[2:] - q1[:-2]) / (2 * dt)
    np.testing.assert_allclose(v1[1:-1], rate, rtol=0, atol=1e-3 * np.abs(v1).max())


@pytest.mark.parametrize("example, expected", [(1, 1.5e-5), (2, 2.4e-7)])
def test_condensed_agrees_with_dynamic_on_the_paper_examples(example, expected):
    """Condensation error against the step-converged dynamic solution.

    Without the axial inertia the residual vibration after the spin-up runs slow by the share of
    the axial kinetic energy of the foreshortening (slope^2 ~ 1e-3 of the lateral mass): 1.4e-4 m
    on example 1 and 3e-5 m on example 2.  With its first-order correction: measured 1.5e-5 m and
    2.4e-7 m, the rest being of order (omega_bending / omega_axial)^2 = (10 / 759)^2 ~ 2e-4 of
    the correction and the other terms of the quasi-static series.  The test allows twice the
    measured figure, so dropping the correction (10x and 100x more) or q1' from the Coriolis
    force (8e-3 m) fails, while step-size noise (below 1e-8 m at dt = 5 ms) does not.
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
    # (dt * omega_max = 23 > 2.785: simulate warns and names the status unstable_step)
    with pytest.warns(RuntimeWarning, match="past RK4's stability limit"):
        assert simulate(scene, "proposed", dt=0.01).attrs["status"] == "unstable_step"
    fast = simulate(scene, "proposed", axial="condensed", dt=0.01)
    assert fast.attrs["status"] == "ok"
    assert max_change(fast.u2_probe, dynamic.u2_probe) < 3e-4


def test_newmark_on_the_condensed_model_converges_and_stays_stable_at_small_steps():
    """Newmark's condensed axial rows take the axial inertia with q2', q2'' of the step's start:
    a lag of first order in dt.  Measured against the converged dynamic solution of example 1:
    8.3e-7 m at 1 ms and 4.2e-7 m at 0.5 ms (first order, as the lag says).  Taking the inertia
    at the end-of-step iterate instead made 0.5 ms steps diverge at 11.7 s, hence the small step.
    RK4 on the condensed model converges to 1.5e-5 m of the dynamic solution (its q1' is the rate
    of the static solution alone); the two integrators are allowed twice that apart.
    """
    scene = paper_example(1)
    reference, _ = reference_solution(1)
    errors = []
    for dt, every in ((0.001, 10), (0.0005, 20)):
        run = simulate(scene, "proposed", integrator="newmark", axial="condensed", dt=dt,
                       output_interval=dt * every)
        assert run.attrs["status"] == "ok"
        errors.append(max_change(run.u2_probe, reference.u2_probe))
    assert errors[1] < errors[0] < 2e-6
    rk4 = simulate(scene, "proposed", axial="condensed", dt=0.0025, output_interval=0.01)
    assert max_change(rk4.u2_probe, run.u2_probe) < 3e-5


def test_dynamic_is_the_default_and_bad_values_are_named():
    scene = paper_example(1, t_end=1.0)
    a = simulate(scene, "proposed")
    b = simulate(scene, "proposed", axial="dynamic")
    np.testing.assert_array_equal(a.u2_probe, b.u2_probe)
    assert b.attrs["axial"] == "dynamic"
    with pytest.raises(ValueError, match="axial"):
        simulate(scene, "proposed", axial="static")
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
