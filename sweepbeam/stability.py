"""Steady states at constant spin and the linearized gyroscopic system about them.

At constant spin omega, a state at rest in the spinning frame solves the static equations
(docs/model.md, eqs. 27-28 with q' = q'' = 0, omega_dot = 0)

    r(q) = omega^2 (s + M q) - f(q) = 0,       s = (S1, 0),  M = diag(m11, m22),

the stationarity of the effective potential Pi(q) = V(q) - omega^2 (s^T q + 1/2 q^T M q) (the
Jacobi integral at zero velocity, :func:`sweepbeam.energy.jacobi_integral`).  Small motions x about
it obey the gyroscopic system

    M x'' + G x' + K x = 0,   G = 2 omega [[0, -m12], [m12^T, 0]],   K = K_t(q) - omega^2 M,

with K_t the analytic tangent of the elastic forces (:func:`~sweepbeam.kernels.elastic.tangent_stiffness`).
Its eigenvalues lambda (first-order companion form) give the rotating-frame frequencies Im(lambda)
and the stability: a real positive lambda is divergence (K turned indefinite: buckling, or the
linear model's loss of stiffness above its first bending frequency), a complex lambda with a
positive real part is flutter.  Everything is in the kernels' units (coordinates per L, forces per
rho L^2, frequencies in rad/s); this module calls the jitted force kernels and otherwise uses
NumPy/SciPy only.  ``body`` (a :class:`~sweepbeam.body.Body`; None the paper's) carries a hub,
a tip body, damping (added to G: M x'' + (G + C) x' + K x = 0) and flapwise bending.
"""
from dataclasses import dataclass

import numpy as np
from scipy.linalg import eig, eigh
from scipy.optimize import minimize

from .energy import jacobi_integral
from .formulations import FORMULATIONS, build_model
from .kernels.elastic import strain_and_forces, tangent_stiffness
from .modes import SUPPORTS
from .scenes import Beam, as_modes
from ._validation import one_of

NEWTON_MAX_ITERATIONS = 50
# Newton stops when its step is at round-off of the coordinates (the absolute floor covers the
# undeformed state at omega = 0, where every coordinate is exactly zero).
NEWTON_RTOL = 1e-12
NEWTON_ATOL = 1e-15
# An eigenvalue counts as growing when its real part exceeds this fraction of the largest |lambda|
# (the axial frequency): QZ round-off on the companion pencil is ~1e-13 of it, while a divergence
# 1e-6 above a critical speed of a few rad/s still grows at ~1e-2 /s, far above this threshold.
GROWTH_RTOL = 1e-9
# Imaginary parts below this fraction of the largest |lambda| are a real (non-oscillating) root.
REAL_RTOL = 1e-9
# Buckled states are sought from the straight state pushed this far (per L) along its softest
# mode, in either sign; the minimiser then finds the well, whatever its depth.
BUCKLING_SEED = 1e-3
# A state is "buckled" (not the straight state found again) above this lateral size per L.
BUCKLED_MIN_SIZE = 1e-8

STRAIGHT, BUCKLED = 0, 1
NONE, DIVERGENCE, FLUTTER = 0, 1, 2
INSTABILITY_NAMES = ("stable", "divergence", "flutter")


