"""The four formulations as kernel models (docs/model.md, "The four formulations").

Each builder turns the dimensionless :class:`~sweepbeam.integrals.ModalIntegrals` into the
:class:`~sweepbeam.kernels.model.ModalModel` array bundle that the integrators run; the choice of
formulation lives entirely here, the kernels have one code path for all of them.
"""
from functools import lru_cache

import numpy as np
from scipy.linalg import cho_factor, cho_solve, eigh, solve_triangular

from .body import (Body, as_body, centrifugal_tension_stiffness, damping_matrix,
                   inertia_and_loads, rotation_correction)
from .integrals import modal_integrals
from .kernels.a122 import a122
from .kernels.model import ModalModel, counts_for

FORMULATIONS = ("linear", "hdv", "naive", "proposed")
# Every formulation simulate and sweep run: the modal ones above and the fully nonlinear beam of
# cable elements (sweepbeam/exact.py), which has no modal model.
EXACT = "exact"
PROPOSED = "proposed"  # the seed paper's mode approximation method
# The reduced geometrically exact beam on tangent-angle modes (sweepbeam/elastica.py): no modal
# model of these arrays either.
ELASTICA = "elastica"
ALL_FORMULATIONS = FORMULATIONS + (EXACT, ELASTICA)
# "dynamic": axial modes with their inertia.  "condensed": axial modes solved quasi-statically
# from the axial equation at every evaluation (kernels/motion.py): their frequencies sit far
# above the excitation, and dropping them removes the stiffness that limits an explicit step.
AXIAL_MODELS = ("dynamic", "condensed")

# Singular values below this fraction of the largest are dependent directions of the naive
# strain space (e.g. products of sines that are themselves axial-mode slopes).
_RANK_TOLERANCE = 1e-11


def _no_strain_basis(mu1, mu2):
    return np.zeros((0, mu1)), np.zeros((0, mu2, mu2))


def _projected_strain_basis(ints):
    """Strain coordinates of the proposed method, e = Lc^-1 (A11 q1 + 1/2 A122(q2, q2)).

    KS = Lc Lc^T is factored once; applying Lc^-1 to A11 and A122 makes the strain basis
    orthonormal in the EA inner product, so that the strain energy is EA L |e|^2 / 2 and no
    strain system is solved during a run.
    """
    chol = np.linalg.cholesky(ints.KS)
    g = solve_triangular(chol, ints.A11, lower=True)
    h = solve_triangular(chol, ints.A122.reshape(ints.nu1, -1), lower=True)
    return g, h.reshape(ints.nu1, ints.mu2, ints.mu2)


def _exact_strain_basis(ints):
    """An orthonormal basis of every strain u1,x + 1/2 (u2,x)^2 the modes can make.

    The naive method integrates the von Karman energy without projection; on the Gauss rule that
    is the proposed form with a strain basis spanning the axial slopes and all products of
    bending slopes, so both methods share one kernel.
    """
    root_w = np.sqrt(ints.weights)
    iu, ju = np.triu_indices(ints.mu2)
    columns = np.hstack([ints.dphi1, ints.dphi2[:, iu] * ints.dphi2[:, ju]]) * root_w[:, None]
    u, sing, _ = np.linalg.svd(columns, full_matrices=False)
    u = u[:, sing > _RANK_TOLERANCE * sing[0]]
    g = u.T @ (ints.dphi1 * root_w[:, None])
    return g, a122(np.ascontiguousarray(u), ints.dphi2, root_w)


def _translation_loads(ints, body):
    """The modal loads per unit acceleration of a translating base (kernels/motion.py): the
    integrals of the mode shapes over xi, R1 and R2 (docs/model.md's modal integrals), and a tip
    mass's share mu phi(1) (a translation does not turn the tip body: its inertia takes none)."""
    mu = body.tip_mass_ratio
    if not mu:
        return dict(translation1=ints.R1, translation2=ints.R2)
    return dict(translation1=ints.R1 + mu * ints.tip_u1, translation2=ints.R2 + mu * ints.tip_u2)


