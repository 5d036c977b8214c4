"""An independent symbolic check of the equations of motion (docs/model.md, "The equations of motion").

For each formulation and support, the energies T and V of docs/model.md are written with sympy as
integrands in xi = x / L over [0, 1], expanded as polynomials in the generalized coordinates and
velocities, and every coefficient function is integrated numerically with SciPy's adaptive
Gauss-Kronrod ``quad_vec`` (the package uses a fixed Gauss-Legendre rule).  Lagrange's equations

    d/dt dLag/dq' - dLag/dq = 0,      Lag = T - V,

are then formed by sympy differentiation with q_i(t) and omega(t) as functions of time, and the
accelerations of :func:`sweepbeam.kernels.motion.state_derivative` are substituted into them at
random states.  Nothing of the package's algebra is reused: no modal matrix, no strain basis, no
mode function (the mode functions are written here in sympy, and only compared with the package's
to pin down the shared convention for the coordinates), no truncation rule.

The one modelling step that is not plain differentiation is the HDV model: q1 are stretch
coordinates, u1 = s - 1/2 int_0^x (u2,x)^2, and the kinetic energy in these coordinates is
truncated to second order in (q, q'), which is what the linear HDV model is.  The shortening
int_0^x is evaluated here by a nested quadrature, so the centrifugal stiffness omega^2 KG comes out
of the double integral, not from the closed form rho (L^2 - x^2)/2.
"""
import math
import zlib
from functools import lru_cache

import mpmath
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad_vec

from sweepbeam import modes as package_modes
from sweepbeam.formulations import build_model
from sweepbeam.kernels.motion import state_derivative

XI = sp.Symbol("xi", real=True)
TIME = sp.Symbol("t", real=True)
LEN, LINV, RHO, EA, EI = sp.symbols("L Linv rho EA EI", positive=True)
W, WD = sp.symbols("W Wd", real=True)  # omega and omega_dot as plain symbols
OMEGA = sp.Function("omega", real=True)(TIME)
HALF = sp.Rational(1, 2)

# The paper's beam (Table 1); the lengths of its two examples.
RHO_V, EA_V, EI_V = 1.2, 2.8e7, 1.4e4
LENGTHS = (10.0, 20.0)

# Tolerance.  The coefficients here are integrated to a relative accuracy of ~1e-12 each (see
# ``integrate_vector``; the package's Gauss rule is at round-off), so a coefficient error perturbs
# each term of an equation by at most ~1e-12 of that term.  An equation has at most a few hundred
# terms, and round-off in the package's sums is ~1e-16 of the largest term, so the residual of a
# correct right-hand side is below ~1e-10 of the equation's largest term (measured: at most 3e-13
# over all cases here).  1e-8 leaves a factor of 100 above that bound and is still far below the
# physical terms the check must see: relative to the largest term of their equation, the weakest
# are the centrifugal softening omega^2 m11 q1 of the axial equations (~ omega^2 / omega_axial^2,
# up to ~2e-5 here) and the Coriolis / omega_dot couplings through m12 (2e-4 and more); see
# ``test_check_detects_perturbed_terms``.
RTOL = 1e-8


# --------------------------------------------------------------------------------------------
# Mode functions, written independently in sympy (derivatives by sympy differentiation).

@lru_cache(maxsize=None)
def clamped_free_beta(i):
    """The i-th root of 1 + cos(b) cosh(b) = 0, by mpmath's bracketing solver on ((i-1)pi, i pi)."""
    with mpmath.workdps(40):
        f = lambda b: 1 + mpmath.cos(b) * mpmath.cosh(b)  # noqa: E731
        lo, hi = (i - 1) * mpmath.pi + mpmath.mpf("1e-6"), i * mpmath.pi
        root = mpmath.findroot(f, (lo, hi), solver="anderson")
        assert lo < root < hi and abs(f(root)) < 1e-30
        return sp.Float(str(root), 35)


def _normalised(expr):
    """expr / sqrt(int_0^1 expr^2 dxi) (unit mean square, the package's convention)."""
    f = sp.lambdify([XI], expr**2, "mpmath")
    with mpmath.workdps(30):
        norm = float(mpmath.quad(f, [0, 0.5, 1]))
    return expr / sp.Float(math.sqrt(norm), 17)


