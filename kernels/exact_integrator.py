"""The step loop of the exact beam: generalized-alpha with Newton on the banded tangent.

Equations of motion in the frame spinning with the base (angle theta, Omega = theta', a3 x . = J),
per rho L, for the nodal coordinates q (kernels/exact_beam.py):

    M (q'' + 2 Omega J q' + Omega' J q - Omega^2 q + a_b) + f(q) = 0,   M = Ms (x) I2 constant.

The centrifugal load is the -Omega^2 M q term itself (q is the position, not a displacement), so
there is no load vector; M commutes with J, and every term is banded.  A translating base adds
the body force -rho a of its acceleration (a1, a2) per L in the spinning frame
(kernels/drive.base_load): a uniform field is interpolated exactly by the Hermite functions with
the nodal positions at (a1, a2) and the slopes at zero, so a_b is that vector, and M a_b is the
consistent load of the field.

Why generalized-alpha (Chung & Hulbert 1993) with rho_inf ~ 0.9: the mesh has axial frequencies
of order 10^4-10^5 rad/s (c_a^(1/2) N) and bending ones of order c_b^(1/2) N^2, none of which the
step resolves or the response needs.  An explicit rule would need steps below 1/omega_max.  The
trapezoidal rule (Newmark average acceleration) is unconditionally stable only for linear
systems: on a nonlinear beam the undamped, unresolved axial modes exchange energy with the
bending through the stretch and can grow, and Newton then struggles.  An energy-momentum rule
(Simo-Tarnow) cures that exactly but its discrete gradient of the curvature energy costs a
second, messier tangent.  Generalized-alpha is second order, unconditionally stable on the
linearized system, damps the unresolved modes by a fixed factor per step (spectral radius
rho_inf at omega dt -> inf) and leaves the resolved ones almost untouched (the damping of a mode
is O((omega dt)^3)), with the plain tangent of the forces.  rho_inf = 1 is the trapezoidal rule.

Each step is Newton on q_{n+1} with the analytic tangent (frozen after the step's first iteration
for a few: modified Newton)
    S = Ms (x) [c_m I + c_g J] + (1 - alpha_f) K_t(q_f),
    c_m = (1 - alpha_m)/(beta dt^2) - (1 - alpha_f) Omega_f^2,
    c_g = (1 - alpha_f) (2 gamma Omega_f/(beta dt) + Omega'_f),
factored by a banded LU (kernels/exact_beam.py), and nothing is allocated in the loop.
"""
import math
from collections import namedtuple

import numpy as np

from .accelerate import jit
from .exact_beam import (BAND, WIDTH, add_lateral_mass, add_mass_block, band_factor, band_solve,
                         constrain, curvature_rate_damping, elastic_force_and_tangent, mass_times)
from .drive import T_STEADY, base_load, drive_rates
from .scene_record import (N_SUMMARY, STATUS_DIVERGED, STATUS_OK,  # noqa: F401
                           diverging, scene_closed, scene_observed, scene_opened)

# A run is called diverged when any coordinate exceeds kernels/scene_record.DIVERGENCE_BOUND (ten
# beam lengths, as the modal models), or when Newton fails to converge within a step.
# Newton iterations of a step that reuse its first tangent before it is rebuilt at each.
FROZEN_ITERATIONS = 4

# The mesh, shared by every scene of a batch (all arrays; see kernels/exact_beam.py):
# ms the scalar mass band, dn/d2n/wa/wb the quadrature tables, fixed the held coordinates (int8),
# probe_index the q indices of the x components of the 4 Hermite quantities at the probe,
# probe_weight their weights, probe_slope_weight those of the slope r' there, probe_xi (1,) the
# probe's undeformed xi, q_rest the straight beam.  The beam's body (sweepbeam/exact.py,
# build_mesh): a tip mass is in ms; ``hub_shift`` is delta = R / L on the x components of the
# nodal positions (a point's radius is R + x: the centrifugal and Euler loads act on q +
# hub_shift); ``body`` = (j, d, c): the tip inertia J_t / (rho L^3) on the coordinate
# ``rotary_index`` (the tip's lateral slope r'_y, its rotation to first order), the damping d
# (beta c_b = d sqrt(c_b)) and c = 1 for chordwise, 0 for flapwise bending (then the lateral
# component is along the spin axis: no Coriolis, Euler or centrifugal term on it).
ExactMesh = namedtuple("ExactMesh", ["ms", "dn", "d2n", "wa", "wb", "fixed", "probe_index",
                                     "probe_weight", "probe_slope_weight", "probe_xi", "q_rest",
                                     "hub_shift", "body", "rotary_index"])
