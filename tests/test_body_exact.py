"""The exact beam with the beam's own additions (sweepbeam/exact.py, build_mesh): a tip body at
rest against the characteristic equation, a hub at speed against Rayleigh-Ritz, flapwise and
chordwise, and the free decay of its residual vibration at zeta omega_1 beside the modal model."""
import dataclasses

import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam import exact
from sweepbeam.body import Body, body_of
from sweepbeam.stability import eigenanalysis

from test_body import BEAM, SCALE, ritz_frequencies, tip_body_roots

ELEMENTS = 16


@pytest.mark.parametrize("mu,j", [(0.5, 0.0), (1.0, 0.05)])
def test_exact_frequencies_at_rest_with_a_tip_body(mu, j):
    mesh = exact.build_mesh("cantilever", ELEMENTS, body=Body(0.0, mu, j, 0.0, "chordwise"))
    got = np.sqrt(exact.lateral_eigenvalues_at_rest(mesh)[:3])
    # Hermite cubics hold a tip body's boundary conditions naturally (the moment and the shear
    # at the tip are free), so the element error is that of the bare beam, 4e-5 at the third
    # frequency of 16 elements (tests/test_exact_linear.py); 1e-4 fails for a wrong sign of j.
    np.testing.assert_allclose(got, tip_body_roots(mu, j) ** 2, rtol=1e-4)


@pytest.mark.parametrize("bending", ["flapwise", "chordwise"])
def test_exact_frequencies_at_speed_with_a_hub_match_rayleigh_ritz(bending):
    gamma, delta = 6.0, 1.0
    mesh = exact.build_mesh("cantilever", ELEMENTS, body=Body(delta, 0.0, 0.0, 0.0, bending))
    omega = gamma * SCALE
    q = exact.spinning_straight_state(mesh, BEAM.c_axial, BEAM.c_bending, omega)
    modes = eigenanalysis(*exact.linearization(mesh, BEAM.c_axial, BEAM.c_bending, omega, q))
    got = modes.frequency[modes.bending_share > 0.5][:3] / SCALE
    # The exact beam's tension is that of the stretched beam, larger than Ritz's inextensible
    # N(x) by the strain rho Omega^2 L^2 (1/2 + delta) / EA ~ 4e-5, and chordwise its Coriolis
    # coupling to the axial motion shifts by (2 Omega / omega_axial)^2 ~ 2e-4; 16 elements add
    # 4e-5 (at rest).  5e-4 is that sum with room, and a missing hub is off by 3 %.
    np.testing.assert_allclose(got, ritz_frequencies(gamma, delta, bending == "flapwise"),
                               rtol=5e-4)


@pytest.mark.parametrize("bending", ["flapwise", "chordwise"])
def test_exact_frequencies_at_speed_with_a_hub_and_a_tip_body_match_rayleigh_ritz(bending):
    gamma, delta, mu, j = 6.0, 0.5, 0.3, 0.01
    mesh = exact.build_mesh("cantilever", ELEMENTS, body=Body(delta, mu, j, 0.0, bending))
    omega = gamma * SCALE
    q = exact.spinning_straight_state(mesh, BEAM.c_axial, BEAM.c_bending, omega)
    modes = eigenanalysis(*exact.linearization(mesh, BEAM.c_axial, BEAM.c_bending, omega, q))
    got = modes.frequency[modes.bending_share > 0.5][:3] / SCALE
    # As with the hub alone (5e-4); the tip body's boundary conditions are natural for the
    # Hermite elements, so they converge as fast as the bare beam.
    expected = ritz_frequencies(gamma, delta, bending == "flapwise", mu=mu, j=j)
    np.testing.assert_allclose(got, expected, rtol=5e-4)


@pytest.mark.slow
def test_exact_residual_vibration_decays_at_zeta_omega_1_as_the_modal_model():
    zeta = 0.05
    scene = sb.Scene(BEAM, "cantilever", sb.SpinUp(0.3, 1.0), 12.0, damping_ratio=zeta,
                     tip_mass=0.2 * BEAM.rho * BEAM.L)
    omega_1 = tip_body_roots(scene.tip_mass_ratio, 0.0)[0] ** 2 * SCALE
    runs = {f: sb.simulate(scene, formulation=f) for f in ("exact", "proposed")}
    for formulation, ds in runs.items():
        late = ds.where(ds.time > 2.0, drop=True)
        u, t = late.u2_probe.values, late.time.values
        peaks = np.flatnonzero((np.abs(u[1:-1]) > np.abs(u[:-2]))
                               & (np.abs(u[1:-1]) >= np.abs(u[2:]))) + 1
        rate = -np.polyfit(t[peaks], np.log(np.abs(u[peaks])), 1)[0]
        # At 0.3 rad/s (gamma 0.28) the first mode is the mode at rest to O(gamma^2 / 12) ~ 1e-2
        # of the stiffening, which dissipates nothing: its decay rate is zeta omega_1 within
        # 1 %; the peaks on a 10 ms grid add 0.2 %.  Without damping this rate is 0.
        assert rate == pytest.approx(zeta * omega_1, rel=2e-2), formulation
    exact_u, modal_u = runs["exact"].u2_probe.values, runs["proposed"].u2_probe.values
    # Small deflections (1e-3 of L): the exact and von Karman beams agree to the proposed
    # method's modal truncation, 2 % of the peak (0.6 % on the paper's example 1).
    assert np.max(np.abs(exact_u - modal_u)) < 2e-2 * np.max(np.abs(exact_u))
    assert runs["exact"].attrs["damping_ratio"] == zeta


def test_paper_mesh_carries_an_empty_body():
    mesh = exact.build_mesh("cantilever", 8)
    assert not mesh.hub_shift.any() and list(mesh.body) == [0.0, 0.0, 1.0]
    tip = exact.build_mesh("cantilever", 8, body=body_of(dataclasses.replace(
        sb.paper_example(1), tip_mass=1.2)))
    # The tip mass is on the last node's position: the beam's mass plus m_t / (rho L) = 0.1.
    assert tip.ms.sum() - mesh.ms.sum() == pytest.approx(0.1, rel=1e-12)
