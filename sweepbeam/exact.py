"""The fully nonlinear beam, ``formulation="exact"``: ANCF cable elements (kernels/exact_beam.py)
integrated by generalized-alpha (kernels/exact_integrator.py).

Nothing of the kinematics is truncated: exact stretch |r'| - 1, exact curvature, in the frame
spinning with the base; the same supports, probes, spin profiles and Dataset contract as the modal
formulations.  docs/exact.md argues the discretization and the integrator and holds the evidence
for the defaults below.
"""
from functools import lru_cache

import numpy as np

from .kernels.exact_beam import MASS_BAND
from .kernels.exact_integrator import ExactMesh, alpha_parameters, integrate_exact_batch, make_work
from ._validation import integer_in_range, positive_finite

# Gauss points per element.  The energy density is rational in the nodal coordinates; this many
# points integrate a straight (or uniformly stretched) element's energy exactly, and the peak of
# the paper's examples moves by < 1e-7 relative from 4 to 6 points (docs/exact.md).
GAUSS_POINTS = 4
# Element counts accepted (a cable element per 1/MAX_ELEMENTS of the beam is far past converged
# for any scene this tool sweeps; more only costs time).
MAX_ELEMENTS = 512
# Spectral radius at infinite frequency of generalized-alpha (kernels/exact_integrator.py).
RHO_INF = 0.9
# Newton stops when the largest increment of a coordinate (per L) is below this: 1e-11 L is
# 1e-10 m on a 10 m beam, six orders below the 1e-4 relative accuracy the defaults aim at, and
# Newton's quadratic convergence makes the error after the last increment far smaller still.
NEWTON_TOL = 1e-11
NEWTON_MAX_ITER = 25
# Default discretization (docs/exact.md, "Convergence"): peaks within 1e-4 relative of a run
# with 4x the elements and a quarter of the step on both paper examples.
DEFAULT_ELEMENTS = 8
DEFAULT_DT = 2e-3


def gauss_legendre_unit(points):
    """Nodes and weights of the Gauss-Legendre rule on [0, 1]."""
    x, w = np.polynomial.legendre.leggauss(points)
    return 0.5 * (x + 1.0), 0.5 * w


def hermite(s, h):
    """The cubic Hermite functions on an element of length h and their first and second
    derivatives with respect to xi, at local coordinates s in [0, 1]: three (len(s), 4) arrays
    for the quantities (r_i, r'_i, r_j, r'_j)."""
    s = np.asarray(s, dtype=float)
    value = np.stack([1 - 3 * s**2 + 2 * s**3, h * (s - 2 * s**2 + s**3), 3 * s**2 - 2 * s**3,
                      h * (-s**2 + s**3)], axis=-1)
    first = np.stack([-6 * s + 6 * s**2, h * (1 - 4 * s + 3 * s**2), 6 * s - 6 * s**2,
                      h * (-2 * s + 3 * s**2)], axis=-1) / h
    second = np.stack([-6 + 12 * s, h * (-4 + 6 * s), 6 - 12 * s, h * (-2 + 6 * s)],
                      axis=-1) / h**2
    return value, first, second


def check_elements(elements, support):
    """The element count, checked (the pinned beam's midpoint probe needs no node there)."""
    if elements is None:
        return DEFAULT_ELEMENTS
    return integer_in_range("elements", elements, 2, MAX_ELEMENTS)


@lru_cache(maxsize=32)
def build_mesh(support, elements):
    """The :class:`~sweepbeam.kernels.exact_integrator.ExactMesh` of ``elements`` equal elements."""
    n_el = check_elements(elements, support)
    h = 1.0 / n_el
    s, w = gauss_legendre_unit(GAUSS_POINTS)
    _, dn, d2n = hermite(s, h)
    # The scalar mass matrix of an element, exact (the integrand is a degree-6 polynomial).
    sm, wm = gauss_legendre_unit(4)
    nm, _, _ = hermite(sm, h)
    element_mass = h * np.einsum("g,gk,gl->kl", wm, nm, nm)
    n_shape = 2 * (n_el + 1)
    ms = np.zeros((n_shape, 2 * MASS_BAND + 1))
    for e in range(n_el):
        for k in range(4):
            for m in range(4):
                ms[2 * e + k, m - k + MASS_BAND] += element_mass[k, m]
    n = 2 * n_shape
    fixed = np.zeros(n, np.int8)
    if support == "cantilever":
        # r(0) = 0 and r'(0) along a1: the slope direction is held, its length (the stretch) free.
        fixed[[0, 1, 3]] = 1
        probe_xi = 1.0
    else:
        # Both ends pinned on the spinning body, held axially as well; slopes free.
        fixed[[0, 1, 4 * n_el, 4 * n_el + 1]] = 1
        probe_xi = 0.5
    e = min(int(np.floor(probe_xi * n_el)), n_el - 1)
    weights, _, _ = hermite(np.array([probe_xi * n_el - e]), h)
    q_rest = np.zeros(n)
    q_rest[0::4] = np.arange(n_el + 1) * h
    q_rest[2::4] = 1.0
    f64 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    return ExactMesh(f64(ms), f64(dn), f64(d2n), f64(h * w), fixed,
                     np.array([4 * e, 4 * e + 2, 4 * e + 4, 4 * e + 6], np.int64),
                     f64(weights[0]), np.array([probe_xi]), q_rest)


def check_step(dt):
    return DEFAULT_DT if dt is None else positive_finite("dt", dt, "s")


def integrate_exact(mesh, c_axial, c_bending, omega_s, t_s, dt, stride, length, n_out, record=True,
                    y0=None, rho_inf=RHO_INF):
    """Run a batch of scenes on one mesh; returns a dict of the kernel's output arrays."""
    c_axial = np.array(c_axial, dtype=np.float64, ndmin=1)
    n_scenes = c_axial.shape[0]
    as_batch = lambda a, dtype=np.float64: np.array(np.broadcast_to(a, (n_scenes,)),  # noqa: E731
                                                    dtype=dtype, order="C")
    n = mesh.q_rest.shape[0]
    if y0 is None:
        y0 = np.zeros((n_scenes, 2 * n))
        y0[:, :n] = mesh.q_rest
    n_hist = n_out if record else 0
    out = dict(u2_probe=np.empty((n_scenes, n_hist)), u1_probe=np.empty((n_scenes, n_hist)),
               summary=np.empty((n_scenes, 5)), status=np.empty(n_scenes, np.int8),
               steps=np.empty(n_scenes, np.int64), wall_time=np.empty(n_scenes),
               iterations=np.empty(n_scenes, np.int64))
    integrate_exact_batch(mesh, make_work(n), alpha_parameters(rho_inf), NEWTON_TOL,
                          NEWTON_MAX_ITER, c_axial, as_batch(c_bending), as_batch(omega_s),
                          as_batch(t_s), as_batch(dt), as_batch(stride, np.int64),
                          as_batch(length), np.ascontiguousarray(y0, dtype=np.float64),
                          int(n_out), out["u2_probe"], out["u1_probe"], out["summary"],
                          out["status"], out["steps"], out["wall_time"], out["iterations"])
    return out
