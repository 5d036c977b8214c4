"""The exponential integrator's matrices of a batch of scenes (kernels/exponential.py has the
scheme); simulate's scene is a batch of one.

A is the lateral block of the condensed model's state derivative linearized at the scene's
highest spin rate (the steady rate of a spin-up, where the bending modes are stiffest and the
run spends most of its time) about the state the beam settles in there
(sweepbeam/stability.settled_state): the straight one while it is stable, its eigenvalues then
the bending frequencies +-i omega_j with the Coriolis coupling of the condensed axial motion,
and the buckled one past a pinned beam's buckling speed, whose stiffness the membrane force of
the deflection sets (linearized about the straight state there, the paper's pinned example
was 1e-3 m off at 50 ms and diverged at 100 ms).  Any A gives a consistent fourth-order scheme (the remainder
N = f - A z carries the rest); this one leaves in N only what varies on the slow modes' time
scale: the spin's change and the motion about the settled state.

The phi functions come from one matrix exponential of a block matrix (Higham, "Functions of
Matrices", 2008, sec. 10.7.4), that of the half step Z/2 (the whole step's follow by the
doubling rule, :func:`propagators_of`):

    expm([[Z, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], [0, 0, 0, 0]]) = [[e^Z, phi1, phi2, phi3], ...]

A batch's scenes that differ only in their drive share their matrices, and the distinct ones
take their exponentials as one stack (:func:`expm_stack`), each matrix with its own scaling:
a scene's matrices are the same to the bit in any batch, alone (simulate) or in a sweep's.
"""
import threading

import numpy as np

from .formulations import build_model
from .kernels.exponential import (F_END, F_MIDDLE, F_START, HALF, HALF_PHI, LINEAR, PROPAGATORS,
                                  WHOLE)
from .kernels.linearize import lateral_jacobian
from .kernels.workspace import workspace_buffer
from .scenes import Beam
from .stability import settled_state


# The straight state's A counts as growing above this real part of its roots, per the largest
# |root|: an undamped straight state's roots are +-i omega to round-off (1e-15 of them, and the
# central differences' 1e-12), a buckling one's grow at a fraction of omega (0.4 on example 2).
STRAIGHT_GROWTH = 1e-8
# The integrator's name in simulate and in a sweep's config; it needs the axial modes condensed.
EXPONENTIAL_RK4 = "etdrk4"


def check_axial(integrator, axial):
    """Refuse the exponential integrator without condensed axial modes (simulate, a sweep's
    config and the CLI alike)."""
    if integrator == EXPONENTIAL_RK4 and axial != "condensed":
        raise ValueError(f"integrator {integrator!r} needs axial = 'condensed' (it integrates the "
                         f"bending modes' linear part exactly; the axial modes must follow them "
                         f"quasi-statically); got axial = {axial!r}")


def batch_propagators(integrator, support, formulation, modes, constant_strain, body, c_axial,
                      c_bending, omega_max, dt):
    """The propagators of a batch's scenes (arrays over it of c_axial, c_bending, the highest
    spin rate and the step) for kernels/batch.integrate_batch, or None for an integrator that
    takes none: one (PROPAGATORS, m, m) block a scene, in a fresh array (writeable: Numba would
    compile the loop again for a read-only one).

    Scenes that differ only in what drives them (T_s: a sweep's scenes over the drive's timing)
    share their propagators; the distinct ones not seen before are made together, with their
    matrix exponentials in one stack (:func:`expm_stack`).  A scene's propagators are a function
    of its own inputs only, whatever else is in its batch, so a sweep gives simulate's bits."""
    if integrator != EXPONENTIAL_RK4:
        return None
    model = (support, formulation, tuple(modes), bool(constant_strain), body)
    rows = np.column_stack([np.asarray(v, dtype=np.float64).reshape(-1)
                            for v in (c_axial, c_bending, omega_max, dt)])
    distinct = {}  # (c_axial, c_bending, omega, dt) -> its index among the batch's distinct
    scene_row = [distinct.setdefault(row, len(distinct)) for row in map(tuple, rows.tolist())]
    found = [_REMEMBERED.get(model + row) for row in distinct]
    missing = [i for i, block in enumerate(found) if block is None]
    if missing:
        keys = list(distinct)
        fresh = _propagators(model, np.array([keys[i] for i in missing]))
        for i, block in zip(missing, fresh):
            block.flags.writeable = False
            found[i] = _remember(model + keys[i], block)
    return np.stack(found)[scene_row]


# The propagators of the last REMEMBERED scenes' (model, c_axial, c_bending, omega, dt), oldest
# first (7 x 36 doubles an entry for the paper's modes): a warm simulate of a scene with a new
# drive, and a sweep's batches over T_s, make none again.  Worker threads share them.
REMEMBERED = 1024
_REMEMBERED = {}
_REMEMBERING = threading.Lock()


