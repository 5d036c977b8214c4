"""The lateral block of a condensed model's state derivative, linearized about a state at rest in
the spinning frame: the matrix A that the exponential integrator integrates exactly
(kernels/exponential.py)."""
import numpy as np

from .accelerate import jit
from .exponential import lateral_index
from .model import mode_counts
from .motion import condensed_state_derivative
from .workspace import workspace_views

# Central differences of a derivative that is a polynomial of degree three in the lateral state
# (the membrane force): the error is the cubic term's eps^2, some 1e-12 of the stiffness.
STEP = 1e-6


@jit
def lateral_jacobian(model, c_a, c_b, omega, q2, buffer, out):
    """out (m x m, m = 2 mu2) = d(q2', q2'')/d(q2, q2') at the lateral coordinates ``q2`` (per L)
    and q2' = 0, spin rate ``omega`` held constant, no base load; ``buffer`` a workspace buffer
    of ``model``."""
    ws = workspace_views(buffer, model)
    n1, n2, _ = mode_counts(model)
    n = 2 * (n1 + n2)
    m = 2 * n2
    up, down = np.zeros(n), np.zeros(n)
    rate_up, rate_down = np.empty(n), np.empty(n)
    for j in range(m):
        up[:] = 0.0
        for i in range(n2):
            up[n1 + i] = q2[i]
        down[:] = up
        up[lateral_index(n1, n2, j)] += STEP
        down[lateral_index(n1, n2, j)] -= STEP
        condensed_state_derivative(model, up, omega, 0.0, c_a, c_b, ws, rate_up)
        condensed_state_derivative(model, down, omega, 0.0, c_a, c_b, ws, rate_down)
        for i in range(m):
            k = lateral_index(n1, n2, i)
            out[i, j] = (rate_up[k] - rate_down[k]) / (2.0 * STEP)
