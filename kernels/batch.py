"""Integrate a batch of scenes that share one modal model in one compiled loop.

A batch is what one dask task runs: hundreds of scenes (different drives, lengths or materials,
all entering through per-scene scalars and drive rows) so that the per-task overhead of the
scheduler is paid once per batch.  Each scene's probe statistics are accumulated on the fly, so
a sweep without histories keeps no time series at all.
"""

import numpy as np
from numba.extending import overload

from .accelerate import jit
from .borrow import borrowed
from .drive import T_STEADY
from .integrators import (ETD_CONDENSED, ETDRK4, NEWMARK, NEWMARK_CONDENSED,  # noqa: F401
                          NEWMARK_SCHEME, RK4, RK4_CONDENSED, RK4_SCHEME, condensed_settle,
                          etd_condensed_advance, etd_condensed_advance_inlined, newmark_advance,
                          newmark_advance_inlined, newmark_begin, newmark_condensed_begin,
                          rk4_advance, rk4_advance_inlined, rk4_condensed_advance,
                          rk4_condensed_advance_inlined, scheme, skip)
from .lanes import lane_buffers, rk4_condensed_lanes, rk4_lanes
from .modal_probe import axial_probe, lateral_probe
from .model import mode_counts
from .scene_record import (DIVERGENCE_BOUND, N_SUMMARY, STATUS_DIVERGED,  # noqa: F401
                           STATUS_OK, STEADY_MEAN, STEADY_STD, T_U2_MIN, U2_MAX, U2_MIN,
                           diverging, scene_closed, scene_observed, scene_opened)
from .workspace import workspace_buffer, workspace_views

# Scenes side by side in SIMD lanes (kernels/lanes.py): the RK4 schemes (dynamic and condensed)
# of a model compiled for its mode counts run W scenes at a time when a batch has at least W (a
# sweep's batches whatever their size: sweepbeam/engine/_batch.py).  4 doubles fill an AVX2
# register; 0 (or 1) runs every batch through the one-scene loop.  The results are the same to
# the last bit either way (tests/test_lanes.py).
LANES = 4
# Widths beyond a few registers only add idle lanes and compile time.
MAX_LANES = 16


def integrate_batch(model, method, c_axial, c_bending, drives, table, dt, stride, length, y0,
                    n_out, hist_u2, hist_u1, summary, status, steps_done, wall_time,
                    lanes=None, propagators=None):
    """Integrate every scene of the batch from t = 0 to (n_out - 1) * stride * dt.

    Per-scene inputs (arrays over the batch): the frequency scales ``c_axial = EA/(rho L^2)`` and
    ``c_bending = EI/(rho L^4)``, the motion of the base (``drives``, one row of
    kernels/drive.py per scene, and ``table``, the batch's spline pieces that rows index into),
    the step ``dt``, the output ``stride`` in steps, the beam ``length`` (to turn
    dimensionless deflections into metres) and the initial state ``y0`` (rows of q/L, q'/L).
    Outputs: probe histories every stride steps (``hist_u2``/``hist_u1`` may have zero columns to
    record none), the probe summary columns (U2_MIN ...), ``status``, ``steps_done`` and
    ``wall_time`` per scene.  A diverged scene keeps NaN for the rest of its history and its
    summaries.

    ``lanes``: None for the default (:data:`LANES` lanes where they apply and the batch fills
    them), 0 or 1 for the one-scene loop, W >= 2 for W lanes wherever they apply, whatever the
    batch size (the tests and the benchmark).  A scene's ``wall_time`` in lanes is its share of
    the loop (kernels/lanes.py).

    ``propagators``: the exponential integrator's matrices, (scenes, PROPAGATORS, m, m) with
    m = 2 mu2 (sweepbeam/exponential.py); given for it and only for it.
    """
    exponential = scheme(method, model) == ETD_CONDENSED
    if exponential != (propagators is not None):
        raise ValueError("propagators are given with the exponential integrator, and only with it")
    loop, width = compiled_loop(model, method, c_axial.shape[0], lanes)
    scenes = (c_axial, c_bending, drives, table, dt, stride, length, y0)
    results = (hist_u2, hist_u1, summary, status, steps_done, wall_time)
    # The scratch and the state are allocated here, so that the compiled loop can borrow them
    # (kernels/borrow.py).
    owned = (model, workspace_buffer(model), np.empty(y0.shape[1]))
    if exponential:
        owned += (np.array(propagators, np.float64),)  # writable: one compiled type
    if width:
        loop(owned + lane_buffers(model, width), scenes, int(n_out), results, (0,) * width)
    else:
        loop(owned, scenes, int(n_out), results)


