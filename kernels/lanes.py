"""W scenes of one model side by side: the RK4 step in SIMD lanes.

The RK4 step of a model compiled for its mode counts is latency-bound chains of small sums
and solves (the condensed one most), one scene at a time.  Here W independent scenes of a batch
advance together: the state and the step's scratch are lane arrays, ``y[i, lane]``
(kernels/simd.py), and every arithmetic statement of the step works on all W lanes at once in
packed instructions, so the W chains overlap and fill the vector registers (4 doubles with
AVX2, the CPU this was written on: issue 13 assumed AVX-512's 8).  W is fixed at compile time
by the type of the sentinel ``lanes = (0,) * W``; 2 and 4 are tested, 8 is benchmarked.

:func:`condensed_state_derivative_lanes` and :func:`state_derivative_lanes` are a second form
of the equations of kernels/motion.condensed_state_derivative and state_derivative
(strain_and_forces, generalized_forces, lateral_forces, damping_forces, condense_axial,
accelerations): the same statements in the same order, each operand a lane vector where the
scalar one is per scene (state, scratch, spin, c_a, c_b, dt) and the model's scalar where it is
shared.  Without fast-math, IEEE arithmetic of the same operands in the same order gives the
same bits, so each lane is the one-scene loop's scene to the last bit.  The scalar kernels stay
the one source of the physics: everything whose lane axis does not matter is theirs (each
scene's drive via kernels/drive.drive_of_step, its start via the scheme's begin, the probe
statistics of kernels/probe_summary.py).  tests/test_lanes.py keeps the two forms equal bit for
bit (histories, summaries, statuses and steps against kernels/batch.py's one-scene loop, both
schemes): an edit to one form that the other does not follow fails there.

The loop keeps the lanes busy: a lane whose scene is done (its last step, or diverged) closes
it and takes the next scene of the batch, whatever its dt or length; lanes with no scene left
integrate a beam at rest (zeros, no denormals) until the others finish.  A scene's wall time
is its time in a lane divided by W, its share of the loop.
"""
from collections import namedtuple

import numpy as np

from . import simd
from .accelerate import jit
from .borrow import borrowed
from .clock import wall_clock
from .drive import T_STEADY, WIDTH, drive_of_step
from .integrators import condensed_settle, skip
from .model import mode_counts
from .probe_summary import add_sample, close_scene, summary_start
from .workspace import workspace_views

LaneWorkspace = namedtuple(
    "LaneWorkspace",
    [
        # RK4: the state, the next stage's state, the four stage derivatives.
        "y", "stage", "d1", "d2", "d3", "d4",
        # One evaluation of the equations (kernels/workspace.py's fields of the same names; hq
        # is h q2 with row k * mu2 + j for hq[k, j]).
        "e", "hq", "f2", "r2", "compliance", "p", "pv", "dp", "a2",
        # Each lane's spin rates and base loads of the step (drive_of_step's memo slots 0-14),
        # and its c_axial, c_bending and dt (PARAMS rows).
        "rates", "params",
        # The axial forces of a model with axial inertia.
        "f1", "r1",
    ],
)
C_AXIAL, C_BENDING, STEP = 0, 1, 2

# Per-lane bookkeeping: the float columns of the probe statistics (summary_start's order) and
# the scene's start on the wall clock; the integer columns of the scene (IDLE: none), its step,
# its step count and its count of steady samples.
U2_MIN, U2_MAX, T_MIN, MEAN, M2, STARTED = range(6)
N_FLOATS = 6
SCENE, STEPS, N_STEPS, N_STEADY = range(4)
N_INTS = 4
IDLE = -1


