"""Gauss quadrature of the quadratic strain tensors (A122 and its relatives)."""
import numpy as np

from .accelerate import jit


@jit
def a122(psi, dphi, weights):
    """T[k, j, m] = sum_g w_g psi[g, k] dphi[g, j] dphi[g, m]: the quadratic part of the strain.

    With ``psi`` the strain functions and ``dphi`` the slopes of the bending modes at the Gauss
    points this is A122 (eq. 34, per unit EA), symmetric in (j, m); only j <= m is summed and the
    other half mirrored.  The loop order keeps the innermost index contiguous in both inputs.
    """
    n_points, n_strain = psi.shape
    n_modes = dphi.shape[1]
    out = np.zeros((n_strain, n_modes, n_modes))
    for g in range(n_points):
        for k in range(n_strain):
            wk = weights[g] * psi[g, k]
            for j in range(n_modes):
                wkj = wk * dphi[g, j]
                for m in range(j, n_modes):
                    out[k, j, m] += wkj * dphi[g, m]
    for k in range(n_strain):
        for j in range(n_modes):
            for m in range(j):
                out[k, j, m] = out[k, m, j]
    return out
