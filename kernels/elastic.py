"""Elastic forces and their tangent stiffness, one code path for all four formulations.

Every formulation is written as  f1 = c_a (k1 q1 + g^T e),
f2 = c_b k2 q2 + omega^2 kg q2 + c_a sum_k e_k h_k q2,  with e = g q1 + 1/2 h(q2, q2):

- linear: k1 = K11, k2 = K22, no strain basis (nu = 0), kg = 0;
- HDV: as linear plus the centrifugal geometric stiffness kg;
- proposed: k1 = 0, k2 = A22^T KB^-1 A22, (g, h) = the strain systems' Cholesky factor applied
  once to (A11, A122), so e are the strain coordinates p1 in an EA-orthonormal basis;
- naive: the same with a strain basis that spans every strain the displacement modes can make,
  so the projection is exact and the energy is the full von Karman energy.
"""
from .accelerate import jit
from .model import mode_counts


@jit(inline="always")
def strain_and_forces(model, q1, q2, omega, c_a, c_b, e, hq, f1, f2, axial_at_rest=False):
    """Fill e (strain coordinates), hq = h q2 (their slope in q2), and the elastic forces f1, f2.

    ``axial_at_rest`` (a constant of the caller, so the compiler drops the branch): take q1 = 0
    without reading it and leave f1 alone; the condensed model (kernels/motion.py) adds its
    axial response afterwards."""
    k1, k2, kg, g, h = model.k1, model.k2, model.kg, model.g, model.h
    n1, n2, nu = mode_counts(model)
    w2 = omega * omega
    for k in range(nu):
        ek = 0.0
        if not axial_at_rest:
            for j in range(n1):
                ek += g[k, j] * q1[j]
        quad = 0.0
        for j in range(n2):
            s = 0.0
            for m in range(n2):
                s += h[k, j, m] * q2[m]
            hq[k, j] = s
            quad += s * q2[j]
        e[k] = ek + 0.5 * quad
    for i in range(0 if axial_at_rest else n1):
        s = 0.0
        for j in range(n1):
            s += k1[i, j] * q1[j]
        for k in range(nu):
            s += g[k, i] * e[k]
        f1[i] = c_a * s
    for i in range(n2):
        lin = 0.0
        geo = 0.0
        for j in range(n2):
            lin += k2[i, j] * q2[j]
            geo += kg[i, j] * q2[j]
        mem = 0.0
        for k in range(nu):
            mem += e[k] * hq[k, i]
        f2[i] = c_b * lin + w2 * geo + c_a * mem


@jit(inline="always")
def tangent_stiffness(model, omega, c_a, c_b, e, hq, kt):
    """Analytic d(f1, f2)/d(q1, q2) into kt, from e and hq of :func:`strain_and_forces` at q.

    d e_k / d q1 = g_k and d e_k / d q2 = hq_k, so the membrane part is c_a [g hq]^T [g hq] plus
    the stress term c_a sum_k e_k h_k in the (q2, q2) block.
    """
    k1, k2, kg, g, h = model.k1, model.k2, model.kg, model.g, model.h
    n1, n2, nu = mode_counts(model)
    w2 = omega * omega
    for i in range(n1):
        for j in range(n1):
            s = k1[i, j]
            for k in range(nu):
                s += g[k, i] * g[k, j]
            kt[i, j] = c_a * s
        for j in range(n2):
            s = 0.0
            for k in range(nu):
                s += g[k, i] * hq[k, j]
            kt[i, n1 + j] = c_a * s
            kt[n1 + j, i] = c_a * s
    for i in range(n2):
        for j in range(n2):
            s = 0.0
            for k in range(nu):
                s += e[k] * h[k, i, j] + hq[k, i] * hq[k, j]
            kt[n1 + i, n1 + j] = c_b * k2[i, j] + w2 * kg[i, j] + c_a * s
