"""The reduced geometrically exact beam, ``formulation="elastica"``: the tangent angle on a few
modes, exact kinematics, inextensible (kernels/elastica.py has the equations; docs/elastica.md
argues the basis, the quadrature, the stretch and the step, with the measurements).

The basis is the slopes of the clamped-free beam's modes, phi_i = W_i' (W_i normalized to
int W_i^2 = 1): at small amplitude the model is then the Euler-Bernoulli beam in its own modes
(M(0) = I, K = diag (beta_i L)^4), and of every basis of n functions this one has the lowest
highest frequency (the modal basis meets the Rayleigh-Ritz bound of the n-th eigenvalue), which
bounds the step.  With a tip body two polynomial shapes take the last modes' places
(:func:`tip_functions`).
"""
import math
import time
from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre
from scipy.linalg import eigh

from .body import PAPER_BODY, as_body, body_of
from .drive import drive_attrs, drive_rows
from .kernels.drive import WIDTH as WIDTH_DRIVE, omega_history
from .kernels.elastica import (BODY, CHORDWISE, DAMPING, EXPONENTIAL_AB3, HUB, LINEAR,
                               POINT_LANES, PROPAGATORS, ROTARY, RK4, WEIGHT_0, WEIGHT_1, WEIGHT_2,
                               WHOLE, ElasticaModel, advance, counts_for, integrate_elastica_batch,
                               make_work, mass_and_load, point_blocks, state_derivative)
from .modes import clamped_free_modes, clamped_free_roots
from ._run_limits import check_run, warn_if_step_too_long
from .status import Status
from .steps import DEFAULT_OUTPUT_INTERVAL, RK4_SAFETY, RK4_STABILITY_LIMIT, dividing_step
from ._validation import (ParameterTypeError, boolean, integer_in_range, max_steps_setting,
                          positive_finite, whole_intervals, whole_steps)
from ._variables import dataset_attrs, history_dataset

ELASTICA = "elastica"
AXIAL = "inextensible"  # its axial model, as a ModelChoice names it
# Mode counts accepted: the clamped-free modes are accurate to 16 (sweepbeam/modes.py), far past
# the 8 that the accuracy targets need (docs/elastica.md).
MIN_MODES, MAX_MODES = 1, 16
DEFAULT_MODES = 6
# Gauss points: at least n + 2 (fewer cannot carry the highest mode's slope: the mass matrix
# is then far off or singular), at most MAX_QUADRATURE (past converged for 16 modes).
MAX_QUADRATURE = 96
# Default points: n + 4.  The rule converges spectrally (docs/elastica.md, "Quadrature": on a
# 0.3 L swing with 6 modes, 8 points are 7e-7 of the peak off 40 points, 10 points 7e-8, 12
# points 7e-9), far ahead of the modes (3e-5 at 6 modes).  The highest modes' frequencies at
# rest need more (2 n + 6 for 1e-9), but they carry little of the motion.
QUADRATURE_PER_MODE, QUADRATURE_EXTRA = 1, 4
# The stiffness K = int W_i'' W_j'' is constant: integrated once on a rule far finer than any
# mode needs (its entries are beta_i^4 delta_ij to round-off).
STIFFNESS_POINTS = 160
# The finite-difference step of the linearization (per unit of a coordinate): central
# differences are then accurate to ~1e-10 of the derivative.
LINEARIZATION_STEP = 1e-6
# A supports the elastica does not take, and why (docs/elastica.md, "The pinned beam").
REFUSED_SUPPORTS = {
    "pinned": "the held beam carries its load by membrane tension, which an inextensible beam "
              "cannot have; on the validity and stability grids (Omega_s up to 12 rad/s, L 4-20 "
              "m, T_s 0-30 s) it swings at most 0.018 L, far below where rotations outgrow the "
              "von Karman strain (docs/elastica.md): use formulation='proposed' (within 1 % of "
              "the exact beam on 92 % of those spin-ups), 'exact' or 'auto'",
}


def check_modes(modes, name="modes"):
    """The elastica's mode count: one integer in [MIN_MODES, MAX_MODES]; None is the default."""
    if modes is None:
        return DEFAULT_MODES
    if isinstance(modes, (tuple, list, np.ndarray)):
        raise ParameterTypeError(f"{name} must be one integer in [{MIN_MODES}, {MAX_MODES}] for "
                                 f"formulation 'elastica' (the tangent angle's modes, not "
                                 f"(mu1, mu2, nu1, nu2)); got {modes!r}")
    return integer_in_range(name, modes, MIN_MODES, MAX_MODES)


