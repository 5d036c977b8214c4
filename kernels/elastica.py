"""The reduced geometrically exact beam: tangent-angle coordinates, exact kinematics, few modes.

A section of the inextensible planar beam is fixed by its tangent angle theta(xi, t) in the frame
spinning with the base (xi = x / L, lengths per L as in every kernel).  With theta = sum_i q_i
phi_i(xi), phi_i(0) = 0 at the clamped root, the centreline is

    r(xi) = (delta, 0) + int_0^xi t(eta) d eta,     t = (cos theta, sin theta),  n = (-sin, cos),

so the curvature theta' is exact and V = 1/2 c_b q^T K q with K = int phi' phi'^T constant.  The
velocity and the derivative of r in q are running integrals too,

    r' = int_0^xi theta' n,   J_i = dr / dq_i = int_0^xi phi_i n,
    r'' = sum_j J_j q_j'' - int_0^xi theta'^2 t      (theta' here the rate d theta / dt),

and d'Alembert's principle, int a . dr / dq_i = -dV / dq_i with the inertial acceleration seen
in the spinning frame

    a = r'' + c (2 Omega a3 x r' + Omega' a3 x r) + Omega^2 (a3 x (a3 x r))_c + a_b,

gives M(q) q'' = b(q, q', t):

    M = int J J^T + mu J(1) J(1)^T + j phi(1) phi(1)^T,
    b = -int J f - mu J(1) f(1) - j (c Omega' + (1 - c) Omega^2 sin th cos th) phi(1)
        - c_b K (q + beta q'),
    f = -int_0^xi theta'^2 t + c (2 Omega a3 x r' + Omega' a3 x r) - Omega^2 (x, c y) + a_b.

mu, j are the tip body's mass and inertia (per rho L, rho L^3) at xi = 1, th = theta(1) its exact
rotation: chordwise its rotary energy is 1/2 j (Omega + th')^2, flapwise (slender body pitching
about the in-plane axis) 1/2 j (th'^2 + Omega^2 cos^2 th).  c = 1 for chordwise bending (the beam
in the spin plane) and c = 0 for flapwise (the beam in the plane of a1 and the spin axis: no
Coriolis or Euler term in that plane, the centrifugal field on the radial component only).
beta c_b = d sqrt(c_b) is Kelvin-Voigt damping on the curvature rate, a_b the base's acceleration
per L in the spinning frame (kernels/drive.base_load).

Quadrature (sweepbeam/elastica.py builds the tables): every integral over [0, 1] by a G-point
Gauss-Legendre rule, and every running integral int_0^xi by the cumulative rule on the same
points (the interpolating polynomial of degree G - 1 integrated exactly).  ``cumulative`` holds
G + 1 rows: the running integral at the G points, and the whole integral (the Gauss weights) that
places the tip; ``outer`` the weights of the outer integral at those G + 1 places: the Gauss
weights and the tip mass mu.  One product ``cumulative @ columns`` then gives r, r', the
convective term and every J_i at once, with the tip as one more point.

The columns of an evaluation (``COLUMNS + 2 n`` of them) are t, theta' n, theta'^2 t, then
phi_i n for each mode.

Integration (sweepbeam/elastica.py argues the choice and sets the steps): RK4, or the
exponential Adams-Bashforth scheme of order 3, which integrates the straight beam's
linearization at the step's spin level exactly and extrapolates the rest from the last three
steps: one evaluation a step, at steps far past RK4's stability limit of the highest mode.
"""
import math
from collections import namedtuple

import numpy as np
from numba.extending import overload

from .accelerate import jit
from .drive import T_STEADY, drive_of_step
from .scene_record import DIVERGENCE_BOUND, scene_closed, scene_observed, scene_opened

# A run is called diverged when a coordinate (a mode's amplitude of the tangent angle, rad)
# exceeds the one DIVERGENCE_BOUND, or a rate is not finite: the mode slopes are O(1) to
# O(beta_n), so the beam would be coiled on itself several times, which no spinning beam does;
# an unstable step grows exponentially and crosses it within a few steps.

# Columns of an evaluation: t (2), theta' n (2), theta'^2 t (2), then the x components of
# phi_i n for every mode and their y components (J_i = dr / dq_i at the rows of the running
# integrals: x at MODE + i, y at MODE + n + i).
TANGENT, VELOCITY, CONVECTIVE, MODE = 0, 2, 4, 6
COLUMNS = 6

