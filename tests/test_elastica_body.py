"""The elastica with the beam's own additions (sweepbeam/elastica.py): a tip body at rest against
the characteristic equation, a hub and a tip body at speed against Rayleigh-Ritz, flapwise and
chordwise, and Kelvin-Voigt damping's decay rate."""
import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam import elastica
from sweepbeam.body import Body

from test_body import SCALE, BEAM, ritz_frequencies, tip_body_roots


def lowest(model, c_bending, omega, count=3):
    roots = elastica.frequencies(model, c_bending, omega)
    return np.sort(np.abs(roots.imag))[::2][:count]


@pytest.mark.parametrize("mu,j", [(0.5, 0.0), (0.2, 0.005), (1.0, 0.05)])
def test_frequencies_at_rest_with_a_tip_body(mu, j):
    model = elastica.build_model(10, None, Body(0.0, mu, j, 0.0, "chordwise"))
    # With the tip body's shear and moment shapes in the basis (elastica.tip_functions) the
    # Ritz values converge fast: measured within 5e-7 of the characteristic equation's roots at
    # 10 functions (the bare clamped-free slopes were 1.4 % off in the second with j = 0.005,
    # 9 % with j = 0.05).  1e-5 holds them; a tip inertia left out is off by 1 % or more.
    np.testing.assert_allclose(lowest(model, 1.0, 0.0), tip_body_roots(mu, j) ** 2, rtol=1e-5)


@pytest.mark.parametrize("bending", ["flapwise", "chordwise"])
@pytest.mark.parametrize("delta,mu,j", [(1.0, 0.0, 0.0), (0.5, 0.5, 0.02)])
def test_frequencies_at_speed_with_a_hub_and_a_tip_body_match_rayleigh_ritz(bending, delta, mu,
                                                                             j):
    gamma = 6.0
    model = elastica.build_model(14, None, Body(delta, mu, j, 0.0, bending))
    got = lowest(model, BEAM.c_bending, gamma * SCALE) / SCALE
    expected = ritz_frequencies(gamma, delta, bending == "flapwise", mu=mu, j=j)
    # Ritz on ten polynomials is the same inextensible linear beam (tension N = delta (1 - xi)
    # + (1 - xi^2)/2 + mu (1 + delta), the softening, the tip body); the elastica's 14
    # functions converge algebraically on the spinning beam (the tension's shape is not theirs):
    # measured within 1e-5 of Ritz (2e-4 at 6, 3e-5 at 10).  3e-5 holds, a missing hub term is
    # off by 3 %, a missing tip body's by more.
    np.testing.assert_allclose(got, expected, rtol=3e-5)


def test_residual_vibration_decays_at_zeta_omega_1():
    zeta = 0.05
    scene = sb.Scene(BEAM, "cantilever", sb.SpinUp(0.3, 1.0), 12.0, damping_ratio=zeta,
                     tip_mass=0.2 * BEAM.rho * BEAM.L)
    omega_1 = tip_body_roots(scene.tip_mass_ratio, 0.0)[0] ** 2 * SCALE
    ds = sb.simulate(scene, formulation="elastica")
    late = ds.where(ds.time > 2.0, drop=True)
    u, t = late.u2_probe.values, late.time.values
    peaks = np.flatnonzero((np.abs(u[1:-1]) > np.abs(u[:-2])) & (np.abs(u[1:-1]) >= np.abs(u[2:])))
    rate = -np.polyfit(t[peaks + 1], np.log(np.abs(u[peaks + 1])), 1)[0]
    # As for the modal and exact beams (tests/test_body_exact.py): at 0.3 rad/s the first mode is
    # the mode at rest to 1e-2 of its stiffening, which dissipates nothing: the decay rate is
    # zeta omega_1 within 1 %, and the peaks on a 10 ms grid add 0.2 %.  Undamped it is 0.
    assert rate == pytest.approx(zeta * omega_1, rel=2e-2)
    undamped = sb.simulate(sb.Scene(BEAM, "cantilever", sb.SpinUp(0.3, 1.0), 12.0,
                                    tip_mass=scene.tip_mass), formulation="elastica")
    late = undamped.where(undamped.time > 2.0, drop=True).u2_probe.values
    assert np.abs(late[-300:]).max() > 0.9 * np.abs(late[:300]).max()