def default_quadrature(modes):
    return QUADRATURE_PER_MODE * modes + QUADRATURE_EXTRA


def check_quadrature(quadrature, modes):
    """Gauss points for ``modes`` modes: an integer in [modes + 2, MAX_QUADRATURE]; None is the
    default modes + 4."""
    if quadrature is None:
        return default_quadrature(modes)
    return integer_in_range("quadrature", quadrature, modes + 2, MAX_QUADRATURE)


def check_support(scene):
    reason = REFUSED_SUPPORTS.get(scene.support)
    if reason is not None:
        raise ValueError(f"formulation 'elastica' does not take support {scene.support!r}: "
                         f"{reason}")


@lru_cache(maxsize=128)
def gauss_tables(points):
    """(xi, weights, cumulative) of the Gauss-Legendre rule on [0, 1]: ``cumulative``
    ((points + 1) x points) integrates the interpolating polynomial through the points from 0 to
    each point (rows 0 .. points - 1) and to 1 (the last row: the weights themselves)."""
    x, w = legendre.leggauss(points)
    # Lagrange polynomial h in Legendre coefficients: a[k, h] = (2k + 1)/2 w_h P_k(x_h) (the
    # rule is exact for P_k l_h, of degree < 2 points).
    vander = legendre.legvander(x, points - 1)
    coefficients = (2.0 * np.arange(points)[:, None] + 1.0) / 2.0 * (vander.T * w[None, :])
    integrals = legendre.legint(coefficients, lbnd=-1.0, axis=0)
    running = 0.5 * legendre.legval(np.append(x, 1.0), integrals).T  # d xi = dx / 2
    tables = (0.5 * (x + 1.0), 0.5 * w, np.ascontiguousarray(running))
    for table in tables:
        table.flags.writeable = False  # remembered
    return tables


def tip_functions(body):
    """The exponents of the polynomial shapes that replace the last modes when the beam carries
    a tip body: every clamped-free slope has phi'(1) = 0 (no moment at the tip) and phi''(1) = 0
    (no shear), which a tip inertia (moment j theta''(1)) and a tip mass (its inertia force as
    shear) contradict, so that the modal series converges slowly there (docs/elastica.md: the
    second frequency with mu = 0.2, j = 0.005 is 1.4 % off at six modes, 0.6 % at fourteen).
    xi^2 (1 - 2 xi / 3) carries the shear (theta'(1) = 0, theta''(1) = -2) and xi the moment."""
    shapes = ()
    if body.tip_mass_ratio or body.tip_inertia_ratio:
        shapes += ("shear",)
    if body.tip_inertia_ratio:
        shapes += ("moment",)
    return shapes


def basis(xi, modes, body=PAPER_BODY, derivative=0):
    """The tangent angle's basis functions at xi (an array), or their ``derivative``-th
    derivatives (0 or 1): the slopes of the first clamped-free modes, and with a tip body its
    :func:`tip_functions` in place of the last (while at least one mode is left)."""
    xi = np.asarray(xi, dtype=float)
    extra = tip_functions(body)[:max(modes - 1, 0)]
    out = clamped_free_modes(xi, modes - len(extra), 1 + derivative)
    for shape in extra:
        if shape == "shear":
            column = xi**2 * (1.0 - 2.0 * xi / 3.0) if derivative == 0 else 2.0 * xi * (1.0 - xi)
        else:
            column = xi if derivative == 0 else np.ones_like(xi)
        out = np.column_stack([out, column])
    return out


def stiffness_matrix(modes, body=PAPER_BODY):
    """K = int_0^1 phi_i' phi_j' (per c_b): int W_i'' W_j'' = beta_i^4 delta_ij for the modes."""
    x, w = legendre.leggauss(STIFFNESS_POINTS)
    curvature = basis(0.5 * (x + 1.0), modes, body, 1)
    return (curvature * (0.5 * w)[:, None]).T @ curvature


def build_model(modes=None, quadrature=None, body=None, specialize=False):
    """The :class:`~sweepbeam.kernels.elastica.ElasticaModel` of ``modes`` modes on
    ``quadrature`` Gauss points with the scene's ``body`` (sweepbeam.body.body_of; None the
    paper's); ``specialize`` compiles the loop for the two counts (cached: scenes of a sweep
    share it)."""
    n = check_modes(modes)
    return _models(n, check_quadrature(quadrature, n), as_body(body))[1 if specialize else 0]


