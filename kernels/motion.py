"""Equations of motion in the spinning frame (docs/model.md, corrected eqs. 27-28).

    m11 q1'' = omega^2 S1 + 2 omega m12 q2' + omegadot m12 q2 + omega^2 m11 q1 - f1 - a1 T1
    m22 q2'' = -omegadot S2 - 2 omega m21 q1' - omegadot m21 q1 + omega^2 m22 q2 - f2 - a2 T2

(a1, a2): the base's acceleration per L in the spinning frame, along a1 and along the bending
direction (kernels/drive.base_load); T1, T2 the integrals of the mode shapes (model.translation1,
translation2): the inertial load -rho a of a translating base on every element.  The base terms
are skipped where they are zero, so a fixed base keeps the arithmetic of the paper's scenes.

:func:`generalized_forces` returns the right-hand sides (everything but the mass times the
acceleration); RK4 multiplies by the inverse mass blocks, Newmark uses them in its residual.

A model with condensed axial modes (``model.condensed_modes`` not empty) has no axial degrees
of freedom: q1 follows (q2, q2', q2'', omega) through the axial equation with the axial inertia
to first order in (omega_bending / omega_axial)^2 (the inertia of the foreshortening), and the
axial velocity q1' is the time derivative of the static solution (it carries the Coriolis
coupling 2 omega m21 q1').  See :func:`condense_axial`.  The q1, q1' slots of the state then
hold algebraic values:
condensed_state_derivative overwrites them with the condensed q1 and q1', and q1' has zero
derivative.
"""
import math

from .accelerate import jit
from .elastic import strain_and_forces
from .model import mode_counts
from .simd import any_nonzero, where_nonzero


@jit(inline="always")
def generalized_forces(model, q1, q2, v1, v2, omega, omega_dot, c_a, c_b, e, hq, f1, f2, r1, r2,
                       base1=0.0, base2=0.0):
    strain_and_forces(model, q1, q2, omega, c_a, c_b, e, hq, f1, f2)
    n1, n2, _ = mode_counts(model)
    w2 = omega * omega
    m11, m12, s1 = model.m11, model.m12, model.s1
    for i in range(n1):
        s = w2 * s1[i] - f1[i]
        for j in range(n1):
            s += w2 * m11[i, j] * q1[j]
        for j in range(n2):
            s += m12[i, j] * (2.0 * omega * v2[j] + omega_dot * q2[j])
        r1[i] = s
    subtract_base_load(r1, base1, model.translation1, n1)
    lateral_forces(model, q1, q2, v1, omega, omega_dot, f2, r2, False, base2)
    damping_forces(model, v2, c_b, r2)


@jit(inline="always")
def damping_forces(model, v2, c_b, r2):
    """r2 -= sqrt(c_b) D q2', the Kelvin-Voigt force beta c_b k2 q2' (kernels/model.py); an
    undamped model (D empty) leaves r2 and its arithmetic untouched."""
    d = model.damping
    if d.shape[0] > 0:
        _, n2, _ = mode_counts(model)
        scale = math.sqrt(c_b)
        for i in range(n2):
            s = 0.0
            for j in range(n2):
                s += d[i, j] * v2[j]
            r2[i] -= scale * s


@jit(inline="always")
def damping_tangent(model, c_b, rate, jac, offset):
    """jac[offset + i, offset + j] += rate sqrt(c_b) D: the damping force's derivative through
    q2' = rate q2 + ... (Newmark's rate is 2 / dt); nothing for an undamped model."""
    d = model.damping
    if d.shape[0] > 0:
        _, n2, _ = mode_counts(model)
        scale = rate * math.sqrt(c_b)
        for i in range(n2):
            for j in range(n2):
                jac[offset + i, offset + j] += scale * d[i, j]


@jit(inline="always")
def lateral_forces(model, q1, q2, v1, omega, omega_dot, f2, r2, axial_at_rest=False, base2=0.0):
    """The lateral right-hand sides r2, given the elastic forces f2; ``axial_at_rest`` takes
    q1 = q1' = 0 without reading them (see strain_and_forces); ``base2`` the base's lateral
    acceleration per L."""
    m22, m12, s2 = model.m22, model.m12, model.s2
    n1, n2, _ = mode_counts(model)
    w2 = omega * omega
    for i in range(n2):
        s = -omega_dot * s2[i] - f2[i]
        for j in range(n2):
            s += w2 * m22[i, j] * q2[j]
        if not axial_at_rest:
            for j in range(n1):
                s -= m12[j, i] * (2.0 * omega * v1[j] + omega_dot * q1[j])
        r2[i] = s
    subtract_base_load(r2, base2, model.translation2, n2)


@jit(inline="always")
def subtract_base_load(r, base, translation, count):
    """r[i] -= base translation[i], i < count, where the base moves (base != 0.0, lane by lane
    for the lane vectors of kernels/simd.py); a fixed base leaves r and its arithmetic alone."""
    if any_nonzero(base):
        for i in range(count):
            r[i] = where_nonzero(base, r[i] - base * translation[i], r[i])


