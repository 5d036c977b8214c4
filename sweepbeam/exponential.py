"""The exponential integrator's matrices of one scene (kernels/exponential.py has the scheme).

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
Matrices", 2008, sec. 10.7.4):

    expm([[Z, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], [0, 0, 0, 0]]) = [[e^Z, phi1, phi2, phi3], ...]
"""
from functools import lru_cache

import numpy as np
from scipy.linalg import expm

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
    takes none."""
    if integrator != EXPONENTIAL_RK4:
        return None
    return np.stack([scene_propagators(support, formulation, tuple(modes), bool(constant_strain),
                                       body, float(a), float(b), float(w), float(h))
                     for a, b, w, h in zip(c_axial, c_bending, omega_max, dt)])


def phi_functions(z, count=3):
    """(e^Z, phi_1(Z), ..., phi_count(Z)) of a square matrix Z."""
    m = z.shape[0]
    block = np.zeros(((count + 1) * m, (count + 1) * m))
    block[:m, :m] = z
    for k in range(count):
        block[k * m:(k + 1) * m, (k + 1) * m:(k + 2) * m] = np.eye(m)
    top = expm(block)[:m]
    return tuple(top[:, k * m:(k + 1) * m] for k in range(count + 1))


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
    """The scheme's matrices for the step ``dt`` (s), in the kernel's order."""
    z = dt * linear
    whole, phi1, phi2, phi3 = phi_functions(z)
    half, half_phi1 = phi_functions(0.5 * z, 1)
    out = np.empty((PROPAGATORS,) + linear.shape)
    out[LINEAR] = linear
    out[HALF] = half
    out[HALF_PHI] = 0.5 * dt * half_phi1
    out[WHOLE] = whole
    out[F_START] = dt * (phi1 - 3.0 * phi2 + 4.0 * phi3)
    out[F_MIDDLE] = 2.0 * dt * (phi2 - 2.0 * phi3)
    out[F_END] = dt * (4.0 * phi3 - phi2)
    return out


@lru_cache(maxsize=1024)  # 7 x 36 doubles an entry for the paper's modes
def scene_propagators(support, formulation, modes, constant_strain, body, c_axial, c_bending,
                      omega, dt):
    """The propagators of a scene's condensed model (the arguments of build_model, the scene's
    c_axial, c_bending, highest spin rate and step), read-only: remembered, as the scenes of a
    sweep over the drive's timing share them."""
    model = build_model(support, formulation, *modes, constant_strain, axial="condensed",
                        body=body)
    linear = lateral_linearization(model, c_axial, c_bending, omega)
    # The straight state is an equilibrium of every scene at constant spin; only where it grows
    # is the settled state another (the search for it costs ~1 ms, the straight A 0.02 ms).
    roots = np.linalg.eigvals(linear)
    if roots.real.max() > STRAIGHT_GROWTH * np.abs(roots).max():
        settled = settled_lateral(support, formulation, modes, constant_strain, body, c_axial,
                                  c_bending, omega)
        linear = lateral_linearization(model, c_axial, c_bending, omega, settled)
    out = propagators_of(linear, dt)
    out.flags.writeable = False
    return out
