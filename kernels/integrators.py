"""One fixed step of the three integrators, on the first-order state y = (q, q').

- Classical RK4: four state derivatives per step; stable for dt * omega_max < 2 sqrt(2) on
  undamped modes (2.785 on the negative real axis).
- Newmark average acceleration (gamma = 1/2, beta = 1/4): unconditionally stable for linear
  systems, second order; the nonlinear elastic forces are handled by Newton iterations on the
  end-of-step coordinates with the analytic tangent stiffness.
"""
from .accelerate import jit
from .elastic import tangent_stiffness
from .linalg import solve_in_place
from .model import is_condensed, mode_counts
from .motion import (axial_inertia_of_bending, condensed_state_derivative, damping_tangent,
                     generalized_forces, state_derivative)
from .drive import base_load, drive_of_step, drive_rates
from .exponential import etd_step
from .stages import rk4_stages

NEWTON_MAX_ITERATIONS = 30
# The Newton correction is accepted at a relative size near round-off of the coordinates; the
# absolute floor keeps a scene at rest (q = 0) from iterating on noise.
NEWTON_RTOL = 1e-11
NEWTON_ATOL = 1e-16


RK4 = 0
NEWMARK = 1
ETDRK4 = 2


@jit(inline="always")
def dynamic_state_derivative(model, y, omega, omega_dot, c_a, c_b, ws, dy, base1, base2):
    """state_derivative with its forces in the Workspace ``ws``, called as
    condensed_state_derivative is."""
    state_derivative(model, y, omega, omega_dot, c_a, c_b, ws.e, ws.hq, ws.f1, ws.f2, ws.r1,
                     ws.r2, dy, base1, base2)


# The state derivatives compiled once as functions of their own, for the steps of generic models
# and for the condensed models' settle in every loop.  Inlined, the whole motion
# was compiled again at each site (Numba copies and re-types an inlined function at each of its
# call sites): a generic loop's start and its step held it twice, in two compiled functions,
# and the first default simulate call of example 1 compiled for 31-48 s of CPU, 22-26 s with
# the derivative called (Numba 0.68.1, a loaded 2-core machine).  Called, each evaluation
# passes the model and the workspace (a few hundred words), a small share of a generic step; the
# steps of models compiled for their mode counts keep the motion inlined.
called_dynamic_state_derivative = jit(dynamic_state_derivative.py_func)
called_condensed_state_derivative = jit(condensed_state_derivative.py_func)


@jit(inline="always")
def rk4_step(derivative, model, y, t, dt, drive, table, c_a, c_b, ws):
    """One RK4 step; ``derivative`` is dynamic_state_derivative or condensed_state_derivative;
    ``drive`` the scene's row and ``table`` the batch's spline pieces (kernels/drive.py)."""
    drive_of_step(drive, table, t, dt, ws.spin)
    rk4_stages(derivative, model, y, dt, c_a, c_b, ws)


@jit(inline="always")
def newmark_acceleration(derivative, model, y, t, drive, table, c_a, c_b, ws):
    """The acceleration that the equations of motion give at (t, y): Newmark's starting value."""
    w, wd = drive_rates(drive, table, t)
    b1, b2 = base_load(drive, table, t)
    derivative(model, y, w, wd, c_a, c_b, ws, ws.rates, b1, b2)
    n1, n2, _ = mode_counts(model)
    n = n1 + n2
    for i in range(n):
        ws.acc[i] = ws.rates[n + i]


@jit(inline="always")
def newmark_rates(model, y, qn, vn, an, dt, c_mass, condensed, acc):
    """Velocities (into y) and accelerations of the end-of-step coordinates y[:n] by Newmark's
    average-acceleration rule; condensed axial coordinates have no acceleration."""
    n1, n2, _ = mode_counts(model)
    n = n1 + n2
    for i in range(n):
        y[n + i] = 2.0 / dt * (y[i] - qn[i]) - vn[i]
        acc[i] = c_mass * (y[i] - qn[i] - dt * vn[i]) - an[i]
    if condensed:
        for i in range(n1):
            acc[i] = 0.0


