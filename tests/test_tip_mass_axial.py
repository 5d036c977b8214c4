"""The cantilever's axial modes with a tip mass (sweepbeam/modes.py, tip_mass_bar_roots): the bar
with the mass at its end, so that the proposed method's projected strain carries the tension the
mass pulls the free end with, and the method agrees with the exact beam on a tip-mass spin-up."""
import numpy as np
import pytest
from scipy.linalg import eigh

import sweepbeam as sb
from sweepbeam.body import Body
from sweepbeam.formulations import build_model
from sweepbeam.modes import tip_mass_bar_roots

BEAM = sb.Beam(rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7, L=10.0)


@pytest.mark.parametrize("mu", [0.0, 0.05, 0.25, 4.0])
def test_the_roots_solve_the_free_end_condition_and_give_the_axial_frequencies(mu):
    roots = tip_mass_bar_roots(6, mu)
    # cos b = mu b sin b, the free end's EA u' = m_t omega^2 u, to round-off of the root solve.
    np.testing.assert_allclose(np.cos(roots), mu * roots * np.sin(roots), atol=1e-13)
    assert np.all(np.diff(roots) > 0) and np.all((roots > np.arange(6) * np.pi)
                                                 & (roots <= np.arange(6) * np.pi + np.pi / 2))
    # The linear modal model of these modes with the tip mass has the bar's frequencies
    # beta_i sqrt(EA / rho) / L exactly: its modes are the bar's eigenfunctions (the Ritz
    # solution of an exact basis), to quadrature round-off.
    model = build_model("cantilever", "linear", 6, 2, 6, 2, body=Body(0.0, mu, 0.0, 0.0,
                                                                      "chordwise"))
    np.testing.assert_allclose(np.sqrt(eigh(model.k1, model.m11, eigvals_only=True)), roots,
                               rtol=1e-10)


def test_without_a_tip_mass_the_modes_are_the_free_bars():
    np.testing.assert_array_equal(tip_mass_bar_roots(5, 0.0),
                                  (2 * np.arange(1, 6) - 1) * np.pi / 2)


@pytest.mark.slow
def test_the_proposed_method_with_a_tip_mass_agrees_with_the_exact_beam():
    # 3 kg at the tip of example 1's beam (a quarter of its 12 kg), spun to 6 rad/s in 15 s: the
    # tip mass pulls the free end with 3 x 36 x 10 = 1080 N, half the beam's own centrifugal
    # tension at the root.
    scene = sb.Scene(BEAM, "cantilever", sb.SpinUp(6.0, 15.0), 20.0, tip_mass=3.0)
    truth = sb.simulate(scene, formulation="exact", elements=16)
    peak = np.abs(truth.u2_probe.values).max()
    errors = {}
    for modes in ((2, 3, 2, 3), (4, 5, 4, 5)):
        run = sb.simulate(scene, formulation="proposed", modes=modes, axial="condensed")
        every = round(run.attrs["dt"] * run.attrs["output_every"] / (truth.attrs["dt"]
                                                                    * truth.attrs["output_every"]))
        u, ref = run.u2_probe.values, truth.u2_probe.values[::every]
        n = min(u.size, ref.size)
        errors[modes] = np.abs(u[:n] - ref[:n]).max() / peak
    # The tip swings 0.10 L: the von Karman strain's own error there is 1-2 % (docs/validity:
    # 1 % at 0.06 L, 5 % at 0.16 L), measured 1.7 % of the peak over the history; with the free
    # bar's axial modes it was 18 % (10 % at the peak), and 4.5 % even at 8 modes.
    assert errors[(2, 3, 2, 3)] < 0.02
    # Converged in the modes: two more of each move the history by 0.05 % of the peak.
    assert abs(errors[(2, 3, 2, 3)] - errors[(4, 5, 4, 5)]) < 2e-3
