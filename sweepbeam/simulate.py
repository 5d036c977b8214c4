"""One scene, one formulation: ``simulate`` returns the probe history as an xarray Dataset."""
import math
import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from . import auto
from .drive import drive_attrs, drive_rows
from .elastica import simulate_elastica
from .exact import simulate_exact
from .formulations import ALL_FORMULATIONS, AXIAL_MODELS, ELASTICA, EXACT, build_model
from .exponential import EXPONENTIAL_RK4, batch_propagators, check_axial
from .kernels.batch import ETDRK4, N_SUMMARY, NEWMARK, RK4, integrate_batch
from .kernels.drive import omega_history
from .body import body_of
from .scenes import Scene, as_modes
from ._run_limits import check_run, rk4_step_too_long, warn_if_step_too_long
from .status import STATUS_NAMES, Status
from .steps import DEFAULT_OUTPUT_INTERVAL, default_step, scene_step_frequencies, step_and_stride
from ._validation import boolean, integer_in_range, max_steps_setting, one_of, positive_finite
from ._variables import dataset_attrs, history_dataset

INTEGRATORS = {"rk4": RK4, "newmark": NEWMARK, EXPONENTIAL_RK4: ETDRK4}


def _initial_state(initial_state, n_state):
    expected = (f"initial_state must be {n_state} finite numbers (q1, q2, q1', q2' in m and "
                f"m/s)")
    if isinstance(initial_state, (str, bytes)):
        raise ValueError(f"{expected}; got {initial_state!r}")
    try:
        y0 = np.asarray(initial_state, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"{expected}; got {initial_state!r}") from None
    if y0.shape != (n_state,) or not np.all(np.isfinite(y0)):
        raise ValueError(f"{expected}; got shape {np.shape(initial_state)}")
    return y0[None, :]


