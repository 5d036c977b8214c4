"""Exponential RK4 (ETDRK4, Cox and Matthews 2002) on the lateral block of a condensed model.

With the axial modes condensed, the step of RK4 is held by the stiffest bending mode (dt omega_max
< 2.785), whose motion a spin-up hardly excites: it follows its load quasi-statically.  Writing
the lateral block z = (q2, q2') of the state as

    z' = A z + N(t, z),    N = f(t, z) - A z,

with A the scene's linearization at its highest spin rate about the state it settles in there
(sweepbeam/exponential.py), and
integrating the linear part exactly, leaves a step held by the accuracy of N, which the spin and
the large deflection make vary on the slow modes' time scale, not by the stiffest frequency:

    a  = E2 z + P2 N(t, z)
    b  = E2 z + P2 N(t + h/2, a)
    c  = E2 a + P2 (2 N(t + h/2, b) - N(t, z))
    z+ = E z + F1 N(t, z) + F2 (N(t + h/2, a) + N(t + h/2, b)) + F3 N(t + h, c)

E = e^{hA}, E2 = e^{hA/2}, P2 = h/2 phi1(hA/2), F1 = h (phi1 - 3 phi2 + 4 phi3)(hA),
F2 = 2 h (phi2 - 2 phi3)(hA), F3 = h (4 phi3 - phi2)(hA), with phi_k the functions
phi_0 = exp, phi_k(Z) = (phi_{k-1}(Z) - I/(k-1)!) Z^-1.  At A = 0 the scheme is classical RK4
(phi_k(0) = 1/k!).  The condensed axial slots (q1, q1'), which every evaluation of the
derivative overwrites from the lateral state, take RK4's update, as in the RK4 scheme
(kernels/batch.py says why).

The matrices, PROPAGATORS of them m x m (m = 2 mu2), are formed per scene in Python
(sweepbeam/exponential.py) and loaded into the Workspace at the scene's start; the order is
that of the index constants below.
"""
from .accelerate import jit
from .drive import drive_of_step
from .model import mode_counts
from .stages import rk4_update, stage_derivative

LINEAR, HALF, HALF_PHI, WHOLE, F_START, F_MIDDLE, F_END = range(7)
PROPAGATORS = 7


@jit(inline="always")
def lateral_index(n1, n2, i):
    """The state index of entry i of the lateral block (q2, then q2'): the state is
    (q1, q2, q1', q2'), so q2' starts at 2 n1 + n2 and entry i >= n2 sits at 2 n1 + i."""
    return n1 + i if i < n2 else 2 * n1 + i


@jit(inline="always")
def _product(p, x, i, n1, n2):
    """(P x)_i on the lateral block of the state x."""
    s = 0.0
    for j in range(2 * n2):
        s += p[i, j] * x[lateral_index(n1, n2, j)]
    return s


@jit(inline="always")
def _remainder(a, z, out, n1, n2):
    """out -= A z on the lateral block: the derivative becomes the remainder N."""
    for i in range(2 * n2):
        out[lateral_index(n1, n2, i)] -= _product(a, z, i, n1, n2)


@jit(inline="always")
def etd_step(derivative, model, y, t, dt, drive, table, c_a, c_b, ws):
    """One ETDRK4 step; ``derivative`` is condensed_state_derivative, called as rk4_step calls
    it; the scene's propagators are in ws.propagator."""
    d1, d2, d3, d4, x, a = ws.stage1, ws.stage2, ws.stage3, ws.stage4, ws.stage_state, ws.rates
    p, half_y = ws.propagator, ws.propagated
    linear, half, half_phi, whole = p[LINEAR], p[HALF], p[HALF_PHI], p[WHOLE]
    n1, n2, _ = mode_counts(model)
    n = n1 + n2
    m = 2 * n2
    spin = ws.spin
    drive_of_step(drive, table, t, dt, spin)
    # One call site of the derivative, as in rk4_step (its comment says why).
    for k in range(4):
        z, out = stage_derivative(derivative, model, k, y, x, c_a, c_b, ws)
        _remainder(linear, z, out, n1, n2)
        if k == 0:
            for i in range(m):
                half_y[i] = _product(half, y, i, n1, n2)
            for i in range(m):
                a[lateral_index(n1, n2, i)] = half_y[i] + _product(half_phi, d1, i, n1, n2)
            for i in range(m):
                x[lateral_index(n1, n2, i)] = a[lateral_index(n1, n2, i)]
        elif k == 1:
            for i in range(m):
                x[lateral_index(n1, n2, i)] = half_y[i] + _product(half_phi, d2, i, n1, n2)
        elif k == 2:
            # c = E2 a + P2 (2 N(b) - N(z)): E2 a first, then a's slots take the load
            for i in range(m):
                half_y[i] = _product(half, a, i, n1, n2)
            for i in range(m):
                j = lateral_index(n1, n2, i)
                a[j] = 2.0 * d3[j] - d1[j]
            for i in range(m):
                x[lateral_index(n1, n2, i)] = half_y[i] + _product(half_phi, a, i, n1, n2)
    start, middle, end = p[F_START], p[F_MIDDLE], p[F_END]
    for i in range(m):
        j = lateral_index(n1, n2, i)
        a[j] = d2[j] + d3[j]
    for i in range(m):
        x[lateral_index(n1, n2, i)] = (
            _product(whole, y, i, n1, n2) + _product(start, d1, i, n1, n2)
            + _product(middle, a, i, n1, n2) + _product(end, d4, i, n1, n2))
    for i in range(m):
        j = lateral_index(n1, n2, i)
        y[j] = x[j]
    for j in range(n1):
        rk4_update(y, j, dt, d1, d2, d3, d4)
        rk4_update(y, n + j, dt, d1, d2, d3, d4)