def clamped_free_mode(i):
    """Textbook clamped-free eigenfunction cosh z - cos z - sigma (sinh z - sin z), z = beta xi."""
    b = clamped_free_beta(i)
    sigma = (sp.sinh(b) - sp.sin(b)) / (sp.cosh(b) + sp.cos(b))
    z = b * XI
    return _normalised(sp.cosh(z) - sp.cos(z) - sigma * (sp.sinh(z) - sp.sin(z)))


@lru_cache(maxsize=None)
def mode_expressions(support, mu1, mu2, nu1, nu2, constant_strain):
    """phi1, phi2, psi1, psi2 as sympy expressions of xi (docs/model.md, "Mode functions of the two supports")."""
    pi = sp.pi
    if support == "cantilever":
        phi1 = [sp.sin((2 * i - 1) * pi * XI / 2) for i in range(1, mu1 + 1)]
        phi2 = [clamped_free_mode(i) for i in range(1, mu2 + 1)]
        psi1 = [sp.cos((2 * k - 1) * pi * XI / 2) for k in range(1, nu1 + 1)]
        psi2 = [sp.diff(clamped_free_mode(k), XI, 2) for k in range(1, nu2 + 1)]
    elif support == "pinned":
        phi1 = [sp.sin(i * pi * XI) for i in range(1, mu1 + 1)]
        phi2 = [sp.sin(i * pi * XI) for i in range(1, mu2 + 1)]
        first = 0 if constant_strain else 1
        psi1 = [sp.cos(k * pi * XI) for k in range(first, first + nu1)]
        psi2 = [sp.sin(k * pi * XI) for k in range(1, nu2 + 1)]
    else:
        raise ValueError(support)
    return phi1, phi2, psi1, psi2


def _symbols(name, n):
    return list(sp.symbols(f"{name}0:{n}", real=True))


class Placeholders:
    """Symbols standing for the mode functions at xi, and a numeric evaluator of all of them."""

    def __init__(self, support, mu1, mu2, nu1, nu2, constant_strain):
        phi1, phi2, psi1, psi2 = mode_expressions(support, mu1, mu2, nu1, nu2, constant_strain)
        self.F1, self.G1 = _symbols("F1_", mu1), _symbols("G1_", mu1)      # phi1, phi1'
        self.F2, self.G2, self.H2 = (_symbols("F2_", mu2), _symbols("G2_", mu2),
                                     _symbols("H2_", mu2))                # phi2, phi2', phi2''
        self.P1, self.P2 = _symbols("P1_", nu1), _symbols("P2_", nu2)      # psi1, psi2
        # C_ij(xi) = int_0^xi phi2i' phi2j' (the stretch shortening of the HDV model).
        self.pairs = [(i, j) for i in range(mu2) for j in range(i, mu2)]
        self.Cs = [sp.Symbol(f"C_{i}_{j}", real=True) for i, j in self.pairs]
        self.local = self.F1 + self.G1 + self.F2 + self.G2 + self.H2 + self.P1 + self.P2
        exprs = (phi1 + [sp.diff(p, XI) for p in phi1] + phi2 + [sp.diff(p, XI) for p in phi2]
                 + [sp.diff(p, XI, 2) for p in phi2] + psi1 + psi2)
        self._local = sp.lambdify([XI], exprs, "numpy")
        self._slopes = sp.lambdify([XI], [sp.diff(p, XI) for p in phi2], "numpy")

    def _slope_products(self, xi):
        s = self._slopes(xi)
        return np.array([s[i] * s[j] for i, j in self.pairs], dtype=float)

    def C(self, i, j):
        return self.Cs[self.pairs.index((min(i, j), max(i, j)))]

    def values(self, xi, with_c):
        local = np.array(self._local(xi), dtype=float)
        if not with_c:
            return local
        inner, _ = quad_vec(self._slope_products, 0.0, xi, epsabs=1e-15, epsrel=1e-14,
                            norm="max", limit=200)
        return np.concatenate([local, inner])


