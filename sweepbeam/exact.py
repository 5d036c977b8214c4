"""The fully nonlinear beam, ``formulation="exact"``: ANCF cable elements (kernels/exact_beam.py)
integrated by generalized-alpha (kernels/exact_integrator.py).

Nothing of the kinematics is truncated: exact stretch |r'| - 1, exact curvature, in the frame
spinning with the base; the same supports, probes, spin profiles and Dataset contract as the modal
formulations.  docs/exact.md argues the discretization and the integrator and holds the evidence
for the defaults below.
"""
import math
import time
from functools import lru_cache

import numpy as np
from scipy.linalg import eigh

from .body import as_body, body_of
from .drive import drive_attrs, drive_frequency, drive_rows
from .kernels.drive import WIDTH as WIDTH_DRIVE, omega_history
from .kernels.exact_beam import BAND, MASS_BAND, WIDTH, elastic_state, static_solve
from .kernels.exact_integrator import (ExactMesh, alpha_parameters,
                                       integrate_exact_batch, make_work)
from .modes import clamped_free_roots
from .steps import DEFAULT_OUTPUT_INTERVAL, dividing_step, step_attrs
from ._run_limits import check_run, step_seconds, warn_if_long
from .status import Status
from ._validation import integer_in_range, max_steps_setting, positive_finite
from ._variables import dataset_attrs, make_dataset

# Gauss points per element for the axial and the bending energy.  Three integrate both energies
# of the linearized beam exactly (u1,x^2 and u2,xx^2 are polynomials of degree 4 and 2), and
# impose fewer of the spurious membrane constraints that make cubic cable elements lock than four
# do: the elastica of tests/test_exact_statics.py is 30 % closer at 8-32 elements (docs/exact.md).
AXIAL_POINTS = 3
BENDING_POINTS = 3
# Element counts accepted: 512 is far past converged for every scene measured, including beams
# that fold back on themselves (docs/exact.md); more would only cost time.
MAX_ELEMENTS = 512
# Spectral radius at infinite frequency of generalized-alpha (kernels/exact_integrator.py).
RHO_INF = 0.9
# Newton stops when the largest increment of a coordinate (per L) is below this: 1e-11 L is
# 1e-10 m on a 10 m beam, six orders below the 1e-4 relative accuracy the defaults aim at, and
# Newton's quadratic convergence makes the error after the last increment far smaller still.
NEWTON_TOL = 1e-11
NEWTON_MAX_ITER = 25
# Default discretization (docs/exact.md, "Defaults and convergence"): peaks within 1e-4 relative
# of a run with 4x the elements and a quarter of the step on both paper examples and on three
# faster spin-ups (up to an 8 m swing of a 14 m beam); swings of about L need more elements.
DEFAULT_ELEMENTS = 16
# The exact beam's one integrator (the name its Datasets and auto's model names give it).
INTEGRATOR = "generalized_alpha"
# The default step is STEP_PHASE / omega_ref with omega_ref = sqrt(omega_1^2 + Omega_s^2), an
# upper estimate of the first bending frequency at speed (omega_1 at rest, raised at most by the
# centrifugal stiffening of a string, Omega_s^2): generalized-alpha's relative period error is
# about (omega dt)^2 / 12, 5e-5 at omega dt = 0.025 for the mode that carries the motion.
STEP_PHASE = 0.025
# A given step may resolve the first mode more coarsely, but not beyond a radian per step (six
# steps a period): past that the step is no longer an approximation of the beam's motion.
MAX_STEP_PHASE = 1.0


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


def check_elements(elements):
    """The element count, checked (any count: a probe between nodes is interpolated)."""
    if elements is None:
        return DEFAULT_ELEMENTS
    return integer_in_range("elements", elements, 2, MAX_ELEMENTS)


