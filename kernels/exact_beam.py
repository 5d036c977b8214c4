"""The geometrically exact planar beam by ANCF cable elements: element forces, tangent, energy.

Discretization (docs/exact.md says why): the position r(xi) of the beam's centreline in the
spinning frame, per L, is a cubic Hermite interpolation of the nodal positions r_i and slopes
r'_i = dr/dxi (xi = x/L), so a node carries 4 coordinates (r_x, r_y, r'_x, r'_y) and nothing is
linearized: the axial strain is the exact stretch eps = |r'| - 1 and the curvature the exact
kappa = (r' x r'') / |r'|^3 (curvature per deformed length; the O(eps) simpler form
(r' x r'') / |r'|^2 of some ANCF codes is not used).  Energies per rho L^3, as everywhere in the
kernels: V = 1/2 int (c_a eps^2 + c_b kappa^2) dxi with c_a = EA/(rho L^2), c_b = EI/(rho L^4).

Coordinates are numbered node by node, q[4 i + 2 k + c] = component c of shape quantity k (0:
r_i, 1: r'_i) of node i; with ``p = 2 i + k`` the "shape index", q[2 p + c].  An element touches
shape indices 2e .. 2e + 3, so every matrix of the model is banded with half-bandwidth
``BAND = 7`` in q (3 in p).  The mass matrix is constant, ``Ms (x) I2`` with Ms the scalar
Hermite mass matrix over shape indices, kept as a band ``ms[p, p' - p + 3]``.

Quadrature tables come from the Python side (every element has the same length 1/N): ``dn[g, k]``
and ``d2n[g, k]`` are the first and second xi-derivatives of the four Hermite functions at point g
(slope functions scaled by the element length), ``wa[g]`` and ``wb[g]`` the weights (times the
element length) of the axial and the bending energy there: the two energies may be integrated by
different rules (sweepbeam/exact.py says why), a point of one rule having weight 0 in the other.
"""
import math

from .accelerate import jit

# Half-bandwidth of every matrix in q (4 coordinates per node, elements span two nodes).
BAND = 7
WIDTH = 2 * BAND + 1
# Half-bandwidth of the scalar mass matrix over shape indices.
MASS_BAND = 3


@jit(inline="always")
def _point_derivatives(q, first, dn, d2n, g):
    """r' and r'' (per L) at Gauss point g of the element whose first coordinate is q[first]."""
    ax = ay = bx = by = 0.0
    for k in range(4):
        x = q[first + 2 * k]
        y = q[first + 2 * k + 1]
        ax += dn[g, k] * x
        ay += dn[g, k] * y
        bx += d2n[g, k] * x
        by += d2n[g, k] * y
    return ax, ay, bx, by


@jit(inline="always")
def point_energy(ax, ay, bx, by, c_a, c_b):
    """Strain energy density 1/2 (c_a eps^2 + c_b kappa^2) at a point with r' = a, r'' = b."""
    g = ax * ax + ay * ay
    eps = math.sqrt(g) - 1.0
    kappa = (ax * by - ay * bx) / (g * math.sqrt(g))
    return 0.5 * (c_a * eps * eps + c_b * kappa * kappa)


@jit(inline="always")
def _point_gradient_hessian(ax, ay, bx, by, c_a, c_b, grad, hess):
    """Gradient (4) and Hessian (4 x 4) of the energy density in (a, b) = (r', r'')."""
    g = ax * ax + ay * ay
    sq = math.sqrt(g)
    eps = sq - 1.0
    c = ax * by - ay * bx
    g32 = 1.0 / (g * sq)
    g52 = g32 / g
    g72 = g52 / g
    kappa = c * g32
    # d kappa / d(a, b); P b = (b_y, -b_x), P^T a = (-a_y, a_x) with cross(a, b) = a^T P b.
    pbx, pby = by, -bx
    pax, pay = -ay, ax
    k0 = g32 * pbx - 3.0 * c * g52 * ax
    k1 = g32 * pby - 3.0 * c * g52 * ay
    k2 = g32 * pax
    k3 = g32 * pay
    axial = c_a * eps / sq
    grad[0] = axial * ax + c_b * kappa * k0
    grad[1] = axial * ay + c_b * kappa * k1
    grad[2] = c_b * kappa * k2
    grad[3] = c_b * kappa * k3
    # Bending: c_b (grad kappa grad kappa^T + kappa hess kappa); hess kappa has no (b, b) block.
    kk = (k0, k1, k2, k3)
    for i in range(4):
        for j in range(4):
            hess[i, j] = c_b * kk[i] * kk[j]
    a = (ax, ay)
    pb = (pbx, pby)
    pa = (pax, pay)
    ck = c_b * kappa
    # Axial: c_a [a a^T / g + eps (I - a a^T / g) / sq], in the (a, a) block only.
    t = c_a * (1.0 - eps / sq) / g
    d = c_a * eps / sq
    for i in range(2):
        for j in range(2):
            haa = (-3.0 * g52 * (pb[i] * a[j] + a[i] * pb[j]) + 15.0 * c * g72 * a[i] * a[j])
            hess[i, j] += t * a[i] * a[j] + ck * haa
            # P = [[0, 1], [-1, 0]]
            p_ij = 1.0 if (i == 0 and j == 1) else (-1.0 if (i == 1 and j == 0) else 0.0)
            hab = ck * (g32 * p_ij - 3.0 * g52 * a[i] * pa[j])
            hess[i, 2 + j] += hab
            hess[2 + j, i] += hab
        hess[i, i] += d - 3.0 * ck * c * g52