def point_lanes(a):
    """The last axis of a (the G points) in lane vectors: (..., B, POINT_LANES), zeros past G."""
    a = np.asarray(a, dtype=np.float64)
    points = a.shape[-1]
    out = np.zeros(a.shape[:-1] + (point_blocks(points) * POINT_LANES,))
    out[..., :points] = a
    return out.reshape(a.shape[:-1] + (point_blocks(points), POINT_LANES))


def pair_tables(cumulative, outer):
    """(P, s, Q, d) of the rule (kernels/elastica.py): P = C^T diag(outer) C (symmetrized: the
    kernel reads its rows as its columns), s = C^T outer, and the axial probe's Q = D C, d = D 1
    with D (G x (G + 1)) the weights of the tail integrals int_xi_g^1 + mu at the tip."""
    points = cumulative.shape[1]
    pair = cumulative.T @ (outer[:, None] * cumulative)
    tails = np.empty((points, points + 1))
    tails[:, :points] = cumulative[points][None, :] - cumulative[:points]
    tails[:, points] = outer[points]
    return (0.5 * (pair + pair.T), cumulative.T @ outer, tails @ cumulative, tails.sum(axis=1))


@lru_cache(maxsize=64)
def _models(n, points, body):
    xi, weights, cumulative = gauss_tables(points)
    array = np.zeros(BODY)
    array[HUB] = body.hub_ratio
    array[ROTARY] = body.tip_inertia_ratio
    array[CHORDWISE] = 0.0 if body.bending == "flapwise" else 1.0
    f64 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    stiffness = stiffness_matrix(n, body)
    outer = np.append(weights, body.tip_mass_ratio)
    phi = basis(xi, n, body)
    pair, pair_sum, tension, tension_sum = pair_tables(cumulative, outer)
    model = ElasticaModel(f64(phi), f64(cumulative), f64(outer),
                          f64(basis(np.array([1.0]), n, body)[0]), f64(stiffness), array,
                          point_lanes(phi.T), point_lanes(pair), point_lanes(pair_sum[None]),
                          point_lanes(weights[None]), point_lanes(tension), f64(tension_sum), ())
    if body.damping_ratio:
        # beta = 2 zeta / omega_1, omega_1 = sqrt(c_b lambda_1) of this model at rest with its
        # tip body: the kernel multiplies d = 2 zeta / sqrt(lambda_1) by sqrt(c_b).
        lam = eigh(stiffness, mass_at_rest(model), eigvals_only=True)[0]
        array[DAMPING] = 2.0 * body.damping_ratio / math.sqrt(lam)
    return model, model._replace(counts=counts_for(n, points))


def _work(model, levels=1):
    n, points = model.phi.shape[1], model.phi.shape[0]
    return make_work(n, points, levels)


def mass_and_rhs(model, y, omega=0.0, omega_dot=0.0, base=(0.0, 0.0), c_bending=1.0):
    """(M(q), b(q, q', t)) at the state y = (q, q') (the equations M q'' = b)."""
    n = model.phi.shape[1]
    mass, rhs = np.empty((n, n)), np.empty(n)
    mass_and_load(model, np.ascontiguousarray(y, dtype=np.float64), float(omega),
                  float(omega_dot), float(base[0]), float(base[1]), float(c_bending),
                  _work(model), mass, rhs)
    return mass, rhs


def mass_at_rest(model):
    """M(0): the mass matrix of the straight beam, with the tip body."""
    return mass_and_rhs(model, np.zeros(2 * model.phi.shape[1]))[0]


def derivative(model, y, omega=0.0, omega_dot=0.0, base=(0.0, 0.0), c_bending=1.0):
    """(q', q'') at the state y (kernels/elastica.acceleration)."""
    out = np.empty(2 * model.phi.shape[1])
    state_derivative(model, np.ascontiguousarray(y, dtype=np.float64), float(omega),
                     float(omega_dot), float(base[0]), float(base[1]), float(c_bending),
                     _work(model), out)
    return out


def linearization(model, c_bending, omega, q=None):
    """(M, C, K) of the small motions x about the state q at rest in the spinning frame
    (default straight) at constant spin omega: M x'' + C x' + K x = 0, by central differences
    of b(q, q') (the equations are M(q) q'' = b; at a state of rest b = 0, so M(q) is the
    whole inertia of the perturbation)."""
    n = model.phi.shape[1]
    q = np.zeros(n) if q is None else np.asarray(q, dtype=float)
    y = np.concatenate([q, np.zeros(n)])
    mass = mass_and_rhs(model, y, omega, 0.0, (0.0, 0.0), c_bending)[0]
    jac = np.empty((n, 2 * n))
    for k in range(2 * n):
        e = np.zeros(2 * n)
        e[k] = LINEARIZATION_STEP
        plus = mass_and_rhs(model, y + e, omega, 0.0, (0.0, 0.0), c_bending)[1]
        minus = mass_and_rhs(model, y - e, omega, 0.0, (0.0, 0.0), c_bending)[1]
        jac[:, k] = -(plus - minus) / (2.0 * LINEARIZATION_STEP)
    return mass, jac[:, n:], jac[:, :n]