# The integration schemes (sweepbeam/elastica.py argues the choice): classical RK4, and the
# exponential Adams-Bashforth scheme of order 3 (one evaluation a step).
RK4, EXPONENTIAL_AB3 = 0, 1
# The exponential scheme's matrices of a scene (sweepbeam/elastica.py forms them) at each of its
# spin levels, each stored transposed (row j is column j, so that a product is a sum of
# contiguous columns), in this order: the linear part A, e^{hA}, and the weights of the
# remainders at t_n, t_{n-1}, t_{n-2}.  The levels are the straight beam's linearizations at
# Omega^2 = k / (levels - 1) Omega_max^2; a step takes the level nearest to its spin, so that
# the remainder does not carry the centrifugal stiffening of a spin far from the linearization's
# (with one level at Omega_max, the highest modes' stiffening at the spin-up's start is of
# their frequency's size, and the scheme went unstable at some steps: docs/elastica.md).
LINEAR, WHOLE, WEIGHT_0, WEIGHT_1, WEIGHT_2 = range(5)
PROPAGATORS = 5
HISTORY = 3

# body: delta = R / L, j = J_t / (rho L^3), d (beta c_b = d sqrt(c_b)), c (1 chordwise, 0
# flapwise); the tip mass mu is the last outer weight.
HUB, ROTARY, DAMPING, CHORDWISE = 0, 1, 2, 3
BODY = 4

ElasticaModel = namedtuple("ElasticaModel", ["phi", "cumulative", "outer", "root_outer",
                                             "phi_tip", "stiffness", "body", "counts"])
ElasticaModel.__doc__ = """The tables of one basis and quadrature with one body.

phi (G x n): the modes at the Gauss points; cumulative ((G + 1) x G): the running integral at the
points and the whole integral; outer (G + 1): the Gauss weights and mu, root_outer their square
roots; phi_tip (n): the modes at
xi = 1; stiffness (n x n): K = int phi' phi'^T (per c_b); body (BODY); counts: () for loops that
read (n, G) from the arrays, or (zeros(n), zeros(G)) as tuples to compile them in."""


def elastica_counts(model):
    """(n, G): modes and Gauss points."""
    return model.phi.shape[1], model.phi.shape[0]


@overload(elastica_counts, inline="always")
def _elastica_counts(model):
    counts = model.types[model.fields.index("counts")]
    if len(counts) == 0:
        return elastica_counts
    n, points = (len(c) for c in counts)
    return lambda model: (n, points)


def counts_for(n, points):
    """The ``counts`` entry of a model compiled for its mode and point counts."""
    return ((0,) * n, (0,) * points)


ElasticaWork = namedtuple("ElasticaWork", ["columns", "running", "force", "scaled", "mass",
                                           "rhs", "k1", "k2", "k3", "k4", "stage", "spin",
                                           "remainders", "past_states", "past_accelerations",
                                           "propagator"])


def make_work(n, points, levels=1):
    """Scratch of one batch (the loop allocates nothing)."""
    width = COLUMNS + 2 * n
    spin = np.zeros(15)
    spin[0] = np.nan  # kernels/spin.spin_rates_of_step: no phase cached yet
    return ElasticaWork(np.empty((points, width)), np.empty((points + 1, width)),
                        np.empty((points + 1, 2)), np.empty((2 * points + 2, n)),
                        np.empty((n, n)), np.empty(n),
                        *(np.empty(2 * n) for _ in range(5)), spin,
                        np.empty((HISTORY, n)), np.empty((HISTORY, 2 * n)),
                        np.empty((HISTORY, n)),
                        np.empty((levels, PROPAGATORS, 2 * n, 2 * n)))


@jit(inline="always")
def _columns(model, y, ws):
    """The integrands at the Gauss points of the state y = (q, q')."""
    n, points = elastica_counts(model)
    phi, columns = model.phi, ws.columns
    for g in range(points):
        angle = 0.0
        rate = 0.0
        for i in range(n):
            angle += phi[g, i] * y[i]
            rate += phi[g, i] * y[n + i]
        c = math.cos(angle)
        s = math.sin(angle)
        columns[g, TANGENT] = c
        columns[g, TANGENT + 1] = s
        columns[g, VELOCITY] = -rate * s
        columns[g, VELOCITY + 1] = rate * c
        columns[g, CONVECTIVE] = rate * rate * c
        columns[g, CONVECTIVE + 1] = rate * rate * s
        for i in range(n):
            columns[g, MODE + i] = -phi[g, i] * s
        for i in range(n):
            columns[g, MODE + n + i] = phi[g, i] * c


