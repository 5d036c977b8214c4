"""Modal integrals (docs/model.md, eqs. 29-34 and 40-41) by Gauss quadrature over xi = x / L.

The integrals are computed once per (support, modes) for a beam of unit length and unit
properties; :meth:`ModalIntegrals.scaled` turns them into those of any beam by the powers of L
below, so a sweep over L never repeats quadrature.  With the mode and strain functions
dimensionless in xi (and u = sum phi q with q in metres):

    R ~ rho L      S ~ rho L^2    m ~ rho L      K11 ~ EA / L   K22 ~ EI / L^3   KG ~ rho L
    A11 ~ EA       A22 ~ EI / L   A122 ~ EA / L  KS ~ EA L      KB ~ EI L

(Strain functions that carry the 1/L of a derivative would give A11 ~ EA/L, A22 ~ EI/L^3,
A122 ~ EA/L^2 instead.  The elastic forces after the strain systems are solved do not depend on
that choice; docs/model.md, "Scaling with L".)
"""
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .kernels.a122 import a122
from .modes import SUPPORTS


def gauss_points(count):
    """Gauss-Legendre points and weights on [0, 1]."""
    x, w = np.polynomial.legendre.leggauss(count)
    return 0.5 * (x + 1.0), 0.5 * w


def quadrature_order(*counts):
    """Enough points to integrate products of four mode slopes of the highest mode to round-off.

    The integrands are trigonometric/exponential with total wavenumber below 4 (n + 1) pi for n
    modes; Gauss-Legendre reaches round-off once the point count exceeds about half of that plus a
    margin (tests/test_integrals.py checks this by doubling the order).
    """
    return 40 + 8 * max(counts)


@dataclass(frozen=True)
class ModalIntegrals:
    """Dimensionless integrals of one support and one set of mode counts (unit L, rho, EA, EI)."""

    support: str
    mu1: int
    mu2: int
    nu1: int
    nu2: int
    constant_strain: bool
    R1: np.ndarray
    R2: np.ndarray
    S1: np.ndarray
    S2: np.ndarray
    m11: np.ndarray
    m22: np.ndarray
    m12: np.ndarray
    K11: np.ndarray
    K22: np.ndarray
    KG: np.ndarray
    KG_hub: np.ndarray
    KG_string: np.ndarray
    A11: np.ndarray
    A22: np.ndarray
    A122: np.ndarray
    KS: np.ndarray
    KB: np.ndarray
    probe_u1: np.ndarray
    probe_u2: np.ndarray
    probe_slope_squares: np.ndarray
    tip_u1: np.ndarray
    tip_u2: np.ndarray
    tip_slope2: np.ndarray
    xi: np.ndarray
    weights: np.ndarray
    dphi1: np.ndarray
    dphi2: np.ndarray

    # Powers (rho, EA, EI, L) of each integral, as in the module docstring.
    SCALING = {
        "R1": (1, 0, 0, 1), "R2": (1, 0, 0, 1), "S1": (1, 0, 0, 2), "S2": (1, 0, 0, 2),
        "m11": (1, 0, 0, 1), "m22": (1, 0, 0, 1), "m12": (1, 0, 0, 1),
        "K11": (0, 1, 0, -1), "K22": (0, 0, 1, -3), "KG": (1, 0, 0, 1),
        "KG_hub": (1, 0, 0, 0), "KG_string": (1, 0, 0, -1),
        "A11": (0, 1, 0, 0), "A22": (0, 0, 1, -1), "A122": (0, 1, 0, -1),
        "KS": (0, 1, 0, 1), "KB": (0, 0, 1, 1),
    }

    def scaled(self, beam):
        """The integrals of eqs. 29-34, 40-41 in SI units for ``beam`` (no new quadrature)."""
        out = {}
        for name, (p_rho, p_ea, p_ei, p_len) in self.SCALING.items():
            factor = beam.rho**p_rho * beam.EA**p_ea * beam.EI**p_ei * beam.L**p_len
            out[name] = factor * getattr(self, name)
        return out


@lru_cache(maxsize=64)
def modal_integrals(support, mu1, mu2, nu1, nu2, constant_strain=True, tip_mass_ratio=0.0):
    """The integrals of one support and mode set; ``tip_mass_ratio`` m_t / (rho L) chooses the
    cantilever's axial modes (those of the bar with that tip mass, sweepbeam/modes.py), so a
    sweep over L with a tip mass has integrals per L, a few ms each."""
    basis = SUPPORTS[support]
    tip = float(tip_mass_ratio)
    xi, w = gauss_points(quadrature_order(mu1, mu2, nu1, nu2))
    phi1, dphi1 = basis.axial(xi, mu1, 0, tip), basis.axial(xi, mu1, 1, tip)
    phi2, dphi2, ddphi2 = basis.bending(xi, mu2), basis.bending(xi, mu2, 1), basis.bending(xi, mu2, 2)
    psi1 = basis.axial_strain(xi, nu1, constant_strain, tip)
    psi2 = basis.bending_strain(xi, nu2)

    def inner(a, b, weight=1.0):
        return (a * (w * weight)[:, None]).T @ b

    # Stretch-coordinate shortening at the probe: 1/2 int_0^xi_p (u2')^2, on its own Gauss rule.
    xp, wp = gauss_points(quadrature_order(mu2))
    xp, wp = xp * basis.probe_xi, wp * basis.probe_xi
    dphi2_p = basis.bending(xp, mu2, 1)
    probe = np.array([basis.probe_xi])
    return ModalIntegrals(
        support=support, mu1=mu1, mu2=mu2, nu1=nu1, nu2=nu2, constant_strain=constant_strain,
        R1=w @ phi1, R2=w @ phi2, S1=(w * xi) @ phi1, S2=(w * xi) @ phi2,
        m11=inner(phi1, phi1), m22=inner(phi2, phi2), m12=inner(phi1, phi2),
        K11=inner(dphi1, dphi1), K22=inner(ddphi2, ddphi2),
        KG=inner(dphi2, dphi2, 0.5 * (1.0 - xi**2)),
        # The geometric stiffness of the hub's share rho Omega^2 R (L - x) of the centrifugal
        # tension (per Omega^2 R) and of a tip mass's constant tension (per Omega^2 (R + L) m_t /
        # rho): sweepbeam/body.py.
        KG_hub=inner(dphi2, dphi2, 1.0 - xi), KG_string=inner(dphi2, dphi2),
        A11=inner(psi1, dphi1), A22=inner(psi2, ddphi2), A122=a122(psi1, dphi2, w),
        KS=inner(psi1, psi1), KB=inner(psi2, psi2),
        probe_u1=basis.axial(probe, mu1, 0, tip)[0], probe_u2=basis.bending(probe, mu2)[0],
        probe_slope_squares=(dphi2_p * wp[:, None]).T @ dphi2_p,
        # The mode shapes and the bending slope at the free end xi = 1, where a tip body sits.
        tip_u1=basis.axial(np.ones(1), mu1, 0, tip)[0], tip_u2=basis.bending(np.ones(1), mu2)[0],
        tip_slope2=basis.bending(np.ones(1), mu2, 1)[0],
        xi=xi, weights=w, dphi1=dphi1, dphi2=dphi2,
    )
