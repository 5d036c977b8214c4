"""Newmark's Newton iterations use the analytic tangent stiffness: it must be the derivative of
the elastic forces (checked against central differences) and symmetric (the forces derive from
a potential)."""
import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam.formulations import build_model
from sweepbeam.kernels.elastic import strain_and_forces, tangent_stiffness

BEAM = sb.Beam(rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7, L=10.0)


def forces(model, q, omega):
    n1, n2 = model.m11.shape[0], model.m22.shape[0]
    nu = model.g.shape[0]
    e, hq, f1, f2 = np.empty(nu), np.empty((nu, n2)), np.empty(n1), np.empty(n2)
    strain_and_forces(model, q[:n1].copy(), q[n1:].copy(), omega, BEAM.c_axial, BEAM.c_bending,
                      e, hq, f1, f2)
    return np.concatenate([f1, f2]), e, hq


@pytest.mark.parametrize("formulation", sb.FORMULATIONS)
@pytest.mark.parametrize("support,modes", [("cantilever", (3, 4, 3, 4)), ("pinned", (3, 4, 4, 4))])
def test_tangent_is_the_derivative_of_the_forces(formulation, support, modes):
    model = build_model(support, formulation, *modes)
    n = modes[0] + modes[1]
    rng = np.random.default_rng(7)
    q = np.concatenate([1e-5 * rng.normal(size=modes[0]), 0.02 * rng.normal(size=modes[1])])
    omega = 5.0
    _, e, hq = forces(model, q, omega)
    kt = np.empty((n, n))
    tangent_stiffness(model, omega, BEAM.c_axial, BEAM.c_bending, e, hq, kt)
    np.testing.assert_allclose(kt, kt.T, rtol=1e-12, atol=1e-12 * np.abs(kt).max())
    fd = np.empty((n, n))
    for j in range(n):
        step = 1e-6 * max(abs(q[j]), 1e-4)
        dq = np.zeros(n)
        dq[j] = step
        fd[:, j] = (forces(model, q + dq, omega)[0] - forces(model, q - dq, omega)[0]) / (2 * step)
    # The forces are cubic in q, so central differences err by step^2 f''' / 6: ~1e-12 relative
    # to the largest entry, plus cancellation ~ eps |f| / step ~ 1e-9 of it.
    np.testing.assert_allclose(fd, kt, atol=1e-7 * np.abs(kt).max())