@jit(inline="always")
def _running(model, ws):
    """running = cumulative @ columns: the running integrals at the points and at the tip.

    The one dense product of an evaluation ((G + 1) x G by G x (6 + 2 n)), by BLAS: Numba's
    loops reach a quarter of its speed on these short rows (the vectorized body is longer than
    a row, so the scalar remainder loop does the work; measured in docs/elastica.md).  OpenBLAS
    computes a product this small in the calling thread with a fixed kernel, so the result does
    not depend on the batch or the worker (tests/test_elastica_engine.py)."""
    np.dot(model.cumulative, ws.columns, ws.running)


@jit(inline="always")
def assemble(model, y, omega, omega_dot, base1, base2, c_b, ws):
    """M(q) into ws.mass and b(q, q', t) into ws.rhs at the state y = (q, q'); ws.running and
    ws.force keep the running integrals and f at the points and the tip (the axial probe reads
    them)."""
    n, points = elastica_counts(model)
    _columns(model, y, ws)
    _running(model, ws)
    body, outer, root, running, force = (model.body, model.outer, model.root_outer, ws.running,
                                         ws.force)
    scaled, mass, rhs = ws.scaled, ws.mass, ws.rhs
    delta, c = body[HUB], body[CHORDWISE]
    spin2 = omega * omega
    for i in range(n):
        rhs[i] = 0.0
    for g in range(points + 1):
        weight = outer[g]
        rx = delta + running[g, TANGENT]
        ry = running[g, TANGENT + 1]
        vx = running[g, VELOCITY]
        vy = running[g, VELOCITY + 1]
        # a3 x (x, y) = (-y, x)
        fx = -running[g, CONVECTIVE] - c * (2.0 * omega * vy + omega_dot * ry) - spin2 * rx + base1
        fy = (-running[g, CONVECTIVE + 1] + c * (2.0 * omega * vx + omega_dot * rx - spin2 * ry)
              + base2)
        force[g, 0] = fx
        force[g, 1] = fy
        wx = weight * fx
        wy = weight * fy
        w = root[g]
        for i in range(n):
            jx = running[g, MODE + i]
            jy = running[g, MODE + n + i]
            rhs[i] -= wx * jx + wy * jy
            scaled[2 * g, i] = w * jx
            scaled[2 * g + 1, i] = w * jy
    # M = sum_g w_g J_g^T J_g = S^T S with S the rows sqrt(w_g) J_g, by BLAS (as _running).
    np.dot(scaled.T, scaled, mass)
    phi_tip, stiffness = model.phi_tip, model.stiffness
    j_tip = body[ROTARY]
    if j_tip != 0.0:
        tip_angle = 0.0
        for i in range(n):
            tip_angle += phi_tip[i] * y[i]
        load = j_tip * (c * omega_dot
                        + (1.0 - c) * spin2 * math.sin(tip_angle) * math.cos(tip_angle))
        for i in range(n):
            rhs[i] -= load * phi_tip[i]
            for k in range(n):
                mass[i, k] += j_tip * phi_tip[i] * phi_tip[k]
    damping = body[DAMPING] * math.sqrt(c_b)
    for i in range(n):
        elastic = 0.0
        for k in range(n):
            elastic += stiffness[i, k] * (c_b * y[k] + damping * y[n + k])
        rhs[i] -= elastic


