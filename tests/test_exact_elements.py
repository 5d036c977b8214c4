"""The cable element itself: forces are the gradient of the energy, the tangent is the
derivative of the forces, rigid motions cost no energy, and the mass matrix is the beam's."""
import numpy as np
import pytest

from sweepbeam import exact
from sweepbeam.kernels.exact_beam import strain_energy

C_AXIAL, C_BENDING = 30.0, 0.7  # O(1) and unequal, so that both energies show in every check


def state(mesh, size, seed=0):
    """A strongly deformed configuration: the straight beam plus random nodal offsets."""
    return mesh.q_rest + size * np.random.default_rng(seed).standard_normal(mesh.q_rest.size)


def energy(mesh, q):
    n_el = mesh.ms.shape[0] // 2 - 1
    return strain_energy(q, n_el, mesh.dn, mesh.d2n, mesh.wa, mesh.wb, C_AXIAL, C_BENDING)


@pytest.mark.parametrize("support", ["cantilever", "pinned"])
def test_force_is_the_energy_gradient_and_tangent_its_derivative(support):
    mesh = exact.build_mesh(support, 4)
    q = state(mesh, 0.1)
    force, tangent = exact.elastic_force_and_tangent(mesh, q, C_AXIAL, C_BENDING)
    step = 1e-6
    basis = np.eye(q.size)
    grad = np.array([(energy(mesh, q + step * e) - energy(mesh, q - step * e)) / (2 * step)
                     for e in basis])
    jac = np.array([(exact.elastic_force_and_tangent(mesh, q + step * e, C_AXIAL, C_BENDING)[0]
                     - exact.elastic_force_and_tangent(mesh, q - step * e, C_AXIAL, C_BENDING)[0])
                    / (2 * step) for e in basis]).T
    # Central differences err by O(step^2 f''') ~ 1e-12 relative plus round-off ~ eps/step ~ 1e-10
    # relative: 1e-7 of the largest entry is far above both and far below any wrong term.
    np.testing.assert_allclose(force, grad, rtol=0, atol=1e-7 * np.max(np.abs(force)))
    np.testing.assert_allclose(tangent, jac, rtol=0, atol=1e-7 * np.max(np.abs(tangent)))
    np.testing.assert_allclose(tangent, tangent.T, rtol=0, atol=1e-12 * np.max(np.abs(tangent)))


def test_rigid_motions_cost_nothing():
    """Cubic Hermite interpolation holds straight lines exactly, so a straight beam translated
    and turned by any angle has zero stretch and zero curvature: no energy, no force."""
    mesh = exact.build_mesh("cantilever", 6)
    angle, shift = 1.1, np.array([0.3, -2.0])
    turn = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    q = mesh.q_rest.reshape(-1, 2) @ turn.T
    q[0::2] += shift  # positions (not slopes) move with the translation
    q = q.reshape(-1)
    force, _ = exact.elastic_force_and_tangent(mesh, q, C_AXIAL, C_BENDING)
    assert energy(mesh, q) < 1e-28
    assert np.max(np.abs(force)) < 1e-12


def test_uniform_stretch_and_circle():
    """Closed-form energies: a uniform stretch eps gives c_a eps^2 / 2; a quarter circle of
    radius R (1 + eps) made of the beam stretched by eps has curvature 1 / (R (1 + eps)) per
    deformed length, so c_a eps^2 / 2 + c_b / (2 R^2 (1 + eps)^2), to the interpolation's O(h^4).
    """
    mesh = exact.build_mesh("cantilever", 16)
    eps = 0.01
    stretched = mesh.q_rest * (1 + eps)
    assert energy(mesh, stretched) == pytest.approx(0.5 * C_AXIAL * eps**2, rel=1e-12)
    radius = 2 / np.pi
    s = mesh.q_rest[0::4]
    arc = np.zeros_like(mesh.q_rest)
    arc[0::4], arc[1::4] = radius * np.sin(s / radius), radius * (1 - np.cos(s / radius))
    arc[2::4], arc[3::4] = np.cos(s / radius), np.sin(s / radius)
    arc *= 1 + eps
    expected = 0.5 * C_AXIAL * eps**2 + 0.5 * C_BENDING / (radius * (1 + eps)) ** 2
    # The Hermite arc's own stretch and curvature err by O(h^4) ~ 1e-6 at 16 elements; 1e-4
    # leaves room and fails for the curvature (r' x r'') / |r'|^2, 2 eps = 2 % higher here.
    assert energy(mesh, arc) == pytest.approx(expected, rel=1e-4)


def test_mass_matrix_is_the_beams():
    """Mass 1 per (rho L) in each direction, centre of mass at L/2, moment of inertia about the
    root L^3/3, all exact for the Hermite mass matrix since x and x^2 are interpolated exactly."""
    mesh = exact.build_mesh("cantilever", 5)
    mass = exact.dense_mass(mesh)
    unit = np.zeros(mesh.q_rest.size)
    unit[0::4] = 1.0
    assert unit @ mass @ unit == pytest.approx(1.0, rel=1e-13)
    assert unit @ mass @ mesh.q_rest == pytest.approx(0.5, rel=1e-13)
    assert mesh.q_rest @ mass @ mesh.q_rest == pytest.approx(1 / 3, rel=1e-13)
