"""The SciPy baseline solves the same equations as the kernels (to round-off) and, through
solve_ivp, reaches the same probe history as sweepbeam's RK4."""
import numpy as np
import pytest

from sweepbeam import build_model, paper_example, simulate
from sweepbeam.baseline import ModalEquations, solve_scene, spin_rate
from sweepbeam.kernels.elastic import strain_and_forces, tangent_stiffness
from sweepbeam.kernels.motion import state_derivative
from sweepbeam.kernels.spin import spin_rate as kernel_spin_rate
from sweepbeam.reference import max_change

CASES = [
    ("cantilever", "linear", (2, 3, 2, 3)),
    ("cantilever", "hdv", (2, 3, 2, 3)),
    ("cantilever", "naive", (2, 3, 2, 3)),
    ("cantilever", "proposed", (3, 4, 3, 4)),
    ("pinned", "naive", (2, 3, 3, 3)),
    ("pinned", "proposed", (2, 3, 3, 3)),
    ("pinned", "hdv", (3, 2, 4, 2)),
]
# Scales of the paper's example 1 (c_axial = EA / rho L^2, c_bending = EI / rho L^4 in 1/s^2).
C_AXIAL, C_BENDING = 2.8e7 / 1.2 / 10**2, 1.4e4 / 1.2 / 10**4


def _equations_and_state(support, formulation, modes, seed=0):
    model = build_model(support, formulation, *modes)
    eqs = ModalEquations(model, C_AXIAL, C_BENDING, 6.0, 15.0)
    rng = np.random.default_rng(seed)
    # Deflections of a few per cent of L and velocities of order 1/s: the paper's range.
    y = np.concatenate([0.03 * rng.normal(size=eqs.n), 0.3 * rng.normal(size=eqs.n)])
    return model, eqs, y


def _kernel_buffers(model):
    n1, n2, nu = model.m11.shape[0], model.m22.shape[0], model.g.shape[0]
    return (np.empty(nu), np.empty((nu, n2)), np.empty(n1), np.empty(n2), np.empty(n1),
            np.empty(n2))


@pytest.mark.parametrize("t", [0.0, 4.2, 11.0, 15.0, 30.0])
def test_spin_rate_matches_kernel(t):
    assert spin_rate(t, 6.0, 15.0) == pytest.approx(kernel_spin_rate(t, 6.0, 15.0), abs=1e-15)
    assert spin_rate(t, 2.5, 0.0) == kernel_spin_rate(t, 2.5, 0.0)


@pytest.mark.parametrize("support, formulation, modes", CASES)
@pytest.mark.parametrize("t", [3.7, 18.0])
def test_rhs_matches_kernel_state_derivative(support, formulation, modes, t):
    model, eqs, y = _equations_and_state(support, formulation, modes)
    e, hq, f1, f2, r1, r2 = _kernel_buffers(model)
    dy = np.empty_like(y)
    w, wd = kernel_spin_rate(t, 6.0, 15.0)
    state_derivative(model, y, w, wd, C_AXIAL, C_BENDING, e, hq, f1, f2, r1, r2, dy)
    # Same sums in a different order: agreement to a few ulps of the largest term.
    np.testing.assert_allclose(eqs(t, y), dy, rtol=0, atol=1e-13 * np.abs(dy).max())


@pytest.mark.parametrize("support, formulation, modes", CASES)
def test_tangent_stiffness_matches_kernel(support, formulation, modes):
    model, eqs, y = _equations_and_state(support, formulation, modes, seed=1)
    e, hq, f1, f2, r1, r2 = _kernel_buffers(model)
    n1, n = eqs.n1, eqs.n
    kt = np.empty((n, n))
    strain_and_forces(model, y[:n1], y[n1:n], 4.0, C_AXIAL, C_BENDING, e, hq, f1, f2)
    tangent_stiffness(model, 4.0, C_AXIAL, C_BENDING, e, hq, kt)
    expected = eqs.tangent_stiffness(y[:n1], y[n1:n], 4.0)
    np.testing.assert_allclose(expected, kt, rtol=0, atol=1e-13 * np.abs(kt).max())


