"""An independent symbolic check of the elastica's equations of motion (kernels/elastica.py).

The test writes the discrete Lagrangian of the inextensible beam on its own: two tangent-angle
functions (the slopes of the clamped-free modes, from the textbook cosh/cos form in mpmath, and
with a tip body the shear shape in the second's place; matched to the package's only for
sign), a Gauss rule with its own cumulative table (each Lagrange
polynomial integrated in the monomial basis), positions as running sums of (cos theta,
sin theta), and the energies of docs/elastica.md in sympy:

    T = 1/2 sum_g w_g |r_g' + c Omega a3 x r_g|^2 (+ flapwise 1/2 Omega^2 x_g^2) + the tip body's,
    V = 1/2 c_b q^T K q + sum_g w_g a_b . r_g + mu a_b . r_tip,   D = 1/2 beta c_b q'^T K q'.

Lagrange's equations with a Rayleigh dissipation,

    d/dt dL/dq' - dL/dq + dD/dq' = 0,

are formed by sympy differentiation (the time derivative by the chain rule through q, q' and
Omega), solved for q'' at random states and compared with the kernel's q''.  Nothing of the
kernel's hand-made terms (the convective running integral, Coriolis, Euler, the tip body's loads,
the running-integral table) is reused.
"""
import math
import zlib
from functools import lru_cache

import mpmath
import numpy as np
import pytest
import sympy as sp
from numpy.polynomial import Polynomial

from sweepbeam import elastica
from sweepbeam.body import Body

N_MODES = 2
POINTS = 4
C_B = 1.7  # EI / (rho L^4), 1/s^2

# The two discretizations agree to round-off if the kernel is right: its cumulative table comes
# from Legendre series and this one from monomials (the two differ by ~1e-14 at 4 points), its
# K from a 160-point rule and this one from mpmath (~1e-14), and the sums are of a few hundred
# terms of size |q''| ~ 1e2 (the largest with these coordinates and rates).  1e-9 of the
# largest term is four decades above those and far below the weakest physical term checked
# (the tip inertia's Euler load j Omega' phi(1), ~1e-3 of the equation; the base load ~1e-2).
RTOL = 1e-9


def textbook_basis(body):
    """The basis as mpmath callables (value, slope) of xi: the slopes W_i' of the clamped-free
    modes normalized to int W^2 = 1, from the classical form W = cosh z - cos z - sigma (sinh z
    - sin z), z = beta xi, with 1 + cos b cosh b = 0; with a tip body the last is the shear
    shape xi^2 (1 - 2 xi / 3) (docs/elastica.md, "The basis")."""
    mpmath.mp.dps = 30
    functions = []
    for i in range(N_MODES):
        if i == N_MODES - 1 and (body.tip_mass_ratio or body.tip_inertia_ratio):
            functions.append((lambda x: x**2 * (1 - 2 * x / 3), lambda x: 2 * x * (1 - x)))
            continue
        beta = mpmath.findroot(lambda b: 1 + mpmath.cos(b) * mpmath.cosh(b), (1.875, 4.694)[i])
        sigma = (mpmath.cosh(beta) + mpmath.cos(beta)) / (mpmath.sinh(beta) + mpmath.sin(beta))

        def shape(z, s=sigma):
            return mpmath.cosh(z) - mpmath.cos(z) - s * (mpmath.sinh(z) - mpmath.sin(z))

        norm = mpmath.sqrt(mpmath.quad(lambda x, b=beta, f=shape: f(b * x) ** 2, [0, 1]))
        functions.append((
            lambda x, b=beta, s=sigma, nm=norm: b * (mpmath.sinh(b * x) + mpmath.sin(b * x)
                                                     - s * (mpmath.cosh(b * x) - mpmath.cos(b * x))) / nm,
            lambda x, b=beta, s=sigma, nm=norm: b**2 * (mpmath.cosh(b * x) + mpmath.cos(b * x)
                                                        - s * (mpmath.sinh(b * x) + mpmath.sin(b * x))) / nm))
    return functions