def integrate_vector(func, size):
    """int_0^1 func(xi) dxi of a vector function, each component to ~1e-12 of its own size.

    quad_vec controls the max-norm error of the whole vector, so a first pass estimates each
    component's integral I and the integral of its magnitude |f|, and the second integrates the
    components divided by max(|I|, 1e-2 int |f|) to an absolute 1e-13: the relative accuracy then
    holds for every coefficient, except exact zeros (orthogonal modes) and near-zeros, whose
    absolute error is at the round-off level of their own integrand.  (Checked against 30-digit
    mpmath quadrature of every coefficient when this test was written: worst 3e-13 relative, from
    the cancellation in cosh z - sigma sinh z of the second cantilever mode.)  quad_vec's error
    estimate adds a pessimistic round-off bound (~3e-12 here), hence the looser assertion.
    """
    if size == 0:
        return np.zeros(0)
    both = lambda x: np.concatenate([func(x), np.abs(func(x))])  # noqa: E731
    first, _ = quad_vec(both, 0.0, 1.0, epsabs=0.0, epsrel=1e-10, norm="max", limit=400)
    value, magnitude = first[:size], first[size:]
    scale = np.maximum(np.maximum(np.abs(value), 1e-2 * magnitude), 1e-9 * magnitude.max())
    second, err = quad_vec(lambda x: func(x) / scale, 0.0, 1.0, epsabs=1e-13, epsrel=0.0,
                           norm="max", limit=400)
    assert err < 1e-10, err
    return second * scale


def integrate(integrands, gens, ph, truncate=None):
    """int_0^1 of each integrand (polynomials in ``gens`` with coefficients in xi and the mode
    placeholders): the same polynomials with numeric coefficients.  ``truncate`` = (symbols, n)
    drops monomials of total degree above n in those symbols."""
    polys, coeffs = [], []
    for expr in integrands:
        terms = sp.Poly(sp.expand(expr), *gens).terms()
        if truncate is not None:
            index = [gens.index(s) for s in truncate[0]]
            terms = [(m, c) for m, c in terms if sum(m[k] for k in index) <= truncate[1]]
        polys.append([m for m, _ in terms])
        coeffs.extend(c for _, c in terms)
    with_c = any(c.has(*ph.Cs) for c in coeffs)
    args = ph.local + (ph.Cs if with_c else [])
    kernel = sp.lambdify([XI] + args, coeffs, "numpy")
    func = lambda x: np.array(kernel(x, *ph.values(x, with_c)), dtype=float)  # noqa: E731
    values = iter(integrate_vector(func, len(coeffs)))
    out = []
    for monomials in polys:
        out.append(sp.Add(*[sp.Float(next(values)) * sp.Mul(*[g**p for g, p in zip(gens, m)])
                            for m in monomials]))
    return out


# --------------------------------------------------------------------------------------------
# Energies and Lagrange's equations.

