"""Equations of motion in the spinning frame (MODEL.md, corrected eqs. 27-28).

    m11 q1'' = omega^2 S1 + 2 omega m12 q2' + omegadot m12 q2 + omega^2 m11 q1 - f1
    m22 q2'' = -omegadot S2 - 2 omega m21 q1' - omegadot m21 q1 + omega^2 m22 q2 - f2

:func:`generalized_forces` returns the right-hand sides (everything but the mass times the
acceleration); RK4 multiplies by the inverse mass blocks, Newmark uses them in its residual.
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
def state_derivative(model, y, omega, omega_dot, c_a, c_b, e, hq, f1, f2, r1, r2, dy):
    """dy/dt for the first-order state y = (q1, q2, q1', q2')."""
    n1 = model.m11.shape[0]
    n2 = model.m22.shape[0]
    n = n1 + n2
    q1 = y[:n1]
    q2 = y[n1:n]
    v1 = y[n:n + n1]
    v2 = y[n + n1:]
    generalized_forces(model, q1, q2, v1, v2, omega, omega_dot, c_a, c_b, e, hq, f1, f2, r1, r2)
    for i in range(n):
        dy[i] = y[n + i]
    minv11, minv22 = model.minv11, model.minv22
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
