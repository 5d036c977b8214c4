"""W scenes of one model side by side: the RK4 step in SIMD lanes.

The RK4 step of a model compiled for its mode counts is latency-bound chains of small sums
and solves (the condensed one most), one scene at a time.  Here W independent scenes of a batch
advance together: the state and the step's scratch are lane arrays, ``y[i, lane]``, and every
arithmetic statement of the step works on all W lanes at once in packed instructions, so the W
chains overlap and fill the vector registers (4 doubles with AVX2, the CPU this was written on:
issue 13 assumed AVX-512's 8).  W is fixed at compile time by the type of the sentinel
``lanes = (0,) * W``; 2 and 4 are tested, 8 is benchmarked.

The step is not a second form of the equations: it is kernels/stages.rk4_stages with the
derivatives of kernels/motion.py (condensed_state_derivative, and state_derivative through
kernels/integrators.dynamic_state_derivative), the very functions of the one-scene loop, handed
the LaneArrays of kernels/simd.py, on which each per-scene operand (state, scratch, spin rates,
c_a, c_b, dt) is a lane vector and each of the model's entries a number.  Without fast-math, IEEE
arithmetic of the same operands in the same order gives the same bits, so each lane is the
one-scene loop's scene to the last bit (tests/test_lanes.py compares them: histories,
summaries, statuses and steps, both schemes).  What is one scene's stays scalar: each scene's
drive (kernels/drive.drive_of_step into a per-lane memo), its start (the scheme's begin), and
its record (kernels/scene_record.py, parked in a row per lane between steps).

The loop keeps the lanes busy: a lane whose scene is done (its last step, or diverged) closes
it and takes the next scene of the batch, whatever its dt or length; lanes with no scene left
integrate a beam at rest (zeros, no denormals) until the others finish.  A scene's wall time
is its time in a lane divided by W, its share of the loop.
"""
from collections import namedtuple

import numpy as np

from .accelerate import jit
from .borrow import borrowed
from .drive import T_STEADY, WIDTH, drive_of_step
from .integrators import condensed_settle, dynamic_state_derivative, skip
from .modal_probe import axial_probe, lateral_probe
from .model import mode_counts
from .motion import condensed_state_derivative
from .scene_record import (RECORD_FLOATS, RECORD_INTS, diverging, park, scene_closed,
                           scene_observed, scene_opened, unparked)
from .simd import lane_views
from .stages import rk4_stages
from .workspace import workspace_views

# The fields of kernels/workspace.Workspace that RK4 and the state derivatives use, by the same
# names, as lane arrays: the state, the stages, each lane's spin rates and base loads of the
# step (drive_of_step's memo slots; 0-2 unused), one evaluation of the equations (hq with its
# rows k, j of h q2), and PARAMS: each lane's c_axial, c_bending and dt.
LaneWorkspace = namedtuple(
    "LaneWorkspace",
    ["y", "stage_state", "stage1", "stage2", "stage3", "stage4", "spin",
     "e", "hq", "f1", "f2", "r1", "r2",
     "compliance", "axial_p", "axial_rate", "axial_correction", "first_pass_acc", "params"],
)
C_AXIAL, C_BENDING, STEP = 0, 1, 2
PARAMS = 3

# A lane's schedule: its scene (IDLE: none), the steps it has taken and the steps it takes.
SCENE, STEPS, N_STEPS = range(3)
IDLE = -1


def lane_workspace(model, width):
    """A LaneWorkspace for ``model`` and ``width`` lanes: consecutive row ranges of one zeroed
    (rows, width) buffer (hq a (nu, mu2, width) view of its rows).

    Made here, in Python, and handed to the compiled loop (which borrows it), not made inside
    it as kernels/workspace.workspace_views is: made inside a specialized loop, with the mode
    counts as compile-time constants, Numba 0.68 compiled some stores through 2-D views made
    there to nothing (a field read inside a loop; found by tests/test_lanes.py's comparison)."""
    n1, n2, nu = model.m11.shape[0], model.m22.shape[0], model.g.shape[0]
    n = n1 + n2
    sizes = (2 * n,) * 6 + (WIDTH, nu, nu * n2, n1, n2, n1, n2) + (n1,) * 4 + (n2, PARAMS)
    buffer = np.zeros((sum(sizes), width))
    ends = np.cumsum(sizes)
    views = [buffer[end - size:end] for end, size in zip(ends, sizes)]
    hq = LaneWorkspace._fields.index("hq")
    views[hq] = views[hq].reshape(nu, n2, width)
    return LaneWorkspace(*views)


def lane_buffers(model, width):
    """The arrays a lane loop borrows: the lane workspace, the per-lane drive memo (NaN: the
    spin memo unset), the parked records and the schedule."""
    memo = np.full((width, WIDTH), np.nan)
    return (lane_workspace(model, width), memo, np.zeros((width, RECORD_FLOATS)),
            np.zeros((width, RECORD_INTS), np.int64), np.zeros((width, 3), np.int64))