class Derivation:
    """Lagrange's equations of one formulation: residual terms and accelerations, numerically."""

    def __init__(self, support, formulation, mu1, mu2, nu1, nu2, constant_strain):
        self.mu1, self.mu2 = mu1, mu2
        ph = Placeholders(support, mu1, mu2, nu1, nu2, constant_strain)
        Q1, Q2, D1, D2, A1, A2 = (_symbols(n, m) for n, m in
                                  (("Q1_", mu1), ("Q2_", mu2), ("D1_", mu1), ("D2_", mu2),
                                   ("A1_", mu1), ("A2_", mu2)))
        Q, D, A = Q1 + Q2, D1 + D2, A1 + A2
        q = [sp.Function(f"q{k}", real=True)(TIME) for k in range(mu1 + mu2)]
        to_symbols = {**{sp.Derivative(qk, TIME): d for qk, d in zip(q, D)},
                      **dict(zip(q, Q)), OMEGA: W}
        gens = Q + D + [W, LEN, LINV, RHO, EA, EI]

        # Kinetic energy per dxi (dx = L dxi, x = L xi), velocities by sympy time derivatives.
        q1, q2 = q[:mu1], q[mu1:]
        u2 = sum(f * qk for f, qk in zip(ph.F2, q2))
        u1 = sum(f * qk for f, qk in zip(ph.F1, q1))
        stretch = formulation == "hdv"
        if stretch:  # u1 = s - 1/2 int_0^x (u2,x)^2 dx' = s - 1/(2L) sum C_ij q2i q2j
            u1 -= HALF * LINV * sum(ph.C(i, j) * q2[i] * q2[j]
                                    for i in range(mu2) for j in range(mu2))
        va = sp.diff(u1, TIME) - OMEGA * u2
        vb = sp.diff(u2, TIME) + OMEGA * (LEN * XI + u1)
        t_density = (LEN * RHO * HALF * (va**2 + vb**2)).xreplace(to_symbols)
        truncate = (Q + D, 2) if stretch else None
        (kinetic,) = integrate([t_density], gens, ph, truncate)

        # Strain energy.
        eps_lin = LINV * sum(g * qk for g, qk in zip(ph.G1, Q1))     # u1,x (or s,x for HDV)
        slope = LINV * sum(g * qk for g, qk in zip(ph.G2, Q2))       # u2,x
        kappa = LINV**2 * sum(h * qk for h, qk in zip(ph.H2, Q2))    # u2,xx
        if formulation in ("linear", "hdv"):
            (potential,) = integrate(
                [LEN * (HALF * EA * eps_lin**2 + HALF * EI * kappa**2)], gens, ph)
        elif formulation == "naive":
            (potential,) = integrate(
                [LEN * (HALF * EA * (eps_lin + HALF * slope**2)**2 + HALF * EI * kappa**2)],
                gens, ph)
        elif formulation == "proposed":
            # p1 = KS^-1 int EA psi1 eps dx, p2 = KB^-1 int EI psi2 kappa dx (eqs. 23-24), and
            # V = 1/2 p1^T KS p1 + 1/2 p2^T KB p2 = 1/2 b1^T KS^-1 b1 + 1/2 b2^T KB^-1 b2.
            n1, n2 = len(ph.P1), len(ph.P2)
            eps = eps_lin + HALF * slope**2
            parts = integrate(
                [LEN * EA * p * eps for p in ph.P1] + [LEN * EI * p * kappa for p in ph.P2]
                + [a * b for a in ph.P1 for b in ph.P1] + [a * b for a in ph.P2 for b in ph.P2],
                gens, ph)
            b1, b2 = sp.Matrix(parts[:n1]), sp.Matrix(parts[n1:n1 + n2])
            ks = np.array([float(v) for v in parts[n1 + n2:n1 + n2 + n1 * n1]]).reshape(n1, n1)
            kb = np.array([float(v) for v in parts[n1 + n2 + n1 * n1:]]).reshape(n2, n2)
            ks_inv = sp.Matrix(np.linalg.inv(ks)) / (EA * LEN)   # KS = EA L int psi1 psi1^T
            kb_inv = sp.Matrix(np.linalg.inv(kb)) / (EI * LEN)
            potential = sp.expand(HALF * (b1.T * ks_inv * b1)[0] + HALF * (b2.T * kb_inv * b2)[0])
        else:
            raise ValueError(formulation)

        lagrangian = (kinetic - potential).subs(LINV, 1 / LEN)
        to_time = {**{d: sp.Derivative(qk, TIME) for qk, d in zip(q, D)},
                   **dict(zip(Q, q)), W: OMEGA}
        lag_t = lagrangian.xreplace(to_time)
        back = {**{sp.Derivative(qk, (TIME, 2)): a for qk, a in zip(q, A)},
                **{sp.Derivative(qk, TIME): d for qk, d in zip(q, D)},
                sp.Derivative(OMEGA, TIME): WD, **dict(zip(q, Q)), OMEGA: W}
        equations = []
        for qk in q:
            eq = sp.diff(sp.diff(lag_t, sp.Derivative(qk, TIME)), TIME) - sp.diff(lag_t, qk)
            eq = sp.expand(eq.xreplace(back))
            assert not eq.has(TIME), eq
            equations.append(eq)
        args = Q + D + A + [W, WD, LEN, RHO, EA, EI]
        self._terms = [sp.lambdify(args, list(sp.Add.make_args(eq)), "math") for eq in equations]
        mass, force = sp.linear_eq_to_matrix(equations, A)
        assert not mass.free_symbols - {RHO, LEN}, "the mass matrix must be constant"
        self._mass = sp.lambdify(args, mass, "numpy")
        self._force = sp.lambdify(args, force, "numpy")

    def _args(self, state, accel, omega, omega_dot, length):
        return [*state, *accel, omega, omega_dot, length, RHO_V, EA_V, EI_V]

    def residual(self, state, accel, omega, omega_dot, length):
        """Per equation: (sum of its terms with ``accel`` substituted, largest |term|)."""
        args = self._args(state, accel, omega, omega_dot, length)
        out = []
        for terms in self._terms:
            values = terms(*args)
            out.append((math.fsum(values), max(abs(v) for v in values)))
        return out

    def accelerations(self, state, omega, omega_dot, length):
        args = self._args(state, np.zeros(self.mu1 + self.mu2), omega, omega_dot, length)
        return np.linalg.solve(np.array(self._mass(*args), float),
                               np.array(self._force(*args), float).ravel())


