"""Statics of the exact beam against solutions that need none of its code.

The elastica (a cantilever under a large dead tip load) by shooting on theta'' = -(P/EI) cos theta,
and the stretch of a spinning straight bar in closed form.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from sweepbeam import exact

# Tip load P L^2 / EI of the elastica: the tip turns by 75 degrees, far past where von Karman's
# strain holds (64 degrees; the test asserts > 60).
LOAD = 4.0
# Axial per bending stiffness, c_a / c_b = A L^2 / I: 2e5 is the paper's beam at L = 10 m.
SLENDER = 2.0e5


def elastica(load, slender):
    """Tip position (x, y) and rotation of the extensible cantilever (L = EI = 1, EA = slender)
    under a dead lateral tip load ``load`` = P L^2 / EI, by shooting.

    The energy is the exact beam's, W = 1/2 EA eps^2 + 1/2 EI kappa^2 per undeformed length with
    r' = (1 + eps)(cos theta, sin theta) and kappa = theta' / (1 + eps), less the load's work
    P y(1).  Its Euler-Lagrange equations, with the moment m = EI theta' / (1 + eps)^2:
        theta' = m (1 + eps)^2 / EI,   m' = -P (1 + eps) cos theta,
        EA eps = P sin theta + m^2 (1 + eps) / EI   (solved for eps in closed form),
    theta(0) = 0 (clamped), m(1) = 0 (free end); the shooting is on m(0).
    """
    def rhs(_, y):
        theta, m = y[0], y[1]
        eps = (load * np.sin(theta) + m * m) / (slender - m * m)
        return [m * (1 + eps) ** 2, -load * (1 + eps) * np.cos(theta),
                (1 + eps) * np.cos(theta), (1 + eps) * np.sin(theta)]

    def shoot(moment0, full=False):
        sol = solve_ivp(rhs, (0.0, 1.0), [0.0, moment0, 0.0, 0.0], rtol=1e-12, atol=1e-13)
        return sol.y[:, -1] if full else sol.y[1, -1]

    moment0 = brentq(shoot, 1e-6, load, xtol=1e-14)
    theta, _, x, y = shoot(moment0, full=True)
    return x, y, theta


def tip(q):
    """Tip position and rotation of the mesh state q (the last node's r and r')."""
    return q[-4], q[-3], np.arctan2(q[-1], q[-2])


def test_elastica_under_a_large_tip_load():
    x_ref, y_ref, theta_ref = elastica(LOAD, SLENDER)
    assert np.degrees(theta_ref) > 60.0
    q = exact.static_tip_load(exact.build_mesh("cantilever", 32), SLENDER, 1.0, (0.0, LOAD))
    x, y, theta = tip(q)
    # At 32 elements the tip is off by ~3e-7 L (measured; the next test shows the convergence):
    # 5e-6 leaves a margin of ten.
    assert abs(x - x_ref) < 5e-6 and abs(y - y_ref) < 5e-6
    assert abs(theta - theta_ref) < 5e-6


def test_elastica_converges_fast_in_elements():
    x_ref, y_ref, _ = elastica(LOAD, SLENDER)
    errors = []
    for elements in (8, 16, 32):
        q = exact.static_tip_load(exact.build_mesh("cantilever", elements), SLENDER, 1.0,
                                  (0.0, LOAD))
        errors.append(np.hypot(q[-4] - x_ref, q[-3] - y_ref))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # Cubic Hermite elements converge at order 4 or better once the mesh resolves the membrane
    # constraint (coarser meshes lock: 2 to 4 elements converge at order ~2); measured 5.1 and
    # 5.7 here.  3.5 separates them from any third-order (or still locking) discretization.
    assert np.all(orders > 3.5), orders


@pytest.mark.parametrize("support", ["cantilever", "pinned"])
def test_spinning_bar_stretch(support):
    """A straight bar spinning at constant speed stretches as EA u'' + rho Omega^2 (x + u) = 0.

    Cantilever (u(0) = 0, u'(L) = 0): u = tan(kx)... u(x) = sin(kx) / (k cos kL) - x; pinned and
    held at both ends (u(0) = u(L) = 0): u(x) = L sin(kx) / sin(kL) - x; k^2 = rho Omega^2 / EA.
    The stretch |r'| - 1 = u' of a straight bar is exactly the linear strain, so these closed
    forms are the exact beam's own solution, without truncation.
    """
    c_axial, omega = 2.0e3, 15.0  # per L: k = omega / sqrt(c_a) = 0.34, a large stretch
    k = omega / np.sqrt(c_axial)
    mesh = exact.build_mesh(support, 16)
    q = exact.spinning_straight_state(mesh, c_axial, 1.0, omega)
    xi = mesh.q_rest[0::4]
    if support == "cantilever":
        expected = np.sin(k * xi) / (k * np.cos(k)) - xi
    else:
        expected = np.sin(k * xi) / np.sin(k) - xi
    # Cubic Hermite elements err by O((h k)^4) ~ 2e-7 of the field between the nodes and less at
    # them: measured 6e-9 (cantilever) and 3e-8 (pinned) of the largest stretch at 16 elements.
    # 1e-7 is three times the larger; a wrong centrifugal load or axial stiffness is off by O(1).
    np.testing.assert_allclose(q[0::4] - xi, expected, rtol=0,
                               atol=1e-7 * np.max(np.abs(expected)))
    assert np.max(np.abs(q[1::2])) == 0.0  # it stays straight