ExactWork = namedtuple("ExactWork", ["q", "v", "a", "q1", "v1", "a1", "qf", "vf", "w", "r",
                                     "band", "grad", "hess"])


def make_work(n):
    """Scratch for a mesh of n coordinates (allocated once per batch, outside the loop)."""
    return ExactWork(*(np.empty(n) for _ in range(10)), np.empty((n, WIDTH)), np.empty(4),
                     np.empty((4, 4)))


def alpha_parameters(rho_inf):
    """(alpha_m, alpha_f, beta, gamma) of Chung-Hulbert generalized-alpha for spectral radius
    rho_inf in [0, 1]: second order, and optimal high-frequency damping for that radius."""
    alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    alpha_f = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 - alpha_m + alpha_f
    beta = 0.25 * (1.0 - alpha_m + alpha_f) ** 2
    return np.array([alpha_m, alpha_f, beta, gamma])


@jit(inline="always")
def _n_elements(mesh):
    return mesh.ms.shape[0] // 2 - 1


@jit(inline="always")
def _begin(mesh, ws, omega, omega_dot, c_a, c_b, base1, base2):
    """The consistent initial acceleration from the equations of motion at t = 0, under the
    base's acceleration (base1, base2) per L."""
    n = ws.q.shape[0]
    ws.r[:] = 0.0
    ws.band[:, :] = 0.0
    elastic_force_and_tangent(ws.q, _n_elements(mesh), mesh.dn, mesh.d2n, mesh.wa, mesh.wb, c_a, c_b,
                              ws.r, ws.band, 0.0, ws.grad, ws.hess)
    add_mass_block(mesh.ms, 1.0, 0.0, ws.band)
    j_tip, c = mesh.body[0], mesh.body[2]
    k = mesh.rotary_index[0]
    if j_tip != 0.0:
        # The tip body's rotary inertia, and the Euler load of its spin (chordwise) on r'_y; the
        # other inertia terms below are accelerations of the whole beam, which it does not share.
        ws.band[k, BAND] += j_tip
        ws.r[k] += c * j_tip * omega_dot + (1.0 - c) * j_tip * omega * omega * ws.q[k]
    for i in range(n):
        ws.r[i] = -ws.r[i]
    constrain(ws.band, ws.r, mesh.fixed)
    if not band_factor(ws.band):
        return False
    band_solve(ws.band, ws.r)
    for i in range(0, n, 2):
        # -(2 Omega J v + Omega' J (q + s) - Omega^2 (q + s)), J (x, y) = (-y, x), s the hub
        x = ws.q[i] + mesh.hub_shift[i]
        ax = c * 2.0 * omega * ws.v[i + 1] + c * omega_dot * ws.q[i + 1] + omega * omega * x
        ay = c * -2.0 * omega * ws.v[i] - c * omega_dot * x + c * omega * omega * ws.q[i + 1]
        if i % 4 == 0:  # a node's position (not its slope) takes the base's acceleration
            ax -= base1
            ay -= base2
        ws.a[i] = 0.0 if mesh.fixed[i] else ws.r[i] + ax
        ws.a[i + 1] = 0.0 if mesh.fixed[i + 1] else ws.r[i + 1] + ay
    return True


