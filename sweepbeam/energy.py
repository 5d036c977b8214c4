"""The rotating-frame energy (Jacobi integral) of a modal model: conserved at constant spin.

    h = T2 - T0 + V,  T2 = 1/2 q'^T M q',  T0 = 1/2 omega^2 (q2^T m22 q2 + 2 S1^T q1 + q1^T m11 q1)

(the constant 1/2 omega^2 int rho x^2 dropped), V the formulation's strain energy, including the
HDV's centrifugal potential 1/2 omega^2 q2^T KG q2.  Values are per rho L^3 (J / (kg m^2)), for
dimensionless states y = (q/L, q'/L) as the kernels use.
"""
import numpy as np


def strain_coordinates(model, q1, q2):
    """e = g q1 + 1/2 h(q2, q2) for rows of q1, q2 (the kernels' strain coordinates)."""
    return q1 @ model.g.T + 0.5 * np.einsum("kjm,tj,tm->tk", model.h, q2, q2)


def strain_energy(model, q1, q2, omega, c_axial, c_bending):
    e = strain_coordinates(model, q1, q2)
    quad = lambda a, k, b: np.einsum("ti,ij,tj->t", a, k, b)  # noqa: E731
    return (0.5 * c_axial * (quad(q1, model.k1, q1) + np.sum(e * e, axis=1))
            + 0.5 * c_bending * quad(q2, model.k2, q2) + 0.5 * omega**2 * quad(q2, model.kg, q2))


def jacobi_integral(model, states, omega, c_axial, c_bending):
    """h for each row of ``states`` at constant spin ``omega``."""
    states = np.atleast_2d(states)
    n1, n2 = model.m11.shape[0], model.m22.shape[0]
    n = n1 + n2
    q1, q2 = states[:, :n1], states[:, n1:n]
    v1, v2 = states[:, n:n + n1], states[:, n + n1:]
    quad = lambda a, k, b: np.einsum("ti,ij,tj->t", a, k, b)  # noqa: E731
    t2 = 0.5 * (quad(v1, model.m11, v1) + quad(v2, model.m22, v2))
    t0 = 0.5 * omega**2 * (quad(q2, model.m22, q2) + 2.0 * q1 @ model.s1 + quad(q1, model.m11, q1))
    return t2 - t0 + strain_energy(model, q1, q2, omega, c_axial, c_bending)
