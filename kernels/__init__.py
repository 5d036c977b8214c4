"""The numeric core of sweepbeam: Numba-jitted kernels on plain arrays and floats.

Nothing here imports from ``sweepbeam`` or holds Python objects; every kernel can be called and
tested with NumPy arrays.  The jit options live in :mod:`sweepbeam.kernels.accelerate`.

State convention shared by all kernels: coordinates are made dimensionless by the beam length,
``qhat = q / L``, and forces are divided by ``rho L^2``.  A scene then enters only through two
squared frequency scales, ``c_axial = EA / (rho L^2)`` and ``c_bending = EI / (rho L^4)``, and its
spin profile; the modal matrices in :class:`~sweepbeam.kernels.model.ModalModel` are the
dimensionless integrals over xi = x / L, shared by every length and material in a sweep.
"""
