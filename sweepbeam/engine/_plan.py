"""The scenes of a sweep: their flat numbering, their steps, and the batches that cover them.

Scenes are numbered in C order over the config's dims (formulation, then the grid's axes).  A
scene's Scene is made from that number when its batch is made (``SceneGrid.scene``), so a sweep
of any size holds only per-axis tables here.  The step of a scene depends on its model and on the
scalars in :data:`STEP_SCALARS` (not on T_s): it is computed once per distinct (model, frequency
scales, peak spin) over the grid of those axes, with the same rules as ``simulate``.

Scenes sharing a model (:func:`model_key`: formulation, modes, axial model and the body the
scene puts on the beam) run in the same batches, one compiled loop each.  ``formulations =
["auto"]``: every scene of that formulation is decided here (sweepbeam/auto.py, at the config's
tolerance, steps dividing the output interval).  Batches are ranges of positions in the order
that groups the models (:attr:`ScenePlan.order`); a job carries the flat indices of its scenes.
"""
import math
import os

import numpy as np

from .. import auto, elastica, exact
from ..formulations import ELASTICA, EXACT, PROPOSED
from ..steps import RK4_STABILITY_LIMIT, step_and_stride, step_frequency_bounds
from .._run_limits import LONG_RUN_SECONDS, MODAL_STEP_SECONDS, describe_duration
from .._validation import check_work, whole_intervals
from ._batch import kernel_inputs, model_of
from ._grid import UNITS
from ..body import body_of
from ..condensation import default_axial
from ..drive import drive_frequency

# The scalars a scene's step depends on: the model's body (hub_radius, tip body, damping, and
# rho and L through the ratios), the frequency scales EA/(rho L^2), EI/(rho L^4), and the peak
# spin (omega_s; a ripple's amplitude).  A scalar that changes the model or the highest
# frequency belongs here; the others (T_s, T_coast, the ripple's and the base's frequencies
# and amplitudes) only drive the beam.
STEP_SCALARS = ("omega_s", "L", "rho", "E", "A", "I", "hub_radius", "tip_mass", "tip_inertia",
                "damping_ratio", "ripple_amplitude",
                # the drive's frequency, which the default step resolves (drive_frequency)
                "ripple_frequency", "base_ax", "base_ay", "base_az", "base_frequency")


def model_key(choice, scene):
    """The model a scene runs: its formulation, modes, axial model (``choice``) and body
    (sweepbeam.body.body_of: hub ratio, tip ratios, damping, bending plane)."""
    return (choice, body_of(scene))


def _elastica_choice(cfg):
    """The elastica's model in a sweep: its mode count and Gauss points in ``modes``, its own
    integrator (the config's integrator names the modal formulations'), specialized."""
    n = cfg.elastica_modes
    return auto.ModelChoice(ELASTICA, (n, elastica.check_quadrature(cfg.quadrature, n)),
                            elastica.AXIAL, elastica.DEFAULT_INTEGRATOR, np.nan, True)


def _usable_cores():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on every platform (macOS has no affinity)
        return os.cpu_count() or 1