# Called, not inlined (as the evaluations below): a step loop holds it up to five times, and an
# inlined copy each would multiply the compilation; a call costs nanoseconds of a microsecond.
@jit
def acceleration(model, y, omega, omega_dot, base1, base2, c_b, ws, out):
    """out = (q', q'') at the state y = (q, q'): the equations of motion of the module docstring
    solved for q'' by a Cholesky factorization of M (symmetric positive definite: the kinetic
    energy of the relative motion)."""
    n, _ = elastica_counts(model)
    assemble(model, y, omega, omega_dot, base1, base2, c_b, ws)
    mass, rhs = ws.mass, ws.rhs
    # Cholesky M = L L^T in the lower triangle, its diagonal holding 1 / L_ii (the solves then
    # multiply: a division costs a dozen multiplications), then the two triangular solves.
    for i in range(n):
        for k in range(i + 1):
            s = mass[i, k]
            for m in range(k):
                s -= mass[i, m] * mass[k, m]
            if k == i:
                mass[i, i] = 1.0 / math.sqrt(s)  # the diagonal holds its reciprocal
            else:
                mass[i, k] = s * mass[k, k]
    for i in range(n):
        s = rhs[i]
        for m in range(i):
            s -= mass[i, m] * out[n + m]
        out[n + i] = s * mass[i, i]
    for i in range(n - 1, -1, -1):
        s = out[n + i]
        for m in range(i + 1, n):
            s -= mass[m, i] * out[n + m]
        out[n + i] = s * mass[i, i]
    for i in range(n):
        out[i] = y[n + i]


@jit
def axial_stretch(model, qdd, c_a, ws):
    """The tip's axial displacement (per L) by the stretch of the beam, to first order in the
    strain: eps = N / EA with the tension N = -t . (int_xi^1 a + mu a(1)) that the inextensible
    motion carries, and du1 = int_0^1 eps cos theta.  Reads the running integrals and f of the
    last :func:`acceleration` at this state and its q'' (``qdd``)."""
    n, points = elastica_counts(model)
    cumulative, running, force, columns, outer = (model.cumulative, ws.running, ws.force,
                                                   ws.columns, model.outer)
    # The inertial acceleration a = J q'' + f at the points (rows 0..G-1) and the tip (row G),
    # into force (f is not needed after this).
    for g in range(points + 1):
        ax = force[g, 0]
        ay = force[g, 1]
        for i in range(n):
            ax += running[g, MODE + i] * qdd[i]
            ay += running[g, MODE + n + i] * qdd[i]
        force[g, 0] = ax
        force[g, 1] = ay
    mu = outer[points]
    total_x = mu * force[points, 0]
    total_y = mu * force[points, 1]
    for h in range(points):
        total_x += cumulative[points, h] * force[h, 0]
        total_y += cumulative[points, h] * force[h, 1]
    stretch = 0.0
    for g in range(points):
        tail_x = total_x
        tail_y = total_y
        for h in range(points):
            tail_x -= cumulative[g, h] * force[h, 0]
            tail_y -= cumulative[g, h] * force[h, 1]
        c = columns[g, TANGENT]
        tension = -(c * tail_x + columns[g, TANGENT + 1] * tail_y)
        stretch += outer[g] * tension * c
    return stretch / c_a


@jit
def rk4_finish(model, y, h, c_b, ws):
    """The rest of an RK4 step from y, whose first stage ws.k1 is already evaluated at the
    step's start; the rates and base loads of the step are in ws.spin
    (kernels/drive.drive_of_step).  Updates y in place."""
    n2 = y.shape[0]
    spin, stage = ws.spin, ws.stage
    for i in range(n2):
        stage[i] = y[i] + 0.5 * h * ws.k1[i]
    acceleration(model, stage, spin[5], spin[6], spin[11], spin[12], c_b, ws, ws.k2)
    for i in range(n2):
        stage[i] = y[i] + 0.5 * h * ws.k2[i]
    acceleration(model, stage, spin[5], spin[6], spin[11], spin[12], c_b, ws, ws.k3)
    for i in range(n2):
        stage[i] = y[i] + h * ws.k3[i]
    acceleration(model, stage, spin[7], spin[8], spin[13], spin[14], c_b, ws, ws.k4)
    for i in range(n2):
        y[i] += h / 6.0 * (ws.k1[i] + 2.0 * (ws.k2[i] + ws.k3[i]) + ws.k4[i])


@jit(inline="always")
def _tip_angle(model, y):
    n, _ = elastica_counts(model)
    angle = 0.0
    for i in range(n):
        angle += model.phi_tip[i] * y[i]
    return angle


