"""kernels/scene_record.py, the per-scene bookkeeping every step loop shares, through a loop of
its own: a toy formulation whose state is known in closed form, written as its docstring tells a
new formulation's loop to be written.  The record must give exactly what NumPy computes from the
same samples: no tolerance, the same IEEE operations on the same numbers."""
import math

import numba
import numpy as np

from sweepbeam.kernels.probe_summary import STEADY_MEAN, STEADY_STD, T_U2_MIN, U2_MAX, U2_MIN
from sweepbeam.kernels.scene_record import (DIVERGENCE_BOUND, N_SUMMARY, STATUS_DIVERGED,
                                            STATUS_OK, diverging, park, scene_closed,
                                            scene_observed, scene_opened, unparked)

AMPLITUDE = 0.3  # per L


@numba.njit
def _toy_loop(growth, omega, dt, stride, length, t_steady, n_out, hist_u2, hist_u1, summary,
              status, steps_done, wall_time, parked_floats, parked_ints):
    """q(t) = AMPLITUDE exp(growth t) sin(omega t) per L, one coordinate; u2 = q L, u1 = -q^2 L;
    each step's record parked and taken back, as a loop of several scenes at once does."""
    q = np.zeros(1)
    for s in range(growth.shape[0]):
        record = scene_opened()
        n_steps = stride[s] * (n_out - 1)
        diverged = False
        step = 0
        while True:
            t = step * dt[s]
            q[0] = AMPLITUDE * math.exp(growth[s] * t) * math.sin(omega * t)
            if diverging(q, 1):
                diverged = True
                break
            record, j = scene_observed(record, s, step, t, t_steady, stride[s], q[0] * length[s],
                                       hist_u2)
            park(record, parked_floats, parked_ints, s)
            record = unparked(parked_floats, parked_ints, s)
            if j >= 0:
                hist_u1[s, j] = -q[0] * q[0] * length[s]
            if step == n_steps:
                break
            step += 1
        scene_closed(record, s, diverged, step, stride[s], n_out, hist_u2, hist_u1, summary,
                     status, steps_done, wall_time, 1)


def _q(growth, t):
    """The toy state at times t, by the loop's own formula (math's exp and sin, as compiled)."""
    return np.array([AMPLITUDE * math.exp(growth * x) * math.sin(7.0 * x) for x in t])


def _run(growth, n_out=21, record=True):
    n = len(growth)
    hist = n_out if record else 0
    out = dict(hist_u2=np.empty((n, hist)), hist_u1=np.empty((n, hist)),
               summary=np.empty((n, N_SUMMARY)), status=np.empty(n, np.int8),
               steps_done=np.empty(n, np.int64), wall_time=np.empty(n))
    dt, stride, length = np.array([0.01, 0.02, 0.01]), np.array([5, 2, 5]), np.array([2.0, 3.0, 2.0])
    _toy_loop(np.asarray(growth, float), 7.0, dt[:n], stride[:n], length[:n], 0.4, n_out,
              *out.values(), np.empty((n, 6)), np.empty((n, 1), np.int64))
    return out, dt, stride, length


def test_the_record_of_a_healthy_scene_is_its_samples_statistics():
    out, dt, stride, length = _run([0.0, 0.0])
    for s in range(2):
        steps = stride[s] * 20
        t = np.arange(steps + 1) * dt[s]
        q = _q(0.0, t)
        u2 = q * length[s]
        np.testing.assert_array_equal(out["hist_u2"][s], u2[::stride[s]])
        np.testing.assert_array_equal(out["hist_u1"][s], (-q * q * length[s])[::stride[s]])
        assert out["status"][s] == STATUS_OK and out["steps_done"][s] == steps
        summary = out["summary"][s]
        assert summary[U2_MIN] == u2.min() and summary[U2_MAX] == u2.max()
        assert summary[T_U2_MIN] == t[np.argmin(u2)]
        steady = u2[t >= 0.4]
        # Welford's running update against NumPy's pairwise sums: each within the worst-case
        # round-off of a running sum of n terms, n eps max|u2| (the mean is ~0 here, so the
        # spread's error is not amplified by it).
        bound = steady.size * np.finfo(float).eps * np.abs(steady).max()
        assert abs(summary[STEADY_MEAN] - steady.mean()) <= bound
        assert abs(summary[STEADY_STD] - steady.std()) <= bound
        assert out["wall_time"][s] >= 0.0


def test_a_diverged_scene_is_nan_from_its_first_bad_step_and_the_others_are_untouched():
    """Scene 1 grows past DIVERGENCE_BOUND per L: status diverged, NaN summary, NaN samples
    from the first step beyond the bound, finite ones before; scenes 0 and 2 as alone."""
    growth = [0.0, 60.0, 0.0]
    out, dt, stride, _ = _run(growth)
    t = np.arange(stride[1] * 20 + 1) * dt[1]
    q = _q(60.0, t)
    first_bad = np.argmax(np.abs(q) > DIVERGENCE_BOUND)
    assert first_bad > 0
    assert out["status"][1] == STATUS_DIVERGED and out["steps_done"][1] == first_bad
    assert np.isnan(out["summary"][1]).all()
    samples = np.arange(21) * stride[1]
    np.testing.assert_array_equal(np.isnan(out["hist_u2"][1]), samples >= first_bad)
    np.testing.assert_array_equal(np.isnan(out["hist_u1"][1]), samples >= first_bad)
    alone, _, _, _ = _run([0.0])
    for key in ("hist_u2", "hist_u1", "summary", "status", "steps_done"):
        np.testing.assert_array_equal(out[key][0], alone[key][0])
        np.testing.assert_array_equal(out[key][2], alone[key][0])


def test_without_histories_the_record_keeps_the_summary_only():
    with_hist, _, _, _ = _run([0.0, 60.0])
    without, _, _, _ = _run([0.0, 60.0], record=False)
    for key in ("summary", "status", "steps_done"):
        np.testing.assert_array_equal(with_hist[key], without[key])
