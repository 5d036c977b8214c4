"""A scene's drive (its spin history and base translation) packed for the kernels.

The layout of a row and of the table of spline pieces is kernels/drive.py's.  ``drive_row``
packs one Scene, ``drive_rows`` a batch of them (their tables stacked into one), and
``spin_up_rows`` the spin-up and constant spins that a sweep grid over (omega_s, T_s) makes,
without building scenes.
"""
import numpy as np
from scipy.interpolate import CubicSpline

from .kernels import drive as k
from .scenes import ConstantSpin, Ripple, Slew, SpinUp, TabulatedSpin

KIND_CODES = {"constant": k.CONSTANT, "spin_up": k.SPIN_UP, "slew": k.SLEW, "ripple": k.RIPPLE,
              "tabulated": k.TABULATED}
EMPTY_TABLE = np.zeros((0, k.TABLE_WIDTH))


def spin_up_rows(omega_s, t_s):
    """Rows of the spin-ups (eq. 42) to ``omega_s`` over ``t_s`` (arrays; t_s = 0 is a constant
    spin): what the kernels took as (omega_s, t_s) before drives, slot for slot, so that a
    grid's scenes keep their arithmetic (T_s also starts the steady statistics, as it did)."""
    omega_s, t_s = np.broadcast_arrays(np.asarray(omega_s, float), np.asarray(t_s, float))
    rows = np.zeros(omega_s.shape + (k.WIDTH,))
    rows[..., k.KIND] = np.where(t_s > 0.0, k.SPIN_UP, k.CONSTANT)
    rows[..., k.OMEGA_S] = omega_s
    rows[..., k.T_S] = t_s
    rows[..., k.T_STEADY] = t_s
    return rows


def steady_time(spin):
    """The time from which the spin is steady: the probe's steady statistics start there (the
    spin-up's and ripple's T_s, the slew's stop, the table's end)."""
    if isinstance(spin, Slew):
        return spin.T_stop
    return float(spin.T_s)


def drive_row(scene, table_start=0):
    """(row, pieces): the drive row of ``scene`` and its block of spline pieces (no rows unless
    the spin is tabulated), the row indexing them from ``table_start`` in the batch's table."""
    spin = scene.spin
    row = np.zeros(k.WIDTH)
    row[k.KIND] = KIND_CODES[spin.kind]
    row[k.OMEGA_S] = spin.omega_s
    row[k.T_S] = spin.T_s
    row[k.T_STEADY] = steady_time(spin)
    pieces = EMPTY_TABLE
    if isinstance(spin, Slew):
        row[k.T_COAST] = spin.T_coast
    elif isinstance(spin, Ripple):
        row[k.RIPPLE_AMPLITUDE] = spin.amplitude
        row[k.RIPPLE_FREQUENCY] = spin.frequency
    elif isinstance(spin, TabulatedSpin):
        pieces = spline_pieces(spin.times, spin.omega)
        row[k.TABLE_START] = table_start
        row[k.TABLE_LENGTH] = pieces.shape[0]
    elif not isinstance(spin, (SpinUp, ConstantSpin)):
        raise ValueError(f"no drive for spin {spin!r}")
    base = scene.base
    if base is not None and not base.is_rest:
        length = scene.beam.L
        row[k.BASE_X] = base.ax / length
        row[k.BASE_Y] = base.ay / length
        row[k.BASE_Z] = base.az / length
        row[k.BASE_FREQUENCY] = base.frequency
        row[k.MOVES] = 1.0
    row[k.LATERAL] = k.LATERAL_FLAPWISE if scene.bending == "flapwise" else k.LATERAL_CHORDWISE
    return row, pieces


def drive_rows(scenes):
    """(rows, table) of a batch of scenes: a (scenes x WIDTH) array and their stacked pieces."""
    rows, blocks, at = [], [], 0
    for scene in scenes:
        row, pieces = drive_row(scene, at)
        rows.append(row)
        blocks.append(pieces)
        at += pieces.shape[0]
    return np.array(rows).reshape(-1, k.WIDTH), np.ascontiguousarray(
        np.concatenate([EMPTY_TABLE] + blocks))


def spline_pieces(times, omega):
    """The table rows of a tabulated spin: the not-a-knot cubic spline through (times, omega),
    piece by piece, with its antiderivative from 0 for the angle, and a last piece from the
    table's end on: omega held at its last value and the angle growing linearly."""
    spline = CubicSpline(times, omega, bc_type="not-a-knot")
    angle = spline.antiderivative()
    n = times.size - 1
    pieces = np.zeros((n + 1, k.TABLE_WIDTH))
    pieces[:n, k.PIECE_START] = times[:-1]
    pieces[:n, k.PIECE_OMEGA:k.PIECE_OMEGA + 4] = spline.c.T
    pieces[:n, k.PIECE_ANGLE:k.PIECE_ANGLE + 5] = angle.c.T
    end = times[-1]
    pieces[n, k.PIECE_START] = end
    pieces[n, k.PIECE_OMEGA + 3] = spline(end)
    pieces[n, k.PIECE_ANGLE + 3] = spline(end)
    pieces[n, k.PIECE_ANGLE + 4] = angle(end)
    return pieces


def drive_history(scene, times):
    """(omega, omega_dot, theta, a1, a_lateral) of ``scene`` at ``times`` as the kernels see them
    (a (len, 5) array; the base accelerations in m/s^2, in the spinning frame)."""
    row, pieces = drive_row(scene)
    out = k.drive_history(row, pieces, np.ascontiguousarray(times, dtype=np.float64))
    out[:, 3:] *= scene.beam.L
    return out


def drive_attrs(scene):
    """The drive's parameters for a Dataset's attrs: the spin's kind and parameters, and the
    base acceleration."""
    spin = scene.spin
    attrs = dict(spin=spin.kind, omega_s=float(spin.omega_s), T_s=float(spin.T_s),
                 t_steady=steady_time(spin))
    if isinstance(spin, Slew):
        attrs.update(T_coast=spin.T_coast)
    elif isinstance(spin, Ripple):
        attrs.update(ripple_amplitude=spin.amplitude, ripple_frequency=spin.frequency)
    elif isinstance(spin, TabulatedSpin):
        attrs.update(spin_table_times=spin.times, spin_table_omega=spin.omega)
    base = scene.base
    if base is not None and not base.is_rest:
        attrs.update(base_acceleration=np.array([base.ax, base.ay, base.az]),
                     base_frequency=base.frequency)
    return attrs


def drive_frequency(scene):
    """The highest angular frequency (rad/s) of the loads the scene's drive puts on the beam,
    which a step must resolve: a ripple's centrifugal load beats at twice its frequency, the
    base's acceleration at its own, and a table's cubic pieces are taken as half a period of
    their fastest content (pi over the shortest piece); 0 for the smooth spins (a spin-up's
    and a slew's frequency is their ramp's, which the bending's frequencies exceed)."""
    frequency = 0.0
    spin = scene.spin
    if isinstance(spin, Ripple) and spin.amplitude > 0:
        frequency = 2.0 * spin.frequency
    elif isinstance(spin, TabulatedSpin) and spin.times.size > 1:
        frequency = np.pi / float(np.diff(spin.times).min())
    base = scene.base
    if base is not None and not base.is_rest:
        frequency = max(frequency, base.frequency)
    return float(frequency)
