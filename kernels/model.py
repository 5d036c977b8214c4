"""The array bundle that describes one modal model to the kernels.

All entries are dimensionless integrals over xi = x / L (see the package docstring): mass blocks
``m11, m22, m12`` (and the inverses of the diagonal blocks, formed once), the first moments ``s1,
s2``, the linear stiffnesses ``k1`` (per c_axial) and ``k2`` (per c_bending), the centrifugal
geometric stiffness ``kg`` (per omega^2; nonzero only for the HDV formulation), and the strain
basis made orthonormal in the EA inner product: ``g`` (nu x mu1) and ``h`` (nu x mu2 x mu2), so
that the strain coordinates are ``e = g q1 + 1/2 h(q2, q2)`` and the membrane energy per
(EA L) is ``|e|^2 / 2``.  The probe vectors turn coordinates into the probe's deflections;
``probe_u1_quadratic`` is the axial shortening term of the stretch coordinates (HDV only).
``damping`` is D = 2 zeta / sqrt(lambda_1) k2 of a damped model (the lateral damping force is
sqrt(c_bending) D q2', Kelvin-Voigt on the curvature rate: sweepbeam/body.py), empty (0 x 0) when
undamped, and the kernels then skip it.  A hub, a tip body and flapwise bending are folded into
m, s and kg (sweepbeam/body.py), so the kernels do not see them.
``translation1, translation2`` (mu1, mu2) are the integrals of the mode shapes, the modal loads
per unit base acceleration of a translating base (kernels/motion.py).

Axial condensation: a model whose axial modes are condensed quasi-statically carries the
m11-orthonormal eigenvectors ``condensed_modes`` phi (mu1 x mu1) of its axial stiffness
``k1 + g^T g``, their eigenvalues ``condensed_stiffness`` (per c_axial), and the couplings in the
axial eigen-coordinates p (q1 = phi p): ``condensed_g = g phi``, ``condensed_m12 = phi^T m12``,
``condensed_s1 = phi^T s1``, ``condensed_translation1 = phi^T translation1`` (phi^T m11 phi = I,
so m11 drops out); a model with axial inertia (the
default) carries empty arrays there.  See :func:`~sweepbeam.kernels.motion.condense_axial`.

Mode counts: ``counts`` is ``()`` for a model whose kernels read the mode counts (mu1, mu2, nu)
from its arrays at run time, or ``(zeros(mu1), zeros(mu2), zeros(nu))`` as tuples, which puts
the counts into the model's Numba type: the kernels are then compiled for these counts, every
loop has a constant trip count and the compiler unrolls the small ones.  Same arithmetic in the
same order, so the results are bit-identical; one compilation per mode set (cached on disk).
"""
from collections import namedtuple

from numba.extending import overload

ModalModel = namedtuple(
    "ModalModel",
    [
        "m11", "m22", "m12", "minv11", "minv22", "s1", "s2",
        "k1", "k2", "kg", "g", "h", "damping",
        "probe_u1", "probe_u2", "probe_u1_quadratic",
        "condensed_modes", "condensed_stiffness",
        "condensed_g", "condensed_m12", "condensed_s1",
        "translation1", "translation2", "condensed_translation1",
        "counts",
    ],
)


def counts_for(mu1, mu2, nu):
    """The ``counts`` entry of a model compiled for its mode counts."""
    return ((0,) * mu1, (0,) * mu2, (0,) * nu)


def is_condensed(model):
    """Whether the model's axial modes are condensed (its condensed_* arrays are filled)."""
    return model.condensed_modes.shape[0] > 0


@overload(is_condensed, inline="always")
def _is_condensed(model):
    return is_condensed


def mode_counts(model):
    """(mu1, mu2, nu): axial modes, bending modes, strain coordinates."""
    return model.m11.shape[0], model.m22.shape[0], model.g.shape[0]


@overload(mode_counts, inline="always")
def _mode_counts(model):
    counts = model.types[model.fields.index("counts")]
    if len(counts) == 0:
        return mode_counts
    mu1, mu2, nu = (len(c) for c in counts)
    return lambda model: (mu1, mu2, nu)
