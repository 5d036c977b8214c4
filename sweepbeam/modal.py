"""One scene of a modal formulation (linear, hdv, naive, proposed): its plan (model, step,
drive rows, kernel inputs, attrs; remembered), its run through the batch kernel and its Dataset.
``simulate`` checks a call's options and comes here; auto runs its choices here directly."""
import math
import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .body import body_of
from .drive import drive_attrs, drive_rows
from .exponential import EXPONENTIAL_RK4, batch_propagators
from .formulations import build_model
from .kernels import batch as kernel_batch
from .kernels.batch import ETDRK4, N_SUMMARY, NEWMARK, RK4, integrate_batch
from .kernels.drive import omega_history
from ._run_limits import check_run, rk4_step_too_long, warn_if_step_too_long
from .status import STATUS_NAMES, Status
from .steps import DEFAULT_OUTPUT_INTERVAL, default_step, scene_step_frequencies, step_and_stride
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


def kernel_inputs(scenes):
    """The per-scene inputs of the kernels for these Scenes, arrays over the batch: the one
    place where a Scene becomes kernel numbers (the frequency scales, L, and the drive rows of
    the spin and base with the table of their spline pieces, sweepbeam/drive.drive_rows)."""
    drive, table = drive_rows(scenes)
    return dict(c_axial=np.array([s.beam.c_axial for s in scenes]),
                c_bending=np.array([s.beam.c_bending for s in scenes]),
                L=np.array([s.beam.L for s in scenes]), drive=drive, table=table,
                # where the exponential integrator linearizes (sweepbeam/exponential.py)
                omega_max=np.array([s.spin.omega_max for s in scenes]))


def integrate_scenes(model, integrator, support, formulation, modes, constant_strain, body,
                     inputs, dt, stride, n_out, record):
    """Integrate a batch of scenes of one modal model (``inputs``: :func:`kernel_inputs`, arrays
    over the batch; ``dt`` and ``stride`` per scene) from rest; returns a dict of the kernel's
    outputs (summary, status, steps, kernel_time, and the histories u2_probe, u1_probe with
    n_out samples each where ``record``, none otherwise).

    Fresh C-contiguous, writeable copies with fixed dtypes, so that every call hits the one
    compiled (and cached) signature of integrate_batch that a sweep warms: Numba types a
    read-only array (as deserialisation may deliver) differently and would compile again.  A
    specialized RK4 model's batches run in lanes whatever their size (idle lanes pad a small
    one), so that a sweep compiles one loop per model, not also the one-scene loop for its
    last, smaller batch (kernels/batch.compiled_loop).  LANES is read here, at the call, so that
    a change of it (sweeps/bench_lanes.py's lanes against none) reaches the sweep.
    """
    n = len(inputs["L"])
    n_state = 2 * (model.m11.shape[0] + model.m22.shape[0])
    n_hist = n_out if record else 0
    out = dict(summary=np.empty((n, N_SUMMARY)), status=np.empty(n, np.int8),
               steps=np.empty(n, np.int64), kernel_time=np.empty(n),
               u2_probe=np.empty((n, n_hist)), u1_probe=np.empty((n, n_hist)))
    f64 = lambda a: np.array(a, dtype=np.float64, order="C")  # noqa: E731
    integrate_batch(model, INTEGRATORS[integrator], f64(inputs["c_axial"]),
                    f64(inputs["c_bending"]), f64(inputs["drive"]), f64(inputs["table"]),
                    f64(dt), np.array(stride, dtype=np.int64, order="C"), f64(inputs["L"]),
                    np.zeros((n, n_state)), int(n_out), out["u2_probe"], out["u1_probe"],
                    out["summary"], out["status"], out["steps"], out["kernel_time"],
                    lanes=kernel_batch.LANES, propagators=batch_propagators(
                        integrator, support, formulation, modes, constant_strain, body,
                        inputs["c_axial"], inputs["c_bending"], inputs["omega_max"], dt))
    return out


# Remembered: a warm call of a scene seen before with the same options builds no model, step,
# drive or spin history again (docs/speed.md, "The whole call").
_plan = lru_cache(maxsize=64)(_make_plan)
