"""Equations of motion in the spinning frame (MODEL.md, corrected eqs. 27-28).

    m11 q1'' = omega^2 S1 + 2 omega m12 q2' + omegadot m12 q2 + omega^2 m11 q1 - f1
    m22 q2'' = -omegadot S2 - 2 omega m21 q1' - omegadot m21 q1 + omega^2 m22 q2 - f2

:func:`generalized_forces` returns the right-hand sides (everything but the mass times the
acceleration); RK4 multiplies by the inverse mass blocks, Newmark uses them in its residual.

A model with condensed axial modes (``model.static_axial_modes`` not empty) drops the axial
inertia: q1 follows (q2, q2', omega) through the axial equation without m11 q1'', and the axial
velocity q1' is the time derivative of that static solution (it carries the Coriolis coupling
2 omega m21 q1').  The neglected axial inertia is of relative size
(omega_excitation / omega_axial)^2.  The q1, q1' slots of the state then hold algebraic values:
condensed_state_derivative overwrites them with the condensed q1 and q1', and q1' has zero
derivative.
"""
from .accelerate import jit
from .elastic import strain_and_forces


@jit(inline="always")
def generalized_forces(model, q1, q2, v1, v2, omega, omega_dot, c_a, c_b, e, hq, f1, f2, r1, r2):
    m11, m22, m12, s1, s2 = model.m11, model.m22, model.m12, model.s1, model.s2
    strain_and_forces(model, q1, q2, omega, c_a, c_b, e, hq, f1, f2)
    n1 = q1.shape[0]
    n2 = q2.shape[0]
    w2 = omega * omega
    for i in range(n1):
        s = w2 * s1[i] - f1[i]
        for j in range(n1):
            s += w2 * m11[i, j] * q1[j]
        for j in range(n2):
            s += m12[i, j] * (2.0 * omega * v2[j] + omega_dot * q2[j])
        r1[i] = s
    for i in range(n2):
        s = -omega_dot * s2[i] - f2[i]
        for j in range(n2):
            s += w2 * m22[i, j] * q2[j]
        for j in range(n1):
            s -= m12[j, i] * (2.0 * omega * v1[j] + omega_dot * q1[j])
        r2[i] = s


@jit(inline="always")
def condense_axial(model, q2, v2, omega, omega_dot, c_a, e, hq, r1, r2, z, q1, v1, a2):
    """Solve the axial equation without inertia for q1 and q1', and correct the lateral forces.

    On entry e, hq, r1, r2 are those of q1 = 0 and q1' = 0, so r1 = F, the axial load of
    (q2, q2', omega); the static axial equation is A q1 = F with A = c_a K - omega^2 m11 and
    K = k1 + g^T g.  With K phi_i = lambda_i m11 phi_i (phi_i m11-orthonormal, formed once),
    A^-1 = sum_i phi_i phi_i^T / (c_a lambda_i - omega^2): no factorization during a run.
    The lateral forces are linear in q1 and q1' at fixed q2 (through e, omega_dot m21 q1 and the
    Coriolis force 2 omega m21 q1'), so r2 is corrected, not recomputed.

    q1' is the time derivative of the static solution, A q1' = dF/dt - dA/dt q1:
        A q1' = 2 omega omega_dot (s1 + m11 q1) + m12 (3 omega_dot q2' + 2 omega q2'')
                - c_a g^T h(q2, q2')
    (the omega_ddot m12 q2 term is left out: omega_ddot is not at hand and that term is some
    1e-3 of the others).  q2'' itself depends on q1' through the Coriolis force, but only by the
    factor 4 omega^2 / omega_axial^2 (~1e-4): q2'' at q1' = 0 is used, a first fixed-point pass
    (q1' is then off by that factor, and the lateral acceleration by its square).
    Dropping q1' altogether would remove the gyroscopic coupling that shapes the residual
    vibration after a spin-up (8e-3 m against 1e-4 m on the paper's cantilever).

    On exit q1, q1' are filled, e and r2 are those of (q1, q2, q1', q2'), r1 = 0 (no axial
    acceleration).  ``z`` (mu1) and ``a2`` (mu2) are scratch.
    """
    phi, lam, g, m11, m12 = (model.static_axial_modes, model.static_axial_stiffness, model.g,
                             model.m11, model.m12)
    minv22, s1 = model.minv22, model.s1
    n1 = q1.shape[0]
    n2 = q2.shape[0]
    nu = g.shape[0]
    w2 = omega * omega
    static_axial_solve(phi, lam, c_a, w2, r1, z, q1)
    for k in range(nu):
        gq = 0.0
        for j in range(n1):
            gq += g[k, j] * q1[j]
        e[k] += gq
        for i in range(n2):
            r2[i] -= c_a * gq * hq[k, i]
    for i in range(n2):
        s = 0.0
        for j in range(n1):
            s += m12[j, i] * q1[j]
        r2[i] -= omega_dot * s
    for i in range(n2):
        s = 0.0
        for j in range(n2):
            s += minv22[i, j] * r2[j]
        a2[i] = s
    for i in range(n1):
        s = 2.0 * omega * omega_dot * s1[i]
        for j in range(n1):
            s += 2.0 * omega * omega_dot * m11[i, j] * q1[j]
        for j in range(n2):
            s += m12[i, j] * (3.0 * omega_dot * v2[j] + 2.0 * omega * a2[j])
        r1[i] = s
    for k in range(nu):
        rate = 0.0
        for j in range(n2):
            rate += hq[k, j] * v2[j]
        for i in range(n1):
            r1[i] -= c_a * g[k, i] * rate
    static_axial_solve(phi, lam, c_a, w2, r1, z, v1)
    for i in range(n2):
        s = 0.0
        for j in range(n1):
            s += m12[j, i] * v1[j]
        r2[i] -= 2.0 * omega * s
    for i in range(n1):
        r1[i] = 0.0


