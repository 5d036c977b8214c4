"""What every step loop keeps of a scene: the one per-scene bookkeeping of the batch loop
(kernels/batch.py), the lane loop (kernels/lanes.py) and the exact beam's loop
(kernels/exact_integrator.py), and the entry point for a new formulation's loop.

A loop over the scenes of a batch calls, for scene s (its state, its begin and its advance are
the loop's own; the outputs are integrate_batch's arrays, kernels/batch.py):

    record = scene_opened()                      # the scene's start: the clock, no samples
    step = 0
    while True:                                  # at t = step * dt, before the step from t
        if diverging(coordinates, count):        # beyond DIVERGENCE_BOUND, or NaN
            diverged = True; break
        u2 = ...                                 # the probe's lateral deflection (m)
        record, j = scene_observed(record, s, step, step * dt, t_steady, stride, u2, hist_u2)
        if j >= 0:                               # a sample step: u2 is in hist_u2[s, j]
            hist_u1[s, j] = ...                  # the axial deflection (m), made only here
        if step == n_steps: break
        ... advance; on a failed step: step += 1; diverged = True; break
        step += 1
    scene_closed(record, s, diverged, step, stride, n_out, hist_u2, hist_u1, summary, status,
                 steps_done, wall_time, 1)

``step`` at the close is the steps taken (a failed step counts), and a diverged scene's samples
from that step on, and its summaries, are NaN.  The lateral deflection feeds the statistics at
every step (kernels/probe_summary.py), so a sweep without histories (``hist_u2`` of zero
columns) keeps no time series.  A loop that holds several scenes at once parks each record in
a row of two arrays between steps (:func:`park`, :func:`unparked`).  The arrays are passed one
by one, not as a tuple unpacked inside these helpers: with tuples unpacked inside them (inside
the loop, once inlined), Numba 0.68 compiled the history's stores of a specialized loop to
nothing.
"""
import numpy as np

from .accelerate import jit
from .clock import wall_clock
from .probe_summary import (N_SUMMARY, STATUS_DIVERGED, STATUS_OK, STEADY_MEAN,  # noqa: F401
                            STEADY_STD, T_U2_MIN, U2_MAX, U2_MIN, add_sample, summarize,
                            summary_start)

# A run is called diverged when any coordinate (in units of L) exceeds this bound: every mode
# shape is O(1), and the exact beam's coordinates are positions, so the beam would then be
# deflected by some ten lengths.
DIVERGENCE_BOUND = 10.0

# A parked record: its floats (the clock at the start, then summary_start's floats in order)
# and its integers (the count of steady samples).
RECORD_FLOATS = 6
RECORD_INTS = 1


@jit(inline="always")
def scene_opened():
    """The record of a scene that starts now: (started, u2_min, u2_max, t_min, n_steady, mean,
    m2), the wall clock and the probe statistics before the first sample."""
    u2_min, u2_max, t_min, n_steady, mean, m2 = summary_start()
    return wall_clock(), u2_min, u2_max, t_min, n_steady, mean, m2


@jit(inline="always")
def diverging(x, count):
    """Whether a coordinate x[i], i < count, is beyond DIVERGENCE_BOUND or NaN."""
    big = 0.0
    for i in range(count):
        big = max(big, abs(x[i]))
    return not big <= DIVERGENCE_BOUND


@jit(inline="always")
def scene_observed(record, s, step, t, t_steady, stride, u2, hist_u2):
    """The record with the probe's lateral deflection u2 (m) at ``step``, time t, added (steady
    statistics from t_steady on), and u2 written to hist_u2 if the step is a sample.  Returns
    (record, j): j the history column of the sample, or -1 at a step that is none."""
    started, u2_min, u2_max, t_min, n_steady, mean, m2 = record
    u2_min, u2_max, t_min, n_steady, mean, m2 = add_sample(
        u2, t, t_steady, u2_min, u2_max, t_min, n_steady, mean, m2)
    j = -1
    if hist_u2.shape[1] > 0 and step % stride == 0:
        j = step // stride
        hist_u2[s, j] = u2
    return (started, u2_min, u2_max, t_min, n_steady, mean, m2), j


@jit(inline="always")
def scene_closed(record, s, diverged, step, stride, n_out, hist_u2, hist_u1, summary, status,
                 steps_done, wall_time, share):
    """Scene s's outcome after ``step`` steps: its status, summary (NaN, and NaN samples from
    ``step`` on, if diverged), steps and wall time (its time since :func:`scene_opened` over
    ``share``, the scenes that shared the loop meanwhile)."""
    started, u2_min, u2_max, t_min, n_steady, mean, m2 = record
    steps_done[s] = step
    if diverged:
        status[s] = STATUS_DIVERGED
        for j in range(N_SUMMARY):
            summary[s, j] = np.nan
        if hist_u2.shape[1] > 0:
            # Samples at or after the first bad step are NaN.
            for j in range((step + stride - 1) // stride, n_out):
                hist_u2[s, j] = np.nan
                hist_u1[s, j] = np.nan
    else:
        status[s] = STATUS_OK
        summarize(s, u2_min, u2_max, t_min, n_steady, mean, m2, summary)
    wall_time[s] = (wall_clock() - started) / share


@jit(inline="always")
def park(record, floats, ints, row):
    """Keep ``record`` in row ``row`` of floats (RECORD_FLOATS columns on) and ints
    (RECORD_INTS)."""
    started, u2_min, u2_max, t_min, n_steady, mean, m2 = record
    floats[row, 0] = started
    floats[row, 1] = u2_min
    floats[row, 2] = u2_max
    floats[row, 3] = t_min
    floats[row, 4] = mean
    floats[row, 5] = m2
    ints[row, 0] = n_steady


@jit(inline="always")
def unparked(floats, ints, row):
    """The record that :func:`park` kept in ``row``."""
    return (floats[row, 0], floats[row, 1], floats[row, 2], floats[row, 3], ints[row, 0],
            floats[row, 4], floats[row, 5])