def _remember(key, block):
    with _REMEMBERING:
        _REMEMBERED[key] = block
        while len(_REMEMBERED) > REMEMBERED:
            del _REMEMBERED[next(iter(_REMEMBERED))]
    return block


def _propagators(model_key, rows):
    """The propagators (n, PROPAGATORS, m, m) of the rows (c_axial, c_bending, omega, dt) of one
    model's scenes."""
    support, formulation, modes, constant_strain, body = model_key
    model = build_model(support, formulation, *modes, constant_strain, axial="condensed",
                        body=body)
    linear = np.stack([lateral_linearization(model, a, b, w) for a, b, w, _ in rows])
    # The straight state is an equilibrium of every scene at constant spin; only where it grows
    # is the settled state another (the search for it costs ~1 ms, the straight A 0.02 ms).
    roots = np.linalg.eigvals(linear)
    growing = roots.real.max(axis=-1) > STRAIGHT_GROWTH * np.abs(roots).max(axis=-1)
    for i in np.flatnonzero(growing):
        a, b, w, _ = rows[i]
        settled = settled_lateral(support, formulation, modes, constant_strain, body, a, b, w)
        linear[i] = lateral_linearization(model, a, b, w, settled)
    return propagators_of(linear, rows[:, 3])


# Pade approximant r13 of degree 13 (Higham 2005, eq. 2.5 of Al-Mohy and Higham 2009), the
# constants of its scaling rule (theta_13 as scipy.sparse.linalg.expm takes it) and of the
# rounding bound that may add squarings (their eq. 5.1 / scipy's _ell: c = 1 / |C_27|).
PADE13 = (64764752532480000., 32382376266240000., 7771770303897600., 1187353796428800.,
          129060195264000., 10559470521600., 670442572800., 33522128640., 1323241920.,
          40840800., 960960., 16380., 182., 1.)
THETA13 = 4.25
PADE13_ERROR = 113250775606021113483283660800000000.
UNIT_ROUNDOFF = 2.0**-53


def expm_stack(a):
    """e^A of each matrix of a stack ``a`` (n, m, m): the scaling and squaring algorithm of
    Al-Mohy and Higham (2009, "A new scaling and squaring algorithm for the matrix exponential",
    SIAM J. Matrix Anal. Appl. 31, 970) at Pade degree 13 with exact 1-norms of the powers, as
    scipy.sparse.linalg.expm takes it for such matrices, in NumPy's stacked products and solves.

    Every matrix has its own scaling 2^-s: its exponential does not depend on the others in the
    stack.  Degree 13 is what the algorithm picks for the propagators' steps (dt omega of 1 and
    more); smaller norms, where it would pick a lower degree, lose no accuracy to it.  Why not
    scipy.linalg.expm on the stack: it loops over the matrices in Python, and on two busy cores
    its LAPACK calls waited 11-20 ms each for OpenBLAS's threads (0.07 ms with one thread)."""
    a = np.asarray(a, dtype=np.float64)
    n, m, _ = a.shape
    a2 = a @ a
    a4 = a2 @ a2
    a6 = a4 @ a2

    # ||A^k||_1^(1/k) for k = 6, 8, 10 (their eta_3, eta_4 and eta_5 = min of the two)
    d6, d8, d10 = (np.abs(np.stack([a6, a4 @ a4, a4 @ a6])).sum(axis=-2).max(axis=-1)
                   ** np.array([[1 / 6], [1 / 8], [1 / 10]]))
    eta = np.minimum(np.maximum(d6, d8), np.maximum(d8, d10))
    with np.errstate(divide="ignore"):  # eta = 0 (a nilpotent A): no squaring
        s = np.fmax(np.ceil(np.log2(eta / THETA13)), 0.0).astype(np.int64)
    s += _rounding_squarings(a * np.ldexp(1.0, -s)[:, None, None])
    scale = np.ldexp(1.0, -s)[:, None, None]
    b = PADE13
    x, x2, x4, x6 = a * scale, a2 * scale**2, a4 * scale**4, a6 * scale**6
    eye = np.eye(m)
    u = x @ (x6 @ (b[13] * x6 + b[11] * x4 + b[9] * x2)
             + b[7] * x6 + b[5] * x4 + b[3] * x2 + b[1] * eye)
    v = x6 @ (b[12] * x6 + b[10] * x4 + b[8] * x2) + b[6] * x6 + b[4] * x4 + b[2] * x2 + b[0] * eye
    out = np.linalg.solve(v - u, u + v)
    for k in range(int(s.max(initial=0))):
        more = s > k
        out[more] = out[more] @ out[more]
    return out


