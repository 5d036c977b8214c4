"""The SciPy baseline: the same modal models integrated by ``scipy.integrate.solve_ivp``.

This is the comparison the speed-accuracy chart is drawn against, written the way a careful
user would write it: the :class:`~sweepbeam.kernels.model.ModalModel` that ``simulate`` runs (so
both solve the same equations, in the same dimensionless coordinates q/L), a vectorised NumPy
right-hand side with no Numba, and the analytic Jacobian for the implicit solvers (Radau, BDF,
LSODA), built from the same tangent-stiffness formulas as ``kernels/elastic.py``.  Tests check
both against the kernels to round-off.
"""
import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from .formulations import FORMULATIONS, build_model
from .scenes import Scene, as_modes
from .steps import DEFAULT_OUTPUT_INTERVAL
from ._validation import one_of, positive_finite
from ._variables import dataset_attrs, make_dataset

SOLVERS = ("RK45", "DOP853", "LSODA", "Radau", "BDF")
# Solvers that use the Jacobian (LSODA only once it switches to its stiff method).
IMPLICIT_SOLVERS = ("LSODA", "Radau", "BDF")
# The state is q/L and q'/L: bending amplitudes are O(1e-2), axial ones O(1e-5) and velocities
# O(1e-1) 1/s in the paper's scenes.  The absolute tolerance is set per unit rtol at the size of
# the smallest coordinate that matters (the centrifugal stretch), so rtol alone steers accuracy.
ATOL_PER_RTOL = 1e-5


def spin_rate(t, omega_s, t_s):
    """omega, omega_dot of the spin-up of eq. 42 (t_s > 0) or of constant spin (t_s <= 0)."""
    if t_s <= 0.0 or t >= t_s:
        return omega_s, 0.0
    phase = 2.0 * math.pi * t / t_s
    rate = omega_s / t_s
    return rate * (t - t_s / (2.0 * math.pi) * math.sin(phase)), rate * (1.0 - math.cos(phase))


class ModalEquations:
    """dy/dt and its Jacobian for y = (q1, q2, q1', q2') / L of one scene, in NumPy.

    Every formulation shares  e = g q1 + 1/2 h(q2, q2),  f1 = c_a (k1 q1 + g^T e),
    f2 = c_b k2 q2 + omega^2 kg q2 + c_a (h q2)^T e  (see ``kernels/elastic.py``).
    """

    def __init__(self, model, c_axial, c_bending, omega_s, t_s):
        self.model = model
        self.c_a, self.c_b = float(c_axial), float(c_bending)
        self.omega_s, self.t_s = float(omega_s), float(t_s)
        self.n1 = model.m11.shape[0]
        self.n2 = model.m22.shape[0]
        self.n = self.n1 + self.n2
        # (nu, n2 * n2) view of h, so that h q2 is one matrix-vector product.
        self._h_flat = model.h.reshape(-1, self.n2)

    def strain(self, q1, q2):
        """Strain coordinates e and their slope hq = h q2 (nu x n2)."""
        hq = (self._h_flat @ q2).reshape(-1, self.n2)
        return self.model.g @ q1 + 0.5 * (hq @ q2), hq

    def elastic_forces(self, q1, q2, omega):
        m = self.model
        e, hq = self.strain(q1, q2)
        f1 = self.c_a * (m.k1 @ q1 + m.g.T @ e)
        f2 = self.c_b * (m.k2 @ q2) + omega**2 * (m.kg @ q2) + self.c_a * (hq.T @ e)
        return f1, f2, e, hq

    def tangent_stiffness(self, q1, q2, omega):
        """d(f1, f2)/d(q1, q2): c_a [g hq]^T [g hq] + the stress term c_a e.h in the q2 block."""
        m = self.model
        e, hq = self.strain(q1, q2)
        de = np.hstack([m.g, hq])
        kt = self.c_a * (de.T @ de)
        kt[:self.n1, :self.n1] += self.c_a * m.k1
        kt[self.n1:, self.n1:] += (self.c_b * m.k2 + omega**2 * m.kg
                                   + self.c_a * np.tensordot(e, m.h, axes=1))
        return kt

    def __call__(self, t, y):
        m, n1, n = self.model, self.n1, self.n
        q1, q2, v1, v2 = y[:n1], y[n1:n], y[n:n + n1], y[n + n1:]
        w, wd = spin_rate(t, self.omega_s, self.t_s)
        f1, f2, _, _ = self.elastic_forces(q1, q2, w)
        w2 = w * w
        r1 = w2 * (m.s1 + m.m11 @ q1) + m.m12 @ (2.0 * w * v2 + wd * q2) - f1
        r2 = -wd * m.s2 + w2 * (m.m22 @ q2) - m.m12.T @ (2.0 * w * v1 + wd * q1) - f2
        return np.concatenate([y[n:], m.minv11 @ r1, m.minv22 @ r2])

    def jacobian(self, t, y):
        m, n1, n = self.model, self.n1, self.n
        w, wd = spin_rate(t, self.omega_s, self.t_s)
        # Generalised forces r = -K(q) q-slope + gyroscopic and centrifugal terms, per block.
        dr_dq = -self.tangent_stiffness(y[:n1], y[n1:n], w)
        dr_dq[:n1, :n1] += w * w * m.m11
        dr_dq[n1:, n1:] += w * w * m.m22
        dr_dq[:n1, n1:] += wd * m.m12
        dr_dq[n1:, :n1] -= wd * m.m12.T
        dr_dv = np.zeros((n, n))
        dr_dv[:n1, n1:] = 2.0 * w * m.m12
        dr_dv[n1:, :n1] = -2.0 * w * m.m12.T
        minv = np.zeros((n, n))
        minv[:n1, :n1] = m.minv11
        minv[n1:, n1:] = m.minv22
        jac = np.zeros((2 * n, 2 * n))
        jac[:n, n:] = np.eye(n)
        jac[n:, :n] = minv @ dr_dq
        jac[n:, n:] = minv @ dr_dv
        return jac

    def probe(self, y):
        """Probe deflections (u2, u1) per unit L for states y of shape (2n, ...)."""
        m, n1, n = self.model, self.n1, self.n
        q1, q2 = y[:n1], y[n1:n]
        u2 = m.probe_u2 @ q2
        u1 = m.probe_u1 @ q1 - 0.5 * np.einsum("j...,jm,m...->...", q2, m.probe_u1_quadratic, q2)
        return u2, u1


