"""Scratch arrays of one integration, allocated once per batch so the step loop allocates nothing.

``f1`` is 3 mu1 long: the elastic axial forces, then the scratch of the axial condensation
(kernels/motion.condense_axial).  ``spin`` (9) holds the spin rates of the current RK4 step and
the half-step phase they were made with (kernels/spin.spin_rates_of_step).  The kernels loop
over the mode counts, not over array lengths.
"""
from collections import namedtuple

import numpy as np

from .accelerate import jit

Workspace = namedtuple(
    "Workspace",
    ["acc", "k1", "k2", "k3", "k4", "ytmp", "qn", "vn", "an", "jac", "res",
     "e", "hq", "f1", "f2", "r1", "r2", "spin"],
)


@jit
def make_workspace(model):
    n1 = model.m11.shape[0]
    n2 = model.m22.shape[0]
    n = n1 + n2
    nu = model.g.shape[0]
    return Workspace(
        np.empty(n), np.empty(2 * n), np.empty(2 * n), np.empty(2 * n), np.empty(2 * n),
        np.empty(2 * n), np.empty(n), np.empty(n), np.empty(n), np.empty((n, n)), np.empty(n),
        np.empty(nu), np.empty((nu, n2)), np.empty(3 * n1), np.empty(n2), np.empty(n1), np.empty(n2),
        np.full(9, np.nan),
    )