def _rounding_squarings(x):
    """Extra squarings so that the Pade approximant's evaluation error stays below the unit
    roundoff (Al-Mohy and Higham 2009, eq. 5.1: ||C_27|| |||x|^27||_1 / ||x||_1 <= u); the
    1-norm of a non-negative matrix is its largest column sum, so that of
    |x|^27 = |x| |x|^2 |x|^8 |x|^16 is the largest entry of the row 1^T |x| times the others."""
    absolute = np.abs(x)
    columns = absolute.sum(axis=-2)[:, None, :]  # 1^T |x|
    row, square = columns, absolute
    for power in (2, 4, 8, 16):
        square = square @ square
        if power != 4:
            row = row @ square
    with np.errstate(divide="ignore", invalid="ignore"):  # x = 0: no extra squaring
        extra = np.ceil(np.log2(row.max(axis=(-2, -1)) / (columns.max(axis=(-2, -1))
                                                          * PADE13_ERROR) / UNIT_ROUNDOFF) / 26)
    return np.fmax(extra, 0.0).astype(np.int64)


def phi_functions(z, count=3):
    """(e^Z, phi_1(Z), ..., phi_count(Z)) of a square matrix Z, or of each of a stack
    (..., m, m), from one exponential of a block matrix each."""
    z = np.asarray(z, dtype=np.float64)
    stack = z.reshape((-1,) + z.shape[-2:])
    n, m = stack.shape[:2]
    block = np.zeros((n, (count + 1) * m, (count + 1) * m))
    block[:, :m, :m] = stack
    for k in range(count):
        block[:, k * m:(k + 1) * m, (k + 1) * m:(k + 2) * m] = np.eye(m)
    top = expm_stack(block)[:, :m]
    return tuple(top[:, :, k * m:(k + 1) * m].reshape(z.shape) for k in range(count + 1))


def lateral_linearization(model, c_axial, c_bending, omega, q2=None):
    """A (2 mu2 x 2 mu2): d(q2', q2'')/d(q2, q2') of a condensed model at spin ``omega`` about
    the lateral coordinates ``q2`` (per L, at rest; default straight)."""
    n2 = model.m22.shape[0]
    out = np.empty((2 * n2, 2 * n2))
    q2 = np.zeros(n2) if q2 is None else np.ascontiguousarray(q2, np.float64)
    lateral_jacobian(model, float(c_axial), float(c_bending), float(omega), q2,
                     workspace_buffer(model), out)
    return out


def settled_lateral(support, formulation, modes, constant_strain, body, c_axial, c_bending,
                    omega):
    """The lateral coordinates (per L) of the state the beam settles in at constant spin
    ``omega``.  The kernels see a beam only through c_axial and c_bending, so a beam of unit
    length, density and area with those scales stands for the scene's."""
    beam = Beam(rho=1.0, E=c_axial, A=1.0, I=c_bending / c_axial, L=1.0)
    state = settled_state(beam, support, formulation, omega, modes, constant_strain, body)
    return state.q[modes[0]:]


def propagators_of(linear, dt):
    """The scheme's matrices for the step ``dt`` (s), in the kernel's order: (PROPAGATORS, m, m)
    of a matrix ``linear``, or (n, PROPAGATORS, m, m) of a stack of n with n steps."""
    linear = np.asarray(linear, dtype=np.float64)
    stack = linear.reshape((-1,) + linear.shape[-2:])
    h = np.broadcast_to(np.asarray(dt, dtype=np.float64), stack.shape[:1])[:, None, None]
    # The half step's functions from one exponential, the whole step's from them by the
    # doubling rule phi_k(2X) = 2^-k (e^X phi_k(X) + sum_{j=1..k} phi_j(X) / (k-j)!)
    # (Skaflestad and Wright 2009, eq. 3.3): one squaring more of the same block matrix.
    half, half1, half2, half3 = phi_functions(0.5 * (h * stack))
    phi1 = 0.5 * (half @ half1 + half1)
    phi2 = 0.25 * (half @ half2 + half1 + half2)
    phi3 = 0.125 * (half @ half3 + 0.5 * half1 + half2 + half3)
    out = np.empty((stack.shape[0], PROPAGATORS) + stack.shape[1:])
    out[:, LINEAR] = stack
    out[:, HALF] = half
    out[:, HALF_PHI] = 0.5 * h * half1
    out[:, WHOLE] = half @ half
    out[:, F_START] = h * (phi1 - 3.0 * phi2 + 4.0 * phi3)
    out[:, F_MIDDLE] = 2.0 * h * (phi2 - 2.0 * phi3)
    out[:, F_END] = h * (4.0 * phi3 - phi2)
    return out[0] if linear.ndim == 2 else out


def scene_propagators(support, formulation, modes, constant_strain, body, c_axial, c_bending,
                      omega, dt):
    """The propagators (PROPAGATORS, m, m) of one scene's condensed model (the arguments of
    build_model, the scene's c_axial, c_bending, highest spin rate and step): the batch of one
    of :func:`batch_propagators`."""
    return batch_propagators(EXPONENTIAL_RK4, support, formulation, modes, constant_strain, body,
                             [c_axial], [c_bending], [omega], [dt])[0]