@jit(inline="always")
def condense_axial(model, q2, v2, omega, omega_dot, c_a, e, hq, r2, q1, v1, ws, base1=0.0):
    """Solve the axial equation for q1 and q1' with the axial inertia to first order, and
    correct the lateral forces.

    On entry e, hq, r2 are those of q1 = 0 and q1' = 0.  The axial equation is
    m11 q1'' + A q1 = F, with F the axial load of (q2, q2', omega), A = c_a K - omega^2 m11 and
    K = k1 + g^T g.  It is solved in the axial eigen-coordinates p, q1 = phi p with
    K phi = m11 phi diag(lambda) and phi^T m11 phi = I (kernels/model.py): there
    A = diag(a_i), a_i = c_a lambda_i - omega^2, so each solve is a product by the compliances
    1 / a_i (A^-1 m11 A^-1 becomes 1 / a_i^2), and the loads are formed in p directly through
    g phi, phi^T m12 and phi^T s1.  The lateral forces are linear in q1 and q1' at fixed q2
    (through e, omega_dot m21 q1 and the Coriolis force 2 omega m21 q1'), so r2 is corrected,
    not recomputed.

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

    A translating base adds its axial load -a1 T1 (``base1`` = a1) to F; its rate, of the order
    Omega a1 against the other loads' rates, is left out of q1' like omega_ddot.

    On exit q1, q1' are filled and r2 is that of (q1, q2, q1', q2'); e and hq stay those of
    q1 = 0.  The condensation's own fields of the Workspace ``ws`` are scratch.
    """
    g, m12, s1 = model.condensed_g, model.condensed_m12, model.condensed_s1
    minv22 = model.minv22
    n1, n2, nu = mode_counts(model)
    compliance, p, pv = ws.compliance, ws.axial_p, ws.axial_rate
    dp, a2 = ws.axial_correction, ws.first_pass_acc
    w2 = omega * omega
    axial_compliance(model, c_a, w2, compliance)
    # The static load, and the terms of the rate's load (pv) that are known early, so that its
    # sums wait only for the static p and the first-pass q2''; m12 q2' serves both.
    for i in range(n1):
        s = 0.0
        for k in range(nu):
            s += g[k, i] * e[k]
        mv = 0.0
        mq = 0.0
        for j in range(n2):
            mv += m12[i, j] * v2[j]
            mq += m12[i, j] * q2[j]
        p[i] = compliance[i] * (w2 * s1[i] - c_a * s + 2.0 * omega * mv + omega_dot * mq)
        pv[i] = 2.0 * omega * omega_dot * s1[i] + 3.0 * omega_dot * mv
    if any_nonzero(base1):
        translation1 = model.condensed_translation1
        for i in range(n1):
            p[i] = where_nonzero(base1, p[i] - compliance[i] * base1 * translation1[i], p[i])
    for k in range(nu):
        rate = 0.0
        for j in range(n2):
            rate += hq[k, j] * v2[j]
        for i in range(n1):
            pv[i] -= c_a * g[k, i] * rate
    for i in range(n1):
        dp[i] = omega_dot * p[i]
    shift_lateral_forces(model, p, dp, c_a, hq, r2)
    for i in range(n2):
        s = 0.0
        for j in range(n2):
            s += minv22[i, j] * r2[j]
        a2[i] = s
    for i in range(n1):
        s = 0.0
        for j in range(n2):
            s += m12[i, j] * a2[j]
        pv[i] = compliance[i] * (pv[i] + 2.0 * omega * (omega_dot * p[i] + s))
    # The inertia of the foreshortening (dp), then the lateral forces of dp and of q1': the
    # membrane force of g phi dp, and the Euler and Coriolis forces of omega_dot dp + 2 omega p'.
    foreshortening_load(model, v2, a2, c_a, hq, dp)
    for i in range(n1):
        dp[i] *= compliance[i] * compliance[i]
        p[i] += dp[i]
    from_axial_coordinates(model, p, q1)
    from_axial_coordinates(model, pv, v1)
    for i in range(n1):
        pv[i] = omega_dot * dp[i] + 2.0 * omega * pv[i]
    shift_lateral_forces(model, dp, pv, c_a, hq, r2)


