"""What the base does over time: one scene's spin history and translation as a row of floats.

Every step loop reads a scene's drive from one float64 row of fixed width (the slots below),
packed in Python by ``sweepbeam.drive.drive_row``, and a per-batch ``table`` of spline pieces
that tabulated spins index into.  Times are in s, rates in rad/s, and the base acceleration per
L (1/s^2), as the kernels' coordinates are.

Spin kinds, each with Omega, Omega' and the angle theta = int_0^t Omega exact:

- CONSTANT: Omega = omega_s;
- SPIN_UP: the seed's eq. 42 to omega_s over T_s (kernels/spin.py), then omega_s;
- SLEW: the spin-up, omega_s for T_coast, the spin-up's mirror image down to rest, rest;
- RIPPLE: Omega = s(t) (1 + amplitude sin(frequency t)), s the spin-up (T_s = 0: omega_s);
- TABULATED: the pieces of a cubic spline (its derivative and its antiderivative), then its
  last value.

The base acceleration is a(t) = (ax, ay, az) cos(frequency t) in the inertial frame; the loads
read it in the spinning frame, (a1, a2) = R(-theta) (ax, ay), and a lateral component that is
a2 for chordwise bending and az for flapwise (the LATERAL slot).  theta is evaluated only for a
row whose MOVES slot is set, so a fixed base costs nothing.
"""
import math

import numpy as np

from .accelerate import jit
from .spin import spin_rate, spin_rates_of_step

# Slots of a drive row.
KIND = 0
OMEGA_S = 1
T_S = 2
T_COAST = 3
RIPPLE_AMPLITUDE = 4
RIPPLE_FREQUENCY = 5
BASE_X = 6           # ax / L, inertial frame, 1/s^2
BASE_Y = 7           # ay / L
BASE_Z = 8           # az / L (along the spin axis: flapwise bending only)
BASE_FREQUENCY = 9   # rad/s; 0 is a constant acceleration
LATERAL = 10         # which component loads the bending modes: LATERAL_CHORDWISE or _FLAPWISE
TABLE_START = 11     # first row of the scene's pieces in the batch's table
TABLE_LENGTH = 12    # number of those rows
T_STEADY = 13        # the time from which the spin is steady (the probe's steady statistics)
MOVES = 14           # 1.0 if the base translates
WIDTH = 15

CONSTANT, SPIN_UP, SLEW, RIPPLE, TABULATED = 0.0, 1.0, 2.0, 3.0, 4.0
LATERAL_CHORDWISE, LATERAL_FLAPWISE = 0.0, 1.0

# Columns of a table row: a piece's start time, the cubic's coefficients for Omega in powers of
# (t - start), highest first (scipy's PPoly order), and the quartic's of the angle.
PIECE_START = 0
PIECE_OMEGA = 1      # 4 columns
PIECE_ANGLE = 5      # 5 columns
TABLE_WIDTH = 10


@jit(inline="always")
def _piece(drive, table, t):
    """The row of the table piece that holds t (the first for t before it)."""
    lo = int(drive[TABLE_START])
    hi = lo + int(drive[TABLE_LENGTH]) - 1
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if table[mid, PIECE_START] <= t:
            lo = mid
        else:
            hi = mid - 1
    return lo


@jit(inline="always")
def _tabulated_rates(drive, table, t):
    k = _piece(drive, table, t)
    x = t - table[k, PIECE_START]
    c0, c1, c2, c3 = (table[k, PIECE_OMEGA], table[k, PIECE_OMEGA + 1],
                      table[k, PIECE_OMEGA + 2], table[k, PIECE_OMEGA + 3])
    return ((c0 * x + c1) * x + c2) * x + c3, (3.0 * c0 * x + 2.0 * c1) * x + c2


@jit(inline="always")
def _tabulated_angle(drive, table, t):
    k = _piece(drive, table, t)
    x = t - table[k, PIECE_START]
    s = 0.0
    for j in range(5):
        s = s * x + table[k, PIECE_ANGLE + j]
    return s


@jit(inline="always")
def _ramp_angle(t, omega_s, t_s):
    """int_0^t of the spin-up (eq. 42) for 0 <= t <= T_s."""
    a = 2.0 * math.pi / t_s
    return omega_s / t_s * (0.5 * t * t + (math.cos(a * t) - 1.0) / (a * a))


@jit(inline="always")
def _spin_up_angle(t, omega_s, t_s):
    if t_s <= 0.0:
        return omega_s * t
    if t < t_s:
        return _ramp_angle(t, omega_s, t_s)
    return omega_s * (t - 0.5 * t_s)


@jit(inline="always")
def _sin_over(k, t):
    """sin(k t) / k, and its limit t at k = 0 (series where the quotient would cancel)."""
    x = k * t
    if abs(x) < 1e-4:
        return t * (1.0 - x * x / 6.0)
    return math.sin(x) / k


@jit(inline="always")
def _t_sin_integral(p, t):
    """int_0^t tau sin(p tau) dtau = (sin pt - pt cos pt) / p^2 (series for small pt)."""
    x = p * t
    if abs(x) < 1e-2:
        return t * t * x * (1.0 / 3.0 - x * x * (1.0 / 30.0 - x * x / 840.0))
    return (math.sin(x) - x * math.cos(x)) / (p * p)