def simulate(scene, formulation="auto", modes=None, integrator=None, dt=None,
             output_every=None, constant_strain=True, initial_state=None, axial="dynamic",
             specialize=None, max_steps=None, elements=None, tolerance=None, quadrature=None):
    """Integrate ``scene`` with one formulation and return its probe history.

    Parameters
    ----------
    scene : Scene
    formulation : "auto" (the default; sweepbeam/auto.py: the cheapest model meeting
        ``tolerance``, the proposed method with the modes, axial model, step and specialization
        it chooses, or the exact beam where the von Karman strain cannot meet it; ``modes``,
        ``dt``, ``output_every``, ``initial_state``, ``elements`` and an ``integrator`` or
        ``axial`` other than the defaults are refused; it takes every scene, hub, tip body,
        damping, flapwise bending, spin history and base included; it says what it chose in
        the attrs ``model`` and ``error_estimate``, and in ``error_estimate_basis`` whether the
        scene lies within the strain model's calibration ("calibrated") or beyond it
        ("extrapolated: <what>", the strain estimate then widened)) | "linear" | "hdv" | "naive" | "proposed" | "exact"
        (the fully nonlinear beam of cable elements, sweepbeam/exact.py: modes, integrator,
        axial, specialize and constant_strain do not apply to it) | "elastica" (the reduced
        geometrically exact cantilever on tangent-angle modes, sweepbeam/elastica.py: ``modes``
        is one mode count, ``quadrature`` its Gauss points; integrator, axial and
        constant_strain do not apply to it)
    tolerance : relative error of the probe's peak and history for "auto" (default 0.01)
    modes : (mu1, mu2, nu1, nu2); default the paper's, (2, 3, 2, 3) cantilever, (2, 3, 3, 3) pinned
    integrator : None (the formulation's default: "rk4", or "etdab3" for "elastica") |
        "rk4" (fixed-step classical Runge-Kutta) | "newmark" (average acceleration) |
        "etdrk4" (exponential RK4, with ``axial="condensed"`` only: the bending modes'
        linearization at the highest spin rate is integrated exactly, so a step past RK4's
        stability limit stays stable and its accuracy is that of the slow motion;
        kernels/exponential.py)
    dt : step in s; default from the model's highest frequency (stability for RK4, and the same
        step for etdrk4, whose gain is the longer step one gives it; accuracy of the stiffest
        bending mode for Newmark), rounded down to divide the output interval
    output_every : output stride in steps; default one sample per 10 ms (with output_every and
        no dt, the default step is shortened to fit a whole number of samples into t_end)
    constant_strain : keep the constant axial strain function of the pinned beam (ablation switch)
    initial_state : optional (q1, q2, q1', q2') in m and m/s; default the beam at rest, undeformed
    axial : "dynamic" (axial modes with inertia) | "condensed" (axial modes follow the bending
        quasi-statically: q1 solves the axial equation without inertia and q1' is its rate, so
        the default RK4 step is set by the bending frequencies alone; q1, q1' of
        ``initial_state`` are then ignored)
    specialize : compile the step loop for this model's mode counts (kernels/model.py): the same
        results to the last bit, a cheaper scene (constant loop lengths, unrolled small
        loops; measured gain in docs/speed.md), and one compilation (then cached on disk) per
        mode set, axial model and integrator.  None (the default) is False, or for "auto": when
        the compilation pays (sweepbeam.auto.should_specialize)
    max_steps : refuse a run of more integration steps than this (default
        ``DEFAULT_MAX_STEPS``, hours of computing: a typo in t_end, dt or L should cost a
        message, not days)
    elements : number of cable elements of the exact beam (formulation "exact" only); default
        converged (sweepbeam/exact.py)
    quadrature : Gauss points of the elastica (formulation "elastica" only); default
        sweepbeam/elastica.py's

    t_end must be a whole number of output intervals (dt * output_every): the run ends exactly
    at t_end or is refused, never rounded to a nearby end time.  A fixed RK4 step past the
    stability limit of the model's highest frequency is warned about, and a run that then
    diverges has status "unstable_step" (the integrator, not the physics, blew up).

    The scene's spin history and base translation drive every formulation (kernels/drive.py).

    Returns an ``xarray.Dataset`` over ``time`` with ``u2_probe``, ``u1_probe`` (m) and ``omega``
    (rad/s, the spin history); attrs record how it was made (the spin's kind and parameters,
    ``t_steady`` the time the spin is steady from, the base acceleration) (with the kernel digest and Numba version), the
    outcome by the names a sweep uses (``status`` "ok", "diverged" or "unstable_step", ``steps``,
    ``t_diverged``, ``kernel_time`` the compiled loop's clock) and ``wall_time``, the whole call.
    """
    started = time.perf_counter()
    if not isinstance(scene, Scene):
        raise ValueError(f"scene must be a sweepbeam.Scene; got {scene!r}")
    one_of("formulation", formulation, ALL_FORMULATIONS + ("auto",))
    if elements is not None and formulation != EXACT:
        raise ValueError(f"elements applies to formulation 'exact' only; got elements = "
                         f"{elements!r} with formulation {formulation!r}")
    if quadrature is not None and formulation != ELASTICA:
        raise ValueError(f"quadrature applies to formulation 'elastica' only; got quadrature = "
                         f"{quadrature!r} with formulation {formulation!r}")
    if formulation == "auto":
        max_steps_setting(max_steps)
        integrator = "rk4" if integrator is None else integrator
        return _simulate_auto(scene, modes, dt, output_every, constant_strain, initial_state,
                              specialize, tolerance, integrator, axial)
    if tolerance is not None:
        raise ValueError("tolerance applies to formulation='auto' only")
    if formulation == EXACT:
        return simulate_exact(scene, elements=elements, dt=dt, output_every=output_every,
                              initial_state=initial_state, max_steps=max_steps)
    if formulation == ELASTICA:
        return simulate_elastica(scene, modes=modes, quadrature=quadrature, dt=dt,
                                 output_every=output_every, initial_state=initial_state,
                                 max_steps=max_steps, specialize=specialize,
                                 **({} if integrator is None else {"integrator": integrator}))
    integrator = "rk4" if integrator is None else integrator
    specialize = False if specialize is None else specialize
    one_of("integrator", integrator, tuple(INTEGRATORS))
    one_of("axial", axial, AXIAL_MODELS)
    check_axial(integrator, axial)
    specialize = boolean("specialize", specialize)
    constant_strain = boolean("constant_strain", constant_strain)
    if dt is not None:
        dt = positive_finite("dt", dt, "s")
    if output_every is not None:
        output_every = integer_in_range("output_every", output_every, 1, 10**9)
    max_steps = max_steps_setting(max_steps)
    modes = as_modes(modes, scene.support, constant_strain)
    return simulate_checked(scene, formulation, modes, integrator, dt, output_every,
                            constant_strain, axial, specialize, max_steps, initial_state, started)