def _condensed_axial_basis(m11, m12, s1, k1, g, translation1):
    """The axial eigen-coordinates of a condensed model (kernels/model.py): m11-orthonormal
    eigenvectors phi and eigenvalues of the axial stiffness k1 + g^T g (per c_a), and the arrays
    that couple the axial coordinates p (q1 = phi p) to the rest: g phi, phi^T m12, phi^T s1,
    phi^T translation1.  In p the axial equation is diagonal, so it is solved without a
    factorization per step."""
    stiffness, modes = eigh(k1 + g.T @ g, m11)
    return dict(condensed_modes=modes, condensed_stiffness=stiffness,
                condensed_g=g @ modes, condensed_m12=modes.T @ m12,
                condensed_s1=modes.T @ s1, condensed_translation1=modes.T @ translation1)


def build_model(support: str, formulation: str, mu1: int, mu2: int, nu1: int, nu2: int,
                constant_strain: bool = True, axial: str = "dynamic", specialize: bool = False,
                body: Body | None = None) -> ModalModel:
    """The kernel model of one formulation (cached: scenes of a sweep share it).

    ``axial="condensed"`` gives the same model with its axial modes condensed quasi-statically.
    ``specialize=True`` gives the same model with its mode counts in its compiled type
    (kernels/model.py): faster steps, bit-identical results, one compilation per mode set.
    ``body`` is the scene's dimensionless :class:`~sweepbeam.body.Body` (hub, tip body, damping,
    bending plane; ``sweepbeam.body.body_of(scene)``); None is the paper's.
    """
    if axial not in AXIAL_MODELS:
        raise ValueError(f"axial must be one of {AXIAL_MODELS}; got {axial!r}")
    return _models(support, formulation, mu1, mu2, nu1, nu2, bool(constant_strain), axial,
                   as_body(body))[1 if specialize else 0]


@lru_cache(maxsize=128)
def _models(support, formulation, mu1, mu2, nu1, nu2, constant_strain, axial, body):
    # (generic, specialized) in one entry: a warm call gets the same objects, and the two share
    # their arrays whatever the cache has evicted.
    generic = _build_model(support, formulation, mu1, mu2, nu1, nu2, constant_strain, axial, body)
    return generic, generic._replace(counts=counts_for(mu1, mu2, generic.g.shape[0]))


def _build_model(support, formulation, mu1, mu2, nu1, nu2, constant_strain, axial, body):
    ints = modal_integrals(support, mu1, mu2, nu1, nu2, constant_strain, body.tip_mass_ratio)
    zero1, zero2 = np.zeros((mu1, mu1)), np.zeros((mu2, mu2))
    k1, k2, kg, quadratic = ints.K11, ints.K22, zero2, zero2
    m11, m22, m12, s1, s2 = inertia_and_loads(ints, body)
    if formulation in ("linear", "hdv"):
        g, h = _no_strain_basis(mu1, mu2)
        if formulation == "hdv":
            # q1 are stretch coordinates: u1 = s - 1/2 int_0^x (u2,x)^2 at the probe.
            kg, quadratic = centrifugal_tension_stiffness(ints, body), ints.probe_slope_squares
    elif formulation == "proposed":
        g, h = _projected_strain_basis(ints)
        k1 = zero1
        k2 = ints.A22.T @ cho_solve(cho_factor(ints.KB), ints.A22)
    elif formulation == "naive":
        g, h = _exact_strain_basis(ints)
        k1 = zero1
    else:
        raise ValueError(f"formulation must be one of {FORMULATIONS}; got {formulation!r}")
    if body.tip_inertia_ratio or body.bending == "flapwise":
        kg = kg + rotation_correction(ints, body, m22)
    arrays = dict(
        m11=m11, m22=m22, m12=m12,
        minv11=np.linalg.inv(m11), minv22=np.linalg.inv(m22),
        s1=s1, s2=s2, k1=k1, k2=k2, kg=kg, g=g, h=h,
        damping=damping_matrix(k2, m22, body.damping_ratio),
        probe_u1=ints.probe_u1, probe_u2=ints.probe_u2, probe_u1_quadratic=quadratic,
        condensed_modes=np.zeros((0, 0)), condensed_stiffness=np.zeros(0),
        condensed_g=np.zeros((0, 0)), condensed_m12=np.zeros((0, 0)),
        condensed_s1=np.zeros(0), condensed_translation1=np.zeros(0),
        **_translation_loads(ints, body),
    )
    if axial == "condensed":
        arrays.update(_condensed_axial_basis(m11, m12, s1, k1, g, arrays["translation1"]))
    return ModalModel(counts=(), **{k: np.ascontiguousarray(v, dtype=np.float64)
                                    for k, v in arrays.items()})