def frequencies(model, c_bending, omega, q=None):
    """The eigenvalues lambda of the linearization (first-order companion form), sorted by
    |Im lambda|: rotating-frame frequencies Im lambda (rad/s) and growth rates Re lambda."""
    mass, damping, stiffness = linearization(model, c_bending, omega, q)
    n = mass.shape[0]
    minv = np.linalg.inv(mass)
    companion = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ stiffness, -minv @ damping]])
    values = np.linalg.eigvals(companion)
    return values[np.argsort(np.abs(values.imag) + 1e-300 * np.abs(values.real))]


def straight_linearization(model, c_bending, omega):
    """(M, C, K) of the small motions about the straight beam at constant spin omega, in closed
    form on the model's tables (:func:`linearization` takes the kernel's central differences):

    M = M(0), C = beta c_b K, K = c_b K + omega^2 (int N phi phi^T - c M_t) + (1 - c) omega^2
    j phi(1) phi(1)^T,

    N = (1 - xi^2)/2 + delta (1 - xi) + mu (1 + delta) the straight beam's centrifugal tension
    per rho omega^2 L^2, M_t = M(0) - j phi(1) phi(1)^T the translational inertia (chordwise
    softening; a body turning with the frame has no centrifugal force of its own rotation), and
    flapwise the slender tip body's pitch stiffening.  The Coriolis force of the straight beam's
    motion is axial, which the inextensible beam does not move in: no gyroscopic term."""
    n, points = model.phi.shape[1], model.phi.shape[0]
    xi = gauss_tables(points)[0]
    delta, j, d, chordwise = (model.body[HUB], model.body[ROTARY], model.body[DAMPING],
                              model.body[CHORDWISE])
    mu = model.outer[points]
    tension = (1.0 - xi**2) / 2.0 + delta * (1.0 - xi) + mu * (1.0 + delta)
    stiffening = (model.phi * (model.outer[:points] * tension)[:, None]).T @ model.phi
    mass = mass_at_rest(model)
    rotary = j * np.outer(model.phi_tip, model.phi_tip)
    stiffness = (c_bending * model.stiffness + omega**2 * (stiffening - chordwise * (mass - rotary))
                 + (1.0 - chordwise) * omega**2 * rotary)
    return mass, d * math.sqrt(c_bending) * model.stiffness, stiffness


def linear_part(model, c_bending, omega):
    """A (2n x 2n): d(q', q'')/d(q, q') of the straight beam at constant spin omega."""
    mass, damping, stiffness = straight_linearization(model, c_bending, omega)
    n = mass.shape[0]
    return np.block([[np.zeros((n, n)), np.eye(n)],
                     [-np.linalg.solve(mass, stiffness), -np.linalg.solve(mass, damping)]])


def highest_frequency(model, c_bending, omega_max):
    """The largest |lambda| of the straight state's linearization at the highest spin (rad/s):
    the frequency that bounds RK4's step (with damping, the fastest damped rate)."""
    return float(np.max(np.abs(np.linalg.eigvals(linear_part(model, c_bending, omega_max)))))


def spin_stiffening(model):
    """sqrt of the largest eigenvalue of M(0)^-1 int N phi phi^T: the highest mode's centrifugal
    stiffening is omega^2 times its square (rad per unit of spin)."""
    mass, _, stiffness = straight_linearization(model, 0.0, 1.0)
    chordwise = model.body[CHORDWISE]
    rotary = model.body[ROTARY] * np.outer(model.phi_tip, model.phi_tip)
    stiffening = stiffness + chordwise * (mass - rotary) - (1.0 - chordwise) * rotary
    return math.sqrt(max(eigh(stiffening, mass, eigvals_only=True)[-1], 0.0))