@jit(inline="always")
def newmark_step(model, y, t, dt, drive, table, c_a, c_b, ws):
    """Advance (y, ws.acc) by dt; False if Newton fails to converge or the tangent is singular."""
    acc, qn, vn, an, jac, res = ws.acc, ws.qn, ws.vn, ws.an, ws.jac, ws.res
    e, hq, f1, f2, r1, r2 = ws.e, ws.hq, ws.f1, ws.f2, ws.r1, ws.r2
    m11, m22, m12 = model.m11, model.m22, model.m12
    n1, n2, _ = mode_counts(model)
    n = n1 + n2
    # Condensed axial modes (kernels/motion.py) have no axial degrees of freedom: the axial rows
    # of the Newton system become the axial equation without m11 q1'' and with the inertia of
    # the foreshortening as a load, and q1' follows from the trapezoidal rule like every other
    # velocity.  The factor is exactly 1.0 otherwise, leaving the arithmetic
    # unchanged.
    condensed = is_condensed(model)
    axial_inertia = 0.0 if condensed else 1.0
    w, wd = drive_rates(drive, table, t + dt)
    b1, b2 = base_load(drive, table, t + dt)
    c_mass = 4.0 / (dt * dt)
    c_gyro = wd + 4.0 * w / dt
    for i in range(n):
        qn[i] = y[i]
        vn[i] = y[n + i]
        an[i] = acc[i]
        y[i] = qn[i] + dt * vn[i] + 0.5 * dt * dt * an[i]
    q1 = y[:n1]
    q2 = y[n1:n]
    v1 = y[n:n + n1]
    v2 = y[n + n1:]
    inertia = ws.foreshortening_inertia
    for _ in range(NEWTON_MAX_ITERATIONS):
        newmark_rates(model, y, qn, vn, an, dt, c_mass, condensed, acc)
        generalized_forces(model, q1, q2, v1, v2, w, wd, c_a, c_b, e, hq, f1, f2, r1, r2, b1,
                           b2)
        tangent_stiffness(model, w, c_a, c_b, e, hq, jac)
        damping_tangent(model, c_b, 2.0 / dt, jac, n1)
        if condensed:
            # The axial inertia of the foreshortening (kernels/motion.condense_axial), with q2'
            # and q2'' of the step's start.  Taken at the iterate's, it feeds q2'' = c_mass (...)
            # back through q1 and the trapezoidal q1' into the lateral rows, and steps below
            # about 1 ms go unstable; the lag is first order in dt on a term that is itself
            # (omega_bending / omega_axial)^2 of the axial response.
            axial_inertia_of_bending(model, vn[n1:], an[n1:], c_a, w * w, hq, inertia,
                                     ws.inertia_p, ws.inertia_q1)
        for i in range(n1):
            s = -r1[i]
            for j in range(n1):
                s += m11[i, j] * acc[j]
                jac[i, j] += (axial_inertia * c_mass - w * w) * m11[i, j]
            for j in range(n - n1):
                jac[i, n1 + j] -= c_gyro * m12[i, j]
            res[i] = -s
            if condensed:
                res[i] += inertia[i]
        for i in range(n - n1):
            s = -r2[i]
            for j in range(n - n1):
                s += m22[i, j] * acc[n1 + j]
                jac[n1 + i, n1 + j] += (c_mass - w * w) * m22[i, j]
            for j in range(n1):
                jac[n1 + i, j] += c_gyro * m12[j, i]
            res[n1 + i] = -s
        if not solve_in_place(jac, res):
            return False
        step = 0.0
        size = 0.0
        for i in range(n):
            y[i] += res[i]
            step = max(step, abs(res[i]))
            size = max(size, abs(y[i]))
        if not step <= NEWTON_RTOL * size + NEWTON_ATOL:
            continue
        newmark_rates(model, y, qn, vn, an, dt, c_mass, condensed, acc)
        return True
    return False


# The integration schemes.  Each driver loop (kernels/batch.py, kernels/trajectory.py) is
# compiled once per scheme with the scheme's three functions fixed, and the scheme is picked in
# Python (:func:`scheme`): a run-time branch between schemes inside the step loop made every
# step several times slower (a branch's arrays escape into calls that the other branch never
# makes, and their reference counting can no longer be pruned; docs/speed.md has the figures).
#   begin(model, y, t, ...)        prepares the integrator's own state at t = 0
#   advance(model, y, t, dt, ...)  one step; False when the step could not be taken
#   settle(model, y, t, ...)       makes y readable at t (the algebraic slots of condensed models;
#                                  the trajectory driver settles each stored state, the batch
#                                  driver only t = 0, as begin)


