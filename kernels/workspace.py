"""Scratch arrays of one integration, allocated once per batch so the step loop allocates nothing.

One field per use, grouped by the kernel that fills it; the kernels loop over the mode counts,
not over array lengths.
"""
from collections import namedtuple

import numpy as np

from .accelerate import jit

Workspace = namedtuple(
    "Workspace",
    [
        # One evaluation of the equations of motion (kernels/elastic.py, kernels/motion.py):
        # strain coordinates, their slope h q2, elastic forces and right-hand sides.
        "e", "hq", "f1", "f2", "r1", "r2",
        # The axial condensation (kernels/motion.condense_axial), in the axial eigen-coordinates:
        # the compliances 1/a_i, the condensed p, its rate, the foreshortening's correction of p,
        # and the lateral accelerations of its first pass (q1' = 0).
        "compliance", "axial_p", "axial_rate", "axial_correction", "first_pass_acc",
        # RK4 (kernels/integrators.rk4_step): the four stage derivatives, the state of the next
        # stage, and the spin rates of the step with the half-step phase they were made with
        # (kernels/spin.spin_rates_of_step).
        "stage1", "stage2", "stage3", "stage4", "stage_state", "spin",
        # A state derivative taken outside an RK4 step: Newmark's starting acceleration, the
        # condensed slots settled at an output time.
        "rates",
        # Newmark (kernels/integrators.newmark_step): the accelerations, the step's start (q, q',
        # q''), the Newton system, and the condensed axial rows' inertia of the foreshortening
        # with the two stages of its solve (kernels/motion.axial_inertia_of_bending).
        "acc", "qn", "vn", "an", "jac", "res",
        "foreshortening_inertia", "inertia_p", "inertia_q1",
    ],
)


@jit
def make_workspace(model):
    n1 = model.m11.shape[0]
    n2 = model.m22.shape[0]
    n = n1 + n2
    nu = model.g.shape[0]
    return Workspace(
        np.empty(nu), np.empty((nu, n2)), np.empty(n1), np.empty(n2), np.empty(n1), np.empty(n2),
        np.empty(n1), np.empty(n1), np.empty(n1), np.empty(n1), np.empty(n2),
        np.empty(2 * n), np.empty(2 * n), np.empty(2 * n), np.empty(2 * n), np.empty(2 * n),
        np.full(9, np.nan),
        np.empty(2 * n),
        np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty((n, n)), np.empty(n),
        np.empty(n1), np.empty(n1), np.empty(n1),
    )