@pytest.mark.parametrize("support, formulation, modes", CASES)
@pytest.mark.parametrize("t", [3.7, 18.0])
def test_jacobian_matches_central_differences(support, formulation, modes, t):
    _, eqs, y = _equations_and_state(support, formulation, modes, seed=2)
    jac = eqs.jacobian(t, y)
    # The RHS is a cubic polynomial in y: central differences are exact up to h^2 times its third
    # derivative and round-off eps |f| / h; h = 1e-6 balances both near 1e-9 of the entries.
    h = 1e-6
    fd = np.empty_like(jac)
    for j in range(y.size):
        step = np.zeros_like(y)
        step[j] = h
        fd[:, j] = (eqs(t, y + step) - eqs(t, y - step)) / (2 * h)
    np.testing.assert_allclose(jac, fd, rtol=0, atol=1e-7 * np.abs(jac).max())


def test_probe_history_agrees_with_sweepbeam_rk4():
    """DOP853 at rtol 1e-9 reaches the RK4 history of paper example 1 (first 4 s).

    sweepbeam's RK4 at its default step is converged to ~1e-13 m on this scene (halving the step
    changes it by less; see sweepbeam.reference).  DOP853 keeps each step's local error below
    rtol |y| + atol, i.e. ~1e-9 of the 0.1 m-sized deflections; this undamped oscillation does not
    amplify errors, so the global error stays within a small multiple of that: 10 rtol max|u2|.
    """
    scene = paper_example(1, t_end=4.0)
    rtol = 1e-9
    rk4 = simulate(scene, "proposed", integrator="rk4", axial="dynamic")  # the baseline's model
    ivp = solve_scene(scene, "proposed", method="DOP853", rtol=rtol)
    assert ivp.attrs["status"] == "ok"
    np.testing.assert_allclose(ivp.time, rk4.time, rtol=0, atol=1e-12)
    scale = float(np.abs(rk4.u2_probe).max())
    assert max_change(ivp.u2_probe, rk4.u2_probe) < 10 * rtol * scale
    assert max_change(ivp.u1_probe, rk4.u1_probe) < 10 * rtol * scale


def test_implicit_solver_with_analytic_jacobian_agrees():
    """Radau with the analytic Jacobian on the stiff problem (axial modes near 2300 rad/s)."""
    scene = paper_example(1, t_end=4.0)
    rtol = 1e-6
    rk4 = simulate(scene, "proposed", integrator="rk4")
    ivp = solve_scene(scene, "proposed", method="Radau", rtol=rtol)
    assert ivp.attrs["status"] == "ok" and ivp.attrs["jacobian"] == 1 and ivp.attrs["njev"] > 0
    scale = float(np.abs(rk4.u2_probe).max())
    assert max_change(ivp.u2_probe, rk4.u2_probe) < 10 * rtol * scale


def test_bad_solver_is_named():
    with pytest.raises(ValueError, match="method"):
        solve_scene(paper_example(1), method="Euler")


@pytest.mark.parametrize("example", [1, 2])
def test_reference_is_step_converged(example):
    """The reference's last halving moved the history by less than 1e-7 m, after at least two
    halvings whose changes shrink (RK4's fourth order, or round-off once below ~1e-12 m)."""
    from sweepbeam.reference import MIN_HALVINGS, REFERENCE_TOLERANCE, reference_solution

    ds, rows = reference_solution(example)
    assert len(rows) >= MIN_HALVINGS + 1
    assert rows[-1].change < REFERENCE_TOLERANCE
    assert rows[-1].change <= max(rows[-2].change, 1e-12)
    assert rows[-1].dt == ds.attrs["dt"] and ds.attrs["status"] == "ok"