def textbook_values(functions, xi):
    return np.array([[float(value(mpmath.mpf(x))) for value, _ in functions] for x in xi])


def textbook_stiffness(functions):
    """K_ij = int phi_i' phi_j' by mpmath quadrature."""
    return np.array([[float(mpmath.quad(lambda x: fi[1](x) * fj[1](x), [0, 1]))
                      for fj in functions] for fi in functions])


def own_rule(points):
    """Gauss-Legendre nodes and weights on [0, 1], and the running integral of each node's
    Lagrange polynomial from 0 to every node, in the monomial basis."""
    x, w = np.polynomial.legendre.leggauss(points)
    xi, w = 0.5 * (x + 1.0), 0.5 * w
    table = np.empty((points, points))
    for h in range(points):
        others = np.delete(xi, h)
        lagrange = Polynomial.fromroots(others) / np.prod(xi[h] - others)
        integral = lagrange.integ(lbnd=0.0)
        table[:, h] = integral(xi)
    return xi, w, table


@lru_cache(maxsize=None)
def lagrangian_equations(body):
    """Callable (q, q', Omega, Omega', a1, a2) -> (mass, rhs) of Lagrange's equations
    mass q'' = rhs for the body (Body) on the test's own discretization.

    The Lagrangian is written in the angles at the points and at the tip, theta_a (a = 0 .. G),
    and their rates; they are linear in q (theta = P q), so Lagrange's equations in q are those
    in theta projected by P: mass = P^T (d2L/dtheta' dtheta') P and
    rhs = P^T (dL/dtheta - (d2L/dtheta' dtheta) P q' - (d2L/dtheta' dOmega) Omega') - beta c_b K q'.
    sympy differentiates the (small) Lagrangian in theta; nothing else is derived by hand."""
    xi, w, table = own_rule(POINTS)
    functions = textbook_basis(body)
    phi = textbook_values(functions, np.append(xi, 1.0))
    # the package's sign convention of each function (the tip's sign), nothing else
    sign = np.sign(phi[-1] * elastica.basis(np.array([1.0]), N_MODES, body)[0])
    phi *= sign
    stiffness = textbook_stiffness(functions) * np.outer(sign, sign)
    theta = sp.symbols(f"th0:{POINTS + 1}", real=True)  # the last: the tip
    rates = sp.symbols(f"thd0:{POINTS + 1}", real=True)
    om, a1, a2 = sp.symbols("Omega a1 a2", real=True)
    chord = body.bending == "chordwise"
    delta, mu, j = body.hub_ratio, body.tip_mass_ratio, body.tip_inertia_ratio

    def position(row):
        x = delta + sum(row[h] * sp.cos(theta[h]) for h in range(POINTS))
        y = sum(row[h] * sp.sin(theta[h]) for h in range(POINTS))
        return x, y

    def rate(expr):  # d/dt at fixed Omega
        return sum(sp.diff(expr, theta[h]) * rates[h] for h in range(POINTS + 1))

    def kinetic(x, y):
        xd, yd = rate(x), rate(y)
        if chord:  # v = r' + Omega a3 x r
            return sp.Rational(1, 2) * ((xd - om * y) ** 2 + (yd + om * x) ** 2)
        return sp.Rational(1, 2) * (xd**2 + yd**2 + om**2 * x**2)

    lag = 0
    for g in range(POINTS):
        x, y = position(table[g])
        lag += w[g] * (kinetic(x, y) - (a1 * x + a2 * y))
    x, y = position(w)
    lag += mu * (kinetic(x, y) - (a1 * x + a2 * y))
    tip, tip_rate = theta[POINTS], rates[POINTS]
    lag += (sp.Rational(1, 2) * j * (om + tip_rate) ** 2 if chord
            else sp.Rational(1, 2) * j * (tip_rate**2 + om**2 * sp.cos(tip) ** 2))
    size = POINTS + 1
    momentum = [sp.diff(lag, v) for v in rates]
    parts = (sp.Matrix(size, size, lambda a, b: sp.diff(momentum[a], rates[b])),
             sp.Matrix(size, size, lambda a, b: sp.diff(momentum[a], theta[b])),
             sp.Matrix([sp.diff(m, om) for m in momentum]),
             sp.Matrix([sp.diff(lag, t) for t in theta]))
    args = theta + rates + (om, a1, a2)
    inertia, coupling, spin, force = (sp.lambdify(args, part, "numpy") for part in parts)
    projection = phi  # theta_a = sum_i phi_i(xi_a) q_i, the tip last

    def equations(q, qd, omega, omega_dot, base1, base2, beta_cb):
        values = (*(projection @ q), *(projection @ qd), omega, base1, base2)
        a = np.array(inertia(*values), dtype=float)
        b = np.array(coupling(*values), dtype=float)
        c = np.array(spin(*values), dtype=float).reshape(-1)
        f = np.array(force(*values), dtype=float).reshape(-1)
        mass = projection.T @ a @ projection
        rhs = projection.T @ (f - b @ projection @ qd - c * omega_dot)
        rhs -= C_B * stiffness @ q + beta_cb * stiffness @ qd
        return mass, rhs

    # beta = 2 zeta / omega_1 with omega_1 = sqrt(c_b lambda_1) of the beam at rest (its body)
    mass_at_rest, _ = equations(np.zeros(N_MODES), np.zeros(N_MODES), 0.0, 0.0, 0.0, 0.0, 0.0)
    lam = np.linalg.eigvals(np.linalg.solve(mass_at_rest, stiffness)).real.min()
    beta_cb = 2.0 * body.damping_ratio / math.sqrt(lam) * math.sqrt(C_B)
    return lambda q, qd, *rest: equations(q, qd, *rest, beta_cb)