def lane_workspace(model, width):
    """A LaneWorkspace for ``model`` and ``width`` lanes: consecutive row ranges of one zeroed
    (rows, width) buffer.

    Made here, in Python, and handed to the compiled loop (which borrows it), not made inside
    it as kernels/workspace.workspace_views is: made inside a specialized loop, with the mode
    counts as compile-time constants, Numba 0.68 compiled some stores through these 2-D views
    to nothing (a field read inside a loop; found by tests/test_lanes.py's comparison)."""
    n1, n2, nu = model.m11.shape[0], model.m22.shape[0], model.g.shape[0]
    n = n1 + n2
    sizes = (2 * n,) * 6 + (nu, nu * n2, n2, n2, n1, n1, n1, n1, n2, WIDTH, 3, n1, n1)
    buffer = np.zeros((sum(sizes), width))
    ends = np.cumsum(sizes)
    return LaneWorkspace(*(buffer[end - size:end] for end, size in zip(ends, sizes)))


def lane_buffers(model, width):
    """The arrays a lane loop borrows: the lane workspace, the per-lane drive memo (NaN: the
    spin memo unset) and the bookkeeping."""
    memo = np.full((width, WIDTH), np.nan)
    return (lane_workspace(model, width), memo, np.zeros((width, N_FLOATS)),
            np.zeros((width, N_INTS), np.int64))


@jit(inline="always")
def _any_nonzero(v):
    for x in v:
        if x != 0.0:
            return True
    return False


@jit(inline="always")
def _subtract_base_load(r, base, translation, count, lanes):
    """r[i] -= base translation[i] in the lanes whose base moves (kernels/motion.py's
    ``if base != 0.0``, lane by lane: the other lanes keep their r untouched)."""
    if _any_nonzero(base):
        for i in range(count):
            ri = simd.load(r, i, lanes)
            simd.store(r, i, simd.where_nonzero(base, simd.sub(ri, simd.mul(base, translation[i])),
                                                ri))


@jit(inline="always")
def _shift_lateral_forces_lanes(model, moved, inertial, c_a, hq, r2, lanes):
    """kernels/motion.shift_lateral_forces in lanes."""
    g, m12 = model.condensed_g, model.condensed_m12
    n1, n2, nu = mode_counts(model)
    zero = simd.splat(0.0, lanes)
    for k in range(nu):
        gq = zero
        for j in range(n1):
            gq = simd.add(gq, simd.mul(g[k, j], simd.load(moved, j, lanes)))
        for i in range(n2):
            simd.store(r2, i, simd.sub(simd.load(r2, i, lanes),
                                       simd.mul(simd.mul(c_a, gq),
                                                simd.load(hq, k * n2 + i, lanes))))
    for i in range(n2):
        s = zero
        for j in range(n1):
            s = simd.add(s, simd.mul(m12[j, i], simd.load(inertial, j, lanes)))
        simd.store(r2, i, simd.sub(simd.load(r2, i, lanes), s))


@jit(inline="always")
def _from_axial_coordinates_lanes(model, p, x, offset, lanes):
    """x[offset + i] = (phi p)_i: kernels/motion.from_axial_coordinates in lanes."""
    phi = model.condensed_modes
    n1, _, _ = mode_counts(model)
    for i in range(n1):
        s = simd.splat(0.0, lanes)
        for j in range(n1):
            s = simd.add(s, simd.mul(phi[i, j], simd.load(p, j, lanes)))
        simd.store(x, offset + i, s)