@jit(inline="always")
def _ripple_angle(t, omega_s, t_s, eps, p):
    """int_0^t s(tau) (1 + eps sin p tau) dtau, s the spin-up to omega_s over t_s."""
    base = _spin_up_angle(t, omega_s, t_s)
    if eps == 0.0 or p == 0.0:
        return base
    if t_s <= 0.0:
        # omega_s (1 - cos pt) / p
        return base + eps * omega_s * 2.0 * math.sin(0.5 * p * t) * _sin_over(p, 0.5 * t)
    a = 2.0 * math.pi / t_s
    end = min(t, t_s)
    # int_0^end (omega_s/t_s) [tau - sin(a tau)/a] sin(p tau)
    sin_sin = 0.5 * (_sin_over(a - p, end) - _sin_over(a + p, end))
    ripple = omega_s / t_s * (_t_sin_integral(p, end) - sin_sin / a)
    if t > t_s:
        # omega_s (cos p t_s - cos p t) / p
        ripple += omega_s * 2.0 * math.sin(0.5 * p * (t + t_s)) * _sin_over(p, 0.5 * (t - t_s))
    return base + eps * ripple


@jit(inline="always")
def drive_rates(drive, table, t):
    """(Omega, Omega') at time t."""
    if drive[KIND] <= SPIN_UP:
        return spin_rate(t, drive[OMEGA_S], drive[T_S])
    return _history_rates(drive, table, t)


# The other spin histories and the moving base are called, not inlined: every step loop holds
# them, and Numba copies and re-types an inlined function's whole IR at each call site, which
# made the specialized loops' compilation minutes longer; the call costs only their scenes.
@jit
def _history_rates(drive, table, t):
    kind = drive[KIND]
    omega_s, t_s = drive[OMEGA_S], drive[T_S]
    if kind == SLEW:
        t_brake = t_s + drive[T_COAST]
        if t < t_brake:
            return spin_rate(t, omega_s, t_s)
        if t < t_brake + t_s:
            w, wd = spin_rate(t - t_brake, omega_s, t_s)
            return omega_s - w, -wd
        return 0.0, 0.0
    if kind == RIPPLE:
        s, sd = spin_rate(t, omega_s, t_s)
        eps, p = drive[RIPPLE_AMPLITUDE], drive[RIPPLE_FREQUENCY]
        sine, cosine = math.sin(p * t), math.cos(p * t)
        return s * (1.0 + eps * sine), sd * (1.0 + eps * sine) + s * eps * p * cosine
    return _tabulated_rates(drive, table, t)


@jit(inline="always")
def drive_angle(drive, table, t):
    """theta(t) = int_0^t Omega: the spinning frame's angle from the inertial one."""
    kind = drive[KIND]
    omega_s, t_s = drive[OMEGA_S], drive[T_S]
    if kind <= SPIN_UP:
        return _spin_up_angle(t, omega_s, t_s)
    if kind == SLEW:
        t_brake = t_s + drive[T_COAST]
        if t < t_brake:
            return _spin_up_angle(t, omega_s, t_s)
        down = min(t - t_brake, t_s)
        return omega_s * (t_brake - 0.5 * t_s + down) - _ramp_angle(down, omega_s, t_s)
    if kind == RIPPLE:
        return _ripple_angle(t, omega_s, t_s, drive[RIPPLE_AMPLITUDE], drive[RIPPLE_FREQUENCY])
    return _tabulated_angle(drive, table, t)


@jit(inline="always")
def base_load(drive, table, t):
    """(a1, a_lateral): the base's acceleration per L in the spinning frame at t, along a1 and
    along the bending direction; (0, 0) for a fixed base (theta is not evaluated)."""
    if drive[MOVES] == 0.0:
        return 0.0, 0.0
    return _moving_base_load(drive, table, t)


@jit
def _moving_base_load(drive, table, t):
    c = math.cos(drive[BASE_FREQUENCY] * t)
    ax, ay = drive[BASE_X] * c, drive[BASE_Y] * c
    theta = drive_angle(drive, table, t)
    ct, st = math.cos(theta), math.sin(theta)
    a1 = ax * ct + ay * st
    if drive[LATERAL] == LATERAL_FLAPWISE:
        return a1, drive[BASE_Z] * c
    return a1, -ax * st + ay * ct


@jit(inline="always")
def drive_of_step(drive, table, t, dt, memo):
    """(Omega, Omega') at t, t + dt/2 and t + dt, the three times of an RK4 step, into memo[3:9],
    and the base loads (a1, a_lateral) there into memo[9:15].  The spin-up keeps its one sine
    per step (kernels/spin.spin_rates_of_step, which owns memo[0:3])."""
    if drive[KIND] <= SPIN_UP:
        spin_rates_of_step(t, dt, drive[OMEGA_S], drive[T_S], memo)
    else:
        for i in range(3):
            memo[3 + 2 * i], memo[4 + 2 * i] = drive_rates(drive, table, t + 0.5 * i * dt)
    for i in range(3):
        memo[9 + 2 * i], memo[10 + 2 * i] = base_load(drive, table, t + 0.5 * i * dt)


@jit
def drive_history(drive, table, times):
    """(Omega, Omega', theta, a1, a_lateral) at each of ``times``: rows of a (len, 5) array (for
    output datasets and tests)."""
    out = np.empty((times.shape[0], 5))
    for i in range(times.shape[0]):
        out[i, 0], out[i, 1] = drive_rates(drive, table, times[i])
        out[i, 2] = drive_angle(drive, table, times[i])
        out[i, 3], out[i, 4] = base_load(drive, table, times[i])
    return out


@jit
def omega_history(drive, table, times):
    """Omega at each of ``times``: the omega variable of an output Dataset, without the angle
    and the base loads that drive_history also evaluates (a share of a warm simulate call)."""
    out = np.empty(times.shape[0])
    for i in range(times.shape[0]):
        out[i], _ = drive_rates(drive, table, times[i])
    return out