@jit(inline="always")
def skip(model, y, t, drive, table, c_a, c_b, ws):
    """Nothing to prepare or settle."""


# A generic model's steps call the derivative (above); the *_inlined steps inline it, for the
# loops of models compiled for their mode counts, where the call would be a large share of a step
# (kernels/batch.py).  condensed_settle calls it in every loop.
@jit(inline="always")
def rk4_advance(model, y, t, dt, drive, table, c_a, c_b, ws):
    rk4_step(called_dynamic_state_derivative, model, y, t, dt, drive, table, c_a, c_b, ws)
    return True


@jit(inline="always")
def rk4_advance_inlined(model, y, t, dt, drive, table, c_a, c_b, ws):
    rk4_step(dynamic_state_derivative, model, y, t, dt, drive, table, c_a, c_b, ws)
    return True


@jit(inline="always")
def rk4_condensed_advance(model, y, t, dt, drive, table, c_a, c_b, ws):
    rk4_step(called_condensed_state_derivative, model, y, t, dt, drive, table, c_a, c_b, ws)
    return True


@jit(inline="always")
def rk4_condensed_advance_inlined(model, y, t, dt, drive, table, c_a, c_b, ws):
    rk4_step(condensed_state_derivative, model, y, t, dt, drive, table, c_a, c_b, ws)
    return True


@jit(inline="always")
def etd_condensed_advance(model, y, t, dt, drive, table, c_a, c_b, ws):
    etd_step(called_condensed_state_derivative, model, y, t, dt, drive, table, c_a, c_b, ws)
    return True


@jit(inline="always")
def etd_condensed_advance_inlined(model, y, t, dt, drive, table, c_a, c_b, ws):
    etd_step(condensed_state_derivative, model, y, t, dt, drive, table, c_a, c_b, ws)
    return True


@jit(inline="always")
def condensed_settle(model, y, t, drive, table, c_a, c_b, ws):
    """RK4 fills the condensed q1, q1' exactly only where it evaluates the state derivative (a
    step's start); after a step they hold an RK4 update of q1 by q1', accurate to the step's
    order.  Newmark's Newton solve satisfies the static axial equation itself."""
    w, wd = drive_rates(drive, table, t)
    b1, b2 = base_load(drive, table, t)
    called_condensed_state_derivative(model, y, w, wd, c_a, c_b, ws, ws.rates, b1, b2)


# Newmark's starts stay called functions with the derivative inlined: inlined into the driver
# and calling the derivative, the condensed one read an unset starting acceleration (a 1 ms run
# of example 1 diverged at its first step in two of three fresh processes; not understood).
@jit
def newmark_begin(model, y, t, drive, table, c_a, c_b, ws):
    newmark_acceleration(dynamic_state_derivative, model, y, t, drive, table, c_a, c_b, ws)


@jit
def newmark_condensed_begin(model, y, t, drive, table, c_a, c_b, ws):
    newmark_acceleration(condensed_state_derivative, model, y, t, drive, table, c_a, c_b, ws)


@jit
def newmark_advance(model, y, t, dt, drive, table, c_a, c_b, ws):
    return newmark_step(model, y, t, dt, drive, table, c_a, c_b, ws)


# Newmark's step inlined into the batch loops of models compiled for their mode counts
# (kernels/model.py).  Called, a step receives the whole model and workspace as some 300 words
# on the stack every step (seen in the loop's assembly), a large share of a specialized step.
# Inlined into the loop of a generic model, it makes the loop's compilation several times
# dearer in memory and time for a small share of a step that costs several times more, so
# generic loops call (docs/speed.md, "The step inlined into the batch loop", has the figures).
newmark_advance_inlined = jit(inline="always")(newmark_advance.py_func)


RK4_SCHEME, RK4_CONDENSED, NEWMARK_SCHEME, NEWMARK_CONDENSED, ETD_CONDENSED = range(5)


def scheme(method, model):
    """Which scheme integrator ``method`` (RK4, NEWMARK or ETDRK4) runs for ``model``."""
    condensed = is_condensed(model)
    if int(method) == ETDRK4:
        if not condensed:
            raise ValueError("the exponential RK4 integrator needs a model with condensed axial "
                             "modes (axial='condensed')")
        return ETD_CONDENSED
    return (RK4_CONDENSED if condensed else RK4_SCHEME) if int(method) == RK4 else (
        NEWMARK_CONDENSED if condensed else NEWMARK_SCHEME)