class _Formulation:
    """One formulation of one beam: its kernel model, scales and scratch arrays."""

    def __init__(self, beam, support, formulation, modes=None, constant_strain=True, body=None):
        if not isinstance(beam, Beam):
            raise ValueError(f"beam must be a sweepbeam.Beam; got {beam!r}")
        one_of("support", support, tuple(SUPPORTS))
        one_of("formulation", formulation, FORMULATIONS)
        self.modes = as_modes(modes, support, constant_strain)
        self.beam, self.support, self.formulation = beam, support, formulation
        self.model = build_model(support, formulation, *self.modes.as_tuple(), bool(constant_strain),
                                 body=body)
        self.c_a, self.c_b = beam.c_axial, beam.c_bending
        m = self.model
        self.n1, self.n2 = m.m11.shape[0], m.m22.shape[0]
        n, nu = self.n1 + self.n2, m.g.shape[0]
        self.mass = np.zeros((n, n))
        self.mass[:self.n1, :self.n1] = m.m11
        self.mass[self.n1:, self.n1:] = m.m22
        self.first_moment = np.concatenate([m.s1, np.zeros(self.n2)])
        self._e, self._hq = np.empty(nu), np.empty((nu, self.n2))
        self._f1, self._f2 = np.empty(self.n1), np.empty(self.n2)
        self._kt = np.empty((n, n))

    @property
    def has_membrane_strain(self):
        """Only formulations with strain coordinates (naive, proposed) are nonlinear."""
        return self.model.g.shape[0] > 0

    def split(self, q):
        q = np.ascontiguousarray(q, dtype=float)
        return q[:self.n1], q[self.n1:]

    def residual_and_stiffness(self, q, omega):
        """r(q) and K = K_t(q) - omega^2 M (= -dr/dq) at constant spin omega."""
        q1, q2 = self.split(q)
        strain_and_forces(self.model, q1, q2, omega, self.c_a, self.c_b, self._e, self._hq,
                          self._f1, self._f2)
        tangent_stiffness(self.model, omega, self.c_a, self.c_b, self._e, self._hq, self._kt)
        force = np.concatenate([self._f1, self._f2])
        residual = omega**2 * (self.first_moment + self.mass @ q) - force
        return residual, self._kt - omega**2 * self.mass

    def effective_potential(self, q, omega):
        q1, q2 = self.split(q)
        state = np.concatenate([q1, q2, np.zeros_like(q1), np.zeros_like(q2)])
        return float(jacobi_integral(self.model, state, omega, self.c_a, self.c_b)[0])

    def potential_gradient(self, q, omega):
        return -self.residual_and_stiffness(q, omega)[0]

    def potential_hessian(self, q, omega):
        return self.residual_and_stiffness(q, omega)[1].copy()

    def gyroscopic(self, omega):
        g = np.zeros_like(self.mass)
        g[:self.n1, self.n1:] = -2.0 * omega * self.model.m12
        g[self.n1:, :self.n1] = 2.0 * omega * self.model.m12.T
        if self.model.damping.shape[0]:  # the Kelvin-Voigt damping (sweepbeam/body.py)
            g[self.n1:, self.n1:] += np.sqrt(self.c_b) * self.model.damping
        return g

    def probe(self, q):
        """Probe deflections (u1, u2) in m of the state q (per L)."""
        q1, q2 = self.split(q)
        m = self.model
        u1 = m.probe_u1 @ q1 - 0.5 * q2 @ m.probe_u1_quadratic @ q2
        return self.beam.L * float(u1), self.beam.L * float(m.probe_u2 @ q2)


@dataclass(frozen=True)
class Eigenanalysis:
    """The linearized motion about one steady state, mode by mode (sorted by frequency)."""

    frequency: np.ndarray     # rad/s in the spinning frame (0 for a non-oscillating root)
    growth_rate: np.ndarray   # 1/s, |Re lambda| of each mode's root (0 when stable)
    bending_share: np.ndarray  # fraction of the mode's modal mass in the bending coordinates
    instability: int          # NONE, DIVERGENCE or FLUTTER

    @property
    def stable(self):
        return self.instability == NONE


@dataclass(frozen=True)
class SteadyState:
    """A state at rest in the spinning frame, with its linearized dynamics."""

    omega: float
    q: np.ndarray             # coordinates per L, (q1, q2)
    branch: int               # STRAIGHT or BUCKLED
    u1_probe: float           # m
    u2_probe: float           # m
    potential: float          # effective potential Pi per rho L^3
    modes: Eigenanalysis

    @property
    def stable(self):
        return self.modes.stable