@jit(inline="always")
def _forces_lanes(model, x, omega, omega_dot, w2, c_a, c_b, lw, base2, lanes, axial_at_rest):
    """kernels/elastic.strain_and_forces, motion.lateral_forces and damping_forces in lanes
    (``axial_at_rest``: q1 = q1' = 0 unread and f1 not formed, a compile-time constant)."""
    n1, n2, nu = mode_counts(model)
    n = n1 + n2
    k1, k2, kg, h, m22, s2 = model.k1, model.k2, model.kg, model.h, model.m22, model.s2
    g, m12 = model.g, model.m12
    e, hq, f1, f2, r2 = lw.e, lw.hq, lw.f1, lw.f2, lw.r2
    zero = simd.splat(0.0, lanes)
    for k in range(nu):
        ek = zero
        if not axial_at_rest:
            for j in range(n1):
                ek = simd.add(ek, simd.mul(g[k, j], simd.load(x, j, lanes)))
        quad = zero
        for j in range(n2):
            s = zero
            for m in range(n2):
                s = simd.add(s, simd.mul(h[k, j, m], simd.load(x, n1 + m, lanes)))
            simd.store(hq, k * n2 + j, s)
            quad = simd.add(quad, simd.mul(s, simd.load(x, n1 + j, lanes)))
        simd.store(e, k, simd.add(ek, simd.mul(0.5, quad)))
    for i in range(0 if axial_at_rest else n1):
        s = zero
        for j in range(n1):
            s = simd.add(s, simd.mul(k1[i, j], simd.load(x, j, lanes)))
        for k in range(nu):
            s = simd.add(s, simd.mul(g[k, i], simd.load(e, k, lanes)))
        simd.store(f1, i, simd.mul(c_a, s))
    for i in range(n2):
        lin = zero
        geo = zero
        for j in range(n2):
            q = simd.load(x, n1 + j, lanes)
            lin = simd.add(lin, simd.mul(k2[i, j], q))
            geo = simd.add(geo, simd.mul(kg[i, j], q))
        mem = zero
        for k in range(nu):
            mem = simd.add(mem, simd.mul(simd.load(e, k, lanes), simd.load(hq, k * n2 + i, lanes)))
        simd.store(f2, i, simd.add(simd.add(simd.mul(c_b, lin), simd.mul(w2, geo)),
                                   simd.mul(c_a, mem)))
    two_omega = simd.mul(2.0, omega)
    for i in range(n2):
        s = simd.sub(simd.mul(simd.neg(omega_dot), s2[i]), simd.load(f2, i, lanes))
        for j in range(n2):
            s = simd.add(s, simd.mul(simd.mul(w2, m22[i, j]), simd.load(x, n1 + j, lanes)))
        if not axial_at_rest:
            for j in range(n1):
                s = simd.sub(s, simd.mul(m12[j, i], simd.add(
                    simd.mul(two_omega, simd.load(x, n + j, lanes)),
                    simd.mul(omega_dot, simd.load(x, j, lanes)))))
        simd.store(r2, i, s)
    _subtract_base_load(r2, base2, model.translation2, n2, lanes)
    d = model.damping
    if d.shape[0] > 0:
        scale = simd.sqrt(c_b)
        for i in range(n2):
            s = zero
            for j in range(n2):
                s = simd.add(s, simd.mul(d[i, j], simd.load(x, n + n1 + j, lanes)))
            simd.store(r2, i, simd.sub(simd.load(r2, i, lanes), simd.mul(scale, s)))


@jit(inline="always")
def _accelerations_lanes(model, x, lw, dy, lanes, condensed):
    """kernels/motion.accelerations in lanes: dy = (q', M^-1 r); a condensed q1 has none."""
    n1, n2, _ = mode_counts(model)
    n = n1 + n2
    minv11, minv22, r1, r2 = model.minv11, model.minv22, lw.r1, lw.r2
    zero = simd.splat(0.0, lanes)
    for i in range(n):
        simd.store(dy, i, simd.load(x, n + i, lanes))
    for i in range(n1):
        s = zero
        if not condensed:
            for j in range(n1):
                s = simd.add(s, simd.mul(minv11[i, j], simd.load(r1, j, lanes)))
        simd.store(dy, n + i, s)
    for i in range(n2):
        s = zero
        for j in range(n2):
            s = simd.add(s, simd.mul(minv22[i, j], simd.load(r2, j, lanes)))
        simd.store(dy, n + n1 + i, s)