def solve_scene(scene, formulation="proposed", modes=None, method="RK45", rtol=1e-6, atol=None,
                output_interval=DEFAULT_OUTPUT_INTERVAL, jacobian=True, constant_strain=True):
    """Integrate ``scene`` with ``solve_ivp`` and return the probe history like ``simulate``.

    The output times are those of ``simulate`` with the same output interval: 0, interval, ...,
    t_end.  ``atol`` defaults to ``ATOL_PER_RTOL * rtol`` on the dimensionless state.  Returns an
    ``xarray.Dataset`` with ``u2_probe``, ``u1_probe`` (m) over ``time`` and attrs with the
    solver's counts (nfev, njev, nlu), ``status`` and ``wall_time`` (s, the solve_ivp call).
    """
    if not isinstance(scene, Scene):
        raise ValueError(f"scene must be a sweepbeam.Scene; got {scene!r}")
    if not scene.is_paper_scene:
        # The peer solves the paper's equations with its own spin-up (spin_rate above).
        raise ValueError(f"the SciPy baseline takes the paper's scenes only (a SpinUp or "
                         f"ConstantSpin, a fixed base, no hub, tip body, damping or flapwise "
                         f"bending); got spin {scene.spin.kind!r}, base {scene.base!r}")
    one_of("formulation", formulation, FORMULATIONS)
    one_of("method", method, SOLVERS)
    rtol = positive_finite("rtol", rtol)
    atol = ATOL_PER_RTOL * rtol if atol is None else positive_finite("atol", atol)
    interval = positive_finite("output_interval", output_interval, "s")
    modes = as_modes(modes, scene.support, constant_strain)
    model = build_model(scene.support, formulation, *modes.as_tuple(), bool(constant_strain))
    beam, spin = scene.beam, scene.spin
    eqs = ModalEquations(model, beam.c_axial, beam.c_bending, spin.omega_s, spin.T_s)
    n_out = int(round(scene.t_end / interval)) + 1
    times = np.arange(n_out) * interval
    options = {}
    if jacobian and method in IMPLICIT_SOLVERS:
        options["jac"] = eqs.jacobian
    started = time.perf_counter()
    sol = solve_ivp(eqs, (0.0, times[-1]), np.zeros(2 * eqs.n), method=method, t_eval=times,
                    rtol=rtol, atol=atol, **options)
    elapsed = time.perf_counter() - started
    u2 = np.full(n_out, np.nan)
    u1 = np.full(n_out, np.nan)
    done = sol.y.shape[1]
    u2[:done], u1[:done] = (beam.L * u for u in eqs.probe(sol.y))
    ds = make_dataset({"u2_probe": u2, "u1_probe": u1}, coords={"time": times},
                      attrs=dataset_attrs(f"SciPy baseline: {formulation}, {scene.support} beam",
                                          f"solve_scene(method={method!r})"))
    ds.attrs.update(
        formulation=formulation, support=scene.support, integrator="scipy." + method,
        modes=np.array(modes.as_tuple(), np.int32), rtol=rtol, atol=atol,
        jacobian=int(bool(options)), nfev=int(sol.nfev), njev=int(sol.njev), nlu=int(sol.nlu),
        status="ok" if sol.success else "failed", message=str(sol.message), wall_time=elapsed,
    )
    return ds
