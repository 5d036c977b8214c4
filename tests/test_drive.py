"""The drive rows (kernels/drive.py, sweepbeam/drive.py): Omega, Omega' and theta of every spin
kind, and the base's acceleration in the spinning frame.

Each is checked against something it was not made from: Omega' against central differences of
Omega, theta against adaptive quadrature of Omega, Omega and Omega' against the scene's own
formulas written out here (the spline against SciPy's), the base load against the rotation of
the inertial acceleration by the quadrature's angle; and the RK4 step's three-times evaluation
against the direct one.
"""
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import CubicSpline

import sweepbeam as sb
from sweepbeam.drive import drive_history, drive_row, drive_rows, spin_up_rows
from sweepbeam.kernels import drive as k
from sweepbeam.scenes import (PAPER_MATERIAL, BaseAcceleration, Ripple, Slew, SpinUp,
                              TabulatedSpin)

BEAM = sb.Beam(L=10.0, **PAPER_MATERIAL)
TABLE_TIMES = np.array([0.0, 0.7, 1.5, 2.0, 3.1, 4.0, 5.2])
TABLE_OMEGA = np.array([0.0, 0.4, 1.3, 2.0, 2.6, 2.9, 3.0])
SPINS = {
    "constant": sb.ConstantSpin(2.5),
    "spin_up": SpinUp(6.0, 4.0),
    "slew": Slew(3.0, 1.5, 0.8),
    "ripple": Ripple(4.0, 0.3, 5.0, 2.0),
    "ripple_from_t0": Ripple(4.0, 0.2, 3.0),
    "ripple_at_ramp_frequency": Ripple(4.0, 0.3, 2.0 * math.pi / 2.0, 2.0),
    "tabulated": TabulatedSpin(TABLE_TIMES, TABLE_OMEGA),
}
# Times that cover every branch (ramps, coast, brake, rest, the table and past it), kept a few
# differencing steps away from the kinks of Omega' (the slew's phase changes are smooth in
# Omega' but the table's end is not: Omega' jumps to 0 there).
TIMES = np.linspace(0.013, 7.9, 397)


def scene(spin, base=None):
    return sb.Scene(BEAM, "cantilever", spin, 8.0, base=base)


def history(spin, times=TIMES, base=None):
    return drive_history(scene(spin, base), times)


def reference_rates(spin, t):
    """(Omega, Omega') from the scene classes' documented formulas, written out here."""
    def spin_up(t, w, ts):
        if ts <= 0 or t >= ts:
            return w, 0.0
        return (w / ts * (t - ts / (2 * np.pi) * np.sin(2 * np.pi * t / ts)),
                w / ts * (1 - np.cos(2 * np.pi * t / ts)))
    if isinstance(spin, sb.ConstantSpin):
        return spin.omega, 0.0
    if isinstance(spin, SpinUp):
        return spin_up(t, spin.omega_s, spin.T_s)
    if isinstance(spin, Slew):
        brake = spin.T_s + spin.T_coast
        if t < brake:
            return spin_up(t, spin.omega_s, spin.T_s)
        w, wd = spin_up(t - brake, spin.omega_s, spin.T_s)
        return (spin.omega_s - w, -wd) if t < spin.T_stop else (0.0, 0.0)
    if isinstance(spin, Ripple):
        s, sd = spin_up(t, spin.omega_s, spin.T_s)
        e, p = spin.amplitude, spin.frequency
        return s * (1 + e * np.sin(p * t)), sd * (1 + e * np.sin(p * t)) + s * e * p * np.cos(p * t)
    spline = CubicSpline(spin.times, spin.omega, bc_type="not-a-knot")
    if t >= spin.times[-1]:
        return float(spline(spin.times[-1])), 0.0
    return float(spline(t)), float(spline(t, 1))


@pytest.mark.parametrize("name", SPINS)
def test_rates_equal_the_scenes_formulas(name):
    spin = SPINS[name]
    got = history(spin)
    expected = np.array([reference_rates(spin, t) for t in TIMES])
    # The same formulas in another order (Horner against SciPy's PPoly, products regrouped):
    # a few ulps of Omega_max and of its rate.
    scale = np.abs(expected).max(axis=0) + 1e-300
    assert np.all(np.abs(got[:, :2] - expected) <= 1e-13 * scale), name


@pytest.mark.parametrize("name", SPINS)
def test_rate_is_the_derivative_of_the_speed(name):
    spin = SPINS[name]
    h = 1e-4
    times = TIMES
    if isinstance(spin, TabulatedSpin):  # Omega' jumps at the table's end
        times = times[np.abs(times - spin.times[-1]) > 2 * h]
    plus, minus, mid = history(spin, times + h), history(spin, times - h), history(spin, times)
    difference = (plus[:, 0] - minus[:, 0]) / (2 * h)
    # Central differences err by h^2 Omega'''/6: Omega''' is at most ~(2 pi / T)^2 Omega' of the
    # ramps or p^3 eps Omega of the ripple, below 200 rad/s^4 here: 3e-7; round-off adds
    # 1e-16 Omega / h ~ 1e-11.  Allowed 1e-6 rad/s^2.
    np.testing.assert_allclose(mid[:, 1], difference, rtol=0, atol=1e-6)


