"""The exponential integrator's matrices of one scene (kernels/exponential.py has the scheme).

A is the lateral block of the condensed model's state derivative linearized at q2 = q2' = 0 at
the scene's highest spin rate (the steady rate of a spin-up, where the bending modes are
stiffest and the run spends most of its time): its eigenvalues are the bending frequencies
+-i omega_j there, the Coriolis coupling of the condensed axial motion included.  Any A gives a
consistent fourth-order scheme (the remainder N = f - A z carries the rest); this one leaves in N
only what varies on the slow modes' time scale: the spin's change and the large deflection.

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


def phi_functions(z, count=3):
    """(e^Z, phi_1(Z), ..., phi_count(Z)) of a square matrix Z."""
    m = z.shape[0]
    block = np.zeros(((count + 1) * m, (count + 1) * m))
    block[:m, :m] = z
    for k in range(count):
        block[k * m:(k + 1) * m, (k + 1) * m:(k + 2) * m] = np.eye(m)
    top = expm(block)[:m]
    return tuple(top[:, k * m:(k + 1) * m] for k in range(count + 1))


def lateral_linearization(model, c_axial, c_bending, omega):
    """A (2 mu2 x 2 mu2): d(q2', q2'')/d(q2, q2') of a condensed model at rest at spin ``omega``."""
    m = 2 * model.m22.shape[0]
    out = np.empty((m, m))
    lateral_jacobian(model, float(c_axial), float(c_bending), float(omega),
                     workspace_buffer(model), out)
    return out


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
    out = propagators_of(lateral_linearization(model, c_axial, c_bending, omega), dt)
    out.flags.writeable = False
    return out