# The helpers of the loop take its arrays one by one, unpacked once at the loop's top
# (kernels/scene_record.py says why).
@jit(inline="always")
def _start_scene(begin, model, lane, s, y0, c_axial, c_bending, drives, table, dt, stride, n_out,
                 y, ws, lane_y, lane_spin, params, floats, ints, schedule):
    """Put scene s into ``lane``: its initial state prepared by the scheme's ``begin`` (as in the
    one-scene loop), its parameters and a fresh record; s = IDLE leaves a beam at rest."""
    n = y.shape[0]
    schedule[lane, SCENE] = s
    if s == IDLE:
        for i in range(n):
            lane_y[i, lane] = 0.0
        for i in range(WIDTH):
            lane_spin[i, lane] = 0.0
        params[C_AXIAL, lane] = 1.0
        params[C_BENDING, lane] = 1.0
        params[STEP, lane] = 0.0
        return
    record = scene_opened()
    for i in range(n):
        y[i] = y0[s, i]
    begin(model, y, 0.0, drives[s], table, c_axial[s], c_bending[s], ws)
    for i in range(n):
        lane_y[i, lane] = y[i]
    params[C_AXIAL, lane] = c_axial[s]
    params[C_BENDING, lane] = c_bending[s]
    params[STEP, lane] = dt[s]
    park(record, floats, ints, lane)
    schedule[lane, STEPS] = 0
    schedule[lane, N_STEPS] = stride[s] * (n_out - 1)


@jit(inline="always")
def _before_step(model, lane, drives, dt, stride, length, hist_u2, hist_u1, lane_y, floats, ints,
                 schedule):
    """The one-scene loop's work between two steps, for the scene in ``lane``: the divergence
    test, its record and samples, the end.  0: take the step; 1: the scene is done; 2: it
    diverged."""
    n1, n2, _ = mode_counts(model)
    s = schedule[lane, SCENE]
    step = schedule[lane, STEPS]
    y = lane_y[:, lane]
    if diverging(y, n1 + n2):
        return 2
    record, j = scene_observed(unparked(floats, ints, lane), s, step, step * dt[s],
                               drives[s, T_STEADY], stride[s], lateral_probe(model, y) * length[s],
                               hist_u2)
    park(record, floats, ints, lane)
    if j >= 0:
        hist_u1[s, j] = axial_probe(model, y) * length[s]
    if step == schedule[lane, N_STEPS]:
        return 1
    return 0


@jit(inline="always")
def _lane_loop(begin, derivative, owned, scenes, n_out, results, lanes):
    """The batch loop of kernels/batch.py for an RK4 model compiled for its mode counts, W =
    len(lanes) scenes at a time; the same arguments and results as its one-scene loop, and
    ``owned`` adds the lane buffers (:func:`lane_buffers`)."""
    model, buffer, y, arrays, memo, floats, ints, schedule = borrowed(owned)
    ws = borrowed(workspace_views(buffer, model))
    lw = lane_views(arrays, lanes)
    lane_y, lane_spin, params = arrays.y, arrays.spin, arrays.params
    c_axial, c_bending, drives, table, dt, stride, length, y0 = scenes
    hist_u2, hist_u1, summary, status, steps_done, wall_time = results
    width = len(lanes)
    n_scenes = c_axial.shape[0]
    queued = 0
    for lane in range(width):
        _start_scene(begin, model, lane, queued if queued < n_scenes else IDLE, y0, c_axial,
                     c_bending, drives, table, dt, stride, n_out, y, ws, lane_y, lane_spin,
                     params, floats, ints, schedule)
        queued += 1
    busy = min(width, n_scenes)
    while busy > 0:
        for lane in range(width):
            while schedule[lane, SCENE] != IDLE:
                done = _before_step(model, lane, drives, dt, stride, length, hist_u2, hist_u1,
                                    lane_y, floats, ints, schedule)
                if done == 0:
                    break
                s = schedule[lane, SCENE]
                scene_closed(unparked(floats, ints, lane), s, done == 2, schedule[lane, STEPS],
                             stride[s], n_out, hist_u2, hist_u1, summary, status, steps_done,
                             wall_time, width)
                following = IDLE
                if queued < n_scenes:
                    following = queued
                    queued += 1
                else:
                    busy -= 1
                _start_scene(begin, model, lane, following, y0, c_axial, c_bending, drives,
                             table, dt, stride, n_out, y, ws, lane_y, lane_spin, params, floats,
                             ints, schedule)
            s = schedule[lane, SCENE]
            if s != IDLE:
                lane_memo = memo[lane]
                drive_of_step(drives[s], table, schedule[lane, STEPS] * dt[s], dt[s], lane_memo)
                for i in range(3, WIDTH):
                    lane_spin[i, lane] = lane_memo[i]
        if busy == 0:
            break
        rk4_stages(derivative, model, lw.y, lw.params[STEP], lw.params[C_AXIAL],
                   lw.params[C_BENDING], lw)
        for lane in range(width):
            if schedule[lane, SCENE] != IDLE:
                schedule[lane, STEPS] += 1


# The two schemes' loops, their functions fixed as compile-time constants (as kernels/batch.py's
# drivers; kernels/integrators.py says why).
@jit
def rk4_lanes(owned, scenes, n_out, results, lanes):
    _lane_loop(skip, dynamic_state_derivative, owned, scenes, n_out, results, lanes)


@jit
def rk4_condensed_lanes(owned, scenes, n_out, results, lanes):
    _lane_loop(condensed_settle, condensed_state_derivative, owned, scenes, n_out, results, lanes)