@lru_cache(maxsize=32)
def build_mesh(support, elements, axial_points=None, bending_points=None, body=None):
    """The :class:`~sweepbeam.kernels.exact_integrator.ExactMesh` of ``elements`` equal elements,
    with the beam's ``body`` (:class:`~sweepbeam.body.Body`; None the paper's): a tip mass at the
    last node (in the mass matrix, which stays Ms (x) I2), the tip inertia on the tip's lateral
    slope r'_y (its rotation to first order: the rotary energy 1/2 J (Omega + theta')^2 with
    theta = atan2(r'_y, r'_x) is not quadratic in q, so its consistent linearization about the
    straight tip, theta = r'_y, keeps the mass matrix constant), the hub as a shift of the
    positions in the inertial loads, Kelvin-Voigt damping and the bending plane."""
    body = as_body(body)
    n_el = check_elements(elements)
    h = 1.0 / n_el
    sa, wa = gauss_legendre_unit(axial_points or AXIAL_POINTS)
    sb, wb = gauss_legendre_unit(bending_points or BENDING_POINTS)
    s = np.concatenate([sa, sb])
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
    ms[2 * n_el, MASS_BAND] += body.tip_mass_ratio  # the last node's position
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
    weights, slope_weights, _ = hermite(np.array([probe_xi * n_el - e]), h)
    q_rest = np.zeros(n)
    q_rest[0::4] = np.arange(n_el + 1) * h
    q_rest[2::4] = 1.0
    f64 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    zeros = lambda w: np.zeros_like(w)  # noqa: E731
    hub_shift = np.zeros(n)
    hub_shift[0::4] = body.hub_ratio
    rotary = np.array([4 * n_el + 3], np.int64)
    mesh = ExactMesh(f64(ms), f64(dn), f64(d2n), f64(h * np.concatenate([wa, zeros(wb)])),
                     f64(h * np.concatenate([zeros(wa), wb])), fixed,
                     np.array([4 * e, 4 * e + 2, 4 * e + 4, 4 * e + 6], np.int64),
                     f64(weights[0]), f64(slope_weights[0]), np.array([probe_xi]), q_rest,
                     hub_shift, np.array([body.tip_inertia_ratio, 0.0,
                                          0.0 if body.bending == "flapwise" else 1.0]), rotary)
    if body.damping_ratio:
        # beta = 2 zeta / omega_1, omega_1 = sqrt(c_b lambda_1) of this mesh at rest with its tip
        # body: the kernel multiplies d = 2 zeta / sqrt(lambda_1) by sqrt(c_b).
        mesh.body[1] = 2.0 * body.damping_ratio / math.sqrt(lateral_eigenvalues_at_rest(mesh)[0])
    return mesh


def lateral_eigenvalues_at_rest(mesh):
    """Eigenvalues lambda (omega^2 per c_b) of the lateral motion of the straight beam at rest,
    with its tip body: at rest the lateral (y) coordinates decouple from the axial ones."""
    mass = dense_mass(mesh)
    j_tip, k = mesh.body[0], mesh.rotary_index[0]
    mass[k, k] += j_tip
    _, tangent = elastic_force_and_tangent(mesh, mesh.q_rest, 1.0, 1.0)
    free = np.flatnonzero((mesh.fixed == 0) & (np.arange(mesh.fixed.size) % 2 == 1))
    pick = np.ix_(free, free)
    return eigh(tangent[pick], mass[pick], eigvals_only=True)


def first_frequency(beam, support):
    """The first bending frequency at rest (rad/s) of the clamped-free or pinned-pinned beam."""
    root = clamped_free_roots(1)[0] if support == "cantilever" else math.pi
    return root**2 * math.sqrt(beam.c_bending)


def default_step(beam, support, omega_s, w_drive=0.0):
    """The largest default step (s) of a scene: STEP_PHASE / sqrt(omega_1^2 + Omega_s^2), or
    STEP_PHASE over the drive's frequency ``w_drive`` (rad/s, sweepbeam.drive.drive_frequency)
    where that is higher: the drive is resolved as finely as the beam's first mode."""
    return STEP_PHASE / max(math.hypot(first_frequency(beam, support), omega_s), w_drive)


def step_source(beam, support, omega_s, w_drive=0.0):
    """(what set the default step, its frequency in rad/s), as sweepbeam.steps.step_rule."""
    w_ref = math.hypot(first_frequency(beam, support), omega_s)
    return ("drive frequency", w_drive) if w_drive > w_ref else ("bending frequency", w_ref)


