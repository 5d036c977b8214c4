"""Mode functions of the two supports, written in xi = x / L (docs/model.md, "Mode functions of the two supports").

Every function returns an array of shape (len(xi), count): column i is mode i + 1 evaluated at xi,
or its ``derivative``-th derivative with respect to xi (divide by L**d for d/dx).  The strain
functions psi are dimensionless.
"""
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq


@lru_cache(maxsize=None)
def clamped_free_roots(count: int) -> np.ndarray:
    """beta_i L of a clamped-free beam, the roots of 1 + cos(b) cosh(b) = 0.

    Solved as cos(b) + 1/cosh(b) = 0, which keeps its digits for large b; root i lies in
    ((i - 1) pi, i pi), where cos changes sign once and the sech term is too small to add a root.
    """
    roots = [
        brentq(lambda b: np.cos(b) + 1.0 / np.cosh(b), (i - 1) * np.pi + 1e-9, i * np.pi,
               xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
        for i in range(1, count + 1)
    ]
    return np.array(roots)


def clamped_free_modes(xi, count, derivative=0):
    """Eigenfunctions of the clamped (xi=0) - free (xi=1) beam, normalised to int_0^1 phi^2 = 1.

    The textbook form cosh z - cos z - sigma (sinh z - sin z) subtracts numbers of size e^beta
    and loses all digits by the 8th mode or so.  Using cosh z - sinh z = e^-z it becomes

        phi = e^-z + c (e^(z-beta) - e^(-z-beta)) - cos z + sigma sin z,   z = beta xi,

    with sigma = (1 + e^-2b + 2 e^-b cos b) / D, c = (sin b - cos b - e^-b) / D and
    D = 1 - e^-2b + 2 e^-b sin b: every exponential is at most 1, so it is accurate for any mode.
    """
    xi = np.asarray(xi, dtype=float)[:, None]
    beta = clamped_free_roots(count)[None, :]
    z = beta * xi
    eb = np.exp(-beta)
    d = 1.0 - eb**2 + 2.0 * eb * np.sin(beta)
    sigma = (1.0 + eb**2 + 2.0 * eb * np.cos(beta)) / d
    c = (np.sin(beta) - np.cos(beta) - eb) / d
    ez = np.exp(-z)
    grow = np.exp(z - beta)
    decay = np.exp(-z - beta)
    # Successive derivatives cycle through these four forms, each with a factor beta.
    forms = (
        ez + c * (grow - decay) - np.cos(z) + sigma * np.sin(z),
        -ez + c * (grow + decay) + np.sin(z) + sigma * np.cos(z),
        ez + c * (grow - decay) + np.cos(z) - sigma * np.sin(z),
        -ez + c * (grow + decay) - np.sin(z) - sigma * np.cos(z),
    )
    return beta**derivative * forms[derivative % 4]


@lru_cache(maxsize=256)
def tip_mass_bar_roots(count: int, tip_mass_ratio: float) -> np.ndarray:
    """beta_i of a bar clamped at xi = 0 with a point mass mu = m_t / (rho L) at xi = 1: its
    axial modes are sin(beta_i xi).

    The free end's condition EA u'(L) = m_t omega^2 u(L), with omega^2 = (EA / rho) (beta / L)^2,
    is cos(b) = mu b sin(b); root i lies in ((i - 1) pi, (i - 1) pi + pi / 2), where the two
    sides cross once.  mu = 0 is the free bar, (2i - 1) pi / 2, taken in closed form.
    """
    if tip_mass_ratio == 0.0:
        return (2 * np.arange(1, count + 1) - 1) * np.pi / 2
    mu = float(tip_mass_ratio)
    return np.array([
        brentq(lambda b: np.cos(b) - mu * b * np.sin(b), (i - 1) * np.pi,
               (i - 1) * np.pi + np.pi / 2, xtol=1e-15, rtol=4 * np.finfo(float).eps,
               maxiter=200)
        for i in range(1, count + 1)
    ])


def sine_modes(xi, wavenumbers, derivative=0):
    """sin(k xi) and its derivatives for each wavenumber k."""
    k = np.asarray(wavenumbers, dtype=float)[None, :]
    z = k * np.asarray(xi, dtype=float)[:, None]
    forms = (np.sin(z), np.cos(z), -np.sin(z), -np.cos(z))
    return k**derivative * forms[derivative % 4]


def cosine_modes(xi, wavenumbers):
    """cos(k xi) for each wavenumber k (k = 0 is the constant strain)."""
    return np.cos(np.asarray(xi, dtype=float)[:, None] * np.asarray(wavenumbers, float)[None, :])


@dataclass(frozen=True)
class Cantilever:
    """Clamped at x = 0, free at x = L; the probe is the free end.

    The axial modes are those of the bar with the scene's tip mass mu = m_t / (rho L) at the
    free end, sin(beta_i xi) (:func:`tip_mass_bar_roots`), and the axial strain functions their
    slopes cos(beta_i xi).  Without a tip mass every slope vanishes at the free end, as the axial
    force must there; a tip mass pulls the end with its centrifugal force, a tension the
    slopes of the free bar's modes could not carry (each is zero at the end), and the
    projected strain of the proposed method would then lose the stiffening it gives the tip.
    """

    name: str = "cantilever"
    probe_xi: float = 1.0

    @staticmethod
    def axial_wavenumbers(count, tip_mass_ratio=0.0):
        return tip_mass_bar_roots(count, float(tip_mass_ratio))

    def axial(self, xi, count, derivative=0, tip_mass_ratio=0.0):
        return sine_modes(xi, self.axial_wavenumbers(count, tip_mass_ratio), derivative)

    def bending(self, xi, count, derivative=0):
        return clamped_free_modes(xi, count, derivative)

    def axial_strain(self, xi, count, constant_strain=True, tip_mass_ratio=0.0):
        # psi_1i ~ phi_1i,x.  ``constant_strain`` has no meaning here: a free end carries no
        # uniform tension.
        return cosine_modes(xi, self.axial_wavenumbers(count, tip_mass_ratio))

    def bending_strain(self, xi, count):
        return clamped_free_modes(xi, count, 2)

    def min_axial_strain_count(self, mu1, constant_strain=True):
        return mu1


@dataclass(frozen=True)
class Pinned:
    """Pinned at both ends and held axially at both; the probe is the midpoint."""

    name: str = "pinned"
    probe_xi: float = 0.5

    def axial(self, xi, count, derivative=0, tip_mass_ratio=0.0):
        _no_tip_mass(tip_mass_ratio)
        return sine_modes(xi, np.pi * np.arange(1, count + 1), derivative)

    def bending(self, xi, count, derivative=0):
        return sine_modes(xi, np.pi * np.arange(1, count + 1), derivative)

    def axial_strain(self, xi, count, constant_strain=True, tip_mass_ratio=0.0):
        """{1, cos(pi xi), ..., cos((nu1 - 1) pi xi)}; without the constant, cos(k pi xi), k = 1..nu1.

        The derivatives of the axial modes all have zero mean; held ends let the beam carry a
        uniform membrane tension, and only the constant strain function can represent it.
        """
        _no_tip_mass(tip_mass_ratio)
        first = 0 if constant_strain else 1
        return cosine_modes(xi, np.pi * np.arange(first, first + count))

    def bending_strain(self, xi, count):
        return sine_modes(xi, np.pi * np.arange(1, count + 1))

    def min_axial_strain_count(self, mu1, constant_strain=True):
        return mu1 + 1 if constant_strain else mu1


def _no_tip_mass(tip_mass_ratio):
    if tip_mass_ratio:  # Scene refuses it: a pinned beam has no free end to carry a tip body
        raise ValueError("a pinned beam has no tip mass")


SUPPORTS = {"cantilever": Cantilever(), "pinned": Pinned()}