# The integrators: "etdab3" (the default), the exponential Adams-Bashforth scheme of order 3 on
# the straight beam's linearization at the highest spin (one evaluation a step; docs/elastica.md
# measures it against RK4), and "rk4".
INTEGRATORS = {"etdab3": EXPONENTIAL_AB3, "rk4": RK4}
DEFAULT_INTEGRATOR = "etdab3"
# The exponential scheme's step (docs/elastica.md, "The integrator").  Its remainder carries
# what the straight beam's linearization at the step's spin level leaves out: the stiffening of
# a spin between two levels (at most omega_max^2 s_max / (2 (levels - 1)), s_max the highest
# mode's centrifugal stiffening per unit spin), and the change of the mass matrix with the
# swing, which grows with the highest mode's frequency.  Measured on spin-ups to 12 rad/s of
# 6-20 m beams (swings to 0.97 L, the tip turned by 160 degrees): six modes stay stable at the
# 10 ms output interval everywhere (within 1.5e-4 of the peak up to 0.9 L); eight modes went
# unstable there at swings past 0.8 L and are stable at 5 ms.  So the step is AB3_STEP (or the
# output interval if shorter) for up to AB3_FULL_STEP_MODES modes, scaled by omega_6 / omega_n
# beyond (as the highest frequency of the same beam), and at most AB3_SPIN_STEP /
# (omega_max sqrt(s_max)) times the levels' spacing factor.  Not longer with a longer output
# interval (a sweep's history every 50 ms): six modes at 25-50 ms went unstable on the largest
# swings of the validity grid.
AB3_STEP = 0.01
AB3_FULL_STEP_MODES = 6
AB3_SPIN_STEP = 1.0


def default_step(model, beam, omega_max, integrator=DEFAULT_INTEGRATOR,
                 interval=DEFAULT_OUTPUT_INTERVAL):
    """The largest default step (s): RK4's half its stability limit 2.785 / omega_max at the
    highest frequency of the straight state at the highest spin (the modal models' rule); the
    exponential scheme's AB3_STEP or the output ``interval`` if shorter, shortened by
    (beta_6 / beta_n)^2 past six modes and by the spin levels' remainder (the comment above)."""
    if integrator == "rk4":
        return RK4_SAFETY * RK4_STABILITY_LIMIT / highest_frequency(model, beam.c_bending,
                                                                    omega_max)
    n = model.phi.shape[1]
    roots = clamped_free_roots(max(n, AB3_FULL_STEP_MODES))
    step = min(interval, AB3_STEP) * min(1.0, (roots[AB3_FULL_STEP_MODES - 1] / roots[n - 1]) ** 2)
    if omega_max > 0.0:
        spacing = math.sqrt(2.0 * (SPIN_LEVELS - 1))
        step = min(step, AB3_SPIN_STEP * spacing / (omega_max * spin_stiffening(model)))
    return step


def startup_substeps(model, beam, omega_max, dt):
    """RK4 substeps of a step of dt within half RK4's stability limit (the exponential scheme's
    first two steps, which fill its history)."""
    return max(1, math.ceil(dt / default_step(model, beam, omega_max, "rk4") - 1e-9))


# The exponential scheme's spin levels (kernels/elastica.py): linearizations at Omega^2 =
# k / 8 Omega_max^2.  Measured on spin-ups to 8 rad/s of an 8 m beam (docs/elastica.md): with one
# level the 10 ms step was 1.7e-3 of the peak off (6 modes) or unstable at 5 ms (10 modes);
# with 9 levels both are within 1e-7, and 17 levels change nothing.
SPIN_LEVELS = 9
# |z| below which phi_k(z) is summed as its series (the closed forms cancel there).
PHI_SERIES = 1.0
PHI_TERMS = 24


def _phi_scalars(z):
    """phi_0 .. phi_3 of the complex numbers z: phi_0 = e^z, phi_k = (phi_{k-1} - 1/(k-1)!) / z,
    by their series sum_j z^j / (j + k)! where |z| < PHI_SERIES."""
    z = np.asarray(z, dtype=complex)
    out = np.empty((4,) + z.shape, dtype=complex)
    out[0] = np.exp(z)
    small = np.abs(z) < PHI_SERIES
    safe = np.where(small, 1.0, z)
    for k in range(1, 4):
        out[k] = (out[k - 1] - 1.0 / math.factorial(k - 1)) / safe
    if small.any():
        zs = z[small]
        for k in range(1, 4):
            term = np.full(zs.shape, 1.0 / math.factorial(k), dtype=complex)
            total = term.copy()
            for j in range(1, PHI_TERMS):
                term = term * zs / (j + k)
                total += term
            out[k][small] = total
    return out


def phi_matrices(z):
    """(e^Z, phi_1(Z), phi_2(Z), phi_3(Z)) of diagonalizable real matrices Z (one, or a stack) by
    their eigenvectors (Z = V diag(lambda) V^-1): the straight beam's linear part has distinct
    eigenvalues (its frequencies +-i omega_j, damped), and this costs a small fraction of the
    block exponential of sweepbeam.exponential.phi_functions, which tests/test_elastica.py
    checks it against."""
    values, vectors = np.linalg.eig(z)
    inverse = np.linalg.inv(vectors)
    return tuple(((vectors * scalars[..., None, :]) @ inverse).real
                 for scalars in _phi_scalars(values))