def string_speed(scene):
    """The spin speed that sets the default step's omega_ref = sqrt(omega_1^2 + Omega^2): the
    spin's peak omega_max raised by the body's extra centrifugal tension, a string's with a hub (at most 2 delta times
    its own) and a tip mass (mu (1 + delta) over the bare beam's peak tension 1/2, per rho Omega^2
    L^2).  The bare omega_1 stays: a tip body only lowers the frequencies."""
    body = body_of(scene)
    if not (body.hub_ratio or body.tip_mass_ratio):
        return scene.spin.omega_max
    delta, mu = body.hub_ratio, body.tip_mass_ratio
    return scene.spin.omega_max * math.sqrt(1.0 + 2.0 * delta + 2.0 * mu * (1.0 + delta))


def step_and_stride(dt, beam, support, omega_s, output_interval=DEFAULT_OUTPUT_INTERVAL,
                    w_drive=0.0):
    """(dt, stride): the default step fitted to the output interval when dt is None, else the
    checked step with the nearest whole stride (as the modal formulations)."""
    if dt is None:
        return dividing_step(default_step(beam, support, omega_s, w_drive), output_interval)
    dt = check_step(dt, beam, support, omega_s)
    return dt, max(1, round(output_interval / dt))


def check_step(dt, beam, support, omega_s):
    """A given step, checked: > 0 and at most MAX_STEP_PHASE / omega_ref (s)."""
    dt = positive_finite("dt", dt, "s")
    limit = MAX_STEP_PHASE / math.hypot(first_frequency(beam, support), omega_s)
    if dt > limit:
        raise ValueError(f"dt must be in (0, {limit:.4g}] s for the exact beam of this scene (a "
                         f"radian per step of its first bending frequency at speed); got {dt!r}")
    return dt


def integrate_exact(mesh, c_axial, c_bending, drives, table, dt, stride, length, n_out,
                    record=True, y0=None, rho_inf=RHO_INF):
    """Run a batch of scenes on one mesh; returns a dict of the kernel's output arrays.
    ``drives`` (scenes x kernels/drive.WIDTH) and ``table``: sweepbeam/drive.py."""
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
               steps=np.empty(n_scenes, np.int64), kernel_time=np.empty(n_scenes),
               iterations=np.empty(n_scenes, np.int64), rotation_peak=np.empty(n_scenes))
    integrate_exact_batch(mesh, make_work(n), alpha_parameters(rho_inf), NEWTON_TOL,
                          NEWTON_MAX_ITER, c_axial, as_batch(c_bending),
                          np.array(np.broadcast_to(drives, (n_scenes, WIDTH_DRIVE)),
                                   dtype=np.float64, order="C"),
                          np.array(table, dtype=np.float64, order="C"), as_batch(dt),
                          as_batch(stride, np.int64),
                          as_batch(length), np.ascontiguousarray(y0, dtype=np.float64),
                          int(n_out), out["u2_probe"], out["u1_probe"], out["summary"],
                          out["status"], out["steps"], out["kernel_time"], out["iterations"],
                          out["rotation_peak"])
    return out


