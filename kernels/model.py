"""The array bundle that describes one modal model to the kernels.

All entries are dimensionless integrals over xi = x / L (see the package docstring): mass blocks
``m11, m22, m12`` (and the inverses of the diagonal blocks, formed once), the first moments ``s1,
s2``, the linear stiffnesses ``k1`` (per c_axial) and ``k2`` (per c_bending), the centrifugal
geometric stiffness ``kg`` (per omega^2; nonzero only for the HDV formulation), and the strain
basis made orthonormal in the EA inner product: ``g`` (nu x mu1) and ``h`` (nu x mu2 x mu2), so
that the strain coordinates are ``e = g q1 + 1/2 h(q2, q2)`` and the membrane energy per
(EA L) is ``|e|^2 / 2``.  The probe vectors turn coordinates into the probe's deflections;
``probe_u1_quadratic`` is the axial shortening term of the stretch coordinates (HDV only).

Axial condensation: a model whose axial modes are condensed quasi-statically carries the
m11-orthonormal eigenvectors ``static_axial_modes`` (mu1 x mu1) of its axial stiffness
``k1 + g^T g`` and their eigenvalues ``static_axial_stiffness`` (per c_axial); a model with axial
inertia (the default) carries empty arrays there.  See :func:`~sweepbeam.kernels.motion.condense_axial`.
"""
from collections import namedtuple

ModalModel = namedtuple(
    "ModalModel",
    [
        "m11", "m22", "m12", "minv11", "minv22", "s1", "s2",
        "k1", "k2", "kg", "g", "h",
        "probe_u1", "probe_u2", "probe_u1_quadratic",
        "static_axial_modes", "static_axial_stiffness",
    ],
)