@lru_cache(maxsize=None)
def derivation(support, formulation, mu1, mu2, nu1, nu2, constant_strain):
    return Derivation(support, formulation, mu1, mu2, nu1, nu2, constant_strain)


def get_derivation(support, formulation, modes, constant_strain=True):
    """Cached per formulation; nu1, nu2 and the constant strain only matter for "proposed"."""
    if formulation != "proposed":
        return derivation(support, formulation, modes[0], modes[1], 1, 1, True)
    return derivation(support, formulation, *modes, constant_strain)


# --------------------------------------------------------------------------------------------
# The package's right-hand side.

def package_accelerations(model, state, omega, omega_dot, length):
    """q'' in metres per s^2 from state_derivative, for a state (q, q') in metres (per s)."""
    n1, n2 = model.m11.shape[0], model.m22.shape[0]
    n = n1 + n2
    nu = model.g.shape[0]
    y = np.ascontiguousarray(np.asarray(state, float) / length)
    dy = np.zeros_like(y)
    scratch = dict(e=np.zeros(nu), hq=np.zeros((nu, n2)), f1=np.zeros(n1), f2=np.zeros(n2),
                   r1=np.zeros(n1), r2=np.zeros(n2))
    c_a, c_b = EA_V / (RHO_V * length**2), EI_V / (RHO_V * length**4)
    state_derivative(model, y, float(omega), float(omega_dot), c_a, c_b, scratch["e"],
                     scratch["hq"], scratch["f1"], scratch["f2"], scratch["r1"], scratch["r2"], dy)
    np.testing.assert_array_equal(dy[:n], y[n:])
    return dy[n:] * length


def random_states(rng, mu1, mu2, length, count):
    """States (q1, q2, q1', q2') in metres and (omega, omega_dot).

    q1 ~ 1e-4 L and q1' ~ 1e-4 L/s; q2 and q2' of 0.01-0.1 L (per s) in all but the last two
    states, which have 0.001-0.01 L: there the membrane forces (quartic in q2) no longer dwarf the
    Coriolis and omega_dot coupling of the lateral equations, so those terms are checked to more
    digits too.
    """
    out = []
    for n in range(count):
        low = -3 if n >= count - 2 else -2

        def lateral():
            return rng.choice([-1, 1], mu2) * 10 ** rng.uniform(low, low + 1, mu2) * length
        q1 = rng.normal(0, 1e-4, mu1) * length
        v1 = rng.normal(0, 1e-4, mu1) * length
        out.append((np.concatenate([q1, lateral(), v1, lateral()]),
                    rng.uniform(0, 10), rng.uniform(-2, 2)))
    return out


def worst_mismatch(deriv, model, states, length):
    """Largest |residual| / |largest term| over states and equations, with a description."""
    worst, where = 0.0, ""
    for state, omega, omega_dot in states:
        accel = package_accelerations(model, state, omega, omega_dot, length)
        for k, (res, big) in enumerate(deriv.residual(state, accel, omega, omega_dot, length)):
            ratio = abs(res) / big
            if ratio > worst:
                mine = deriv.accelerations(state, omega, omega_dot, length)
                worst = ratio
                where = (f"equation {k} (coordinate {'q1' if k < deriv.mu1 else 'q2'}"
                         f"[{k if k < deriv.mu1 else k - deriv.mu1}]) at omega={omega:.3f}, "
                         f"omega_dot={omega_dot:.3f}: residual {res:.3e}, largest term "
                         f"{big:.3e}; package q''={accel}, derived q''={mine}")
    return worst, where


