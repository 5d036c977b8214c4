"""The spin profile that an RK4 step reads (kernels/spin.spin_rates_of_step).

A step takes one sine and cosine and derives the phases of its two ends by the angle-addition
formulas; the rates must match the direct profile (kernels/spin.spin_rate) to round-off at all
three times, through the end of the spin-up, with a changing step and for constant spin.
"""
import numpy as np
import pytest

from sweepbeam.kernels.spin import spin_rate, spin_rates_of_step

# The errors are those of the unit sine and cosine of the ends' phases, scaled by omega_s (or
# omega_s / T_s): one ulp (2.2e-16) from each of sin and cos of the middle and of the half step,
# and up to three roundings of the addition formulas (their products of O(1) factors): some six
# ulps in all (measured: up to 5 ulps at a half step of 0.34 rad).  2e-15 is nine.
TOLERANCE = 2e-15


def _check_steps(t_s, dts, omega_s=6.0, t_end=20.0):
    memo = np.full(9, np.nan)
    scale = max(omega_s, omega_s / t_s if t_s > 0 else 0.0)
    worst = 0.0
    for dt in dts:
        for t in np.arange(0.0, t_end, dt):
            spin_rates_of_step(t, dt, omega_s, t_s, memo)
            for k, at in enumerate((t, t + 0.5 * dt, t + dt)):
                expected = spin_rate(at, omega_s, t_s)
                worst = max(worst, abs(memo[3 + 2 * k] - expected[0]),
                            abs(memo[4 + 2 * k] - expected[1]))
    return worst / scale


@pytest.mark.parametrize("t_s", [15.0, 2.5, 0.37])
def test_step_rates_match_the_profile_through_the_spin_up(t_s):
    # Steps that do and do not divide T_s, so that some steps straddle its end; the step changes
    # between passes (the half-step phase kept in the memo must follow it).
    assert _check_steps(t_s, [0.04, 0.013, 0.04, 1.3]) < TOLERANCE


def test_constant_spin_is_exact():
    memo = np.full(9, np.nan)
    for t_s in (0.0, -1.0):
        spin_rates_of_step(3.0, 0.01, 4.5, t_s, memo)
        np.testing.assert_array_equal(memo[3:], [4.5, 0.0, 4.5, 0.0, 4.5, 0.0])


def test_spin_up_starts_from_rest():
    memo = np.full(9, np.nan)
    spin_rates_of_step(0.0, 0.04, 6.0, 15.0, memo)
    # omega(0) and omega_dot(0) are 0: here the sine of the start is (sin cos - cos sin) of the
    # half step, zero to round-off.
    assert abs(memo[3]) < TOLERANCE * 6.0 and abs(memo[4]) < TOLERANCE * 6.0 / 15.0