def ab3_propagators(linear, dt):
    """(..., PROPAGATORS, m, m) of A (m x m, or a stack of them): A, e^{hA} and the weights W_k = h int_0^1 e^{(1 - s) hA} l_k(s) ds of
    the remainders at t_n, t_{n-1}, t_{n-2} (l_k the Lagrange polynomials on s = 0, -1, -2):
    W0 = h (phi1 + 3/2 phi2 + phi3), W1 = -2 h (phi2 + phi3), W2 = h (phi2 / 2 + phi3) of hA,
    which at A = 0 are Adams-Bashforth's 23/12, -16/12, 5/12 h."""
    whole, phi1, phi2, phi3 = phi_matrices(dt * linear)
    return np.stack([linear, whole, dt * (phi1 + 1.5 * phi2 + phi3), -2.0 * dt * (phi2 + phi3),
                     dt * (0.5 * phi2 + phi3)], axis=-3)


def kernel_propagators(propagators):
    """The matrices as the kernel takes them: each transposed (kernels/elastica.py)."""
    return np.ascontiguousarray(np.swapaxes(propagators, -1, -2))


def spin_levels(omega_max):
    """The spin rates of the exponential scheme's levels: Omega^2 uniform in [0, Omega_max^2]."""
    if not omega_max > 0.0:
        return np.zeros(1)
    return omega_max * np.sqrt(np.linspace(0.0, 1.0, SPIN_LEVELS))


@lru_cache(maxsize=1024)
def scene_propagators(modes, quadrature, body, c_bending, omega_max, dt):
    """The exponential scheme's matrices of a scene at its spin levels, (levels, PROPAGATORS,
    2n, 2n) (read-only; remembered: the scenes of a sweep over the drive's timing share them)."""
    model = build_model(modes, quadrature, body)
    mass, damping, stiffness = straight_linearization(model, c_bending, 0.0)
    _, _, spun = straight_linearization(model, c_bending, 1.0)
    n = mass.shape[0]
    inverse = np.linalg.inv(mass)
    omega = spin_levels(omega_max)
    linear = np.zeros((omega.size, 2 * n, 2 * n))
    linear[:, :n, n:] = np.eye(n)
    linear[:, n:, :n] = -inverse @ (stiffness + omega[:, None, None] ** 2 * (spun - stiffness))
    linear[:, n:, n:] = -inverse @ damping
    out = kernel_propagators(ab3_propagators(linear, dt))
    out.flags.writeable = False
    return out


def check_integrator(integrator):
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {', '.join(map(repr, INTEGRATORS))} for "
                         f"formulation 'elastica'; got {integrator!r}")
    return integrator


def batch_inputs(model, modes, quadrature, body, c_bending, omega_max, dt, integrator):
    """(scheme, propagators, substeps) of a batch's scenes for the kernel: the exponential
    scheme's matrices of each scene (zeros for RK4) and the RK4 substeps of a step (RK4's own
    steps take one; the exponential scheme's first two, which start its history, as many as
    RK4's stability needs at the scene's highest spin)."""
    scheme = INTEGRATORS[check_integrator(integrator)]
    n_scenes, n = len(dt), model.phi.shape[1]
    levels = SPIN_LEVELS if scheme == EXPONENTIAL_AB3 else 1
    propagators = np.zeros((n_scenes, levels, PROPAGATORS, 2 * n, 2 * n))
    substeps = np.ones(n_scenes, np.int64)
    for s in range(n_scenes):
        if scheme == EXPONENTIAL_AB3:
            table = scene_propagators(modes, quadrature, body, float(c_bending[s]),
                                      float(omega_max[s]), float(dt[s]))
            propagators[s, :table.shape[0]] = table
            propagators[s, table.shape[0]:] = table[-1]  # a scene at rest has one level
            substeps[s] = startup_substeps(model, _Scales(c_bending[s]), float(omega_max[s]),
                                           float(dt[s]))
    return scheme, propagators, np.asarray(omega_max, dtype=np.float64) ** 2, substeps


