"""Full state histories of one scene (energy checks, linearisation, baselines)."""
import numpy as np

from .accelerate import jit
from .integrators import scheme
from .workspace import make_workspace


def integrate_trajectory(model, method, c_axial, c_bending, omega_s, t_s, dt, n_steps, stride, y0):
    """States y = (q/L, q'/L) every ``stride`` steps from t = 0; rows after a failed step are NaN."""
    return _trajectory(*scheme(method, model), model, float(c_axial), float(c_bending),
                       float(omega_s), float(t_s), float(dt), int(n_steps), int(stride),
                       np.ascontiguousarray(y0, dtype=np.float64))


@jit
def _trajectory(begin, advance, settle, model, c_axial, c_bending, omega_s, t_s, dt, n_steps,
                stride, y0):
    n_out = n_steps // stride + 1
    states = np.full((n_out, y0.shape[0]), np.nan)
    y = y0.copy()
    ws = make_workspace(model)
    begin(model, y, 0.0, omega_s, t_s, c_axial, c_bending, ws)
    settle(model, y, 0.0, omega_s, t_s, c_axial, c_bending, ws)
    states[0] = y
    for step in range(n_steps):
        if not advance(model, y, step * dt, dt, omega_s, t_s, c_axial, c_bending, ws):
            break
        if (step + 1) % stride == 0:
            settle(model, y, (step + 1) * dt, omega_s, t_s, c_axial, c_bending, ws)
            states[(step + 1) // stride] = y
    return states
