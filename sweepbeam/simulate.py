"""One scene, one formulation: ``simulate`` returns the probe history as an xarray Dataset."""
import datetime as _dt
import time

import numpy as np
import xarray as xr

from .formulations import AXIAL_MODELS, FORMULATIONS, build_model
from .kernels.batch import N_SUMMARY, NEWMARK, RK4, STATUS_DIVERGED, integrate_batch
from .kernels.spin import spin_history
from .scenes import Scene, as_modes
from .steps import DEFAULT_OUTPUT_INTERVAL, default_step, step_and_stride, step_frequencies
from ._validation import integer_in_range, one_of, positive_finite
from ._version import __version__

INTEGRATORS = {"rk4": RK4, "newmark": NEWMARK}
# Status codes of a scene: simulate and sweep set the first two, sweepbeam.classify the others.
STATUS_NAMES = ("ok", "diverged", "inaccurate", "unstable_step", "unverified")


def _initial_state(initial_state, n_state):
    if initial_state is None:
        return np.zeros((1, n_state))
    y0 = np.asarray(initial_state, dtype=float).reshape(-1)
    if y0.shape != (n_state,) or not np.all(np.isfinite(y0)):
        raise ValueError(f"initial_state must be {n_state} finite numbers (q1, q2, q1', q2' in m "
                         f"and m/s); got shape {np.shape(initial_state)}")
    return y0[None, :]


