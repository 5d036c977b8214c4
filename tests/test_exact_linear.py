"""The exact beam linearized: about the straight beam at rest (Euler-Bernoulli's frequencies) and
about the straight state spinning at constant speed (the Campbell analysis of sweepbeam.stability).
"""
import numpy as np
import pytest
from scipy.linalg import eigh
from scipy.optimize import brentq

import sweepbeam as sb
from sweepbeam import exact
from sweepbeam.modes import clamped_free_roots
from sweepbeam.scenes import PAPER_MATERIAL
from sweepbeam.stability import NONE, critical_speed, eigenanalysis

ELEMENTS = 16


def beam(length):
    return sb.Beam(L=length, **PAPER_MATERIAL)


def rest_frequencies(support, length, count=3):
    """(bending, axial) lowest frequencies per sqrt(c_b), sqrt(c_a): at rest the straight beam's
    axial (x) and lateral (y) motions decouple exactly, so each block is its own eigenproblem."""
    b = beam(length)
    mesh = exact.build_mesh(support, ELEMENTS)
    mass, _, stiffness, n_axial = exact.linearization(mesh, b.c_axial, b.c_bending, 0.0,
                                                      mesh.q_rest)
    lateral = slice(n_axial, None)
    axial = slice(0, n_axial)
    assert np.max(np.abs(stiffness[axial, lateral])) == 0.0
    bend = np.sqrt(eigh(stiffness[lateral, lateral], mass[lateral, lateral], eigvals_only=True))
    stretch = np.sqrt(eigh(stiffness[axial, axial], mass[axial, axial], eigvals_only=True))
    return bend[:count] / np.sqrt(b.c_bending), stretch[:count] / np.sqrt(b.c_axial)


@pytest.mark.parametrize("support", ["cantilever", "pinned"])
def test_frequencies_at_rest_are_euler_bernoullis(support):
    bend, stretch = rest_frequencies(support, 10.0)
    i = np.arange(1, 4)
    if support == "cantilever":
        expected_bend = clamped_free_roots(3) ** 2                 # (beta_i L)^2
        expected_axial = (2 * i - 1) * np.pi / 2                   # clamped-free bar
    else:
        expected_bend = (i * np.pi) ** 2                           # pinned-pinned
        expected_axial = i * np.pi                                 # bar held at both ends
    # Hermite cubics converge as h^4 in frequency: at 16 elements the third bending frequency of
    # the cantilever is off by 4e-5 (measured; the first by 1e-8), the axial ones by less; 1e-4
    # is 2.5 times that and fails for any error in the stiffness or mass of an element.
    np.testing.assert_allclose(bend, expected_bend, rtol=1e-4)
    np.testing.assert_allclose(stretch, expected_axial, rtol=1e-4)


def axial_strain_scale(b, omega):
    """The largest centrifugal strain of the spinning straight cantilever, rho Omega^2 L^2 / 2 EA:
    the order of every term in which the exact and the von Karman linearizations differ."""
    return b.rho * omega**2 * b.L**2 / (2 * b.EA)


def test_spinning_cantilever_frequencies_agree_with_campbell():
    b = beam(10.0)
    omegas = np.array([3.0, 6.0, 12.0])
    # The proposed method converged in modes (its first frequency moves by < 3e-5 from these to
    # (12, 14, 12, 14)); it shares the linearized physics except O(eps) terms.
    reference = sb.campbell("proposed", "cantilever", omega=omegas, beam=b, modes=(8, 10, 8, 10))
    mesh = exact.build_mesh("cantilever", ELEMENTS)
    for k, omega in enumerate(omegas):
        q = exact.spinning_straight_state(mesh, b.c_axial, b.c_bending, omega)
        modes = eigenanalysis(*exact.linearization(mesh, b.c_axial, b.c_bending, omega, q))
        assert modes.instability == NONE
        expected = reference.frequency.values[k, :2]
        # The exact beam differs from von Karman's by terms of the order of the axial strain
        # (e.g. its curvature per deformed length, kappa / (1 + eps)): measured 0.4 to 2.7 times
        # the strain scale; 5 times allows for it and fails for any error of the linearization
        # itself (a missing centrifugal softening moves the first frequency by ~40 %).
        tolerance = 5 * axial_strain_scale(b, omega)
        np.testing.assert_allclose(modes.frequency[:2], expected, rtol=tolerance)


def test_cantilever_has_no_critical_speed_like_campbells():
    """The in-plane first frequency of the spinning cantilever stays above zero: the tension
    outruns the softening -Omega^2 m, in the exact beam as in the proposed one (sweepbeam's
    critical_speed finds none up to 10 omega_1); only the linear model loses stability, at
    omega_1, where this frequency vanishes for it."""
    b = beam(10.0)
    omega_1 = clamped_free_roots(1)[0] ** 2 * np.sqrt(b.c_bending)
    assert np.isnan(critical_speed(b, "cantilever", "proposed", 10 * omega_1)[0])
    assert critical_speed(b, "cantilever", "linear", 10 * omega_1)[0] == pytest.approx(omega_1,
                                                                                       rel=1e-6)
    mesh = exact.build_mesh("cantilever", ELEMENTS)
    lowest = []
    for omega in np.linspace(0.5, 10.0, 8) * omega_1:
        q = exact.spinning_straight_state(mesh, b.c_axial, b.c_bending, omega)
        modes = eigenanalysis(*exact.linearization(mesh, b.c_axial, b.c_bending, omega, q))
        assert modes.instability == NONE
        lowest.append(modes.frequency[0])
    assert min(lowest) > omega_1  # stiffened, far from vanishing


def test_pinned_buckling_speed_agrees_with_campbell():
    """The pinned beam held at both ends buckles where its straight state's stiffness
    K_t - Omega^2 M turns indefinite (the compressed outer part, N = rho Omega^2 (L^2/6 - x^2/2));
    sweepbeam.stability finds the speed for the proposed method."""
    b = beam(20.0)
    mesh = exact.build_mesh("pinned", ELEMENTS)

    def lowest_stiffness(omega):
        q = exact.spinning_straight_state(mesh, b.c_axial, b.c_bending, omega)
        mass, _, stiffness, _ = exact.linearization(mesh, b.c_axial, b.c_bending, omega, q)
        return eigh(stiffness, mass, eigvals_only=True)[0]

    speed = brentq(lowest_stiffness, 1.0, 4.0, xtol=1e-12)
    reference, kind = critical_speed(b, "pinned", "proposed", 4.0, modes=(8, 12, 9, 12))
    assert kind != NONE
    # Measured 2.181870 (exact, 16 elements; 32 give 2.181859) against 2.181867 (proposed,
    # converged to 1e-5 in modes); the strain here is ~1e-5.  2e-5 relative covers both
    # discretizations and fails for a buckling load off by the proposed method's default modes
    # (2.2168, 1.6 %).
    assert speed == pytest.approx(reference, rel=2e-5)