def compiled_loop(model, method, n_scenes, lanes=None):
    """(the compiled loop, its lane count W or 0 for the one-scene loop) that integrate_batch
    runs ``n_scenes`` scenes of ``model`` through (``lanes`` as there); the one place that
    picks it, so that a caller can ask whether it is compiled (sweepbeam/auto.py)."""
    if lanes is not None and not (isinstance(lanes, (int, np.integer))
                                  and 0 <= lanes <= MAX_LANES):
        raise ValueError(f"lanes must be None (the default), 0 or 1 (the one-scene loop) or a lane "
                         f"count from 2 to {MAX_LANES}, got {lanes!r}")
    # One compiled loop per integration scheme (kernels/integrators.py); the loop releases the
    # GIL, so batches on several threads run in parallel.
    specialized = len(model.counts) > 0
    width = LANES if lanes is None else int(lanes)
    kind = scheme(method, model)
    if width > 1 and specialized and kind in (RK4_SCHEME, RK4_CONDENSED) and (
            lanes is not None or n_scenes >= width):
        return (rk4_condensed_lanes if kind == RK4_CONDENSED else rk4_lanes), width
    return _DRIVERS[kind, specialized], 0


@jit(inline="always")
def _scene_loop(begin, advance, owned, scenes, n_out, results):
    # The caller owns the model, the workspace and the state (and the exponential integrator's
    # propagators) for the whole call.
    owned = borrowed(owned)
    model, buffer, y = owned[0], owned[1], owned[2]
    # The workspace's views share the buffer's empty reference-count slots; borrowing them again
    # lets the compiler see it through the reshapes (it cannot see through their helper call).
    ws = borrowed(workspace_views(buffer, model))
    c_axial, c_bending, drives, table, dt, stride, length, y0 = scenes
    hist_u2, hist_u1, summary, status, steps_done, wall_time = results
    n1, n2, _ = mode_counts(model)
    n = n1 + n2
    for s in range(c_axial.shape[0]):
        record = scene_opened()
        h = dt[s]
        n_steps = stride[s] * (n_out - 1)
        for i in range(2 * n):
            y[i] = y0[s, i]
        drive = drives[s]
        load_propagators(owned, s, ws)
        begin(model, y, 0.0, drive, table, c_axial[s], c_bending[s], ws)
        diverged = False
        step = 0
        while True:
            t = step * h
            # The axial slots of a condensed model hold, after an RK4 step, RK4's own update of
            # the condensed q1 by q1' from the exact q1 of the step's start (begin makes t = 0
            # exact): O(dt^5), and ~1e-9 m for the rate of the inertia correction that q1'
            # leaves out (Newmark's solve the axial equation themselves).  u1 reads them as
            # they are; an evaluation per sample to make them exact would cost a fraction of a
            # step per sample (measured: docs/speed.md).
            if diverging(y, n):
                diverged = True
                break
            record, j = scene_observed(record, s, step, t, drive[T_STEADY], stride[s],
                                       lateral_probe(model, y) * length[s], hist_u2)
            if j >= 0:
                hist_u1[s, j] = axial_probe(model, y) * length[s]
            if step == n_steps:
                break
            if not advance(model, y, t, h, drive, table, c_axial[s], c_bending[s], ws):
                step += 1
                diverged = True
                break
            step += 1
        scene_closed(record, s, diverged, step, stride[s], n_out, hist_u2, hist_u1, summary,
                     status, steps_done, wall_time, 1)