@jit(inline="always")
def foreshortening_load(model, v2, a2, c_a, hq, out):
    """out = phi^T c_a g^T d2/dt2 [1/2 h(q2, q2)], in the axial eigen-coordinates: the axial
    load whose static response is minus the second derivative of the foreshortening, the axial
    inertia of a bending beam (see :func:`condense_axial`); hq = h q2 from strain_and_forces."""
    g, h = model.condensed_g, model.h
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
    foreshortening, as Newmark's condensed axial rows take it (A q1 = F + t); x and z (mu1
    each) are scratch."""
    m11 = model.m11
    n1, _, _ = mode_counts(model)
    foreshortening_load(model, v2, a2, c_a, hq, t)
    axial_compliance(model, c_a, w2, z)
    for i in range(n1):
        z[i] *= t[i]
    from_axial_coordinates(model, z, x)
    for i in range(n1):
        s = 0.0
        for j in range(n1):
            s += m11[i, j] * x[j]
        t[i] = s


@jit(inline="always")
def shift_lateral_forces(model, dp, inertial, c_a, hq, r2):
    """The lateral forces r2 after q1 moves by phi dp at fixed q2 (the membrane force of the
    strain g phi dp) with the axial inertial load ``inertial`` (in p; m21 phi inertial is the
    Euler and Coriolis force)."""
    g, m12 = model.condensed_g, model.condensed_m12
    n1, n2, nu = mode_counts(model)
    for k in range(nu):
        gq = 0.0
        for j in range(n1):
            gq += g[k, j] * dp[j]
        for i in range(n2):
            r2[i] -= c_a * gq * hq[k, i]
    for i in range(n2):
        s = 0.0
        for j in range(n1):
            s += m12[j, i] * inertial[j]
        r2[i] -= s


@jit(inline="always")
def axial_compliance(model, c_a, w2, out):
    """out_i = 1 / a_i = 1 / (c_a lambda_i - w2): A^-1 in the axial eigen-coordinates.  Formed
    first, so that no division waits on the axial loads."""
    lam = model.condensed_stiffness
    n1, _, _ = mode_counts(model)
    for i in range(n1):
        out[i] = 1.0 / (c_a * lam[i] - w2)


@jit(inline="always")
def from_axial_coordinates(model, p, x):
    """x = phi p: axial modal coordinates from the axial eigen-coordinates."""
    phi = model.condensed_modes
    n1, _, _ = mode_counts(model)
    for i in range(n1):
        s = 0.0
        for j in range(n1):
            s += phi[i, j] * p[j]
        x[i] = s


@jit(inline="always")
def accelerations(model, y, r1, r2, dy, condensed=False):
    """dy = (q', M^-1 r): the first-order form of the equations, given the right-hand sides
    (a ``condensed`` model's q1 has no acceleration, and r1 is not read)."""
    minv11, minv22 = model.minv11, model.minv22
    n1, n2, _ = mode_counts(model)
    n = n1 + n2
    for i in range(n):
        dy[i] = y[n + i]
    for i in range(n1):
        s = 0.0
        if not condensed:
            for j in range(n1):
                s += minv11[i, j] * r1[j]
        dy[n + i] = s
    for i in range(n2):
        s = 0.0
        for j in range(n2):
            s += minv22[i, j] * r2[j]
        dy[n + n1 + i] = s


@jit(inline="always")
def state_derivative(model, y, omega, omega_dot, c_a, c_b, e, hq, f1, f2, r1, r2, dy, base1=0.0,
                     base2=0.0):
    """dy/dt for the first-order state y = (q1, q2, q1', q2') of a model with axial inertia;
    (base1, base2) the base's acceleration per L in the spinning frame."""
    n1, n2, _ = mode_counts(model)
    n = n1 + n2
    generalized_forces(model, y[:n1], y[n1:n], y[n:n + n1], y[n + n1:], omega, omega_dot,
                       c_a, c_b, e, hq, f1, f2, r1, r2, base1, base2)
    accelerations(model, y, r1, r2, dy)


@jit(inline="always")
def condensed_state_derivative(model, y, omega, omega_dot, c_a, c_b, ws, dy, base1=0.0,
                               base2=0.0):
    """dy/dt of a model with condensed axial modes; overwrites the algebraic q1, q1' slots of y.
    ``ws`` is a Workspace (kernels/workspace.py): its force and condensation fields are filled.

    A separate function, not a branch of :func:`state_derivative`: the mere presence of the
    condensation call in the dynamic model's compiled step made it several times slower (the
    views it receives can no longer be kept free of reference counting; docs/speed.md).
    """
    n1, n2, _ = mode_counts(model)
    n = n1 + n2
    q1 = y[:n1]
    q2 = y[n1:n]
    v1 = y[n:n + n1]
    v2 = y[n + n1:]
    # The forces at q1 = q1' = 0 (f1 and r1 are not formed), then the axial response on top.
    strain_and_forces(model, q1, q2, omega, c_a, c_b, ws.e, ws.hq, ws.f1, ws.f2, True)
    lateral_forces(model, q1, q2, v1, omega, omega_dot, ws.f2, ws.r2, True, base2)
    damping_forces(model, v2, c_b, ws.r2)
    condense_axial(model, q2, v2, omega, omega_dot, c_a, ws.e, ws.hq, ws.r2, q1, v1, ws, base1)
    accelerations(model, y, ws.r1, ws.r2, dy, True)