def eigenanalysis(mass, gyroscopic, stiffness, n_axial):
    """Modes of M x'' + G x' + K x = 0 from the companion pencil [[I,0],[0,M]] z' = [[0,I],[-K,-G]] z.

    The first ``n_axial`` coordinates are axial (M is block-diagonal); each mode's bending share
    is the fraction of its modal mass in the others.
    """
    n = mass.shape[0]
    eye, zero = np.eye(n), np.zeros((n, n))
    lam, vec = eig(np.block([[zero, eye], [-stiffness, -gyroscopic]]),
                   np.block([[eye, zero], [zero, mass]]))
    scale = np.max(np.abs(lam))
    is_real = np.abs(lam.imag) <= REAL_RTOL * scale
    growing = lam.real > GROWTH_RTOL * scale
    instability = NONE
    if np.any(growing):
        instability = DIVERGENCE if np.any(growing & is_real) else FLUTTER
    # One root per mode: the upper half-plane root of each conjugate pair and, of each real pair
    # (+sigma, -sigma), the non-negative one.
    oscillating = np.flatnonzero(~is_real & (lam.imag > 0))
    real = np.flatnonzero(is_real)
    real = real[np.argsort(-lam[real].real)][:max(0, n - oscillating.size)]
    keep = np.concatenate([real, oscillating[np.argsort(lam[oscillating].imag)]])
    x = vec[:n, keep]
    axial = np.einsum("ik,ij,jk->k", x[:n_axial].conj(), mass[:n_axial, :n_axial], x[:n_axial]).real
    bending = np.einsum("ik,ij,jk->k", x[n_axial:].conj(), mass[n_axial:, n_axial:], x[n_axial:]).real
    frequency = np.where(is_real[keep], 0.0, lam[keep].imag)
    growth = np.where(growing[keep], np.abs(lam[keep].real), 0.0)
    return Eigenanalysis(frequency, growth, bending / (axial + bending), instability)


def _analyse(form, q, omega, branch):
    _, stiffness = form.residual_and_stiffness(q, omega)
    modes = eigenanalysis(form.mass, form.gyroscopic(omega), stiffness, form.n1)
    u1, u2 = form.probe(q)
    return SteadyState(float(omega), q.copy(), branch, u1, u2, form.effective_potential(q, omega),
                       modes)


def _newton(form, q, omega):
    """Solve r(q) = 0 by Newton from q; returns the root or raises if Newton fails."""
    q = np.array(q, dtype=float)
    for _ in range(NEWTON_MAX_ITERATIONS):
        residual, stiffness = form.residual_and_stiffness(q, omega)
        try:
            step = np.linalg.solve(stiffness, residual)
        except np.linalg.LinAlgError:
            break  # exactly singular: a critical speed hit dead on
        q += step
        if np.max(np.abs(step)) <= NEWTON_RTOL * np.max(np.abs(q)) + NEWTON_ATOL:
            return q
    raise ValueError(f"Newton did not converge for the steady state of {form.formulation} at "
                     f"omega = {omega:g} rad/s (e.g. the linear model at an axial resonance)")


def _straight(form, omega):
    """The centrifugal stretch alone: q2 = 0 is a solution by symmetry and Newton keeps it."""
    return _analyse(form, _newton(form, np.zeros(form.n1 + form.n2), omega), omega, STRAIGHT)


def _buckled(form, straight, omega):
    """Local minima of Pi with q2 != 0, reached from the straight state pushed along its softest
    mode in either sign (only where K has turned indefinite and membrane strain can hold a
    buckled shape: the linear and HDV models have no such state)."""
    if not form.has_membrane_strain:
        return []
    _, stiffness = form.residual_and_stiffness(straight.q, omega)
    values, vectors = eigh(stiffness, form.mass)
    if values[0] >= 0.0:
        return []
    lateral = np.max(np.abs(vectors[form.n1:, 0]))
    if lateral == 0.0:
        return []  # an axial mode went soft: not a buckling of the beam
    softest = vectors[:, 0] / lateral
    found = []
    for sign in (1.0, -1.0):
        guess = straight.q + sign * BUCKLING_SEED * softest

        # A trust region (not plain Newton) because Newton from near the saddle would return to it.
        well = minimize(form.effective_potential, guess, args=(omega,), jac=form.potential_gradient,
                        hess=form.potential_hessian, method="trust-exact")
        try:
            q = _newton(form, well.x, omega)
        except ValueError:
            continue
        if np.max(np.abs(q[form.n1:])) > BUCKLED_MIN_SIZE:
            found.append(_analyse(form, q, omega, BUCKLED))
    return found