def load_propagators(owned, s, ws):
    """Copy scene s's propagators into the Workspace when ``owned`` carries them (the
    exponential integrator's drivers); nothing otherwise."""


@overload(load_propagators, inline="always")
def _load_propagators(owned, s, ws):
    if len(owned.types) < 4:
        return lambda owned, s, ws: None

    def load(owned, s, ws):
        source, target = owned[3], ws.propagator
        for k in range(target.shape[0]):
            for i in range(target.shape[1]):
                for j in range(target.shape[2]):
                    target[k, i, j] = source[s, k, i, j]
    return load


# The scheme's functions reach the loop as constants of these thin drivers, where _scene_loop is
# inlined: a compiled function taking them as arguments is keyed in the disk cache by their
# in-process identity, misses the cache in every new process and cannot save its index.  Each
# scheme has a driver whose step calls the state derivative (generic models) and one whose step
# inlines it (models compiled for their mode counts; kernels/integrators.py says why).
@jit
def _rk4_scenes(owned, scenes, n_out, results):
    _scene_loop(skip, rk4_advance, owned, scenes, n_out, results)


@jit
def _rk4_scenes_inlined(owned, scenes, n_out, results):
    _scene_loop(skip, rk4_advance_inlined, owned, scenes, n_out, results)


@jit
def _rk4_condensed_scenes(owned, scenes, n_out, results):
    _scene_loop(condensed_settle, rk4_condensed_advance, owned, scenes, n_out, results)


@jit
def _rk4_condensed_scenes_inlined(owned, scenes, n_out, results):
    _scene_loop(condensed_settle, rk4_condensed_advance_inlined, owned, scenes, n_out, results)


@jit
def _newmark_scenes(owned, scenes, n_out, results):
    _scene_loop(newmark_begin, newmark_advance, owned, scenes, n_out, results)


@jit
def _newmark_scenes_inlined(owned, scenes, n_out, results):
    _scene_loop(newmark_begin, newmark_advance_inlined, owned, scenes, n_out, results)


@jit
def _newmark_condensed_scenes(owned, scenes, n_out, results):
    _scene_loop(newmark_condensed_begin, newmark_advance, owned, scenes, n_out, results)


@jit
def _newmark_condensed_scenes_inlined(owned, scenes, n_out, results):
    _scene_loop(newmark_condensed_begin, newmark_advance_inlined, owned, scenes, n_out, results)


@jit
def _etd_condensed_scenes(owned, scenes, n_out, results):
    _scene_loop(condensed_settle, etd_condensed_advance, owned, scenes, n_out, results)


@jit
def _etd_condensed_scenes_inlined(owned, scenes, n_out, results):
    _scene_loop(condensed_settle, etd_condensed_advance_inlined, owned, scenes, n_out, results)


# (scheme, compiled for the mode counts) -> driver
_DRIVERS = {(RK4_SCHEME, False): _rk4_scenes, (RK4_SCHEME, True): _rk4_scenes_inlined,
            (RK4_CONDENSED, False): _rk4_condensed_scenes,
            (RK4_CONDENSED, True): _rk4_condensed_scenes_inlined,
            (NEWMARK_SCHEME, False): _newmark_scenes,
            (NEWMARK_SCHEME, True): _newmark_scenes_inlined,
            (NEWMARK_CONDENSED, False): _newmark_condensed_scenes,
            (NEWMARK_CONDENSED, True): _newmark_condensed_scenes_inlined,
            (ETD_CONDENSED, False): _etd_condensed_scenes,
            (ETD_CONDENSED, True): _etd_condensed_scenes_inlined}
