"""Scratch arrays of one integration, allocated once per batch so the step loop allocates nothing.

One field per use, grouped by the kernel that fills it; the kernels loop over the mode counts,
not over array lengths.  The fields are consecutive views of one buffer, so that a batch hands
its compiled loop one array to borrow, not one per field (each array crossing from Python costs
about a microsecond each way).
"""
from collections import namedtuple

import numpy as np

from .accelerate import jit
from .exponential import PROPAGATORS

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
        # (kernels/spin.spin_rates_of_step) and the base loads (kernels/drive.drive_of_step).
        "stage1", "stage2", "stage3", "stage4", "stage_state", "spin",
        # A state derivative taken outside an RK4 step: Newmark's starting acceleration, the
        # condensed slots settled at an output time.
        "rates",
        # Newmark (kernels/integrators.newmark_step): the accelerations, the step's start (q, q',
        # q''), the Newton system, and the condensed axial rows' inertia of the foreshortening
        # with the two stages of its solve (kernels/motion.axial_inertia_of_bending).
        "acc", "qn", "vn", "an", "jac", "res",
        "foreshortening_inertia", "inertia_p", "inertia_q1",
        # The exponential step (kernels/integrators.etd_step), on the lateral block (q2, q2') of
        # size m = 2 mu2: the scene's propagators (kernels/exponential.py: PROPAGATORS matrices
        # m x m, loaded once per scene) and the propagated state of the step's start.
        "propagator", "propagated",
    ],
)


def workspace_buffer(model):
    """The one array that a Workspace's fields are views of (:func:`workspace_views`).

    Allocated in Python and passed to a compiled loop, which borrows it (kernels/borrow.py):
    one array to hand over instead of one per field, so the call costs no more as fields grow.
    """
    return np.empty(_length.py_func(model.m11.shape[0], model.m22.shape[0], model.g.shape[0]))


@jit(inline="always")
def workspace_views(buffer, model):
    """The Workspace of ``model`` as consecutive views of ``buffer`` (:func:`workspace_buffer`);
    the spin memo starts unset (NaN)."""
    n1 = model.m11.shape[0]
    n2 = model.m22.shape[0]
    n = n1 + n2
    nu = model.g.shape[0]
    at = 0
    e, at = _view(buffer, at, nu)
    hq, at = _view(buffer, at, nu * n2)
    f1, at = _view(buffer, at, n1)
    f2, at = _view(buffer, at, n2)
    r1, at = _view(buffer, at, n1)
    r2, at = _view(buffer, at, n2)
    compliance, at = _view(buffer, at, n1)
    axial_p, at = _view(buffer, at, n1)
    axial_rate, at = _view(buffer, at, n1)
    axial_correction, at = _view(buffer, at, n1)
    first_pass_acc, at = _view(buffer, at, n2)
    stage1, at = _view(buffer, at, 2 * n)
    stage2, at = _view(buffer, at, 2 * n)
    stage3, at = _view(buffer, at, 2 * n)
    stage4, at = _view(buffer, at, 2 * n)
    stage_state, at = _view(buffer, at, 2 * n)
    spin, at = _view(buffer, at, 15)
    rates, at = _view(buffer, at, 2 * n)
    acc, at = _view(buffer, at, n)
    qn, at = _view(buffer, at, n)
    vn, at = _view(buffer, at, n)
    an, at = _view(buffer, at, n)
    jac, at = _view(buffer, at, n * n)
    res, at = _view(buffer, at, n)
    foreshortening_inertia, at = _view(buffer, at, n1)
    inertia_p, at = _view(buffer, at, n1)
    inertia_q1, at = _view(buffer, at, n1)
    m = 2 * n2
    propagator, at = _view(buffer, at, PROPAGATORS * m * m)
    propagated, at = _view(buffer, at, m)
    spin[0] = np.nan
    return Workspace(e, hq.reshape((nu, n2)), f1, f2, r1, r2, compliance, axial_p, axial_rate,
                     axial_correction, first_pass_acc, stage1, stage2, stage3, stage4,
                     stage_state, spin, rates, acc, qn, vn, an, jac.reshape((n, n)), res,
                     foreshortening_inertia, inertia_p, inertia_q1,
                     propagator.reshape((PROPAGATORS, m, m)), propagated)


@jit(inline="always")
def _length(n1, n2, nu):
    """The length of a workspace buffer: the sum of workspace_views' field lengths."""
    n = n1 + n2
    return (nu * (1 + n2) + 9 * n1 + 3 * n2 + 17 * n + 15 + n * n
            + (PROPAGATORS * 4 * n2 + 2) * n2)


@jit(inline="always")
def _view(buffer, at, length):
    return buffer[at:at + length], at + length


@jit
def make_workspace(model):
    """A Workspace with a buffer of its own (for callers that do not borrow it)."""
    return workspace_views(np.empty(_length(model.m11.shape[0], model.m22.shape[0],
                                            model.g.shape[0])), model)