def simulate_exact(scene, elements=None, dt=None, output_every=None, initial_state=None,
                   rho_inf=RHO_INF, max_steps=None, dt_from_default=False):
    """``sweepbeam.simulate(scene, formulation="exact")``: the same Dataset contract.

    elements : number of equal cable elements, an integer in [2, MAX_ELEMENTS]; default
        DEFAULT_ELEMENTS
    dt : step (s); default :func:`default_step`, rounded down to divide the output interval
    output_every : output stride in steps; default one sample per 10 ms
    initial_state : not supported (the modal coordinates have no meaning here): must be None
    rho_inf : generalized-alpha's spectral radius at infinite frequency, in [0, 1]
    max_steps : the step budget of ``simulate``
    dt_from_default : ``dt`` is the default step fitted by the caller (to an output interval):
        the attrs say what set it, not "given"
    """
    started = time.perf_counter()
    if initial_state is not None:
        raise ValueError("initial_state is not supported for formulation='exact' (it holds "
                         "modal coordinates); the exact beam starts straight and at rest")
    if isinstance(rho_inf, bool) or not (isinstance(rho_inf, (int, float)) and 0 <= rho_inf <= 1):
        raise ValueError(f"rho_inf must be a number in [0, 1]; got {rho_inf!r}")
    max_steps_setting(max_steps)
    n_el = check_elements(elements)
    beam = scene.beam
    dt_given = dt is not None
    omega_ref = string_speed(scene)
    w_drive = drive_frequency(scene)
    rule = step_source(beam, scene.support, omega_ref, w_drive)
    if output_every is None:
        dt, stride = step_and_stride(dt, beam, scene.support, omega_ref, w_drive=w_drive)
    else:
        stride = integer_in_range("output_every", output_every, 1, 10**9)
        dt = (default_step(beam, scene.support, omega_ref, w_drive) if dt is None
              else check_step(dt, beam, scene.support, omega_ref))
    # The implicit rule has no stability limit: no frequency to warn about (omega_max 0).
    n_out = check_run(scene, INTEGRATOR, dt, stride, 0.0, 8, max_steps, dt_given,
                      drive_frequency=rule[1] if rule[0] == "drive frequency" else None)
    warn_if_long((n_out - 1) * stride, step_seconds("exact", n_el), dt, scene.t_end)
    mesh = build_mesh(scene.support, n_el, body=body_of(scene))
    drives, table = drive_rows([scene])
    out = integrate_exact(mesh, beam.c_axial, beam.c_bending, drives, table, dt, stride, beam.L,
                          n_out, rho_inf=float(rho_inf))
    times = np.arange(n_out) * (dt * stride)
    ds = make_dataset(
        {"u2_probe": out["u2_probe"][0], "u1_probe": out["u1_probe"][0],
         "omega": omega_history(drives[0], table, times)},
        coords={"time": times},
        attrs=dataset_attrs(f"sweepbeam simulate: exact, {scene.support} beam, L = {beam.L:g} m",
                            f"simulate(formulation='exact', elements={n_el})"))
    code = Status(int(out["status"][0]))
    ds.attrs.update(
        formulation="exact", support=scene.support, integrator=INTEGRATOR,
        rho_inf=float(rho_inf), elements=n_el, axial_points=AXIAL_POINTS, bending_points=BENDING_POINTS,
        dt=dt, output_every=stride, t_end=float(times[-1]),
        # The outcomes a sweep stores per scene (_variables.SCENE_OUTCOMES), by the same names.
        status=code.meaning, steps=int(out["steps"][0]),
        t_diverged=float(out["steps"][0] * dt) if code != Status.OK else np.nan,
        kernel_time=float(out["kernel_time"][0]),
        newton_iterations=int(out["iterations"][0]),
        peak_rotation=float(out["rotation_peak"][0]),
        rho=beam.rho, E=beam.E, A=beam.A, I=beam.I, L=beam.L,
        **drive_attrs(scene),
        probe_xi=float(mesh.probe_xi[0]),
        hub_radius=scene.hub_radius, tip_mass=scene.tip_mass, tip_inertia=scene.tip_inertia,
        damping_ratio=scene.damping_ratio, bending=scene.bending,
        **step_attrs(dt_given and not dt_from_default, (dt,) + rule),
        # The whole call as a user waits for it: mesh, step choice, kernel and this Dataset.
        wall_time=time.perf_counter() - started,
    )
    return ds


# The linearized beam, for static and eigenvalue analyses (dense: a mesh has some 100
# coordinates, and these run once per speed, not per step).

def dense_mass(mesh):
    """M = Ms (x) I2 as a dense matrix over every coordinate."""
    n_shape = mesh.ms.shape[0]
    ms = np.zeros((n_shape, n_shape))
    for p in range(n_shape):
        for j in range(max(0, p - MASS_BAND), min(n_shape, p + MASS_BAND + 1)):
            ms[p, j] = mesh.ms[p, j - p + MASS_BAND]
    return np.kron(ms, np.eye(2))


def elastic_force_and_tangent(mesh, q, c_axial, c_bending):
    """The elastic force f(q) and its tangent K(q) (dense), per rho L^2 with q per L."""
    n = q.shape[0]
    force, band = np.zeros(n), np.zeros((n, WIDTH))
    elastic_state(np.ascontiguousarray(q, dtype=np.float64), mesh.ms.shape[0] // 2 - 1, mesh.dn,
                  mesh.d2n, mesh.wa, mesh.wb, float(c_axial), float(c_bending), force, band, np.empty(4),
                  np.empty((4, 4)))
    rows = np.repeat(np.arange(n), WIDTH)
    cols = rows + np.tile(np.arange(WIDTH) - BAND, n)
    inside = (cols >= 0) & (cols < n)
    tangent = np.zeros((n, n))
    tangent[rows[inside], cols[inside]] = band.reshape(-1)[inside]
    return force, tangent