@jit
def strain_energy(q, n_elements, dn, d2n, wa, wb, c_a, c_b):
    """V / (rho L^3) of the configuration q."""
    total = 0.0
    for e in range(n_elements):
        for g in range(wa.shape[0]):
            ax, ay, bx, by = _point_derivatives(q, 4 * e, dn, d2n, g)
            total += point_energy(ax, ay, bx, by, c_a * wa[g], c_b * wb[g])
    return total


@jit(inline="always")
def elastic_force_and_tangent(q, n_elements, dn, d2n, wa, wb, c_a, c_b, force, band, scale,
                              grad, hess):
    """Add the elastic force dV/dq into ``force`` and ``scale`` times its tangent into the band
    matrix ``band[i, j - i + BAND]``; ``grad`` (4) and ``hess`` (4 x 4) are scratch."""
    for e in range(n_elements):
        first = 4 * e
        for g in range(wa.shape[0]):
            ax, ay, bx, by = _point_derivatives(q, first, dn, d2n, g)
            _point_gradient_hessian(ax, ay, bx, by, c_a * wa[g], c_b * wb[g], grad, hess)
            for k in range(4):
                for c in range(2):
                    force[first + 2 * k + c] += dn[g, k] * grad[c] + d2n[g, k] * grad[2 + c]
            if scale == 0.0:
                continue
            for k in range(4):
                for c in range(2):
                    row = 2 * k + c
                    for m in range(4):
                        for d in range(2):
                            col = 2 * m + d
                            value = (dn[g, k] * (dn[g, m] * hess[c, d] + d2n[g, m] * hess[c, 2 + d])
                                     + d2n[g, k] * (dn[g, m] * hess[2 + c, d]
                                                    + d2n[g, m] * hess[2 + c, 2 + d]))
                            band[first + row, col - row + BAND] += scale * value


@jit(inline="always")
def curvature_rate_damping(q, v, n_elements, dn, d2n, wb, coefficient, force, band, scale):
    """Add the Kelvin-Voigt force coefficient int kappa' grad kappa (kappa' = grad kappa . v, the
    curvature rate; coefficient = beta c_b) into ``force``, and ``scale`` times its derivative in
    the velocity, coefficient int grad kappa grad kappa^T, into the band (the derivative in q,
    kappa' times the Hessian of kappa, is left to Newton's iterations: it is of the size of the
    curvature rate and only slows convergence, not the converged step)."""
    for e in range(n_elements):
        first = 4 * e
        for g in range(wb.shape[0]):
            if wb[g] == 0.0:
                continue
            ax, ay, bx, by = _point_derivatives(q, first, dn, d2n, g)
            gg = ax * ax + ay * ay
            sq = math.sqrt(gg)
            c = ax * by - ay * bx
            g32 = 1.0 / (gg * sq)
            g52 = g32 / gg
            kk = (g32 * by - 3.0 * c * g52 * ax, -g32 * bx - 3.0 * c * g52 * ay,
                  -g32 * ay, g32 * ax)
            # grad_q kappa over the element's 8 coordinates, and the curvature rate.
            rate = 0.0
            for k in range(4):
                for cc in range(2):
                    rate += (dn[g, k] * kk[cc] + d2n[g, k] * kk[2 + cc]) * v[first + 2 * k + cc]
            w = coefficient * wb[g]
            for k in range(4):
                for cc in range(2):
                    gk = dn[g, k] * kk[cc] + d2n[g, k] * kk[2 + cc]
                    force[first + 2 * k + cc] += w * rate * gk
                    if scale == 0.0:
                        continue
                    row = 2 * k + cc
                    for m in range(4):
                        for d in range(2):
                            gm = dn[g, m] * kk[d] + d2n[g, m] * kk[2 + d]
                            band[first + row, 2 * m + d - row + BAND] += scale * w * gk * gm


@jit(inline="always")
def add_lateral_mass(ms, value, band):
    """band += Ms (x) diag(0, value): a term on the lateral (y) components alone."""
    n_shape = ms.shape[0]
    for p in range(n_shape):
        for j in range(max(0, p - MASS_BAND), min(n_shape, p + MASS_BAND + 1)):
            band[2 * p + 1, 2 * (j - p) + BAND] += ms[p, j - p + MASS_BAND] * value


