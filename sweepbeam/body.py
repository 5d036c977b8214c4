"""The beam's own additions to the paper's scene, in the modal models (docs/model.md, "Hub,
tip body, damping and flapwise bending").

A scene's body is dimensionless and hashable (:class:`Body`): scenes of a sweep with the same
body share one modal model (:func:`body_of` is the key a sweep groups them by).  Each term below
is derived from the kinetic and potential energy, per rho L (masses), rho L^2 (first moments,
loads) and rho L (geometric stiffness per omega^2), with phi(1), phi2'(1) the mode shapes and the
bending slope at the free end:

- hub radius delta = R / L: the root sits at R from the axis, so a point's radius is R + x and
  its velocity across the beam gains omega R.  The centrifugal load gains delta R1
  (R1 = int phi1), the Euler load delta R2, and the free end's centrifugal tension
  N = rho omega^2 [R (L - x) + (L^2 - x^2) / 2] adds delta int (1 - xi) phi2' phi2'^T to the
  geometric stiffness of HDV (and of the step rules' estimate);
- tip mass mu = m_t / (rho L) at xi = 1, a particle at radius R + L: mu phi(1) phi(1)^T adds to
  m11, m22 and m12, mu (1 + delta) phi(1) to the first moments s1, s2, and its centrifugal pull
  mu (1 + delta) (a constant tension) mu (1 + delta) int phi2' phi2'^T to HDV's kg;
- tip inertia j = J_t / (rho L^3), a rigid body turning with the tip's slope: chordwise its
  angle is theta + u2'(1), so T gains 1/2 J (omega + u2'(1)')^2: j phi2'(1) phi2'(1)^T adds to
  the lateral inertia m22 and j phi2'(1) to the Euler drive s2, and nothing to the centrifugal
  softening (a rigid body turning at omega has no centrifugal force for its own rotation): the
  kernels' -omega^2 m22 q2 would add one, so kg gains j phi2'(1) phi2'(1)^T to cancel it;
- flapwise bending, the deflection along the spin axis: the lateral velocity is u2' alone, so
  there is no Coriolis or Euler coupling (m12 = 0 in the model, whose m12 enters only those
  terms), no Euler drive (s2 = 0) and no -omega^2 m22 softening (kg gains m22 to cancel it); the
  stiffening through the axial strain stays.  A tip body pitching by u2'(1) about the in-plane
  axis, taken as slender (no inertia about the beam's axis, J_t about both others), has the
  rotational energy 1/2 J (u2'(1)'^2 + omega^2 cos^2 u2'(1)): a stiffening omega^2 j phi2'
  phi2'^T, in kg;
- damping: see :func:`damping_matrix`.
"""
from collections import namedtuple

import numpy as np
from scipy.linalg import eigh

Body = namedtuple("Body", ["hub_ratio", "tip_mass_ratio", "tip_inertia_ratio", "damping_ratio",
                           "bending"])
Body.__doc__ = """The dimensionless body of a scene: delta = R / L, mu = m_t / (rho L),
j = J_t / (rho L^3), the damping ratio zeta and the bending plane."""

PAPER_BODY = Body(0.0, 0.0, 0.0, 0.0, "chordwise")


def body_of(scene):
    """The :class:`Body` of a scene: what its modal model depends on beyond support and modes."""
    return Body(float(scene.hub_ratio), float(scene.tip_mass_ratio),
                float(scene.tip_inertia_ratio), float(scene.damping_ratio), scene.bending)


model_key = body_of


def as_body(body):
    """None is the paper's body; anything else must be a :class:`Body`."""
    if body is None:
        return PAPER_BODY
    if not isinstance(body, Body):
        raise ValueError(f"body must be a sweepbeam.body.Body (sweepbeam.body.body_of(scene)) or "
                         f"None; got {body!r}")
    return body


def inertia_and_loads(ints, body):
    """m11, m22, m12, s1, s2 of the body (the paper's arrays themselves for the paper's body)."""
    if body == PAPER_BODY:
        return ints.m11, ints.m22, ints.m12, ints.S1, ints.S2
    delta, mu, j = body.hub_ratio, body.tip_mass_ratio, body.tip_inertia_ratio
    t1, t2, slope = ints.tip_u1, ints.tip_u2, ints.tip_slope2
    m11 = ints.m11 + mu * np.outer(t1, t1)
    m22 = ints.m22 + mu * np.outer(t2, t2) + j * np.outer(slope, slope)
    m12 = ints.m12 + mu * np.outer(t1, t2)
    s1 = ints.S1 + delta * ints.R1 + mu * (1.0 + delta) * t1
    s2 = ints.S2 + delta * ints.R2 + mu * (1.0 + delta) * t2 + j * slope
    if body.bending == "flapwise":
        m12, s2 = np.zeros_like(m12), np.zeros_like(s2)
    return m11, m22, m12, s1, s2


def centrifugal_tension_stiffness(ints, body):
    """int N phi2' phi2'^T per omega^2 with the free end's centrifugal tension N of the body
    (hub and tip mass): HDV's kg, and the step rules' upper estimate of the stiffening."""
    if body == PAPER_BODY:
        return ints.KG
    delta, mu = body.hub_ratio, body.tip_mass_ratio
    return ints.KG + delta * ints.KG_hub + mu * (1.0 + delta) * ints.KG_string


def rotation_correction(ints, body, m22):
    """What kg (per omega^2) gains so that -omega^2 m22 q2 + omega^2 kg q2 is the body's
    softening: the tip inertia's share cancelled chordwise; flapwise all of m22 cancelled, and
    the slender tip body's pitch stiffening (module docstring)."""
    slope = ints.tip_slope2
    rotary = body.tip_inertia_ratio * np.outer(slope, slope)
    if body.bending == "flapwise":
        return m22 + rotary
    return rotary


def first_bending_eigenvalue(k2, m22):
    """lambda_1 of k2 x = lambda m22 x: the first bending frequency at rest is sqrt(c_b lambda_1)."""
    return float(eigh(k2, m22, eigvals_only=True)[0])


def damping_matrix(k2, m22, zeta):
    """D = 2 zeta / sqrt(lambda_1) k2, empty when zeta = 0 (the kernels then skip damping).

    Kelvin-Voigt damping on the curvature rate, beta EI int kappa' phi2'': the lateral force
    beta c_b k2 q2' per rho L^2, with beta = 2 zeta / omega_1 and omega_1 = sqrt(c_b lambda_1) the
    first bending frequency at rest (with the tip body).  c_b varies within a batch, so the model
    carries D and the kernels multiply by sqrt(c_b): beta c_b k2 = sqrt(c_b) D.  Mode n is then
    damped at zeta_n = zeta omega_n / omega_1, and a rigid rotation (no curvature) at all."""
    if zeta == 0.0:
        return np.zeros((0, 0))
    return 2.0 * zeta / np.sqrt(first_bending_eigenvalue(k2, m22)) * k2