def simulate(scene, formulation="proposed", modes=None, integrator="rk4", dt=None,
             output_every=None, constant_strain=True, initial_state=None, axial="dynamic",
             specialize=None, tolerance=None):
    """Integrate ``scene`` with one formulation and return its probe history.

    Parameters
    ----------
    scene : Scene
    formulation : "linear" | "hdv" | "naive" | "proposed" | "auto" (sweepbeam/auto.py: the
        cheapest modal model meeting ``tolerance``; it chooses modes, axial, integrator, dt and
        specialize itself (``integrator`` and ``axial`` are then not read; ``modes``, ``dt``,
        ``output_every``, ``initial_state`` are refused), and says what it chose in the attrs
        ``model`` and ``error_estimate``)
    tolerance : relative error of the probe's peak and history for "auto" (default 0.01)
    modes : (mu1, mu2, nu1, nu2); default the paper's, (2, 3, 2, 3) cantilever, (2, 3, 3, 3) pinned
    integrator : "rk4" (fixed-step classical Runge-Kutta) | "newmark" (average acceleration)
    dt : step in s; default from the model's highest frequency (stability for RK4, accuracy of
        the stiffest bending mode for Newmark), rounded down to divide the output interval
    output_every : output stride in steps; default one sample per 10 ms
    constant_strain : keep the constant axial strain function of the pinned beam (ablation switch)
    initial_state : optional (q1, q2, q1', q2') in m and m/s; default the beam at rest, undeformed
    axial : "dynamic" (axial modes with inertia) | "condensed" (axial modes follow the bending
        quasi-statically: q1 solves the axial equation without inertia and q1' is its rate, so
        the default RK4 step is set by the bending frequencies alone; q1, q1' of
        ``initial_state`` are then ignored)
    specialize : compile the step loop for this model's mode counts (kernels/model.py): the same
        results to the last bit, a scene 2.6-5.9 times cheaper on the paper's examples
        (docs/speed.md), and one compilation (about a minute, then cached on disk) per mode
        set, axial model and integrator.  None (the default) is False, or for "auto": when
        the compilation pays (sweepbeam.auto.should_specialize)

    Returns an ``xarray.Dataset`` over ``time`` with ``u2_probe``, ``u1_probe`` (m) and ``omega``
    (rad/s); attrs record how it was made and ``status`` ("ok" or "diverged").
    """
    if not isinstance(scene, Scene):
        raise ValueError(f"scene must be a sweepbeam.Scene; got {scene!r}")
    if formulation == "auto":
        return _simulate_auto(scene, modes, dt, output_every, constant_strain, initial_state,
                              specialize, tolerance)
    if tolerance is not None:
        raise ValueError("tolerance applies to formulation='auto' only")
    specialize = False if specialize is None else specialize
    one_of("formulation", formulation, FORMULATIONS + ("auto",))
    one_of("integrator", integrator, tuple(INTEGRATORS))
    one_of("axial", axial, AXIAL_MODELS)
    if not isinstance(specialize, (bool, np.bool_)):
        raise ValueError(f"specialize must be True or False; got {specialize!r}")
    modes = as_modes(modes, scene.support, constant_strain)
    beam, spin = scene.beam, scene.spin
    model = build_model(scene.support, formulation, *modes.as_tuple(), bool(constant_strain),
                        axial=axial, specialize=bool(specialize))
    w_axial, w_bend = step_frequencies(model, beam.c_axial, beam.c_bending, spin.omega_s,
                                       scene.support, modes.as_tuple(), constant_strain, axial)
    if dt is not None:
        dt = positive_finite("dt", dt, "s")
    if output_every is None:
        dt, stride = step_and_stride(integrator, dt, w_axial, w_bend, DEFAULT_OUTPUT_INTERVAL)
    else:
        stride = integer_in_range("output_every", output_every, 1, 10**9)
        dt = default_step(integrator, w_axial, w_bend) if dt is None else dt
    n_out = int(round(scene.t_end / (dt * stride))) + 1
    if n_out < 2:
        raise ValueError(f"t_end = {scene.t_end} s is shorter than one output interval "
                         f"(dt * output_every = {dt * stride} s)")
    n_state = 2 * (modes.mu1 + modes.mu2)
    y0 = _initial_state(initial_state, n_state) / beam.L
    hist_u2 = np.empty((1, n_out))
    hist_u1 = np.empty((1, n_out))
    summary = np.empty((1, N_SUMMARY))
    status = np.empty(1, np.int8)
    steps_done = np.empty(1, np.int64)
    wall = np.empty(1)
    started = time.perf_counter()
    integrate_batch(model, INTEGRATORS[integrator], np.array([beam.c_axial]),
                    np.array([beam.c_bending]), np.array([spin.omega_s]), np.array([spin.T_s]),
                    np.array([dt]), np.array([stride], np.int64), np.array([beam.L]), y0, n_out,
                    hist_u2, hist_u1, summary, status, steps_done, wall)
    elapsed = time.perf_counter() - started
    times = np.arange(n_out) * (dt * stride)
    ds = xr.Dataset(
        {
            "u2_probe": ("time", hist_u2[0], {"units": "m", "long_name": "lateral deflection of the probe"}),
            "u1_probe": ("time", hist_u1[0], {"units": "m", "long_name": "axial deflection of the probe"}),
            "omega": ("time", spin_history(times, spin.omega_s, spin.T_s),
                      {"units": "rad/s", "long_name": "angular speed of the base"}),
        },
        coords={"time": ("time", times, {"units": "s", "long_name": "time"})},
    )
    ds.attrs.update(
        formulation=formulation, support=scene.support, integrator=integrator, axial=axial,
        specialize=int(bool(specialize)),
        modes=np.array(modes.as_tuple(), np.int32), mu1=modes.mu1, mu2=modes.mu2,
        nu1=modes.nu1, nu2=modes.nu2, constant_strain=int(bool(constant_strain)),
        dt=dt, output_every=stride, t_end=float(times[-1]),
        status=STATUS_NAMES[STATUS_DIVERGED] if status[0] == STATUS_DIVERGED else "ok",
        steps_done=int(steps_done[0]), time_diverged=float(steps_done[0] * dt) if status[0] else np.nan,
        rho=beam.rho, E=beam.E, A=beam.A, I=beam.I, L=beam.L,
        spin="spin_up" if spin.T_s > 0 else "constant", omega_s=spin.omega_s, T_s=spin.T_s,
        probe_xi=scene.probe_xi, omega_axial_max=w_axial, omega_bending_max=w_bend,
        wall_time=elapsed, kernel_time=float(wall[0]), software="sweepbeam " + __version__,
        created=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    )
    return ds


def _simulate_auto(scene, modes, dt, output_every, constant_strain, initial_state, specialize,
                   tolerance):
    from . import auto

    for name, value in (("modes", modes), ("dt", dt), ("initial_state", initial_state)):
        if value is not None:
            raise ValueError(f"{name} cannot be set with formulation='auto' (it chooses the "
                             f"model and runs from rest); got {value!r}")
    if constant_strain is not True:
        raise ValueError("constant_strain=False is an ablation of a fixed model, not for 'auto'")
    if specialize is not None and not isinstance(specialize, (bool, np.bool_)):
        raise ValueError(f"specialize must be True, False or None (decide); got {specialize!r}")
    return auto.simulate_auto(scene, auto.DEFAULT_TOLERANCE if tolerance is None else tolerance,
                              output_every, specialize)