@jit(inline="always")
def state_derivative_lanes(model, x, omega, omega_dot, c_a, c_b, lw, dy, base1, base2, lanes):
    """kernels/motion.state_derivative (generalized_forces, accelerations) of W scenes of a
    model with axial inertia."""
    n1, n2, _ = mode_counts(model)
    n = n1 + n2
    m11, m12, s1 = model.m11, model.m12, model.s1
    f1, r1 = lw.f1, lw.r1
    w2 = simd.mul(omega, omega)
    two_omega = simd.mul(2.0, omega)
    _forces_lanes(model, x, omega, omega_dot, w2, c_a, c_b, lw, base2, lanes, False)
    for i in range(n1):
        s = simd.sub(simd.mul(w2, s1[i]), simd.load(f1, i, lanes))
        for j in range(n1):
            s = simd.add(s, simd.mul(simd.mul(w2, m11[i, j]), simd.load(x, j, lanes)))
        for j in range(n2):
            s = simd.add(s, simd.mul(m12[i, j], simd.add(
                simd.mul(two_omega, simd.load(x, n + n1 + j, lanes)),
                simd.mul(omega_dot, simd.load(x, n1 + j, lanes)))))
        simd.store(r1, i, s)
    _subtract_base_load(r1, base1, model.translation1, n1, lanes)
    _accelerations_lanes(model, x, lw, dy, lanes, False)


@jit(inline="always")
def condensed_state_derivative_lanes(model, x, omega, omega_dot, c_a, c_b, lw, dy, base1, base2,
                                     lanes):
    """kernels/motion.condensed_state_derivative of W scenes: dy = dx/dt for the lane state x,
    whose algebraic q1, q1' rows are overwritten; omega ... base2 are lane vectors."""
    n1, n2, nu = mode_counts(model)
    n = n1 + n2
    h = model.h
    g, m12, s1 = model.condensed_g, model.condensed_m12, model.condensed_s1
    lam, minv22 = model.condensed_stiffness, model.minv22
    e, hq, r2, a2 = lw.e, lw.hq, lw.r2, lw.a2
    compliance, p, pv, dp = lw.compliance, lw.p, lw.pv, lw.dp
    zero = simd.splat(0.0, lanes)
    w2 = simd.mul(omega, omega)
    # The forces at q1 = q1' = 0 (f1 and r1 are not formed), then the axial response on top.
    _forces_lanes(model, x, omega, omega_dot, w2, c_a, c_b, lw, base2, lanes, True)
    # condense_axial
    for i in range(n1):
        simd.store(compliance, i, simd.div(1.0, simd.sub(simd.mul(c_a, lam[i]), w2)))
    two_omega = simd.mul(2.0, omega)
    for i in range(n1):
        s = zero
        for k in range(nu):
            s = simd.add(s, simd.mul(g[k, i], simd.load(e, k, lanes)))
        mv = zero
        mq = zero
        for j in range(n2):
            mv = simd.add(mv, simd.mul(m12[i, j], simd.load(x, n + n1 + j, lanes)))
            mq = simd.add(mq, simd.mul(m12[i, j], simd.load(x, n1 + j, lanes)))
        load = simd.add(simd.add(simd.sub(simd.mul(w2, s1[i]), simd.mul(c_a, s)),
                                 simd.mul(two_omega, mv)), simd.mul(omega_dot, mq))
        simd.store(p, i, simd.mul(simd.load(compliance, i, lanes), load))
        simd.store(pv, i, simd.add(simd.mul(simd.mul(two_omega, omega_dot), s1[i]),
                                   simd.mul(simd.mul(3.0, omega_dot), mv)))
    if _any_nonzero(base1):
        translation1 = model.condensed_translation1
        for i in range(n1):
            pi = simd.load(p, i, lanes)
            shifted = simd.sub(pi, simd.mul(simd.mul(simd.load(compliance, i, lanes), base1),
                                            translation1[i]))
            simd.store(p, i, simd.where_nonzero(base1, shifted, pi))
    for k in range(nu):
        rate = zero
        for j in range(n2):
            rate = simd.add(rate, simd.mul(simd.load(hq, k * n2 + j, lanes),
                                           simd.load(x, n + n1 + j, lanes)))
        for i in range(n1):
            simd.store(pv, i, simd.sub(simd.load(pv, i, lanes),
                                       simd.mul(simd.mul(c_a, g[k, i]), rate)))
    for i in range(n1):
        simd.store(dp, i, simd.mul(omega_dot, simd.load(p, i, lanes)))
    _shift_lateral_forces_lanes(model, p, dp, c_a, hq, r2, lanes)
    for i in range(n2):
        s = zero
        for j in range(n2):
            s = simd.add(s, simd.mul(minv22[i, j], simd.load(r2, j, lanes)))
        simd.store(a2, i, s)
    for i in range(n1):
        s = zero
        for j in range(n2):
            s = simd.add(s, simd.mul(m12[i, j], simd.load(a2, j, lanes)))
        inner = simd.add(simd.mul(omega_dot, simd.load(p, i, lanes)), s)
        simd.store(pv, i, simd.mul(simd.load(compliance, i, lanes),
                                   simd.add(simd.load(pv, i, lanes),
                                            simd.mul(two_omega, inner))))
    # foreshortening_load into dp
    for i in range(n1):
        simd.store(dp, i, zero)
    for k in range(nu):
        shortening = zero
        for j in range(n2):
            s = zero
            for m in range(n2):
                s = simd.add(s, simd.mul(h[k, j, m], simd.load(x, n + n1 + m, lanes)))
            shortening = simd.add(shortening, simd.add(
                simd.mul(s, simd.load(x, n + n1 + j, lanes)),
                simd.mul(simd.load(hq, k * n2 + j, lanes), simd.load(a2, j, lanes))))
        for i in range(n1):
            simd.store(dp, i, simd.add(simd.load(dp, i, lanes),
                                       simd.mul(simd.mul(c_a, g[k, i]), shortening)))
    for i in range(n1):
        c = simd.load(compliance, i, lanes)
        dpi = simd.mul(simd.load(dp, i, lanes), simd.mul(c, c))
        simd.store(dp, i, dpi)
        simd.store(p, i, simd.add(simd.load(p, i, lanes), dpi))
    _from_axial_coordinates_lanes(model, p, x, 0, lanes)
    _from_axial_coordinates_lanes(model, pv, x, n, lanes)
    for i in range(n1):
        simd.store(pv, i, simd.add(simd.mul(omega_dot, simd.load(dp, i, lanes)),
                                   simd.mul(two_omega, simd.load(pv, i, lanes))))
    _shift_lateral_forces_lanes(model, dp, pv, c_a, hq, r2, lanes)
    _accelerations_lanes(model, x, lw, dy, lanes, True)


