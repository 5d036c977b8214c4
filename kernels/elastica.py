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
weights and the tip mass mu.  J_i, r and r' are running integrals (rows of ``cumulative``) of
integrands at the points, so every outer integral of them is a double sum over the points with
the constant weights P = cumulative^T diag(outer) cumulative (G x G, symmetric; ``pair``):

    M = sum_{h,l} P_hl cos(theta_h - theta_l) phi_h phi_l^T + j phi(1) phi(1)^T,
    b_i = -sum_h phi_hi n_h . F_h - ...,   F_h = sum_l P_hl l_l + s_h e,   s = cumulative^T outer,

(n_h . n_l = cos(theta_h - theta_l)), with f split into the part linear in the integrands at
each point, l = -(theta'^2 + 2 c Omega theta') t + c Omega' n - Omega^2 (t_x, c t_y), and the
part constant along the beam, e = (a_b1 - Omega^2 delta, a_b2 + c Omega' delta).  So an
evaluation is O(G^2 n) and forms no running integral (forming J, r, r' at every point and the
outer sums over them took twice the arithmetic, in two BLAS calls), in lane vectors over the
points (kernels/simd.py; POINT_LANES points a vector, the tables padded with zeros to whole
vectors, which add exact zeros).  The tip's position is sum_h w_h t_h.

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
from .simd import lanes_of, total

# A run is called diverged when a coordinate (a mode's amplitude of the tangent angle, rad)
# exceeds the one DIVERGENCE_BOUND, or a rate is not finite: the mode slopes are O(1) to
# O(beta_n), so the beam would be coiled on itself several times, which no spinning beam does;
# an unstable step grows exponentially and crosses it within a few steps.

# Points a lane vector holds (kernels/simd.py): AVX2's four doubles, the width the machine this
# was measured on (AVX-512, which splits 512-bit operations in two) runs fastest; the default 10
# points fill 3 vectors.
POINT_LANES = 4
LANES = (0,) * POINT_LANES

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

ElasticaModel = namedtuple("ElasticaModel", ["phi", "cumulative", "outer", "phi_tip",
                                             "stiffness", "body", "modes", "pair", "pair_sum",
                                             "weights", "tension", "tension_sum", "counts"])
ElasticaModel.__doc__ = """The tables of one basis and quadrature with one body.

phi (G x n): the modes at the Gauss points; cumulative ((G + 1) x G): the running integral at the
points and the whole integral; outer (G + 1): the Gauss weights and mu; phi_tip (n): the modes at
xi = 1; stiffness (n x n): K = int phi' phi'^T (per c_b); body (BODY).  In lanes over the points
(the last two axes (B, POINT_LANES), B = ceil(G / POINT_LANES), zeros past G): modes (n): phi^T;
pair (G) and pair_sum (1): the rows of P = cumulative^T diag(outer) cumulative and s =
cumulative^T outer (the module docstring); weights (1): the Gauss weights; tension (G) and
tension_sum (G, plain): the axial probe's tables (:func:`axial_stretch`).  counts: () for loops
that read (n, G) from the arrays, or (zeros(n), zeros(G)) as tuples to compile them in."""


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


ElasticaWork = namedtuple("ElasticaWork", ["trig", "field", "kernel", "row", "offset", "mass",
                                           "rhs", "k1", "k2", "k3", "k4", "stage", "spin",
                                           "remainders", "past_states", "past_accelerations",
                                           "propagator", "update"])


@jit(inline="always")
def point_blocks(points):
    """The lane vectors that hold ``points`` points."""
    return -(-points // POINT_LANES)


def make_work(n, points, levels=1):
    """Scratch of one batch (the loop allocates nothing); trig, field, kernel, row are lane
    arrays over the points: cos and sin theta, the linear part l of f (x, y) and n . F, the
    weights P_hl cos(theta_h - theta_l) of the mass, one row of the mass's inner product.
    propagator, remainders, past_accelerations and update are lane arrays over the state's
    coordinates (:func:`_exponential_ab3`)."""
    spin = np.zeros(15)
    spin[0] = np.nan  # kernels/spin.spin_rates_of_step: no phase cached yet
    lanes = (point_blocks(points), POINT_LANES)
    half, whole = (point_blocks(n), POINT_LANES), (point_blocks(2 * n), POINT_LANES)
    return ElasticaWork(np.zeros((2,) + lanes), np.zeros((3,) + lanes),
                        np.zeros((points,) + lanes), np.zeros((1,) + lanes), np.zeros(2),
                        np.empty((n, n)), np.empty(n),
                        *(np.empty(2 * n) for _ in range(5)), spin,
                        np.zeros((HISTORY,) + half), np.empty((HISTORY, 2 * n)),
                        np.zeros((HISTORY,) + half),
                        np.zeros((levels, PROPAGATORS, 2 * n) + whole), np.zeros((1,) + whole))


@jit(inline="always")
def _lane(a, row, point):
    """a[row] at one point, a number (a a lane array's owner: row, vector, lane)."""
    return a[row, point // POINT_LANES, point % POINT_LANES]


@jit(inline="always")
def assemble(model, y, omega, omega_dot, base1, base2, c_b, ws):
    """M(q) into ws.mass (its lower triangle) and b(q, q', t) into ws.rhs at the state y = (q,
    q'); ws.trig, ws.field and ws.offset keep cos and sin theta, l and e (the axial probe and
    the tip's position read them)."""
    n, points = elastica_counts(model)
    blocks = point_blocks(points)
    modes, pair, pair_sum = (lanes_of(model.modes, LANES), lanes_of(model.pair, LANES),
                             lanes_of(model.pair_sum, LANES))
    trig, field, kernel, row = (lanes_of(ws.trig, LANES), lanes_of(ws.field, LANES),
                                lanes_of(ws.kernel, LANES), lanes_of(ws.row, LANES))
    body, mass, rhs = model.body, ws.mass, ws.rhs
    delta, c = body[HUB], body[CHORDWISE]
    spin2 = omega * omega
    for k in range(blocks):
        angle = modes[0, k] * y[0]
        rate = modes[0, k] * y[n]
        for i in range(1, n):
            angle += modes[i, k] * y[i]
            rate += modes[i, k] * y[n + i]
        cos = math.cos(angle)
        sin = math.sin(angle)
        trig[0, k] = cos
        trig[1, k] = sin
        # l = -(theta'^2 + 2 c Omega theta') t + c Omega' n - Omega^2 (t_x, c t_y)
        convective = rate * (rate + 2.0 * c * omega)
        field[0, k] = -convective * cos - c * omega_dot * sin - spin2 * cos
        field[1, k] = -convective * sin + c * omega_dot * cos - c * spin2 * sin
    ex = base1 - spin2 * delta
    ey = base2 + c * omega_dot * delta
    ws.offset[0] = ex
    ws.offset[1] = ey
    # n_h . F_h, F_h = sum_l P_hl l_l + s_h e (P symmetric: its row l is its column), into
    # field[2]; then b = -phi^T (n . F).
    for k in range(blocks):
        fx = pair_sum[0, k] * ex
        fy = pair_sum[0, k] * ey
        for h in range(points):
            fx += pair[h, k] * _lane(ws.field, 0, h)
            fy += pair[h, k] * _lane(ws.field, 1, h)
        field[2, k] = trig[0, k] * fy - trig[1, k] * fx
    for i in range(n):
        load = modes[i, 0] * field[2, 0]
        for k in range(1, blocks):
            load += modes[i, k] * field[2, k]
        rhs[i] = -total(load)
    # M = phi^T (P o cos(theta_h - theta_l)) phi: the weights a row h at a time, then each row
    # i of phi^T times them (its lanes kept in ws.row), times every column k <= i of phi.
    for h in range(points):
        cos_h = _lane(ws.trig, 0, h)
        sin_h = _lane(ws.trig, 1, h)
        for k in range(blocks):
            kernel[h, k] = pair[h, k] * (cos_h * trig[0, k] + sin_h * trig[1, k])
    for i in range(n):
        for k in range(blocks):
            inner = _lane(model.modes, i, 0) * kernel[0, k]
            for h in range(1, points):
                inner += _lane(model.modes, i, h) * kernel[h, k]
            row[0, k] = inner
        for m in range(i + 1):
            entry = row[0, 0] * modes[m, 0]
            for k in range(1, blocks):
                entry += row[0, k] * modes[m, k]
            mass[i, m] = total(entry)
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
            for k in range(i + 1):
                mass[i, k] += j_tip * phi_tip[i] * phi_tip[k]
    damping = body[DAMPING] * math.sqrt(c_b)
    for i in range(n):
        elastic = 0.0
        for k in range(n):
            elastic += stiffness[i, k] * (c_b * y[k] + damping * y[n + k])
        rhs[i] -= elastic


@jit(inline="always")
def tip_position(model, ws):
    """(x - delta, y) of the tip (per L) at the state of the last :func:`assemble`: the
    integral of t."""
    n, points = elastica_counts(model)
    weights, trig = lanes_of(model.weights, LANES), lanes_of(ws.trig, LANES)
    x = weights[0, 0] * trig[0, 0]
    y = weights[0, 0] * trig[1, 0]
    for k in range(1, point_blocks(points)):
        x += weights[0, k] * trig[0, k]
        y += weights[0, k] * trig[1, k]
    return total(x), total(y)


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
    motion carries, and du1 = int_0^1 eps cos theta.  Reads cos, sin theta, l and e of the last
    :func:`acceleration` at this state and its q'' (``qdd``).

    a = f + J q'' is, as f, a running integral of an integrand at the points, alpha = theta'' n
    + l, plus the constant e, so the tail integrals of a in N are double sums over the points
    with constant weights: int eps cos theta = -(1 / c_a) sum_l alpha_l . gamma_l + e . sum_g d_g
    u_g, with u_g = w_g cos theta_g t_g, gamma_l = sum_g Q_gl u_g (``tension``: rows g of Q =
    D cumulative, D the tails' weights, (D)_gh = w_h - cumulative_gh and mu at the tip) and d =
    D 1 (``tension_sum``): O(G^2), no running integral."""
    n, points = elastica_counts(model)
    blocks = point_blocks(points)
    modes, tension = lanes_of(model.modes, LANES), lanes_of(model.tension, LANES)
    trig, field = lanes_of(ws.trig, LANES), lanes_of(ws.field, LANES)
    outer, tension_sum = model.outer, model.tension_sum
    ux = 0.0
    uy = 0.0
    for g in range(points):
        u = outer[g] * _lane(ws.trig, 0, g)
        ux += tension_sum[g] * u * _lane(ws.trig, 0, g)
        uy += tension_sum[g] * u * _lane(ws.trig, 1, g)
    stretch = ux * ws.offset[0] + uy * ws.offset[1]
    for k in range(blocks):
        gamma_x = 0.0 * trig[0, k]
        gamma_y = 0.0 * trig[0, k]
        for g in range(points):
            u = outer[g] * _lane(ws.trig, 0, g)
            gamma_x += tension[g, k] * (u * _lane(ws.trig, 0, g))
            gamma_y += tension[g, k] * (u * _lane(ws.trig, 1, g))
        angle = modes[0, k] * qdd[0]
        for i in range(1, n):
            angle += modes[i, k] * qdd[i]
        # alpha = theta'' n + l
        ax = field[0, k] - angle * trig[1, k]
        ay = field[1, k] + angle * trig[0, k]
        stretch += total(ax * gamma_x + ay * gamma_y)
    return -stretch / c_a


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
def _remainder(p, level, n, state, acceleration_, out):
    """out = (f - A y)[n:] at the spin level: the part of the derivative that the exponential
    scheme extrapolates.  Its upper half is zero (A's upper rows are (0, I), and f's upper half
    is q' itself), so only q'' of f is kept (``acceleration_``, as out a lane array over the n
    coordinates; p[level, LINEAR, j] holds A's lower rows' column j, :func:`_propagators_in`)."""
    columns, known, rest = (lanes_of(p, LANES), lanes_of(acceleration_, LANES),
                            lanes_of(out, LANES))
    for k in range(point_blocks(n)):
        part = known[k]
        for j in range(2 * n):
            part -= columns[level, LINEAR, j, k] * state[j]
        rest[k] = part


@jit(inline="always")
def _exponential_ab3(p, level, n, y, step, ws):
    """y_{n+1} = e^{hA} y_n + W0 N_n + W1 N_{n-1} + W2 N_{n-2} (in place; the remainders N,
    their lower halves, are ws.remainders, a ring over the step number).

    In lane vectors over the rows of the result (p[level, k, j] a column of a matrix, padded
    with zeros to whole vectors): each lane adds the same products in the same order as the
    scalar loop over the rows did, so the same bits, in a quarter of the instructions."""
    now = step % HISTORY
    before = (step + HISTORY - 1) % HISTORY
    earlier = (step + HISTORY - 2) % HISTORY
    remainders = ws.remainders
    columns, out = lanes_of(p, LANES), lanes_of(ws.update, LANES)
    for k in range(point_blocks(2 * n)):
        # (the scalar loop started from 0.0: the same sums but for the sign of an exact zero)
        row = columns[level, WHOLE, 0, k] * y[0]
        for j in range(1, 2 * n):
            row += columns[level, WHOLE, j, k] * y[j]
        for j in range(n):
            a = _lane(remainders, now, j)
            b = _lane(remainders, before, j)
            c = _lane(remainders, earlier, j)
            row += (columns[level, WEIGHT_0, n + j, k] * a + columns[level, WEIGHT_1, n + j, k] * b
                    + columns[level, WEIGHT_2, n + j, k] * c)
        out[0, k] = row
    for i in range(2 * n):
        y[i] = _lane(ws.update, 0, i)


@jit(inline="always")
def _propagators_in(propagators, s, n, p):
    """A scene's propagators (levels x PROPAGATORS x 2n x 2n, each transposed) into the lane
    layout of ws.propagator (zeros past each column's end); of A only the columns of its lower
    rows, from lane 0, the rows :func:`_remainder` subtracts."""
    for level in range(propagators.shape[1]):
        for k in range(PROPAGATORS):
            start = n if k == LINEAR else 0
            for j in range(2 * n):
                for i in range(start, 2 * n):
                    row = i - start
                    p[level, k, j, row // POINT_LANES, row % POINT_LANES] = \
                        propagators[s, level, k, j, i]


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
    n, _ = elastica_counts(model)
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
            _propagators_in(propagators, s, n, p)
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
            tip_x, tip_y = tip_position(model, ws)
            u2 = tip_y * length[s]
            turn = max(turn, abs(_tip_angle(model, y)))
            record, sample = scene_observed(record, s, step, t, drive[T_STEADY], stride[s], u2,
                                            hist_u2)
            if sample >= 0:
                # u1: the tip's foreshortening, 1 - int cos theta (as a sum of -2 sin^2(theta/2)
                # it would keep more digits; the sum of the weights is 1 to round-off, far
                # below the stretch added to it), and the stretch of the moving beam.
                u1 = tip_x - 1.0 + axial_stretch(model, ws.k1[n:], c_axial[s], ws)
                hist_u1[s, sample] = u1 * length[s]
            if step == n_steps:
                break
            if scheme == EXPONENTIAL_AB3:
                now = step % HISTORY
                for i in range(2 * n):
                    ws.past_states[now, i] = y[i]
                for i in range(n):
                    ws.past_accelerations[now, i // POINT_LANES, i % POINT_LANES] = ws.k1[n + i]
                nearest = _spin_level(ws.spin[3], spin_top[s], levels)
                # A new level takes the remainders of the past steps against its own A.
                for k in range(HISTORY if nearest != level else 1):
                    back = (step + HISTORY - k) % HISTORY
                    _remainder(p, nearest, n, ws.past_states[back], ws.past_accelerations[back],
                               ws.remainders[back])
                level = nearest
            if scheme == RK4 or step < HISTORY - 1:
                # RK4 starts the exponential scheme's history, in substeps within its
                # stability limit (sweepbeam/elastica.py sets them).
                _rk4_substeps(model, y, t, h, substeps[s], drive, table, c_bending[s], ws)
            else:
                _exponential_ab3(p, level, n, y, step, ws)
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
