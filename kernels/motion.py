"""Equations of motion in the spinning frame (MODEL.md, corrected eqs. 27-28).

    m11 q1'' = omega^2 S1 + 2 omega m12 q2' + omegadot m12 q2 + omega^2 m11 q1 - f1
    m22 q2'' = -omegadot S2 - 2 omega m21 q1' - omegadot m21 q1 + omega^2 m22 q2 - f2

:func:`generalized_forces` returns the right-hand sides (everything but the mass times the
acceleration); RK4 multiplies by the inverse mass blocks, Newmark uses them in its residual.

A model with condensed axial modes (``model.static_axial_modes`` not empty) has no axial degrees
of freedom: q1 follows (q2, q2', q2'', omega) through the axial equation with the axial inertia
to first order in (omega_bending / omega_axial)^2 (the inertia of the foreshortening), and the
axial velocity q1' is the time derivative of the static solution (it carries the Coriolis
coupling 2 omega m21 q1').  See :func:`condense_axial`.  The q1, q1' slots of the state then
hold algebraic values:
condensed_state_derivative overwrites them with the condensed q1 and q1', and q1' has zero
derivative.
"""
from .accelerate import jit
from .elastic import strain_and_forces
from .model import mode_counts


@jit(inline="always")
def generalized_forces(model, q1, q2, v1, v2, omega, omega_dot, c_a, c_b, e, hq, f1, f2, r1, r2):
    m11, m22, m12, s1, s2 = model.m11, model.m22, model.m12, model.s1, model.s2
    strain_and_forces(model, q1, q2, omega, c_a, c_b, e, hq, f1, f2)
    n1, n2, _ = mode_counts(model)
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
    """Solve the axial equation for q1 and q1' with the axial inertia to first order, and
    correct the lateral forces.

    On entry e, hq, r1, r2 are those of q1 = 0 and q1' = 0, so r1 = F, the axial load of
    (q2, q2', omega); the axial equation is m11 q1'' + A q1 = F with A = c_a K - omega^2 m11 and
    K = k1 + g^T g.  With K phi_i = lambda_i m11 phi_i (phi_i m11-orthonormal, formed once),
    A^-1 = sum_i phi_i phi_i^T / a_i with a_i = c_a lambda_i - omega^2, and
    A^-1 m11 A^-1 = sum_i phi_i phi_i^T / a_i^2: no factorization during a run.
    The lateral forces are linear in q1 and q1' at fixed q2 (through e, omega_dot m21 q1 and the
    Coriolis force 2 omega m21 q1'), so r2 is corrected, not recomputed.

    q1 = A^-1 F - A^-1 m11 q1s'': the static solution q1s = A^-1 F, less the first term of the
    quasi-static series in (omega_bending / omega_axial)^2.  Of q1s'' only the foreshortening
    part is kept, q1s'' = -A^-1 c_a g^T d2/dt2 [1/2 h(q2, q2)], with
        d2/dt2 [1/2 h_k(q2, q2)] = h_k(q2', q2') + (h_k q2) . q2''.
    It is the kinetic energy of the axial shortening that follows a bent beam's vibration: the
    lateral mass grows by the square of the slope, and dropping it left the residual vibration
    after a spin-up 5e-4 slow in frequency (1.4e-4 m off on the paper's cantilever, 1.5e-5 m
    with it).  The other parts of q1s'' (the Coriolis load 2 omega m12 q2' differentiated twice)
    enter the lateral motion at (omega_bending / omega_axial)^2 times the gyroscopic coupling,
    itself of relative size 4 omega^2 / omega_axial^2.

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
    acceleration).  ``z`` (3 mu1) and ``a2`` (mu2) are scratch.
    """
    g, m11, m12, minv22, s1 = model.g, model.m11, model.m12, model.minv22, model.s1
    n1, n2, nu = mode_counts(model)
    compliance = z[2 * n1:3 * n1]
    axial_compliance(model, c_a, omega * omega, compliance)
    static_axial_solve(model, compliance, False, r1, z, q1)
    shift_lateral_forces(model, q1, omega_dot, c_a, e, hq, r2)
    for i in range(n2):
        s = 0.0
        for j in range(n2):
            s += minv22[i, j] * r2[j]
        a2[i] = s
    # The loads of the two remaining axial solves: the rate of the static solution (r1 -> q1')
    # and the inertia of the foreshortening (z[mu1:2 mu1] -> dq1).  The terms known early are
    # summed first, so that the sums wait only for q1s and q2''.
    for i in range(n1):
        s = 2.0 * omega * omega_dot * s1[i]
        for j in range(n2):
            s += 3.0 * omega_dot * m12[i, j] * v2[j]
        for k in range(nu):
            rate = 0.0
            for j in range(n2):
                rate += hq[k, j] * v2[j]
            s -= c_a * g[k, i] * rate
        for j in range(n1):
            s += 2.0 * omega * omega_dot * m11[i, j] * q1[j]
        for j in range(n2):
            s += 2.0 * omega * m12[i, j] * a2[j]
        r1[i] = s
    dq1 = z[n1:2 * n1]
    foreshortening_load(model, v2, a2, c_a, hq, dq1)
    static_axial_solve(model, compliance, False, r1, z, v1)
    static_axial_solve(model, compliance, True, dq1, z, dq1)
    for i in range(n1):
        q1[i] += dq1[i]
    shift_lateral_forces(model, dq1, omega_dot, c_a, e, hq, r2)
    for i in range(n2):
        s = 0.0
        for j in range(n1):
            s += m12[j, i] * v1[j]
        r2[i] -= 2.0 * omega * s
    for i in range(n1):
        r1[i] = 0.0