@jit(inline="always")
def static_axial_solve(phi, lam, c_a, w2, rhs, z, x):
    """x = (c_a K - w2 m11)^-1 rhs in the m11-orthonormal eigenvectors phi of K; z is scratch."""
    n1 = x.shape[0]
    for i in range(n1):
        s = 0.0
        for j in range(n1):
            s += phi[j, i] * rhs[j]
        z[i] = s / (c_a * lam[i] - w2)
    for i in range(n1):
        s = 0.0
        for j in range(n1):
            s += phi[i, j] * z[j]
        x[i] = s


@jit(inline="always")
def accelerations(model, y, r1, r2, dy):
    """dy = (q', M^-1 r): the first-order form of the equations, given the right-hand sides."""
    minv11, minv22 = model.minv11, model.minv22
    n1 = minv11.shape[0]
    n2 = minv22.shape[0]
    n = n1 + n2
    for i in range(n):
        dy[i] = y[n + i]
    for i in range(n1):
        s = 0.0
        for j in range(n1):
            s += minv11[i, j] * r1[j]
        dy[n + i] = s
    for i in range(n2):
        s = 0.0
        for j in range(n2):
            s += minv22[i, j] * r2[j]
        dy[n + n1 + i] = s


@jit(inline="always")
def state_derivative(model, y, omega, omega_dot, c_a, c_b, e, hq, f1, f2, r1, r2, dy):
    """dy/dt for the first-order state y = (q1, q2, q1', q2') of a model with axial inertia."""
    n1 = model.m11.shape[0]
    n = n1 + model.m22.shape[0]
    generalized_forces(model, y[:n1], y[n1:n], y[n:n + n1], y[n + n1:], omega, omega_dot,
                       c_a, c_b, e, hq, f1, f2, r1, r2)
    accelerations(model, y, r1, r2, dy)


@jit(inline="always")
def condensed_state_derivative(model, y, omega, omega_dot, c_a, c_b, e, hq, f1, f2, r1, r2, dy):
    """dy/dt of a model with condensed axial modes; overwrites the algebraic q1, q1' slots of y.

    A separate function, not a branch of :func:`state_derivative`: the mere presence of the
    condensation call in the dynamic model's compiled step made it 3-4 times slower (the views
    it receives can no longer be kept free of reference counting).
    """
    n1 = model.m11.shape[0]
    n2 = model.m22.shape[0]
    n = n1 + n2
    q1 = y[:n1]
    q2 = y[n1:n]
    v1 = y[n:n + n1]
    v2 = y[n + n1:]
    for i in range(n1):
        q1[i] = 0.0
        v1[i] = 0.0
    generalized_forces(model, q1, q2, v1, v2, omega, omega_dot, c_a, c_b, e, hq, f1, f2, r1, r2)
    # f1 and the lateral acceleration slots of dy serve as scratch here.
    condense_axial(model, q2, v2, omega, omega_dot, c_a, e, hq, r1, r2, f1, q1, v1, dy[n + n1:])
    accelerations(model, y, r1, r2, dy)
