"""The per-scene summary of the probe's lateral deflection, part of every scene's record
(kernels/scene_record.py).

Statistics are accumulated on the fly, at every step (so that a sweep without histories keeps no
time series): the extremes, the time of the minimum, and the mean and standard deviation over the
steady part (t from the drive's T_STEADY on, kernels/drive.py) by Welford's update.  A scene
ends "ok" with its summary, or "diverged" with NaN summaries and NaN samples from the first bad
step on.
"""
import math

import numpy as np

from .accelerate import jit

STATUS_OK = 0
STATUS_DIVERGED = 1

# Columns of the per-scene summary array.
U2_MIN, U2_MAX, T_U2_MIN, STEADY_MEAN, STEADY_STD = 0, 1, 2, 3, 4
N_SUMMARY = 5


@jit(inline="always")
def summary_start():
    """(u2_min, u2_max, t_min, n_steady, mean, m2) before the first sample."""
    return np.inf, -np.inf, 0.0, 0, 0.0, 0.0


@jit(inline="always")
def add_sample(u2, t, t_steady, u2_min, u2_max, t_min, n_steady, mean, m2):
    """The running statistics with the probe deflection u2 at time t added."""
    if u2 < u2_min:
        u2_min = u2
        t_min = t
    u2_max = max(u2_max, u2)
    if t >= t_steady:
        n_steady += 1
        delta = u2 - mean
        mean += delta / n_steady
        m2 += delta * (u2 - mean)
    return u2_min, u2_max, t_min, n_steady, mean, m2


@jit(inline="always")
def summarize(s, u2_min, u2_max, t_min, n_steady, mean, m2, summary):
    """Row s of the summary columns from the running statistics of a scene that ended ok."""
    summary[s, U2_MIN] = u2_min
    summary[s, U2_MAX] = u2_max
    summary[s, T_U2_MIN] = t_min
    summary[s, STEADY_MEAN] = mean if n_steady > 0 else np.nan
    summary[s, STEADY_STD] = math.sqrt(m2 / n_steady) if n_steady > 0 else np.nan