# --------------------------------------------------------------------------------------------
# Tests.

def test_mode_conventions_match_package():
    """The coordinates mean the same thing here and in the package: same modes, sign, scale."""
    xi = np.linspace(0.0, 1.0, 11)
    for support, modes, constant in (("cantilever", (2, 2, 2, 2), True),
                                     ("pinned", (2, 2, 3, 2), True),
                                     ("pinned", (2, 2, 2, 2), False)):
        ph = Placeholders(support, *modes, constant)
        mine = np.array([ph.values(x, False) for x in xi])
        basis = package_modes.SUPPORTS[support]
        mu1, mu2, nu1, nu2 = modes
        theirs = np.hstack([basis.axial(xi, mu1), basis.axial(xi, mu1, 1), basis.bending(xi, mu2),
                            basis.bending(xi, mu2, 1), basis.bending(xi, mu2, 2)])
        np.testing.assert_allclose(mine[:, :theirs.shape[1]], theirs, rtol=1e-10, atol=1e-10)
    # Textbook clamped-free roots.
    assert abs(float(clamped_free_beta(1)) - 1.8751040687) < 1e-9
    assert abs(float(clamped_free_beta(2)) - 4.6940911330) < 1e-9


CASES = [
    ("cantilever", (1, 2, 1, 2), True),
    ("cantilever", (2, 2, 2, 2), True),
    ("pinned", (1, 2, 2, 2), True),
    ("pinned", (2, 2, 3, 2), True),
]
PARAMS = [(s, f, m, c) for s, m, c in CASES for f in ("linear", "hdv", "naive", "proposed")]
PARAMS.append(("pinned", "proposed", (2, 2, 2, 2), False))


@pytest.mark.parametrize(
    "support, formulation, modes, constant_strain", PARAMS,
    ids=[f"{s}-{f}-{''.join(map(str, m))}{'' if c else '-noconst'}" for s, f, m, c in PARAMS])
def test_rhs_matches_lagrange(support, formulation, modes, constant_strain):
    deriv = get_derivation(support, formulation, modes, constant_strain)
    model = build_model(support, formulation, *modes, constant_strain=constant_strain)
    seed = zlib.crc32(repr((support, formulation, modes, constant_strain)).encode())
    rng = np.random.default_rng([seed, 20260101])
    for length in LENGTHS:
        states = random_states(rng, modes[0], modes[1], length, 5)
        worst, where = worst_mismatch(deriv, model, states, length)
        assert worst < RTOL, f"L={length}: {where}"


# Relative perturbation of each model array that the check must catch.  m11 enters the residual
# only through omega^2 m11 q1 (its inverse minv11 is a separate array), a term ~1e-5 of the
# axial stiffness at these speeds, so it gets a larger perturbation.
PERTURBED = {"m11": 1e-2, "m22": 1e-4, "m12": 1e-4, "s1": 1e-4, "s2": 1e-4, "k1": 1e-4,
             "k2": 1e-4, "kg": 1e-4, "g": 1e-4, "h": 1e-4, "minv11": 1e-4, "minv22": 1e-4}


@pytest.mark.parametrize("support, formulation, modes", [
    ("cantilever", "hdv", (2, 2, 2, 2)),
    ("pinned", "proposed", (2, 2, 3, 2)),
])
def test_check_detects_perturbed_terms(support, formulation, modes):
    """The comparison has teeth: scaling any one array of the model slightly is caught."""
    deriv = get_derivation(support, formulation, modes)
    model = build_model(support, formulation, *modes)
    rng = np.random.default_rng(7)
    length = LENGTHS[0]
    states = random_states(rng, modes[0], modes[1], length, 5)
    assert worst_mismatch(deriv, model, states, length)[0] < RTOL
    for name, size in PERTURBED.items():
        array = getattr(model, name)
        if not np.any(array):
            continue
        bad = model._replace(**{name: np.ascontiguousarray(array * (1 + size))})
        assert worst_mismatch(deriv, bad, states, length)[0] > 10 * RTOL, name