def straight_state(beam, support, formulation, omega, modes=None, constant_strain=True, body=None):
    """The straight (only stretched) steady state at constant spin ``omega`` (rad/s), stable or
    not: the state every spin-up starts from, and the one whose loss of stability is critical."""
    return _straight(_Formulation(beam, support, formulation, modes, constant_strain, body), omega)


def steady_states(beam, support, formulation, omega, modes=None, constant_strain=True, body=None):
    """Every steady state found at constant spin ``omega`` (rad/s): the straight (stretched) state
    first, then the buckled states (one of each sign) where the straight one has buckled."""
    form = _Formulation(beam, support, formulation, modes, constant_strain, body)
    straight = _straight(form, omega)
    return [straight] + _buckled(form, straight, omega)


def settled_state(beam, support, formulation, omega, modes=None, constant_strain=True, body=None):
    """The state a beam spinning at ``omega`` settles in: the straight one while it is stable,
    else the stable buckled state of the lowest potential, else the (unstable) straight one."""
    states = steady_states(beam, support, formulation, omega, modes, constant_strain, body)
    stable = [s for s in states if s.stable]
    return min(stable, key=lambda s: s.potential) if stable else states[0]


# The scan that brackets a critical speed before bisection: fine enough that no stability window
# narrower than omega_max / CRITICAL_SCAN is missed between two stable samples.
CRITICAL_SCAN = 64
# Bisection stops at this relative width (tests ask for 0.5 %; this is far below).
CRITICAL_RTOL = 1e-7


def critical_speed(beam, support, formulation, omega_max, modes=None, constant_strain=True,
                   body=None):
    """The lowest spin speed (rad/s) at which the straight state loses stability, searched in
    (0, omega_max]; returns (speed, instability), or (nan, NONE) if it stays stable."""
    form = _Formulation(beam, support, formulation, modes, constant_strain, body)

    def unstable(omega):
        return _straight(form, omega).modes.instability

    speeds = np.linspace(omega_max / CRITICAL_SCAN, omega_max, CRITICAL_SCAN)
    first = next(((i, kind) for i, kind in enumerate(map(unstable, speeds)) if kind != NONE), None)
    if first is None:
        return float("nan"), NONE
    first, kind = first
    low, high = (0.0 if first == 0 else speeds[first - 1]), speeds[first]
    while high - low > CRITICAL_RTOL * high:
        mid = 0.5 * (low + high)
        mid_kind = unstable(mid)
        if mid_kind == NONE:
            low = mid
        else:
            high, kind = mid, mid_kind
    return 0.5 * (low + high), kind


def settled_branch(beam, support, formulation, omegas, modes=None, constant_strain=True, body=None):
    """:func:`settled_state` at each of ``omegas`` (increasing), by continuation: a buckled state
    found at one speed is Newton's start at the next, so the post-buckled branch is followed
    without searching for it again; a fresh search runs only where that continuation fails."""
    form = _Formulation(beam, support, formulation, modes, constant_strain, body)
    states, previous = [], None
    for omega in np.asarray(omegas, dtype=float):
        state = None
        if previous is not None and previous.branch == BUCKLED:
            try:
                q = _newton(form, previous.q, omega)
                if np.max(np.abs(q[form.n1:])) > BUCKLED_MIN_SIZE:
                    state = _analyse(form, q, omega, BUCKLED)
                    state = state if state.stable else None
            except (ValueError, np.linalg.LinAlgError):
                state = None
        if state is None:
            straight = _straight(form, omega)
            stable = [s for s in [straight] + _buckled(form, straight, omega) if s.stable]
            state = min(stable, key=lambda s: s.potential) if stable else straight
        states.append(state)
        previous = state
    return states