@jit(inline="always")
def _advance(mesh, ws, t, h, drive, table, c_a, c_b, alpha, tol, max_iter):
    """One generalized-alpha step from (q, v, a) at t; returns the Newton iterations used, or -1
    if Newton failed (no convergence in max_iter, a bad pivot, or a non-finite increment)."""
    alpha_m, alpha_f, beta, gamma = alpha[0], alpha[1], alpha[2], alpha[3]
    n = ws.q.shape[0]
    omega, omega_dot = drive_rates(drive, table, t + (1.0 - alpha_f) * h)
    base1, base2 = base_load(drive, table, t + (1.0 - alpha_f) * h)
    c_m = (1.0 - alpha_m) / (beta * h * h) - (1.0 - alpha_f) * omega * omega
    j_tip, c = mesh.body[0], mesh.body[2]
    k = mesh.rotary_index[0]
    c_g = c * (1.0 - alpha_f) * (2.0 * gamma * omega / (beta * h) + omega_dot)
    # Kelvin-Voigt damping beta c_b = d sqrt(c_b), and d vf / d q1 = (1 - alpha_f) gamma / (beta h).
    damping = mesh.body[1] * math.sqrt(c_b)
    rate_scale = (1.0 - alpha_f) * gamma / (beta * h)
    ne = _n_elements(mesh)
    for i in range(n):
        ws.q1[i] = ws.q[i] + h * ws.v[i] + 0.5 * h * h * ws.a[i]
    for it in range(max_iter):
        for i in range(n):
            ws.a1[i] = (ws.q1[i] - ws.q[i] - h * ws.v[i] - h * h * (0.5 - beta) * ws.a[i]) / (beta * h * h)
            ws.v1[i] = ws.v[i] + h * ((1.0 - gamma) * ws.a[i] + gamma * ws.a1[i])
            ws.qf[i] = (1.0 - alpha_f) * ws.q1[i] + alpha_f * ws.q[i]
            ws.vf[i] = (1.0 - alpha_f) * ws.v1[i] + alpha_f * ws.v[i]
        for i in range(0, n, 2):
            x = ws.qf[i] + mesh.hub_shift[i]
            # c = 1 exactly for chordwise bending: the same arithmetic as without the factor.
            ws.w[i] = ((1.0 - alpha_m) * ws.a1[i] + alpha_m * ws.a[i]
                       - c * 2.0 * omega * ws.vf[i + 1] - c * omega_dot * ws.qf[i + 1]
                       - omega * omega * x)
            ws.w[i + 1] = ((1.0 - alpha_m) * ws.a1[i + 1] + alpha_m * ws.a[i + 1]
                           + c * 2.0 * omega * ws.vf[i] + c * omega_dot * x
                           - c * omega * omega * ws.qf[i + 1])
        if base1 != 0.0 or base2 != 0.0:
            for i in range(0, n, 4):
                ws.w[i] += base1
                ws.w[i + 1] += base2
        mass_times(mesh.ms, ws.w, ws.r)
        if j_tip != 0.0:
            ws.r[k] += j_tip * ((1.0 - alpha_m) * ws.a1[k] + alpha_m * ws.a[k] + c * omega_dot
                                + (1.0 - c) * omega * omega * ws.qf[k])
        # The tangent of the step's first iteration serves the next ones (modified Newton): the
        # predictor is so close that the tangent hardly changes, and an iteration then costs a
        # residual and a back-substitution.  Past FROZEN_ITERATIONS it is rebuilt every time.
        fresh = it == 0 or it >= FROZEN_ITERATIONS
        if fresh:
            ws.band[:, :] = 0.0
        elastic_force_and_tangent(ws.qf, ne, mesh.dn, mesh.d2n, mesh.wa, mesh.wb, c_a, c_b,
                                  ws.r, ws.band, (1.0 - alpha_f) if fresh else 0.0, ws.grad,
                                  ws.hess)
        if damping != 0.0:
            curvature_rate_damping(ws.qf, ws.vf, ne, mesh.dn, mesh.d2n, mesh.wb, damping, ws.r,
                                   ws.band, rate_scale if fresh else 0.0)
        for i in range(n):
            ws.r[i] = 0.0 if mesh.fixed[i] else -ws.r[i]
        if fresh:
            add_mass_block(mesh.ms, c_m, c_g, ws.band)
            if c != 1.0:  # flapwise: the lateral component has no centrifugal softening
                add_lateral_mass(mesh.ms, (1.0 - alpha_f) * omega * omega, ws.band)
            if j_tip != 0.0:
                ws.band[k, BAND] += j_tip * ((1.0 - alpha_m) / (beta * h * h)
                                             + (1.0 - c) * (1.0 - alpha_f) * omega * omega)
            constrain(ws.band, ws.r, mesh.fixed)
            if not band_factor(ws.band):
                return -1
        band_solve(ws.band, ws.r)
        big = 0.0
        for i in range(n):
            ws.q1[i] += ws.r[i]
            big = max(big, abs(ws.r[i]))
        if not big < np.inf:
            return -1
        if big <= tol:
            for i in range(n):
                a1 = (ws.q1[i] - ws.q[i] - h * ws.v[i] - h * h * (0.5 - beta) * ws.a[i]) / (beta * h * h)
                ws.v[i] = ws.v[i] + h * ((1.0 - gamma) * ws.a[i] + gamma * a1)
                ws.a[i] = a1
                ws.q[i] = ws.q1[i]
            return it + 1
    return -1