@jit(inline="always")
def foreshortening_load(model, v2, a2, c_a, hq, out):
    """out = c_a g^T d2/dt2 [1/2 h(q2, q2)], the axial load whose static response is minus the
    second derivative of the foreshortening: the axial inertia of a bending beam (see
    :func:`condense_axial`); hq = h q2 from :func:`strain_and_forces`."""
    g, h = model.g, model.h
    n1, n2, nu = mode_counts(model)
    for i in range(n1):
        out[i] = 0.0
    for k in range(nu):
        shortening = 0.0
        for j in range(n2):
            s = 0.0
            for m in range(n2):
                s += h[k, j, m] * v2[m]
            shortening += s * v2[j] + hq[k, j] * a2[j]
        for i in range(n1):
            out[i] += c_a * g[k, i] * shortening


@jit(inline="always")
def axial_inertia_of_bending(model, v2, a2, c_a, w2, hq, t, z, x):
    """t = m11 A^-1 c_a g^T d2/dt2 [1/2 h(q2, q2)]: the axial inertia force -m11 q1s'' of the
    foreshortening, as Newmark's condensed axial rows take it (A q1 = F + t); x (mu1) and z
    (2 mu1) are scratch."""
    m11 = model.m11
    n1, _, _ = mode_counts(model)
    foreshortening_load(model, v2, a2, c_a, hq, t)
    axial_compliance(model, c_a, w2, z[n1:2 * n1])
    static_axial_solve(model, z[n1:2 * n1], False, t, z, x)
    for i in range(n1):
        s = 0.0
        for j in range(n1):
            s += m11[i, j] * x[j]
        t[i] = s


@jit(inline="always")
def shift_lateral_forces(model, dq1, omega_dot, c_a, e, hq, r2):
    """e and the lateral forces r2 after q1 moves by dq1 at fixed q2 (membrane strain g dq1 and
    the Euler force omega_dot m21 dq1)."""
    g, m12 = model.g, model.m12
    n1, n2, nu = mode_counts(model)
    for k in range(nu):
        gq = 0.0
        for j in range(n1):
            gq += g[k, j] * dq1[j]
        e[k] += gq
        for i in range(n2):
            r2[i] -= c_a * gq * hq[k, i]
    for i in range(n2):
        s = 0.0
        for j in range(n1):
            s += m12[j, i] * dq1[j]
        r2[i] -= omega_dot * s


@jit(inline="always")
def axial_compliance(model, c_a, w2, out):
    """out_i = 1 / a_i = 1 / (c_a lambda_i - w2): A^-1 in the axial eigenvectors.  Formed first,
    so that no division waits on the axial loads."""
    lam = model.static_axial_stiffness
    n1, _, _ = mode_counts(model)
    for i in range(n1):
        out[i] = 1.0 / (c_a * lam[i] - w2)


@jit(inline="always")
def static_axial_solve(model, compliance, squared, rhs, z, x):
    """x = A^-1 rhs (A^-1 m11 A^-1 rhs if ``squared``), A = c_a K - w2 m11, in the
    m11-orthonormal eigenvectors phi of K (see :func:`axial_compliance`); z is scratch, and x
    may be rhs."""
    phi = model.static_axial_modes
    n1, _, _ = mode_counts(model)
    for i in range(n1):
        s = 0.0
        for j in range(n1):
            s += phi[j, i] * rhs[j]
        z[i] = s * compliance[i] * compliance[i] if squared else s * compliance[i]
    for i in range(n1):
        s = 0.0
        for j in range(n1):
            s += phi[i, j] * z[j]
        x[i] = s


@jit(inline="always")
def accelerations(model, y, r1, r2, dy):
    """dy = (q', M^-1 r): the first-order form of the equations, given the right-hand sides."""
    minv11, minv22 = model.minv11, model.minv22
    n1, n2, _ = mode_counts(model)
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
    n1, n2, _ = mode_counts(model)
    n = n1 + n2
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
    n1, n2, _ = mode_counts(model)
    n = n1 + n2
    q1 = y[:n1]
    q2 = y[n1:n]
    v1 = y[n:n + n1]
    v2 = y[n + n1:]
    for i in range(n1):
        q1[i] = 0.0
        v1[i] = 0.0
    generalized_forces(model, q1, q2, v1, v2, omega, omega_dot, c_a, c_b, e, hq, f1, f2, r1, r2)
    # f1 (3 mu1 long in a Workspace) and the lateral acceleration slots of dy serve as scratch.
    condense_axial(model, q2, v2, omega, omega_dot, c_a, e, hq, r1, r2, f1, q1, v1, dy[n + n1:])
    accelerations(model, y, r1, r2, dy)