@jit(inline="always")
def rk4_step_lanes(derivative, model, lw, lanes):
    """kernels/integrators.rk4_step of W scenes; ``derivative`` is state_derivative_lanes or
    condensed_state_derivative_lanes; each lane's spin rates and base loads of the step are in
    lw.rates, its c_axial, c_bending, dt in lw.params."""
    n1, n2, _ = mode_counts(model)
    n = 2 * (n1 + n2)
    y, stage, rates = lw.y, lw.stage, lw.rates
    dt = simd.load(lw.params, STEP, lanes)
    c_a = simd.load(lw.params, C_AXIAL, lanes)
    c_b = simd.load(lw.params, C_BENDING, lanes)
    for k in range(4):
        if k == 0:
            x, out = y, lw.d1
        elif k == 1:
            x, out = stage, lw.d2
        elif k == 2:
            x, out = stage, lw.d3
        else:
            x, out = stage, lw.d4
        at = 2 * ((k + 1) // 2)
        derivative(
            model, x, simd.load(rates, 3 + at, lanes), simd.load(rates, 4 + at, lanes), c_a, c_b,
            lw, out, simd.load(rates, 9 + at, lanes), simd.load(rates, 10 + at, lanes), lanes)
        if k < 3:
            h = dt if k == 2 else simd.mul(0.5, dt)
            for i in range(n):
                simd.store(stage, i, simd.add(simd.load(y, i, lanes),
                                              simd.mul(h, simd.load(out, i, lanes))))
    sixth = simd.div(dt, 6.0)
    for i in range(n):
        d = simd.add(simd.add(simd.add(simd.load(lw.d1, i, lanes),
                                       simd.mul(2.0, simd.load(lw.d2, i, lanes))),
                              simd.mul(2.0, simd.load(lw.d3, i, lanes))),
                     simd.load(lw.d4, i, lanes))
        simd.store(y, i, simd.add(simd.load(y, i, lanes), simd.mul(sixth, d)))


# The helpers of the loop take its arrays one by one, unpacked once at the loop's top: with the
# tuples unpacked inside them (inside the loop, once inlined), Numba 0.68 compiled the history's
# stores of a specialized loop to nothing.
@jit(inline="always")
def _start_scene(begin, model, lane, s, y0, c_axial, c_bending, drives, table, dt, stride, n_out, y, ws,
                 lane_y, lane_rates, params, floats, ints):
    """Put scene s into ``lane``: its initial state prepared by the scheme's ``begin`` (as in the
    one-scene loop), its parameters and fresh statistics; s = IDLE leaves a beam at rest."""
    n = y.shape[0]
    ints[lane, SCENE] = s
    if s == IDLE:
        for i in range(n):
            lane_y[i, lane] = 0.0
        for i in range(WIDTH):
            lane_rates[i, lane] = 0.0
        params[C_AXIAL, lane] = 1.0
        params[C_BENDING, lane] = 1.0
        params[STEP, lane] = 0.0
        return
    for i in range(n):
        y[i] = y0[s, i]
    begin(model, y, 0.0, drives[s], table, c_axial[s], c_bending[s], ws)
    for i in range(n):
        lane_y[i, lane] = y[i]
    params[C_AXIAL, lane] = c_axial[s]
    params[C_BENDING, lane] = c_bending[s]
    params[STEP, lane] = dt[s]
    u2_min, u2_max, t_min, n_steady, mean, m2 = summary_start()
    _keep_statistics(floats, ints, lane, u2_min, u2_max, t_min, n_steady, mean, m2)
    ints[lane, STEPS] = 0
    ints[lane, N_STEPS] = stride[s] * (n_out - 1)
    floats[lane, STARTED] = wall_clock()


@jit(inline="always")
def _keep_statistics(floats, ints, lane, u2_min, u2_max, t_min, n_steady, mean, m2):
    """The lane's probe statistics (summary_start's and add_sample's values) into its columns."""
    floats[lane, U2_MIN] = u2_min
    floats[lane, U2_MAX] = u2_max
    floats[lane, T_MIN] = t_min
    floats[lane, MEAN] = mean
    floats[lane, M2] = m2
    ints[lane, N_STEADY] = n_steady


@jit(inline="always")
def _before_step(model, lane, drives, dt, stride, length, hist_u2, hist_u1, lane_y, floats, ints,
                 bound):
    """The one-scene loop's work between two steps, for the scene in ``lane``: the divergence
    test, the probe statistics and samples, the end.  0: take the step; 1: the scene is done;
    2: it diverged."""
    n1, n2, _ = mode_counts(model)
    n = n1 + n2
    pu1, pu2, pq = model.probe_u1, model.probe_u2, model.probe_u1_quadratic
    s = ints[lane, SCENE]
    step = ints[lane, STEPS]
    t = step * dt[s]
    record = hist_u2.shape[1] > 0
    sample = record and step % stride[s] == 0
    big = 0.0
    for i in range(n):
        big = max(big, abs(lane_y[i, lane]))
    if not big <= bound:
        return 2
    u2 = 0.0
    for j in range(n2):
        u2 += pu2[j] * lane_y[n1 + j, lane]
    u2 *= length[s]
    u2_min, u2_max, t_min, n_steady, mean, m2 = add_sample(
        u2, t, drives[s, T_STEADY], floats[lane, U2_MIN], floats[lane, U2_MAX],
        floats[lane, T_MIN], ints[lane, N_STEADY], floats[lane, MEAN], floats[lane, M2])
    _keep_statistics(floats, ints, lane, u2_min, u2_max, t_min, n_steady, mean, m2)
    if sample:
        u1 = 0.0
        for j in range(n1):
            u1 += pu1[j] * lane_y[j, lane]
        for j in range(n2):
            for m in range(n2):
                u1 -= 0.5 * pq[j, m] * lane_y[n1 + j, lane] * lane_y[n1 + m, lane]
        hist_u2[s, step // stride[s]] = u2
        hist_u1[s, step // stride[s]] = u1 * length[s]
    if step == ints[lane, N_STEPS]:
        return 1
    return 0


@jit(inline="always")
def _lane_loop(begin, derivative, owned, scenes, n_out, results, lanes, bound):
    """The batch loop of kernels/batch.py for an RK4 model compiled for its mode counts, W =
    len(lanes) scenes at a time; the same arguments and results as its one-scene loop, and
    ``owned`` adds the lane buffers (:func:`lane_buffers`); ``bound`` is its DIVERGENCE_BOUND."""
    model, buffer, y, lw, memo, floats, ints = borrowed(owned)
    ws = borrowed(workspace_views(buffer, model))
    lane_y, lane_rates, params = lw.y, lw.rates, lw.params
    c_axial, c_bending, drives, table, dt, stride, length, y0 = scenes
    hist_u2, hist_u1, summary, status, steps_done, wall_time = results
    width = len(lanes)
    n_scenes = c_axial.shape[0]
    record = hist_u2.shape[1] > 0
    queued = 0
    for lane in range(width):
        _start_scene(begin, model, lane, queued if queued < n_scenes else IDLE, y0, c_axial, c_bending,
                     drives, table, dt, stride, n_out, y, ws, lane_y, lane_rates, params, floats,
                     ints)
        queued += 1
    busy = min(width, n_scenes)
    while busy > 0:
        for lane in range(width):
            while ints[lane, SCENE] != IDLE:
                done = _before_step(model, lane, drives, dt, stride, length, hist_u2, hist_u1,
                                    lane_y, floats, ints, bound)
                if done == 0:
                    break
                s = ints[lane, SCENE]
                step = ints[lane, STEPS]
                steps_done[s] = step
                close_scene(s, done == 2, step, stride[s], n_out, record, floats[lane, U2_MIN],
                            floats[lane, U2_MAX], floats[lane, T_MIN], ints[lane, N_STEADY],
                            floats[lane, MEAN], floats[lane, M2], hist_u2, hist_u1, summary,
                            status)
                wall_time[s] = (wall_clock() - floats[lane, STARTED]) / width
                following = IDLE
                if queued < n_scenes:
                    following = queued
                    queued += 1
                else:
                    busy -= 1
                _start_scene(begin, model, lane, following, y0, c_axial, c_bending, drives, table, dt,
                             stride, n_out, y, ws, lane_y, lane_rates, params, floats, ints)
            s = ints[lane, SCENE]
            if s != IDLE:
                lane_memo = memo[lane]
                drive_of_step(drives[s], table, ints[lane, STEPS] * dt[s], dt[s], lane_memo)
                for i in range(3, WIDTH):
                    lane_rates[i, lane] = lane_memo[i]
        if busy == 0:
            break
        rk4_step_lanes(derivative, model, lw, lanes)
        for lane in range(width):
            if ints[lane, SCENE] != IDLE:
                ints[lane, STEPS] += 1


# The two schemes' loops, their functions fixed as compile-time constants (as kernels/batch.py's
# drivers; kernels/integrators.py says why).
@jit
def rk4_lanes(owned, scenes, n_out, results, lanes, bound):
    _lane_loop(skip, state_derivative_lanes, owned, scenes, n_out, results, lanes, bound)


@jit
def rk4_condensed_lanes(owned, scenes, n_out, results, lanes, bound):
    _lane_loop(condensed_settle, condensed_state_derivative_lanes, owned, scenes, n_out, results,
               lanes, bound)
