"""Modal integrals: converged quadrature, the A122 kernel, and the powers of L of a length sweep."""
import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam.integrals import ModalIntegrals, gauss_points, modal_integrals, quadrature_order
from sweepbeam.kernels.a122 import a122
from sweepbeam.modes import SUPPORTS

MATRICES = [name for name in ModalIntegrals.SCALING]


@pytest.mark.parametrize("support,modes", [("cantilever", (8, 12, 8, 12)), ("pinned", (8, 12, 9, 12))])
def test_quadrature_order_is_converged(support, modes, monkeypatch):
    """Doubling the Gauss order changes no integral beyond round-off (relative 1e-12 of its size)."""
    base = modal_integrals(support, *modes)
    monkeypatch.setattr("sweepbeam.integrals.quadrature_order", lambda *c: 2 * quadrature_order(*c))
    modal_integrals.cache_clear()
    try:
        fine = modal_integrals(support, *modes)
    finally:
        modal_integrals.cache_clear()
    for name in MATRICES:
        a, b = getattr(base, name), getattr(fine, name)
        np.testing.assert_allclose(a, b, atol=1e-12 * np.abs(b).max(), err_msg=name)


def test_a122_kernel_matches_einsum_and_is_symmetric():
    rng = np.random.default_rng(1)
    psi, dphi, w = rng.normal(size=(30, 4)), rng.normal(size=(30, 5)), rng.random(30)
    got = a122(psi, dphi, w)
    np.testing.assert_allclose(got, np.einsum("g,gk,gj,gm->kjm", w, psi, dphi, dphi), rtol=1e-13)
    np.testing.assert_array_equal(got, got.transpose(0, 2, 1))


@pytest.mark.parametrize("support,modes", [("cantilever", (3, 4, 3, 4)), ("pinned", (3, 4, 4, 4))])
def test_scaled_integrals_equal_quadrature_in_physical_units(support, modes):
    """ModalIntegrals.scaled(beam) (powers of L) equals integrating over x in [0, L] directly."""
    beam = sb.Beam(rho=2.5, E=3.0e9, A=2.0e-3, I=7.0e-6, L=7.3)
    mu1, mu2, nu1, nu2 = modes
    basis = SUPPORTS[support]
    xi, w = gauss_points(120)
    x, wx, L = xi * beam.L, w * beam.L, beam.L
    phi1, phi1x = basis.axial(xi, mu1), basis.axial(xi, mu1, 1) / L
    phi2, phi2x, phi2xx = basis.bending(xi, mu2), basis.bending(xi, mu2, 1) / L, basis.bending(xi, mu2, 2) / L**2
    psi1, psi2 = basis.axial_strain(xi, nu1), basis.bending_strain(xi, nu2)

    def integral(weight, a, b):
        return (a * (wx * weight)[:, None]).T @ b

    direct = {
        "R1": beam.rho * wx @ phi1, "R2": beam.rho * wx @ phi2,
        "S1": beam.rho * (wx * x) @ phi1, "S2": beam.rho * (wx * x) @ phi2,
        "m11": integral(beam.rho, phi1, phi1), "m22": integral(beam.rho, phi2, phi2),
        "m12": integral(beam.rho, phi1, phi2),
        "K11": integral(beam.EA, phi1x, phi1x), "K22": integral(beam.EI, phi2xx, phi2xx),
        "KG": integral(beam.rho * (L**2 - x**2) / 2, phi2x, phi2x),
        "KG_hub": integral(beam.rho * (L - x), phi2x, phi2x),
        "KG_string": integral(beam.rho, phi2x, phi2x),
        "A11": integral(beam.EA, psi1, phi1x), "A22": integral(beam.EI, psi2, phi2xx),
        "A122": np.einsum("g,gk,gj,gm->kjm", wx * beam.EA, psi1, phi2x, phi2x),
        "KS": integral(beam.EA, psi1, psi1), "KB": integral(beam.EI, psi2, psi2),
    }
    scaled = modal_integrals(support, *modes).scaled(beam)
    for name, value in direct.items():
        np.testing.assert_allclose(scaled[name], value, atol=1e-11 * np.abs(value).max(), err_msg=name)
