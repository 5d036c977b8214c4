"""The smooth spin-up of the seed's eq. 42, or constant spin, with the RK4 step's fast path (one
sine per step); the other spin histories and the base translation are in kernels/drive.py."""
import math

from .accelerate import jit


@jit(inline="always")
def spin_rate(t, omega_s, t_s):
    """Angular speed and acceleration (omega, omega_dot) at time t.

    Spin-up (eq. 42) for ``t_s > 0``: omega = (Omega_s/T_s) [t - (T_s/2pi) sin(2 pi t/T_s)] until
    T_s, then Omega_s.  ``t_s <= 0`` means constant spin at ``omega_s`` from t = 0.
    """
    if t_s <= 0.0 or t >= t_s:
        return omega_s, 0.0
    phase = 2.0 * math.pi * t / t_s
    return spin_rate_from_phase(t, math.sin(phase), math.cos(phase), omega_s, t_s)


@jit(inline="always")
def spin_rate_from_phase(t, sine, cosine, omega_s, t_s):
    """:func:`spin_rate`, given the sine and cosine of the phase 2 pi t / T_s."""
    if t_s <= 0.0 or t >= t_s:
        return omega_s, 0.0
    rate = omega_s / t_s
    return rate * (t - t_s / (2.0 * math.pi) * sine), rate * (1.0 - cosine)


@jit(inline="always")
def spin_rates_of_step(t, dt, omega_s, t_s, memo):
    """(omega, omega_dot) at t, t + dt/2 and t + dt, the three times of an RK4 step, into
    memo[3:9].

    One sine and cosine per step instead of three: those of the step's ends follow from the
    middle's by the angle-addition formulas (the ends' are then off by a few ulps).  The
    sine and cosine of the half-step phase pi dt / T_s are kept in memo[0:3] (the phase first;
    start it with NaN) while dt and T_s stay.  In memory, not in registers: the state
    derivative is short of registers, and six more live values across it cost more than the
    two sines they save.
    """
    if t_s <= 0.0 or t >= t_s:
        for i in range(3, 9, 2):
            memo[i] = omega_s
            memo[i + 1] = 0.0
        return
    half = math.pi * dt / t_s
    if memo[0] != half:
        memo[0] = half
        memo[1] = math.sin(half)
        memo[2] = math.cos(half)
    sh, ch = memo[1], memo[2]
    phase = 2.0 * math.pi * (t + 0.5 * dt) / t_s
    sm, cm = math.sin(phase), math.cos(phase)
    memo[3], memo[4] = spin_rate_from_phase(t, sm * ch - cm * sh, cm * ch + sm * sh, omega_s, t_s)
    memo[5], memo[6] = spin_rate_from_phase(t + 0.5 * dt, sm, cm, omega_s, t_s)
    memo[7], memo[8] = spin_rate_from_phase(t + dt, sm * ch + cm * sh, cm * ch - sm * sh,
                                            omega_s, t_s)