@jit
def _rk4_substeps(model, y, t, h, substeps, drive, table, c_b, ws):
    """``substeps`` RK4 steps of h / substeps from y at t (in place); ws.k1 holds the derivative
    at (t, y), evaluated with the rates of ws.spin for the first substep."""
    sub = h / substeps
    for k in range(substeps):
        if k > 0:
            drive_of_step(drive, table, t + k * sub, sub, ws.spin)
            acceleration(model, y, ws.spin[3], ws.spin[4], ws.spin[9], ws.spin[10], c_b, ws,
                         ws.k1)
        rk4_finish(model, y, sub, c_b, ws)


@jit(inline="always")
def _remainder(p, level, state, acceleration_, out):
    """out = (f - A y)[n:] at the spin level: the part of the derivative that the exponential
    scheme extrapolates.  Its upper half is zero (A's upper rows are (0, I), and f's upper half
    is q' itself), so only q'' of f is kept (``acceleration_``)."""
    n = out.shape[0]
    for i in range(n):
        out[i] = acceleration_[i]
    for j in range(2 * n):
        x = state[j]
        for i in range(n):
            out[i] -= p[level, LINEAR, j, n + i] * x


@jit(inline="always")
def _exponential_ab3(p, level, y, step, ws):
    """y_{n+1} = e^{hA} y_n + W0 N_n + W1 N_{n-1} + W2 N_{n-2} (in place; the remainders N,
    their lower halves, are ws.remainders, a ring over the step number)."""
    m = y.shape[0]
    n = m // 2
    now = step % HISTORY
    before = (step + HISTORY - 1) % HISTORY
    earlier = (step + HISTORY - 2) % HISTORY
    remainders, out = ws.remainders, ws.stage
    for i in range(m):
        out[i] = 0.0
    for j in range(m):
        x = y[j]
        for i in range(m):
            out[i] += p[level, WHOLE, j, i] * x
    for j in range(n):
        a, b, c = remainders[now, j], remainders[before, j], remainders[earlier, j]
        for i in range(m):
            out[i] += (p[level, WEIGHT_0, n + j, i] * a + p[level, WEIGHT_1, n + j, i] * b
                       + p[level, WEIGHT_2, n + j, i] * c)
    for i in range(m):
        y[i] = out[i]


@jit(inline="always")
def _spin_level(omega, top, levels):
    """The level nearest to omega^2 on the uniform grid 0 .. top = Omega_max^2."""
    if levels == 1 or not top > 0.0:
        return levels - 1
    return min(levels - 1, int(omega * omega / top * (levels - 1) + 0.5))


@jit(inline="always")
def _scene_loop(model, ws, y, scheme, propagators, spin_top, substeps, c_axial, c_bending,
                drives, table, dt, stride, length, y0, n_out, hist_u2, hist_u1, summary, status,
                steps_done, wall_time, rotation_peak):
    n, points = elastica_counts(model)
    levels = propagators.shape[1]
    for s in range(c_axial.shape[0]):
        record = scene_opened()
        h = dt[s]
        n_steps = stride[s] * (n_out - 1)
        for i in range(2 * n):
            y[i] = y0[s, i]
        drive = drives[s]
        ws.spin[0] = np.nan
        p = ws.propagator
        if scheme == EXPONENTIAL_AB3:
            for level in range(levels):
                for k in range(PROPAGATORS):
                    for i in range(2 * n):
                        for j in range(2 * n):
                            p[level, k, i, j] = propagators[s, level, k, i, j]
        level = -1
        diverged = False
        turn = 0.0
        step = 0
        while True:
            t = step * h
            for i in range(n):
                # written so that NaN fails it
                if not (abs(y[i]) <= DIVERGENCE_BOUND and abs(y[n + i]) < np.inf):
                    diverged = True
            if diverged:
                break
            # The derivative at the step's start: the first stage of RK4, the newest remainder
            # of the exponential scheme, and the tip's position for the probe.
            drive_of_step(drive, table, t, h / substeps[s], ws.spin)
            acceleration(model, y, ws.spin[3], ws.spin[4], ws.spin[9], ws.spin[10],
                         c_bending[s], ws, ws.k1)
            u2 = ws.running[points, TANGENT + 1] * length[s]
            turn = max(turn, abs(_tip_angle(model, y)))
            record, sample = scene_observed(record, s, step, t, drive[T_STEADY], stride[s], u2,
                                            hist_u2)
            if sample >= 0:
                # u1: the tip's foreshortening, 1 - int cos theta (as a sum of -2 sin^2(theta/2)
                # it would keep more digits; the sum of the weights is 1 to round-off, far
                # below the stretch added to it), and the stretch of the moving beam.
                u1 = (ws.running[points, TANGENT] - 1.0
                      + axial_stretch(model, ws.k1[n:], c_axial[s], ws))
                hist_u1[s, sample] = u1 * length[s]
            if step == n_steps:
                break
            if scheme == EXPONENTIAL_AB3:
                now = step % HISTORY
                for i in range(2 * n):
                    ws.past_states[now, i] = y[i]
                for i in range(n):
                    ws.past_accelerations[now, i] = ws.k1[n + i]
                nearest = _spin_level(ws.spin[3], spin_top[s], levels)
                # A new level takes the remainders of the past steps against its own A.
                for k in range(HISTORY if nearest != level else 1):
                    back = (step + HISTORY - k) % HISTORY
                    _remainder(p, nearest, ws.past_states[back], ws.past_accelerations[back],
                               ws.remainders[back])
                level = nearest
            if scheme == RK4 or step < HISTORY - 1:
                # RK4 starts the exponential scheme's history, in substeps within its
                # stability limit (sweepbeam/elastica.py sets them).
                _rk4_substeps(model, y, t, h, substeps[s], drive, table, c_bending[s], ws)
            else:
                _exponential_ab3(p, level, y, step, ws)
            step += 1
        rotation_peak[s] = np.nan if diverged else turn
        scene_closed(record, s, diverged, step, stride[s], n_out, hist_u2, hist_u1, summary,
                     status, steps_done, wall_time, 1)