def spinning_straight_state(mesh, c_axial, c_bending, omega, tol=1e-13, max_iter=50):
    """The steady state at constant spin that stays straight: f(q) = omega^2 M (q + s) by Newton
    from the undeformed beam (s the mesh's hub shift; the lateral coordinates stay zero by
    symmetry, in either bending plane)."""
    mass = dense_mass(mesh)
    free = np.flatnonzero(mesh.fixed == 0)
    q = mesh.q_rest.copy()
    for _ in range(max_iter):
        force, tangent = elastic_force_and_tangent(mesh, q, c_axial, c_bending)
        residual = (force - omega**2 * mass @ (q + mesh.hub_shift))[free]
        step = np.linalg.solve((tangent - omega**2 * mass)[np.ix_(free, free)], -residual)
        q[free] += step
        if np.max(np.abs(step)) <= tol:
            return q
    raise ValueError(f"Newton found no straight steady state at omega = {omega:g} rad/s")


def linearization(mesh, c_axial, c_bending, omega, q):
    """(M, G, K, n_axial) of the motion about the steady state q at constant spin omega:
    M x'' + G x' + K x = 0 over the free coordinates, the axial (x) components first and the
    lateral (y) ones after, as :func:`sweepbeam.stability.eigenanalysis` takes them.
    G = 2 omega M J (Coriolis), K = K_t(q) - omega^2 M (centrifugal softening).  With the mesh's
    body: the tip inertia on r'_y (flapwise with its pitch stiffening omega^2 j), the damping
    beta K_kappa (K_kappa = c_b int grad kappa grad kappa^T, the curvature's Gram matrix) in G,
    and flapwise no Coriolis term and no softening of the lateral (spin-axis) components."""
    mass = dense_mass(mesh)
    _, tangent = elastic_force_and_tangent(mesh, q, c_axial, c_bending)
    n = q.shape[0]
    chordwise = mesh.body[2]
    turn = chordwise * np.kron(np.eye(n // 2), np.array([[0.0, -1.0], [1.0, 0.0]]))
    softened = np.tile([1.0, chordwise], n // 2)
    gyroscopic = 2.0 * omega * mass @ turn
    stiffness = tangent - omega**2 * mass * softened[None, :]
    j_tip, k = mesh.body[0], mesh.rotary_index[0]
    mass = mass.copy()
    mass[k, k] += j_tip
    stiffness[k, k] += (1.0 - chordwise) * omega**2 * j_tip
    if mesh.body[1]:
        _, curvature = elastic_force_and_tangent(mesh, q, 0.0, 1.0)  # at a straight state
        gyroscopic = gyroscopic + mesh.body[1] * math.sqrt(c_bending) * curvature
    free = np.flatnonzero(mesh.fixed == 0)
    order = np.concatenate([free[free % 2 == 0], free[free % 2 == 1]])
    pick = np.ix_(order, order)
    return (mass[pick], gyroscopic[pick], stiffness[pick], int(np.count_nonzero(order % 2 == 0)))


def static_tip_load(mesh, c_axial, c_bending, load, increments=20, tol=1e-12, max_iter=50):
    """The static equilibrium of the beam at rest under a dead load (load_x, load_y) per
    rho L^2 at the free end (cantilever), reached in equal load increments; returns q."""
    n = mesh.q_rest.shape[0]
    vector = np.zeros(n)
    vector[n - 4:n - 2] = load
    q = mesh.q_rest.copy()
    worst = static_solve(q, vector, mesh.fixed, mesh.ms.shape[0] // 2 - 1, mesh.dn, mesh.d2n,
                         mesh.wa, mesh.wb, float(c_axial), float(c_bending), int(increments), float(tol),
                         int(max_iter), np.zeros(n), np.zeros((n, WIDTH)), np.empty(4),
                         np.empty((4, 4)))
    if worst < 0:
        raise ValueError("Newton did not converge for the static tip load; use more increments")
    return q