@jit
def begin(mesh, ws, omega, omega_dot, c_a, c_b, base1=0.0, base2=0.0):
    """:func:`_begin` for Python callers (tests that follow the whole state)."""
    return _begin(mesh, ws, omega, omega_dot, c_a, c_b, base1, base2)


@jit
def advance(mesh, ws, t, h, drive, table, c_a, c_b, alpha, tol, max_iter):
    """:func:`_advance` for Python callers (tests that follow the whole state)."""
    return _advance(mesh, ws, t, h, drive, table, c_a, c_b, alpha, tol, max_iter)


@jit(inline="always")
def _at_probe(mesh, weights, q):
    """The Hermite interpolation with ``weights`` of the 4 quantities at the probe: (x, y)."""
    x = 0.0
    y = 0.0
    for k in range(4):
        x += weights[k] * q[mesh.probe_index[k]]
        y += weights[k] * q[mesh.probe_index[k] + 1]
    return x, y


@jit(inline="always")
def _probe(mesh, q):
    """(u1, u2) of the probe per L: its position in the spinning frame minus the undeformed one."""
    x, y = _at_probe(mesh, mesh.probe_weight, q)
    return x - mesh.probe_xi[0], y


@jit(inline="always")
def _probe_rotation(mesh, q):
    """The angle (rad) of the beam's tangent at the probe against the spinning frame's a1."""
    x, y = _at_probe(mesh, mesh.probe_slope_weight, q)
    return math.atan2(y, x)


@jit
def integrate_exact_batch(mesh, ws, alpha, tol, max_iter, c_axial, c_bending, drives, table, dt,
                          stride, length, y0, n_out, hist_u2, hist_u1, summary, status,
                          steps_done, wall_time, iterations, rotation_peak):
    """Integrate every scene of the batch from t = 0 to (n_out - 1) * stride * dt.

    The same per-scene inputs (``drives`` rows and their ``table``, kernels/drive.py) and
    outputs as kernels/batch.integrate_batch (``y0`` rows hold the
    nodal q then q' per L, a scene at rest being q_rest, 0), plus ``iterations``: the Newton
    iterations each scene took in all, and ``rotation_peak``: the largest |rotation| of the
    section at the probe (rad; NaN if diverged).  A diverged scene keeps NaN for the rest of its history
    and its summaries.
    """
    n = ws.q.shape[0]
    for s in range(c_axial.shape[0]):
        record = scene_opened()
        h = dt[s]
        n_steps = stride[s] * (n_out - 1)
        for i in range(n):
            ws.q[i] = y0[s, i]
            ws.v[i] = 0.0 if mesh.fixed[i] else y0[s, n + i]
        drive = drives[s]
        omega0, omega_dot0 = drive_rates(drive, table, 0.0)
        base1, base2 = base_load(drive, table, 0.0)
        diverged = not _begin(mesh, ws, omega0, omega_dot0, c_axial[s], c_bending[s], base1,
                              base2)
        step = 0
        total = 0
        turn = 0.0
        while not diverged:
            t = step * h
            if diverging(ws.q, n):
                diverged = True
                break
            u1, u2 = _probe(mesh, ws.q)
            turn = max(turn, abs(_probe_rotation(mesh, ws.q)))
            record, j = scene_observed(record, s, step, t, drive[T_STEADY], stride[s],
                                       u2 * length[s], hist_u2)
            if j >= 0:
                hist_u1[s, j] = u1 * length[s]
            if step == n_steps:
                break
            used = _advance(mesh, ws, t, h, drive, table, c_axial[s], c_bending[s], alpha, tol,
                            max_iter)
            step += 1
            if used < 0:
                diverged = True
                break
            total += used
        iterations[s] = total
        rotation_peak[s] = np.nan if diverged else turn
        scene_closed(record, s, diverged, step, stride[s], n_out, hist_u2, hist_u1, summary,
                     status, steps_done, wall_time, 1)