class ScenePlan:
    def __init__(self, config, max_steps=None, threads=None):
        """Plan the scenes of ``config``, refusing beyond ``max_steps`` integration steps in all
        (default ``DEFAULT_MAX_STEPS``) before the work of planning grows with the grid.  An
        "auto" formulation's scenes are decided on ``threads`` threads (default: the cores
        this process may run on)."""
        self.config = config
        self.threads = threads or _usable_cores()
        self.shape = config.shape
        fixed_dt = None if config.dt == "auto" else config.dt
        # Samples are dt * stride apart: exactly the interval for "auto", the nearest whole
        # number of configured steps otherwise (the same for every scene either way).
        if fixed_dt is None:
            self.sample_interval, interval_name = config.output_interval, "the output interval"
        else:
            _, stride = step_and_stride(config.integrator, fixed_dt, 0.0, 0.0,
                                        config.output_interval)
            self.sample_interval, interval_name = fixed_dt * stride, f"dt x {stride} steps"
        n_intervals = whole_intervals(config.t_end, self.sample_interval, interval_name)
        self.n_out = n_intervals + 1
        # Every scene takes at least one step per interval: a cheap bound before any planning.
        self._check_work(self.n_scenes * n_intervals * (1 if fixed_dt is None else stride),
                         max_steps, "" if fixed_dt is None else f"dt = {fixed_dt:g} s",
                         at_least=fixed_dt is None)
        self.grid = config.grid()
        self.dims = config.dims
        # A per-scene axial model (the config gives none) depends on how the load goes on (T_s,
        # a ripple, the base), not only on the step's scalars: every axis is a step axis then.
        self.per_scene_axial = config.axial is None and PROPOSED in config.formulations
        self.step_dims = ("formulation",) + tuple(
            a for a in config.axes if self.per_scene_axial or a in STEP_SCALARS)
        self._fixed = fixed_dt
        self._plan_steps(n_intervals, max_steps)
        self._decide()
        self._check_work(self.n_steps, max_steps,
                         f"dt down to {float(self.scene_dt.min()):.3g} s")

    def _step_index(self, sub):
        """The grid index of the step grid's point ``sub``: the other axes at their first."""
        at = dict(zip(self.step_dims[1:], sub))
        return tuple(at.get(name, 0) for name in self.config.axes)

    @property
    def scenes_per_step(self):
        """Scenes of one formulation that share a point of the step grid."""
        return math.prod(len(v) for a, v in self.config.axes.items() if a not in self.step_dims)

    def _plan_steps(self, n_intervals, max_steps):
        cfg = self.config
        shape = (len(cfg.formulations),) + tuple(len(cfg.axes[a]) for a in self.step_dims[1:])
        self.dt = np.empty(shape)
        self.stride = np.empty(shape, np.int64)
        self.omega_axial_max = np.empty(shape)
        self.omega_bending_max = np.empty(shape)
        self.omega_drive = np.zeros(shape)  # the drive's frequency the default step resolves
        self.step_model = np.zeros(shape, np.int64)  # index into self.models
        self.models = []  # distinct (formulation index, ModelChoice, body) of the scenes
        self._model_index = {}
        for f, formulation in enumerate(cfg.formulations):
            if formulation == auto.AUTO:
                # its steps and models are per scene (_decide); nothing here applies to it
                self.dt[f] = self.omega_axial_max[f] = self.omega_bending_max[f] = np.nan
                self.stride[f] = 0
                continue
            subs = list(np.ndindex(shape[1:]))
            scenes = [self.grid.scene(self._step_index(sub)) for sub in subs]
            keys = [model_key(self._choice(formulation, scene), scene) for scene in scenes]
            for sub, key, scene, (dt, stride, w_a, w_b) in zip(subs, keys, scenes,
                                                               self._steps(keys, scenes)):
                # One point past the limit is refused by name (and before its stride could
                # overflow int64).
                where = ", ".join(f"{a} = {cfg.axes[a][i]:g} {UNITS[a]}"
                                  for a, i in zip(self.step_dims[1:], sub))
                self._check_work(self.scenes_per_step * n_intervals * stride, max_steps,
                                 f"{self.scenes_per_step} scene(s) with {where}: dt = {dt:.3g} s"
                                 if where else f"dt = {dt:.3g} s", at_least=True)
                point = (f,) + sub
                self.dt[point], self.stride[point] = dt, stride
                self.omega_axial_max[point], self.omega_bending_max[point] = w_a, w_b
                self.omega_drive[point] = drive_frequency(scene)
                self.step_model[point] = self._model_id(f, key)

    def _choice(self, formulation, scene):
        """The ModelChoice of a fixed formulation's scene: the config's, its axial model the
        scene's own default where the config gives none (sweepbeam.condensation)."""
        cfg = self.config
        if formulation == ELASTICA:
            return _elastica_choice(cfg)
        axial = cfg.axial
        if axial is None:
            axial = default_axial(scene, formulation, cfg.integrator)
        return auto.ModelChoice(formulation, tuple(cfg.modes), axial, cfg.integrator, np.nan,
                                cfg.specialize)

    def _model_id(self, f, key):
        if (f, key) not in self._model_index:
            self._model_index[f, key] = len(self.models)
            self.models.append((f,) + key)
        return self._model_index[f, key]

    def _steps(self, keys, scenes):
        """(dt, stride, omega_axial_max, omega_bending_max) of each scene (of model ``keys[i]``)
        by simulate's rules: the frequencies of a model's scenes in one call (steps.py's
        frequency_bounds, which gives each scene simulate's numbers)."""
        cfg = self.config
        out = [None] * len(scenes)
        by_model = {}
        for i, key in enumerate(keys):
            by_model.setdefault(key, []).append(i)
        for (choice, body), points in by_model.items():
            if choice.formulation == EXACT:  # no modal frequencies
                for i in points:
                    scene = scenes[i]
                    dt, stride = exact.step_and_stride(self._fixed, scene.beam, cfg.support,
                                                       exact.string_speed(scene),
                                                       cfg.output_interval,
                                                       drive_frequency(scene))
                    out[i] = (dt, stride, np.nan, np.nan)
                continue
            if choice.formulation == ELASTICA:  # no axial frequencies
                model = elastica.build_model(*choice.modes, body)
                for i in points:
                    beam, omega_max = scenes[i].beam, scenes[i].spin.omega_max
                    dt, stride = elastica.step_and_stride(
                        model, beam, omega_max, choice.integrator, self._fixed, None, cfg.t_end,
                        cfg.output_interval)
                    out[i] = (dt, stride, np.nan, elastica.highest_frequency(
                        model, beam.c_bending, omega_max))
                continue
            model = model_of(cfg.support, choice.formulation, choice.modes, cfg.constant_strain,
                             choice.axial, False, body)
            beams = [scenes[i].beam for i in points]
            w_a, w_b = step_frequency_bounds(
                model, [b.c_axial for b in beams], [b.c_bending for b in beams],
                [scenes[i].spin.omega_max for i in points], cfg.support, cfg.modes,
                cfg.constant_strain, choice.axial, body)
            for i, a, b in zip(points, w_a.tolist(), w_b.tolist()):
                out[i] = step_and_stride(cfg.integrator, self._fixed, a, b,
                                         cfg.output_interval,
                                         drive_frequency(scenes[i])) + (a, b)
        return out

    def over_grid(self, step_array):
        """A per-scene (flat) copy of an array over the step grid."""
        keep = [d in self.step_dims for d in self.dims]
        expanded = step_array.reshape([n if k else 1 for n, k in zip(self.shape, keep)])
        return np.broadcast_to(expanded, self.shape).reshape(-1).copy()

    def _check_work(self, n_steps, max_steps, steps, at_least=False):
        auto = self.config.dt == "auto"
        check_work(n_steps, max_steps, f"this sweep of {self.n_scenes} scenes",
                   f"t_end = {self.config.t_end:g} s" + (f", {steps}" if steps else "")
                   + (" (the default step, set by grid.L, the material, grid.omega_s and the "
                      "modes)" if auto and steps else ""), at_least)

    @property
    def n_steps(self):
        """Integration steps of the whole sweep."""
        return int((self.n_out - 1) * self.scene_stride.astype(object).sum())

    def warnings(self):
        """What the user should know before the run: messages, one per concern."""
        cfg, found = self.config, []
        late = [t for t in cfg.T_s if t > cfg.t_end]
        if late:
            found.append(f"T_s = {', '.join(f'{t:g}' for t in late)} s > t_end = "
                         f"{cfg.t_end:g} s: those scenes end before the spin is steady, so "
                         f"their steady_mean and steady_std are NaN")
        if cfg.integrator == "rk4" and cfg.dt != "auto":
            ratio = self.dt * np.maximum(self.omega_axial_max, self.omega_bending_max)
            past = ratio > RK4_STABILITY_LIMIT
            if past.any():
                found.append(
                    f"dt = {cfg.dt:g} s is past RK4's stability limit (dt * omega_max > "
                    f"{RK4_STABILITY_LIMIT}, up to {ratio.max():.3g}) for "
                    f"{int(past.sum()) * self.scenes_per_step} of {self.n_scenes} scenes: they will "
                    f"blow up numerically (classify marks them unstable_step); use a smaller "
                    f"dt, dt = \"auto\", axial = \"condensed\" or integrator = \"newmark\"")
        seconds = self.n_steps * MODAL_STEP_SECONDS / self.threads
        if seconds > LONG_RUN_SECONDS:  # said before it starts; the progress shows the rest
            found.append(f"this sweep will take {self.n_steps:.3g} integration steps of its "
                         f"fixed formulations, about {describe_duration(seconds)} on "
                         f"{self.threads} core(s) at ~{MODAL_STEP_SECONDS * 1e9:.3g} ns a step "
                         f"(more with many modes or the exact beam, ~10x a step; auto's rows "
                         f"besides)")
        return found

    def first_jobs(self, done):
        """One single-scene job of each model with scenes left (``done`` by flat index): what
        warms every compiled loop the sweep will run before any worker starts."""
        left = ~done[self.order]
        group = self.scene_model[self.order]
        for m in np.unique(group[left]):
            position = int(np.flatnonzero(left & (group == m))[0])
            yield self.job(position, position + 1)

    @property
    def auto_max_dt(self):
        """The longest step auto may take: simulate's (up to 4 output intervals, dividing
        t_end), so that a sweep's scene is its simulate call; with histories, the interval,
        so that every scene samples on the sweep's one time axis."""
        cfg = self.config
        if cfg.history_interval is not None:
            return cfg.output_interval
        return auto.largest_dividing_step(cfg.t_end, cfg.output_interval)

    def _decide(self):
        """Per-scene models of the "auto" formulations, and the order that groups the models.

        An auto scene is grouped by the model the atlas proposes for it (sweepbeam/auto/, its
        decision before any run; the scenes it cannot decide so, by runs, form a group of their
        own); the decisions themselves, with their shadow runs and escalations, run in the
        batches' tasks (sweepbeam/auto/_batch.py), on the workers, and are checkpointed with
        the batches' results, so that a resume never decides again.  The steps and models here
        are the proposals'; the dataset takes each scene's from its batch."""
        cfg = self.config
        n = self.n_scenes
        # Every scene's step, stride and model (fixed formulations: from the step grid).
        self.scene_dt = self.over_grid(self.dt)
        self.scene_stride = self.over_grid(self.stride)
        self.scene_model = self.over_grid(self.step_model)
        per_formulation = n // len(cfg.formulations)
        for f, name in enumerate(cfg.formulations):
            if name != auto.AUTO:
                continue
            for flat in range(f * per_formulation, (f + 1) * per_formulation):
                scene = self.scene(flat)
                proposal = auto.propose(scene, cfg.tolerance, self.auto_max_dt,
                                        cfg.output_interval)
                choice = auto.BY_RUNS if proposal is None else proposal.choice
                if proposal is not None:
                    self.scene_dt[flat] = choice.dt
                    self.scene_stride[flat] = auto.stride(choice.dt, cfg.output_interval)
                else:  # its step is known once it is decided: at least the interval's
                    self.scene_dt[flat] = cfg.output_interval
                    self.scene_stride[flat] = 1
                self.scene_model[flat] = self._model_id(f, model_key(choice, scene))
        # Positions: scenes of one formulation stay together (C order of the formulation axis);
        # within it they are ordered by model (stable, so by flat index next).
        self.order = np.lexsort((np.arange(n), self.scene_model, np.unravel_index(
            np.arange(n), self.shape)[0]))

    def scene(self, flat):
        """The Scene of the scene with flat index ``flat`` (made now, held by nobody)."""
        return self.grid.scene(np.unravel_index(int(flat), self.shape)[1:])

    def model_names(self):
        """The model string of every scene (flat order); a fixed formulation's step is the
        config's (or steps.py's default, per point of the step grid)."""
        dt = "default" if self.config.dt == "auto" else f"{self.config.dt:.6g}"
        elements = self.config.elements or "default"

        def name(model):
            if not np.isnan(model.dt):
                return model.name
            if model.formulation == EXACT:  # the exact beam's own integrator and mesh
                return f"exact elements={elements} generalized_alpha dt={dt}"
            return model.name.replace("dt=nan", f"dt={dt}")

        names = np.array([name(m) for _, m, _ in self.models], dtype=object)
        return names[self.scene_model]

    @property
    def n_scenes(self):
        return int(np.prod(self.shape))

    @property
    def times(self):
        return np.arange(self.n_out) * self.sample_interval

    def job(self, start, stop):
        """The integration job of the scenes at positions start..stop-1 (one model): their
        Scenes are made here, and their kernel inputs from them (_batch.kernel_inputs)."""
        index = self.order[start:stop]
        models = np.unique(self.scene_model[index])
        if models.size != 1:
            raise ValueError(f"batch {start}..{stop} spans {models.size} models")
        f, model, body = self.models[models[0]]
        cfg = self.config
        scenes = [self.grid.scene(at) for at in zip(*np.unravel_index(index, self.shape)[1:])]
        if cfg.formulations[f] == auto.AUTO:
            return dict(
                support=cfg.support, formulation=auto.AUTO, start=int(start), stop=int(stop),
                index=index, scenes=scenes, tolerance=cfg.tolerance,
                output_interval=cfg.output_interval, n_out=self.n_out,
                record=cfg.history_interval is not None, max_dt=self.auto_max_dt,
                **kernel_inputs(scenes))
        return dict(
            support=cfg.support, formulation=model.formulation, modes=model.modes,
            constant_strain=cfg.constant_strain, axial=model.axial, specialize=model.specialize,
            integrator=model.integrator,
            elements=cfg.elements if model.elements is None else model.elements, body=body,
            start=int(start), stop=int(stop), index=index,
            dt=self.scene_dt[index], stride=self.scene_stride[index],
            n_out=self.n_out, record=cfg.history_interval is not None,
            **kernel_inputs(scenes))

    def scene_labels(self, start, stop):
        """'(formulation, axis=value, ...)' of the scenes at positions start..stop-1."""
        cfg = self.config
        labels = []
        for flat in self.order[start:stop]:
            f, *at = np.unravel_index(flat, self.shape)
            axes = ", ".join(f"{a}={v[i]:g}" for (a, v), i in zip(cfg.axes.items(), at))
            labels.append(f"({cfg.formulations[f]}, {axes})")
        return labels

    def batches(self, done, batch_size):
        """(start, stop) position ranges of at most batch_size scenes covering every scene not
        yet done (``done`` by flat index); a batch never crosses a model (one compiled loop)."""
        done = done[self.order]
        group = self.scene_model[self.order]
        todo = np.flatnonzero(~done)
        if todo.size == 0:
            return
        # Split into runs of consecutive positions of one model, then into pieces of batch_size.
        breaks = np.flatnonzero((np.diff(todo) != 1) | (np.diff(group[todo]) != 0)) + 1
        for run in np.split(todo, breaks):
            for first in range(0, run.size, batch_size):
                piece = run[first:first + batch_size]
                yield int(piece[0]), int(piece[-1]) + 1