def integrate_elastica(model, c_axial, c_bending, drives, table, dt, stride, length, n_out,
                       record=True, y0=None, integrator=DEFAULT_INTEGRATOR, omega_max=None,
                       body=None, inputs=None):
    """Run a batch of scenes on one model; returns a dict of the kernel's output arrays.
    ``drives`` (scenes x kernels/drive.WIDTH) and ``table``: sweepbeam/drive.py; ``omega_max``
    (scenes) each scene's highest spin, where the exponential scheme linearizes and the RK4
    substeps are set; ``body`` the model's (sweepbeam.body.body_of); ``inputs`` the
    :func:`batch_inputs` of the call when the caller has them (a remembered plan)."""
    c_axial = np.array(c_axial, dtype=np.float64, ndmin=1)
    n_scenes = c_axial.shape[0]
    as_batch = lambda a, dtype=np.float64: np.array(np.broadcast_to(a, (n_scenes,)),  # noqa: E731
                                                    dtype=dtype, order="C")
    n, points = model.phi.shape[1], model.phi.shape[0]
    c_bending, dt = as_batch(c_bending), as_batch(dt)
    if inputs is None:
        inputs = batch_inputs(model, n, points, as_body(body), c_bending, as_batch(omega_max),
                              dt, integrator)
    scheme, propagators, spin_top, substeps = inputs
    y0 = np.zeros((n_scenes, 2 * n)) if y0 is None else y0
    n_hist = n_out if record else 0
    out = dict(u2_probe=np.empty((n_scenes, n_hist)), u1_probe=np.empty((n_scenes, n_hist)),
               summary=np.empty((n_scenes, 5)), status=np.empty(n_scenes, np.int8),
               steps=np.empty(n_scenes, np.int64), kernel_time=np.empty(n_scenes),
               rotation_peak=np.empty(n_scenes))
    integrate_elastica_batch(model, _work(model, propagators.shape[1]), np.empty(2 * n), scheme,
                             propagators, np.ascontiguousarray(spin_top, dtype=np.float64),
                             substeps, c_axial, c_bending,
                             np.array(np.broadcast_to(drives, (n_scenes, WIDTH_DRIVE)),
                                      dtype=np.float64, order="C"),
                             np.array(table, dtype=np.float64, order="C"), dt,
                             as_batch(stride, np.int64), as_batch(length),
                             np.ascontiguousarray(y0, dtype=np.float64), int(n_out),
                             out["u2_probe"], out["u1_probe"], out["summary"], out["status"],
                             out["steps"], out["kernel_time"], out["rotation_peak"])
    return out


class _Scales:
    """What the step rules read of a beam: its c_bending."""

    def __init__(self, c_bending):
        self.c_bending = c_bending


def step_and_stride(model, beam, omega_max, integrator, dt, output_every, t_end,
                    interval=DEFAULT_OUTPUT_INTERVAL):
    """(dt, stride) by simulate's rules: the default step fitted to the output ``interval`` (or
    to t_end with output_every), a given step with the nearest whole stride."""
    if output_every is None:
        if dt is None:
            return dividing_step(default_step(model, beam, omega_max, integrator, interval),
                                 interval)
        return dt, max(1, round(interval / dt))
    if dt is None:  # the default step, shortened to end exactly at t_end
        dt_max = default_step(model, beam, omega_max, integrator)
        dt = t_end / (output_every * max(1, math.ceil(t_end / (output_every * dt_max) - 1e-9)))
    return dt, output_every


