"""Full state histories of one scene (energy checks, linearisation, baselines)."""
import numpy as np

from .accelerate import jit
from .borrow import borrowed
from .drive import TABLE_WIDTH
from .integrators import (NEWMARK_CONDENSED, NEWMARK_SCHEME, RK4_CONDENSED, RK4_SCHEME,
                          condensed_settle, newmark_advance, newmark_begin,
                          newmark_condensed_begin, rk4_advance, rk4_condensed_advance, scheme,
                          skip)
from .workspace import make_workspace


def integrate_trajectory(model, method, c_axial, c_bending, drive, table, dt, n_steps, stride,
                         y0):
    """States y = (q/L, q'/L) every ``stride`` steps from t = 0; rows after a failed step are NaN.
    ``drive`` is the scene's row and ``table`` its spline pieces (kernels/drive.py)."""
    loop = _DRIVERS[scheme(method, model)]
    scene = (float(c_axial), float(c_bending), np.ascontiguousarray(drive, dtype=np.float64),
             np.ascontiguousarray(table, dtype=np.float64).reshape(-1, TABLE_WIDTH), float(dt))
    run = (int(n_steps), int(stride), np.ascontiguousarray(y0, dtype=np.float64))
    return loop(model, scene, run)


@jit(inline="always")
def _trajectory(begin, advance, settle, model, scene, run):
    model = borrowed(model)  # owned by the caller for the whole call (kernels/borrow.py)
    c_axial, c_bending, drive, table, dt = scene
    n_steps, stride, y0 = run
    n_out = n_steps // stride + 1
    states = np.full((n_out, y0.shape[0]), np.nan)
    y = y0.copy()
    ws = make_workspace(model)
    begin(model, y, 0.0, drive, table, c_axial, c_bending, ws)
    settle(model, y, 0.0, drive, table, c_axial, c_bending, ws)
    states[0] = y
    for step in range(n_steps):
        if not advance(model, y, step * dt, dt, drive, table, c_axial, c_bending, ws):
            break
        if (step + 1) % stride == 0:
            settle(model, y, (step + 1) * dt, drive, table, c_axial, c_bending, ws)
            states[(step + 1) // stride] = y
    return states


# One compiled loop per scheme, its functions fixed as constants (see kernels/batch.py).
@jit
def _rk4_trajectory(model, scene, run):
    return _trajectory(skip, rk4_advance, skip, model, scene, run)


@jit
def _rk4_condensed_trajectory(model, scene, run):
    return _trajectory(skip, rk4_condensed_advance, condensed_settle, model, scene, run)


@jit
def _newmark_trajectory(model, scene, run):
    return _trajectory(newmark_begin, newmark_advance, skip, model, scene, run)


@jit
def _newmark_condensed_trajectory(model, scene, run):
    return _trajectory(newmark_condensed_begin, newmark_advance, skip, model, scene, run)


_DRIVERS = {RK4_SCHEME: _rk4_trajectory, RK4_CONDENSED: _rk4_condensed_trajectory,
            NEWMARK_SCHEME: _newmark_trajectory, NEWMARK_CONDENSED: _newmark_condensed_trajectory}