@pytest.mark.parametrize("name", SPINS)
def test_angle_is_the_integral_of_the_speed(name):
    spin = SPINS[name]
    row, table = drive_row(scene(spin))
    omega = lambda t: k.drive_history(row, table, np.array([t]))[0, 0]  # noqa: E731
    breaks = [0.0, spin.T_s, getattr(spin, "T_stop", 0.0)] + (
        list(spin.times) if isinstance(spin, TabulatedSpin) else [])
    got = history(spin)[:, 2]
    for t, theta in zip(TIMES[::20], got[::20]):
        inside = sorted(b for b in breaks if 0.0 < b < t)
        expected, _ = quad(omega, 0.0, t, points=inside or None, limit=200, epsabs=1e-12,
                           epsrel=1e-12)
        # quad's own tolerance; the closed forms (and the series of the ripple's small-argument
        # quotients) are good to round-off of Omega t.
        assert theta == pytest.approx(expected, rel=1e-10, abs=1e-11), (name, t)


def test_base_load_is_the_inertial_acceleration_seen_from_the_spinning_frame():
    base = BaseAcceleration(ax=0.7, ay=-0.4, frequency=1.3)
    for spin in SPINS.values():
        got = history(spin, base=base)
        theta, c = got[:, 2], np.cos(1.3 * TIMES)
        a1 = (0.7 * np.cos(theta) - 0.4 * np.sin(theta)) * c
        a2 = (-0.7 * np.sin(theta) - 0.4 * np.cos(theta)) * c
        np.testing.assert_allclose(got[:, 3], a1, rtol=0, atol=1e-14)
        np.testing.assert_allclose(got[:, 4], a2, rtol=0, atol=1e-14)
    # Flapwise bending takes the axial component (along the spin axis) as its lateral load.
    flap = sb.Scene(BEAM, "cantilever", SPINS["ripple"], 8.0, bending="flapwise",
                    base=BaseAcceleration(ax=0.7, az=-9.81))
    got = drive_history(flap, TIMES)
    np.testing.assert_allclose(got[:, 4], -9.81, rtol=0, atol=1e-14)
    # A fixed base has no load, and its angle is not needed (MOVES unset).
    assert drive_row(scene(SPINS["slew"]))[0][k.MOVES] == 0.0
    np.testing.assert_array_equal(history(SPINS["slew"])[:, 3:], 0.0)


@pytest.mark.parametrize("name", SPINS)
def test_the_step_reads_the_same_drive(name):
    """drive_of_step (RK4's three times, with the spin-up's one-sine path) against drive_rates
    and base_load at each time."""
    spin = SPINS[name]
    row, table = drive_row(scene(spin, BaseAcceleration(ax=0.3, ay=0.2, frequency=0.9)))
    memo = np.full(15, np.nan)
    dt = 0.037
    for t in np.arange(0.0, 7.0, dt):
        k.drive_of_step(row, table, t, dt, memo)
        times = np.array([t, t + 0.5 * dt, t + dt])
        direct = k.drive_history(row, table, times)
        # The spin-up's fast path is off by a few ulps (tests/test_spin.py).
        np.testing.assert_allclose(memo[3:9].reshape(3, 2), direct[:, :2], rtol=0, atol=1e-14)
        np.testing.assert_allclose(memo[9:15].reshape(3, 2), direct[:, 3:], rtol=0, atol=1e-14)


def test_batch_rows_index_their_own_pieces():
    first = TabulatedSpin(TABLE_TIMES, TABLE_OMEGA)
    second = TabulatedSpin(TABLE_TIMES * 2.0, TABLE_OMEGA[::-1].copy())
    rows, table = drive_rows([scene(first), scene(SpinUp(6.0, 15.0)), scene(second)])
    assert table.shape == (2 * TABLE_TIMES.size, k.TABLE_WIDTH)
    assert rows[2, k.TABLE_START] == TABLE_TIMES.size
    for row, spin in ((rows[0], first), (rows[2], second)):
        got = k.drive_history(row, table, TIMES)
        expected = np.array([reference_rates(spin, t) for t in TIMES])
        np.testing.assert_allclose(got[:, :2], expected, rtol=0, atol=1e-12)


def test_spin_up_rows_are_the_scenes_rows():
    """A sweep's (omega_s, T_s) rows equal the rows of its scenes, slot for slot."""
    for spin in (SpinUp(6.0, 15.0), sb.ConstantSpin(3.0)):
        np.testing.assert_array_equal(spin_up_rows(spin.omega_s, spin.T_s),
                                      drive_row(scene(spin))[0])
    # A fixed base sets nothing else.
    assert np.count_nonzero(drive_row(scene(SpinUp(6.0, 15.0)))[0]) == 4


def test_steady_statistics_start_when_the_spin_is_steady():
    expected = {"constant": 0.0, "spin_up": 4.0, "slew": 2 * 1.5 + 0.8, "ripple": 2.0,
                "ripple_from_t0": 0.0, "ripple_at_ramp_frequency": 2.0,
                "tabulated": TABLE_TIMES[-1]}
    for name, spin in SPINS.items():
        assert drive_row(scene(spin))[0][k.T_STEADY] == expected[name], name


def test_the_scipy_baseline_refuses_what_it_does_not_solve():
    from sweepbeam.baseline import solve_scene

    for spin, base in ((SPINS["slew"], None), (SPINS["spin_up"], BaseAcceleration(ay=1.0))):
        with pytest.raises(ValueError, match="paper's scenes only"):
            solve_scene(scene(spin, base))


@pytest.mark.parametrize("name", sorted(SPINS))
def test_omega_history_is_drive_historys_omega(name):
    """simulate's omega variable comes from omega_history (Omega alone, a share of a warm
    call): the same numbers as drive_history's first column, to the bit."""
    row, table = drive_row(scene(SPINS[name], BaseAcceleration(ax=0.3, frequency=0.9)))
    np.testing.assert_array_equal(k.omega_history(row, table, TIMES),
                                  k.drive_history(row, table, TIMES)[:, 0])
