"""Prescribed spin of the base frame: the smooth spin-up of the seed's eq. 42, or constant spin."""
import math

import numpy as np

from .accelerate import jit


@jit(inline="always")
def spin_rate(t, omega_s, t_s):
    """Angular speed and acceleration (omega, omega_dot) at time t.

    Spin-up (eq. 42) for ``t_s > 0``: omega = (Omega_s/T_s) [t - (T_s/2pi) sin(2 pi t/T_s)] until
    T_s, then Omega_s.  ``t_s <= 0`` means constant spin at ``omega_s`` from t = 0.
    """
    if t_s <= 0.0 or t >= t_s:
        return omega_s, 0.0
    rate = omega_s / t_s
    phase = 2.0 * math.pi * t / t_s
    return rate * (t - t_s / (2.0 * math.pi) * math.sin(phase)), rate * (1.0 - math.cos(phase))


@jit
def spin_history(times, omega_s, t_s):
    """omega at each of ``times`` (for output datasets)."""
    out = np.empty(times.shape[0])
    for i in range(times.shape[0]):
        out[i] = spin_rate(times[i], omega_s, t_s)[0]
    return out