def simulate_elastica(scene, modes=None, quadrature=None, integrator=None, dt=None,
                      output_every=None, output_interval=None, specialize=None, max_steps=None,
                      started=None):
    """``sweepbeam.simulate(scene, formulation="elastica")``, its options checked by the table
    (sweepbeam/_options.py) except what needs the scene or the mode count: the support, the
    quadrature's lower bound (modes + 2), whole intervals and steps.  None is the default:
    DEFAULT_MODES modes, :func:`default_quadrature` points, DEFAULT_INTEGRATOR, the default
    step (:func:`default_step`) fitted to the output interval (default 10 ms), specialized."""
    started = time.perf_counter() if started is None else started
    check_support(scene)
    integrator = check_integrator(DEFAULT_INTEGRATOR if integrator is None else integrator)
    max_steps = max_steps_setting(max_steps)
    n = check_modes(modes)
    points = check_quadrature(quadrature, n)
    specialize = True if specialize is None else boolean("specialize", specialize)
    if dt is not None:
        dt = positive_finite("dt", dt, "s")
    interval = DEFAULT_OUTPUT_INTERVAL
    if output_interval is not None:
        interval = positive_finite("output_interval", output_interval, "s")
        whole_intervals(scene.t_end, interval, "output_interval")
        if dt is not None:
            output_every = whole_steps(interval, dt)
    elif output_every is not None:
        output_every = integer_in_range("output_every", output_every, 1, 10**9)
    plan = _plan(scene, n, points, integrator, dt, output_every, interval, max_steps, specialize)
    # A fixed RK4 step past its limit is warned about on every call, at the caller's line.
    warn_if_step_too_long(integrator, plan.dt, plan.omega_bending_max, stacklevel=4)
    beam = scene.beam
    out = integrate_elastica(plan.model, beam.c_axial, beam.c_bending, plan.drives, plan.table,
                             plan.dt, plan.stride, beam.L, plan.n_out, inputs=plan.inputs)
    times, omega = plan.samples
    ds = history_dataset({"u2_probe": out["u2_probe"][0], "u1_probe": out["u1_probe"][0],
                          "omega": omega.copy()}, times, dataset_attrs(plan.title, plan.action))
    code = Status(int(out["status"][0]))
    if code == Status.DIVERGED:
        # An inextensible beam under a bounded drive keeps a bounded energy: only the integrator
        # can blow it up.
        code = Status.UNSTABLE_STEP
    ds.attrs.update(plan.attrs)
    for name, value in plan.array_attrs.items():
        ds.attrs[name] = value.copy()
    ds.attrs.update(
        # The outcomes a sweep stores per scene (_variables.SCENE_OUTCOMES), by the same names.
        status=code.meaning, steps=int(out["steps"][0]),
        t_diverged=float(out["steps"][0] * plan.dt) if code != Status.OK else np.nan,
        kernel_time=float(out["kernel_time"][0]),
        peak_rotation=float(out["rotation_peak"][0]),
        # The whole call as a user waits for it: plan, kernel and this Dataset.
        wall_time=time.perf_counter() - started,
    )
    return ds


class _Plan:
    """What a run of one scene with one set of options needs before its kernel (remembered: a
    warm call builds no model, step, propagators or spin history again)."""

    def __init__(self, scene, n, points, integrator, dt, output_every, interval, max_steps,
                 specialize):
        body = body_of(scene)
        self.model = build_model(n, points, body, specialize)
        beam, omega_max = scene.beam, scene.spin.omega_max
        dt_given = dt is not None
        self.dt, self.stride = step_and_stride(self.model, beam, omega_max, integrator, dt,
                                               output_every, scene.t_end, interval)
        self.omega_bending_max = highest_frequency(self.model, beam.c_bending, omega_max)
        self.n_out = check_run(scene, integrator, self.dt, self.stride, self.omega_bending_max,
                               8, max_steps, dt_given, warn=False)
        self.drives, self.table = drive_rows([scene])
        self.inputs = batch_inputs(self.model, n, points, body, np.array([beam.c_bending]),
                                   np.array([omega_max]), np.array([self.dt]), integrator)
        times = np.arange(self.n_out) * (self.dt * self.stride)
        omega = omega_history(self.drives[0], self.table, times)
        times.flags.writeable = False
        self.samples = (times, omega)
        self.title = f"sweepbeam simulate: elastica, {scene.support} beam, L = {beam.L:g} m"
        self.action = (f"simulate(formulation='elastica', modes={n}, quadrature={points}, "
                       f"integrator={integrator!r})")
        attrs = dict(
            formulation=ELASTICA, support=scene.support, integrator=integrator, modes=n,
            quadrature=points, specialize=int(specialize), dt=self.dt, output_every=self.stride,
            t_end=float(times[-1]), omega_bending_max=self.omega_bending_max,
            rho=beam.rho, E=beam.E, A=beam.A, I=beam.I, L=beam.L, **drive_attrs(scene),
            probe_xi=scene.probe_xi, hub_radius=scene.hub_radius, tip_mass=scene.tip_mass,
            tip_inertia=scene.tip_inertia, damping_ratio=scene.damping_ratio,
            bending=scene.bending)
        self.array_attrs = {k: v for k, v in attrs.items() if isinstance(v, np.ndarray)}
        self.attrs = {k: v for k, v in attrs.items() if k not in self.array_attrs}


_plan = lru_cache(maxsize=64)(_Plan)


def advance_state(model, y, t, dt, scene, steps=1):
    """The state y = (q, q') after ``steps`` RK4 steps of dt from t under ``scene``'s drive
    (a copy; for tests and analyses that follow the whole state)."""
    y = np.array(y, dtype=np.float64)
    drives, table = drive_rows([scene])
    ws = _work(model)
    for k in range(steps):
        advance(model, ws, y, t + k * dt, dt, drives[0], table, scene.beam.c_bending)
    return y
