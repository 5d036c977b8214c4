"""The Jacobi integral h = T2 - T0 + V is conserved at constant spin (docs/model.md, "Conservation"),
and the integrators' drift of it shrinks at their order as dt shrinks."""
import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam.drive import EMPTY_TABLE, spin_up_rows
from sweepbeam.energy import jacobi_integral
from sweepbeam.formulations import build_model
from sweepbeam.kernels.batch import NEWMARK, RK4
from sweepbeam.kernels.trajectory import integrate_trajectory

BEAM = sb.Beam(rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7, L=10.0)
OMEGA = 3.0
T_END = 1.0


def energy_drift(formulation, method, dt, support="cantilever", modes=(2, 3, 2, 3)):
    model = build_model(support, formulation, *modes)
    n = modes[0] + modes[1]
    y0 = np.zeros(2 * n)
    # A large lateral swing (q2 = 0.5 m on a 10 m beam) so the membrane terms are far from linear.
    y0[modes[0]] = 0.05
    y0[n + modes[0] + 1] = 0.02
    n_steps = int(round(T_END / dt))
    states = integrate_trajectory(model, method, BEAM.c_axial, BEAM.c_bending,
                                  spin_up_rows(OMEGA, 0.0), EMPTY_TABLE, dt,
                                  n_steps, 10, y0)
    h = jacobi_integral(model, states, OMEGA, BEAM.c_axial, BEAM.c_bending)
    assert np.all(np.isfinite(h))
    return np.max(np.abs(h - h[0])) / abs(h[0])


@pytest.mark.compile_heavy  # the only user of its integrate_trajectory scheme
@pytest.mark.parametrize("formulation", sb.FORMULATIONS)
def test_rk4_conserves_the_jacobi_integral_at_fourth_order(formulation):
    # The swing stretches the beam and excites the axial modes (2277 rad/s and the membrane
    # stiffening above it): omega dt from 0.23 down to 0.06 is RK4's asymptotic range.
    drifts = [energy_drift(formulation, RK4, dt) for dt in (1e-4, 5e-5, 2.5e-5)]
    rates = np.log2(np.array(drifts[:-1]) / np.array(drifts[1:]))
    # At least fourth order.  On oscillations RK4's energy error is in fact O(dt^5) per unit time
    # (|R(i w dt)|^2 = 1 - (w dt)^6 / 72 per step), and rates near 5 are what is measured.
    assert np.all((rates > 3.7) & (rates < 5.5)), (drifts, rates)
    assert drifts[-1] < 1e-4


@pytest.mark.compile_heavy  # the only user of its integrate_trajectory scheme
@pytest.mark.parametrize("formulation", sb.FORMULATIONS)
def test_newmark_conserves_the_jacobi_integral_at_second_order(formulation):
    drifts = [energy_drift(formulation, NEWMARK, dt) for dt in (2e-4, 1e-4, 5e-5)]
    if formulation in ("linear", "hdv"):
        # The average acceleration rule conserves the energy of a linear system exactly: only
        # round-off remains, growing with the number of steps (~1e4 steps * 1e-14).
        assert max(drifts) < 1e-9, drifts
        return
    rates = np.log2(np.array(drifts[:-1]) / np.array(drifts[1:]))
    # Second order, within 0.3: the measured rates are 1.9-2.4 (the coarse end still carries
    # the nonlinearity's higher-order terms).
    assert np.all((rates > 1.7) & (rates < 2.6)), (drifts, rates)
    # The naive model's spurious membrane stiffness makes it the hardest case: 1.2e-4 measured.
    assert drifts[-1] < 5e-4