def simulate_checked(scene, formulation, modes, integrator, dt, output_every, constant_strain,
                     axial, specialize, max_steps, initial_state=None, started=None):
    """:func:`simulate` of a modal formulation with options already checked and canonical
    (``modes`` a checked Modes, ``max_steps`` an int, the rest as simulate leaves them): the
    caller vouches for them (sweepbeam/auto.py runs the choices it made), so the plan's key
    holds checked values only (a refused value never reaches it, nor one equal to an accepted
    one)."""
    started = time.perf_counter() if started is None else started
    options = (scene, formulation, modes, integrator, dt, output_every, constant_strain, axial,
               specialize, max_steps)
    plan = _plan(*options)  # a Scene is frozen and made of checked values: hashable
    # on every call, at the caller's line (past simulate and this function)
    warn_if_step_too_long(integrator, plan.dt, plan.omega_max, stacklevel=4)
    n_out, dt = plan.n_out, plan.dt
    y0 = (np.zeros((1, plan.n_state)) if initial_state is None
          else _initial_state(initial_state, plan.n_state) / scene.beam.L)
    hist_u2 = np.empty((1, n_out))
    hist_u1 = np.empty((1, n_out))
    summary = np.empty((1, N_SUMMARY))
    status = np.empty(1, np.int8)
    steps_done = np.empty(1, np.int64)
    wall = np.empty(1)
    integrate_batch(plan.model, INTEGRATORS[integrator], *plan.scene_inputs, y0, n_out,
                    hist_u2, hist_u1, summary, status, steps_done, wall,
                    propagators=plan.propagators)
    times, omega = plan.samples()
    ds = history_dataset(
        {"u2_probe": hist_u2[0], "u1_probe": hist_u1[0], "omega": omega}, times,
        dataset_attrs(plan.title, plan.action))
    code = int(status[0])
    if code == Status.DIVERGED and rk4_step_too_long(integrator, dt, plan.omega_max):
        code = Status.UNSTABLE_STEP  # the integrator, not the physics, blew up
    ds.attrs.update(plan.attrs)
    for name, array in plan.array_attrs.items():
        ds.attrs[name] = array.copy()  # the caller's own, as the histories are
    ds.attrs.update(
        # The outcomes a sweep stores per scene (_variables.SCENE_OUTCOMES), by the same names.
        status=STATUS_NAMES[code], steps=int(steps_done[0]),
        t_diverged=float(steps_done[0] * dt) if code != Status.OK else np.nan,
        kernel_time=float(wall[0]),
        # The whole call as a user waits for it: model, step choice, kernel and this Dataset.
        wall_time=time.perf_counter() - started,
    )
    return ds


@dataclass(frozen=True)
class _Plan:
    """What a run of one scene with one set of options needs before its kernel: the same for
    every call with them (_plan remembers it)."""
    model: object
    n_state: int
    dt: float
    stride: int
    n_out: int
    omega_max: float  # the model's highest frequency: the step's stability limit
    scene_inputs: tuple  # the kernel's per-scene arrays (kernels/batch.integrate_batch)
    propagators: object  # the exponential integrator's matrices of the scene, or None
    # (times, the spin history at them), read-only, for runs of up to _PLAN_SAMPLES samples;
    # None for longer ones (made each call: a plan stays small)
    kept_samples: object
    title: str
    action: str
    attrs: dict  # the attrs that do not depend on the run's outcome (numbers and strings)
    array_attrs: dict  # and those that are arrays (each call copies them)

    def samples(self):
        """(times, omega): the sample times and the spin history at them, omega the caller's
        own (a Dataset's data may be written)."""
        if self.kept_samples is None:
            return _samples(self.scene_inputs, self.n_out, self.dt * self.stride)
        times, omega = self.kept_samples
        return times, omega.copy()


# Plans of up to this many samples keep their times and spin history (16 bytes a sample: at
# most ~20 MB for the 64 plans kept).
_PLAN_SAMPLES = 20_000


def _samples(scene_inputs, n_out, interval):
    times = np.arange(n_out) * interval
    drives, table = scene_inputs[2:4]
    return times, omega_history(drives[0], table, times)