def reference_acceleration(equations, y, omega, omega_dot, base):
    mass, rhs = equations(y[:N_MODES], y[N_MODES:], omega, omega_dot, *base)
    return np.linalg.solve(mass, rhs)


BODIES = {
    "paper": Body(0.0, 0.0, 0.0, 0.0, "chordwise"),
    "hub, tip body, damping": Body(0.35, 0.6, 0.04, 0.03, "chordwise"),
    "flapwise with tip body": Body(0.2, 0.5, 0.05, 0.02, "flapwise"),
}


@pytest.mark.parametrize("name", BODIES)
def test_kernel_solves_lagranges_equations(name):
    body = BODIES[name]
    equations = lagrangian_equations(body)
    model = elastica.build_model(N_MODES, POINTS, body)
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    for _ in range(4):
        # angles up to ~1 rad at the tip, rates to a few rad/s, a spinning and accelerating base
        y = np.concatenate([rng.uniform(-0.4, 0.4, N_MODES), rng.uniform(-3.0, 3.0, N_MODES)])
        omega, omega_dot = rng.uniform(-3.0, 3.0), rng.uniform(-2.0, 2.0)
        base = rng.uniform(-2.0, 2.0, 2)
        expected = reference_acceleration(equations, y, omega, omega_dot, base)
        got = elastica.derivative(model, y, omega, omega_dot, base, C_B)
        np.testing.assert_allclose(got[:N_MODES], y[N_MODES:], rtol=0, atol=0)
        scale = np.max(np.abs(expected))
        np.testing.assert_allclose(got[N_MODES:], expected, rtol=0, atol=RTOL * scale)


def test_check_detects_a_small_change():
    """The comparison can fail: a kernel whose tip inertia is 10 % off the reference's (its
    Euler load and inertia, ~1e-3 of the equation) is far outside the tolerance."""
    body = BODIES["hub, tip body, damping"]
    equations = lagrangian_equations(body)
    model = elastica.build_model(N_MODES, POINTS,
                                 body._replace(tip_inertia_ratio=1.1 * body.tip_inertia_ratio))
    y = np.array([0.2, -0.1, 1.0, 0.5])
    expected = reference_acceleration(equations, y, 1.0, 1.5, (0.0, 0.0))
    got = elastica.derivative(model, y, 1.0, 1.5, (0.0, 0.0), C_B)
    assert np.max(np.abs(got[N_MODES:] - expected)) > 1e3 * RTOL * np.max(np.abs(expected))