@jit(inline="always")
def mass_times(ms, x, out):
    """out = (Ms (x) I2) x."""
    n_shape = ms.shape[0]
    for p in range(n_shape):
        sx = 0.0
        sy = 0.0
        for j in range(max(0, p - MASS_BAND), min(n_shape, p + MASS_BAND + 1)):
            m = ms[p, j - p + MASS_BAND]
            sx += m * x[2 * j]
            sy += m * x[2 * j + 1]
        out[2 * p] = sx
        out[2 * p + 1] = sy


@jit(inline="always")
def add_mass_block(ms, c_m, c_g, band):
    """band += Ms (x) (c_m I + c_g J), J = a3 x (.) = [[0, -1], [1, 0]]."""
    n_shape = ms.shape[0]
    for p in range(n_shape):
        for j in range(max(0, p - MASS_BAND), min(n_shape, p + MASS_BAND + 1)):
            m = ms[p, j - p + MASS_BAND]
            off = 2 * (j - p) + BAND
            band[2 * p, off] += m * c_m
            band[2 * p + 1, off] += m * c_m
            band[2 * p, off + 1] -= m * c_g
            band[2 * p + 1, off - 1] += m * c_g


@jit(inline="always")
def constrain(band, rhs, fixed):
    """Rows and columns of held coordinates become identity rows with a zero right-hand side (a
    held coordinate's increment is zero; the band stays symmetric in its pattern)."""
    n = rhs.shape[0]
    for i in range(n):
        if fixed[i]:
            for j in range(max(0, i - BAND), min(n, i + BAND + 1)):
                band[i, j - i + BAND] = 0.0
                band[j, i - j + BAND] = 0.0
            band[i, BAND] = 1.0
            rhs[i] = 0.0


@jit(inline="always")
def band_factor(band):
    """LU of a band matrix in place, without pivoting; False on a vanishing or non-finite pivot.

    No pivoting: the Newton matrices here are a mass term of order 1/(beta dt^2) plus a tangent
    whose symmetric part is positive definite except where the beam itself is unstable at the
    scale of a step, and elimination without pivoting is stable for such matrices.  Fill-in stays
    inside the band, so the factors overwrite it.
    """
    n = band.shape[0]
    for k in range(n):
        pivot = band[k, BAND]
        if not abs(pivot) > 1e-300:
            return False
        inv = 1.0 / pivot
        for i in range(k + 1, min(n, k + BAND + 1)):
            factor = band[i, k - i + BAND] * inv
            band[i, k - i + BAND] = factor
            if factor != 0.0:
                for j in range(k + 1, min(n, k + BAND + 1)):
                    band[i, j - i + BAND] -= factor * band[k, j - k + BAND]
    return True


@jit(inline="always")
def band_solve(band, rhs):
    """Solve with the factors of :func:`band_factor`; the solution overwrites rhs."""
    n = rhs.shape[0]
    for i in range(n):
        s = rhs[i]
        for k in range(max(0, i - BAND), i):
            s -= band[i, k - i + BAND] * rhs[k]
        rhs[i] = s
    for i in range(n - 1, -1, -1):
        s = rhs[i]
        for j in range(i + 1, min(n, i + BAND + 1)):
            s -= band[i, j - i + BAND] * rhs[j]
        rhs[i] = s / band[i, BAND]


@jit
def elastic_state(q, n_elements, dn, d2n, wa, wb, c_a, c_b, force, band, grad, hess):
    """The elastic force (into ``force``) and its tangent (into ``band``) at q, both zeroed first:
    the linearization that the static and eigenvalue analyses on the Python side use."""
    force[:] = 0.0
    band[:, :] = 0.0
    elastic_force_and_tangent(q, n_elements, dn, d2n, wa, wb, c_a, c_b, force, band, 1.0, grad,
                              hess)


@jit
def static_solve(q, load, fixed, n_elements, dn, d2n, wa, wb, c_a, c_b, increments, tol,
                 max_iter, force, band, grad, hess):
    """Static equilibrium f(q) = lambda * load by Newton, lambda in ``increments`` equal steps
    (a continuation, so that large deflections are reached through equilibria); q is updated in
    place from its starting value.  Returns the largest Newton count of an increment, or -1 if an
    increment did not converge."""
    worst = 0
    for step in range(1, increments + 1):
        lam = step / increments
        converged = False
        for it in range(max_iter):
            force[:] = 0.0
            band[:, :] = 0.0
            elastic_force_and_tangent(q, n_elements, dn, d2n, wa, wb, c_a, c_b, force, band,
                                      1.0, grad, hess)
            for i in range(q.shape[0]):
                force[i] = lam * load[i] - force[i]
            constrain(band, force, fixed)
            if not band_factor(band):
                return -1
            band_solve(band, force)
            big = 0.0
            for i in range(q.shape[0]):
                q[i] += force[i]
                big = max(big, abs(force[i]))
            if big <= tol:
                converged = True
                worst = max(worst, it + 1)
                break
        if not converged:
            return -1
    return worst