def _make_plan(scene, formulation, modes, integrator, dt, output_every, constant_strain, axial,
               specialize, max_steps):
    """The plan of a call whose options simulate has checked (``modes`` a checked Modes)."""
    body = body_of(scene)
    beam, spin = scene.beam, scene.spin
    model = build_model(scene.support, formulation, *modes.as_tuple(), constant_strain,
                        axial=axial, specialize=specialize, body=body)
    w_axial, w_bend = scene_step_frequencies(scene.support, formulation, modes.as_tuple(),
                                             constant_strain, axial, beam.c_axial,
                                             beam.c_bending, spin.omega_max, body)
    dt_given = dt is not None
    if output_every is None:
        dt, stride = step_and_stride(integrator, dt, w_axial, w_bend, DEFAULT_OUTPUT_INTERVAL)
    else:
        stride = output_every
        if dt is None:  # the default step, shortened to end exactly at t_end
            dt_max = default_step(integrator, w_axial, w_bend)
            dt = scene.t_end / (stride * max(1, math.ceil(scene.t_end / (stride * dt_max)
                                                         - 1e-9)))
    omega_max = max(w_axial, w_bend)
    # u2, u1, omega and time, each held twice while the Dataset is built.
    n_out = check_run(scene, integrator, dt, stride, omega_max, 8, max_steps, dt_given,
                      warn=False)
    drives, table = drive_rows([scene])
    scene_inputs = (np.array([beam.c_axial]), np.array([beam.c_bending]), drives, table,
                    np.array([dt]), np.array([stride], np.int64), np.array([beam.L]))
    propagators = batch_propagators(integrator, scene.support, formulation, modes.as_tuple(),
                                    constant_strain, body, [beam.c_axial], [beam.c_bending],
                                    [spin.omega_max], [dt])
    kept = _samples(scene_inputs, n_out, dt * stride) if n_out <= _PLAN_SAMPLES else None
    # The samples are shared by the calls of this plan: read-only.  Not the kernel's inputs
    # (it only reads them): Numba types a read-only array apart and would compile every loop
    # again for them, beside the writable signature that sweeps run and auto finds cached.
    for array in kept or ():
        array.flags.writeable = False
    attrs = dict(
        formulation=formulation, support=scene.support, integrator=integrator, axial=axial,
        specialize=int(bool(specialize)),
        modes=np.array(modes.as_tuple(), np.int32), mu1=modes.mu1, mu2=modes.mu2,
        nu1=modes.nu1, nu2=modes.nu2, constant_strain=int(bool(constant_strain)),
        dt=dt, output_every=stride, t_end=float((n_out - 1) * (dt * stride)),
        rho=beam.rho, E=beam.E, A=beam.A, I=beam.I, L=beam.L,
        **drive_attrs(scene),
        probe_xi=scene.probe_xi, omega_axial_max=w_axial, omega_bending_max=w_bend,
        hub_radius=scene.hub_radius, tip_mass=scene.tip_mass, tip_inertia=scene.tip_inertia,
        damping_ratio=scene.damping_ratio, bending=scene.bending)
    arrays = {name: value for name, value in attrs.items() if isinstance(value, np.ndarray)}
    for name in arrays:
        del attrs[name]
    return _Plan(model, 2 * (modes.mu1 + modes.mu2), dt, stride, n_out, omega_max,
                 scene_inputs, propagators, kept,
                 f"sweepbeam simulate: {formulation}, {scene.support} beam, L = {beam.L:g} m",
                 f"simulate(formulation={formulation!r}, integrator={integrator!r}, "
                 f"axial={axial!r})", attrs, arrays)


def _simulate_auto(scene, modes, dt, output_every, constant_strain, initial_state, specialize,
                   tolerance, integrator, axial):
    for name, value in (("modes", modes), ("dt", dt), ("initial_state", initial_state)):
        if value is not None:
            raise ValueError(f"{name} cannot be set with formulation='auto' (it chooses the "
                             f"model and runs from rest; name a formulation, e.g. "
                             f"formulation='proposed', to fix it); got {value!r}")
    for name, value, default in (("integrator", integrator, "rk4"), ("axial", axial, "dynamic")):
        if value != default:
            raise ValueError(f"{name} cannot be set with formulation='auto' (it chooses it; name "
                             f"a formulation, e.g. formulation='proposed', to fix it); got "
                             f"{value!r}")
    if constant_strain is not True:
        raise ValueError("constant_strain=False is an ablation of a fixed model, not for 'auto'")
    if specialize is not None and not isinstance(specialize, (bool, np.bool_)):
        raise ValueError(f"specialize must be True, False or None (decide); got {specialize!r}")
    return auto.simulate_auto(scene, auto.DEFAULT_TOLERANCE if tolerance is None else tolerance,
                              output_every, specialize)


# Remembered: a warm call of a scene seen before with the same options builds no model, step,
# drive or spin history again (docs/speed.md, "The whole call").
_plan = lru_cache(maxsize=64)(_make_plan)