@jit
def integrate_elastica_batch(model, ws, y, scheme, propagators, spin_top, substeps, c_axial,
                             c_bending, drives, table, dt, stride, length, y0, n_out, hist_u2,
                             hist_u1, summary, status, steps_done, wall_time, rotation_peak):
    """Integrate every scene of the batch from t = 0 to (n_out - 1) * stride * dt.

    ``scheme``: RK4 or EXPONENTIAL_AB3; ``propagators`` (scenes x levels x PROPAGATORS x 2n x
    2n) the exponential scheme's matrices of each scene at its spin levels, each transposed
    (unread by RK4), ``spin_top`` (scenes) the top level's Omega^2; ``substeps`` (scenes) the RK4
    substeps a step takes (RK4: its steps; the exponential scheme: its first two, which start
    its history).  The other per-scene inputs and outputs are those of
    kernels/batch.integrate_batch (``y0`` rows hold q then q', the tangent-angle coordinates and
    their rates; ``y`` is the state's scratch), plus ``rotation_peak``: the largest |rotation|
    of the tip section (rad; NaN if diverged).  A diverged scene keeps NaN for the rest of its
    history and its summaries."""
    _scene_loop(model, ws, y, scheme, propagators, spin_top, substeps, c_axial, c_bending,
                drives, table, dt, stride, length, y0, n_out, hist_u2, hist_u1, summary, status,
                steps_done, wall_time, rotation_peak)


@jit
def state_derivative(model, y, omega, omega_dot, base1, base2, c_b, ws, out):
    """:func:`acceleration` for Python callers (tests, linearizations, the statics)."""
    acceleration(model, y, omega, omega_dot, base1, base2, c_b, ws, out)


@jit
def mass_and_load(model, y, omega, omega_dot, base1, base2, c_b, ws, mass, rhs):
    """M(q) (whole) into ``mass`` and b(q, q', t) into ``rhs``, for Python callers (the Jacobi
    integral, the mass at rest)."""
    n, _ = elastica_counts(model)
    assemble(model, y, omega, omega_dot, base1, base2, c_b, ws)
    for i in range(n):
        rhs[i] = ws.rhs[i]
        for k in range(i + 1):
            mass[i, k] = ws.mass[i, k]
            mass[k, i] = ws.mass[i, k]


@jit
def advance(model, ws, y, t, h, drive, table, c_b):
    """One RK4 step of the state y (in place) from t, for Python callers (tests that follow the
    whole state)."""
    drive_of_step(drive, table, t, h, ws.spin)
    acceleration(model, y, ws.spin[3], ws.spin[4], ws.spin[9], ws.spin[10], c_b, ws, ws.k1)
    rk4_finish(model, y, h, c_b, ws)
