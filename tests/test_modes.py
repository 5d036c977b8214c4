"""Mode functions: accurate to round-off for 16 modes of each kind (docs/model.md, mode functions)."""
import numpy as np
import pytest

from sweepbeam.integrals import gauss_points
from sweepbeam.modes import SUPPORTS, clamped_free_modes, clamped_free_roots

N = 16
XI, W = gauss_points(200)


def gram(a, b):
    return (a * W[:, None]).T @ b


def test_clamped_free_roots_solve_the_frequency_equation():
    beta = clamped_free_roots(N)
    np.testing.assert_allclose(beta[:4], [1.87510407, 4.69409113, 7.85475744, 10.99554073], atol=5e-9)
    # cos b cosh b = -1 evaluated as cos b + sech b, which is exact to round-off for large b.
    np.testing.assert_allclose(np.cos(beta) + 1 / np.cosh(beta), 0.0, atol=1e-14)
    # Roots approach (2i - 1) pi / 2 as 2 e^-b (cos b = -sech b), until that is below round-off.
    gap = beta - (2 * np.arange(1, N + 1) - 1) * np.pi / 2
    assert np.all(np.abs(gap[3:]) < 2.01 * np.exp(-beta[3:]) + 8 * np.finfo(float).eps * beta[3:])


def test_clamped_free_modes_are_orthonormal_eigenfunctions_to_round_off():
    beta = clamped_free_roots(N)
    phi = clamped_free_modes(XI, N)
    # Orthonormal in L2(0, 1) and K22 = diag(beta^4): both need every digit of the high modes,
    # which the textbook cosh/sinh form loses past the 8th (it cancels numbers of size e^beta).
    np.testing.assert_allclose(gram(phi, phi), np.eye(N), atol=1e-12)
    curv = clamped_free_modes(XI, N, 2)
    # Entries of size beta^4 summed over 200 points: round-off ~ 200 eps relative.
    scale = np.outer(beta, beta) ** 2
    np.testing.assert_allclose(gram(curv, curv) / scale, np.eye(N), atol=5e-11)
    ends = np.array([0.0, 1.0])
    np.testing.assert_allclose(clamped_free_modes(ends, N, 0)[0], 0.0, atol=1e-13)
    np.testing.assert_allclose(clamped_free_modes(ends, N, 1)[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(clamped_free_modes(ends, N, 2)[1] / beta**2, 0.0, atol=1e-12)
    np.testing.assert_allclose(clamped_free_modes(ends, N, 3)[1] / beta**3, 0.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(clamped_free_modes(ends, N, 0)[1]), 2.0, atol=1e-12)


def test_derivatives_match_finite_differences():
    x = np.linspace(0.05, 0.95, 7)
    h = 1e-5
    for d in range(3):
        fd = (clamped_free_modes(x + h, 8, d) - clamped_free_modes(x - h, 8, d)) / (2 * h)
        # Central differences err by h^2 f'''/6 ~ 1e-10 beta^3 relative.
        np.testing.assert_allclose(fd, clamped_free_modes(x, 8, d + 1), rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("support", ["cantilever", "pinned"])
def test_axial_and_bending_bases_are_orthogonal(support):
    basis = SUPPORTS[support]
    for funcs in (basis.axial(XI, N), basis.bending(XI, N)):
        g = gram(funcs, funcs)
        np.testing.assert_allclose(g - np.diag(np.diag(g)), 0.0, atol=1e-12)


@pytest.mark.parametrize("support", ["cantilever", "pinned"])
def test_axial_strain_basis_spans_the_axial_slopes(support):
    """span{psi1} must contain span{phi1,x}: the projection of each slope onto psi1 is exact."""
    basis = SUPPORTS[support]
    mu1 = 5
    psi = basis.axial_strain(XI, basis.min_axial_strain_count(mu1))
    slopes = basis.axial(XI, mu1, 1)
    coef = np.linalg.solve(gram(psi, psi), gram(psi, slopes))
    np.testing.assert_allclose(psi @ coef, slopes, atol=1e-10)


def test_pinned_strain_basis_without_the_constant_has_zero_mean():
    psi = SUPPORTS["pinned"].axial_strain(XI, 3, constant_strain=False)
    np.testing.assert_allclose(W @ psi, 0.0, atol=1e-14)
    assert abs(W @ SUPPORTS["pinned"].axial_strain(XI, 3)[:, 0] - 1.0) < 1e-14
