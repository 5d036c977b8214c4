"""The scenes of a sweep: their flat numbering, their steps, and the batches that cover them.

Scenes are numbered in C order over (formulation, omega_s, T_s, L).  Per-scene inputs are derived
from that number when a batch is made, so a sweep of any size holds only per-axis tables here.
The step of a scene depends on its formulation, omega_s and L (not on T_s): it is computed once
per such triple, with the same rules as ``simulate``.

``formulations = ["auto"]``: every scene of that formulation is decided here (sweepbeam/auto.py,
at the config's tolerance, steps dividing the output interval), and its scenes are ordered by
the model they end with, so that each batch runs one model in one compiled loop.  Batches are
ranges of positions in that order (:attr:`ScenePlan.order`); a job carries the flat indices of
its scenes.
"""
from dataclasses import replace

import numpy as np

from .. import auto, exact
from ..formulations import EXACT, build_model
from ..scenes import Beam, ConstantSpin, Scene, SpinUp
from ..steps import RK4_STABILITY_LIMIT, step_and_stride, step_frequencies
from .._validation import check_work, whole_intervals


class ScenePlan:
    def __init__(self, config, max_steps=None):
        """Plan the scenes of ``config``, refusing beyond ``max_steps`` integration steps in all
        (default ``DEFAULT_MAX_STEPS``) before the work of planning grows with the grid."""
        self.config = config
        self.shape = config.shape
        n_f, n_om, n_t, n_l = self.shape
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
        beams = [Beam(L=length, **config.material) for length in config.L]
        self.c_axial = np.array([b.c_axial for b in beams])
        self.c_bending = np.array([b.c_bending for b in beams])
        self.dt = np.empty((n_f, n_om, n_l))
        self.stride = np.empty((n_f, n_om, n_l), np.int64)
        self.omega_axial_max = np.empty((n_f, n_om, n_l))
        self.omega_bending_max = np.empty((n_f, n_om, n_l))
        for f, formulation in enumerate(config.formulations):
            if formulation == auto.AUTO:
                # its steps are per scene (_decide); nothing here applies to it
                self.dt[f] = self.omega_axial_max[f] = self.omega_bending_max[f] = np.nan
                self.stride[f] = 0
                continue
            if formulation == EXACT:
                self._exact_steps(f, beams)
                continue
            model = build_model(config.support, formulation, *config.modes,
                                config.constant_strain, axial=config.axial)
            for i, omega in enumerate(config.omega_s):
                for k in range(n_l):
                    w_a, w_b = step_frequencies(model, self.c_axial[k], self.c_bending[k], omega,
                                                config.support, config.modes,
                                                config.constant_strain, config.axial)
                    dt, stride = step_and_stride(config.integrator, fixed_dt, w_a, w_b,
                                                 config.output_interval)
                    # One scene past the limit is refused by name (and before its stride could
                    # overflow int64).
                    self._check_work(n_t * n_intervals * stride, max_steps,
                                     f"{n_t} scene(s) with omega_s = {omega:g} rad/s, L = "
                                     f"{config.L[k]:g} m: dt = {dt:.3g} s", at_least=True)
                    self.omega_axial_max[f, i, k], self.omega_bending_max[f, i, k] = w_a, w_b
                    self.dt[f, i, k], self.stride[f, i, k] = dt, stride
        self._decide(beams)
        self._check_work(self.n_steps, max_steps,
                         f"dt down to {float(self.scene_dt.min()):.3g} s")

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
                    f"{int(past.sum()) * self.shape[2]} of {self.n_scenes} scenes: they will "
                    f"blow up numerically (classify marks them unstable_step); use a smaller "
                    f"dt, dt = \"auto\", axial = \"condensed\" or integrator = \"newmark\"")
        return found

    def _exact_steps(self, f, beams):
        """Steps of the exact formulation (sweepbeam/exact.py); it has no modal frequencies."""
        cfg = self.config
        self.omega_axial_max[f] = self.omega_bending_max[f] = np.nan
        for i, omega in enumerate(cfg.omega_s):
            for k, beam in enumerate(beams):
                self.dt[f, i, k], self.stride[f, i, k] = exact.step_and_stride(
                    None if cfg.dt == "auto" else cfg.dt, beam, cfg.support, omega,
                    cfg.output_interval)

    def first_jobs(self, done):
        """One single-scene job of each model with scenes left (``done`` by flat index): what
        warms every compiled loop the sweep will run before any worker starts."""
        left = ~done[self.order]
        group = self.scene_model[self.order]
        for m in np.unique(group[left]):
            position = int(np.flatnonzero(left & (group == m))[0])
            yield self.job(position, position + 1)

    def _decide(self, beams):
        """Per-scene models of the "auto" formulations, and the order that groups them."""
        cfg = self.config
        n = self.n_scenes
        # Every scene's step, stride and model (fixed formulations: their config's).
        self.scene_dt = np.broadcast_to(self.dt[:, :, None, :], self.shape).reshape(-1).copy()
        self.scene_stride = np.broadcast_to(self.stride[:, :, None, :],
                                            self.shape).reshape(-1).copy()
        self.error_estimate = np.full(n, np.nan)
        self.error_estimate_strain = np.full(n, np.nan)
        self.models = []  # distinct ModelChoice of the scenes, indexed by scene_model
        fixed = {f: auto.ModelChoice(name, tuple(cfg.modes), cfg.axial, cfg.integrator, np.nan,
                                     cfg.specialize)
                 for f, name in enumerate(cfg.formulations) if name != auto.AUTO}
        self.scene_model = np.empty(n, np.int64)
        index_of = {}
        steps_of = {}
        decisions = {}  # this plan's own: results depend on the config only
        for flat in range(n):
            f, i, j, k = np.unravel_index(flat, self.shape)
            if f in fixed:
                choice = fixed[f]
            else:
                omega, t_s = cfg.omega_s[i], cfg.T_s[j]
                spin = SpinUp(omega, t_s) if omega > 0 and t_s > 0 else ConstantSpin(omega)
                scene = Scene(beams[k], cfg.support, spin, cfg.t_end)
                choice, _, est, _, _ = auto.choose(scene, cfg.tolerance, cfg.output_interval,
                                                   cfg.output_interval, specialize=False,
                                                   decisions=decisions)
                self.scene_dt[flat] = choice.dt
                self.scene_stride[flat] = int(round(cfg.output_interval / choice.dt))
                self.error_estimate[flat] = est.total
                self.error_estimate_strain[flat] = est.strain
            key = (f, choice)
            if key not in index_of:
                index_of[key] = len(self.models)
                self.models.append(choice)
            self.scene_model[flat] = index_of[key]
            steps_of[key] = steps_of.get(key, 0) + cfg.t_end / self.scene_dt[flat]
        # A model of the auto formulation runs specialized when its scenes' steps pay for the
        # compilation (or it is compiled already): the group is the workload.
        for (f, choice), steps in steps_of.items():
            if f not in fixed:
                m = index_of[f, choice]
                self.models[m] = replace(choice, specialize=auto.should_specialize(
                    choice, cfg.support, steps))
        # Positions: scenes of one formulation stay together (C order of the formulation axis);
        # within an auto formulation they are ordered by model (stable, so by flat index next).
        self.order = np.lexsort((np.arange(n), self.scene_model, np.unravel_index(
            np.arange(n), self.shape)[0]))

    def model_names(self):
        """The model string of every scene (flat order); a fixed formulation's step is the
        config's (or steps.py's default, per omega_s and L)."""
        dt = "default" if self.config.dt == "auto" else f"{self.config.dt:.6g}"
        names = np.array([m.name if not np.isnan(m.dt) else
                          m.name.replace("dt=nan", f"dt={dt}") for m in self.models], dtype=object)
        return names[self.scene_model]

    @property
    def n_scenes(self):
        return int(np.prod(self.shape))

    @property
    def times(self):
        return np.arange(self.n_out) * self.sample_interval

    def job(self, start, stop):
        """The integration job of the scenes at positions start..stop-1 (one model)."""
        index = self.order[start:stop]
        f, i, j, k = np.unravel_index(index, self.shape)
        models = np.unique(self.scene_model[index])
        if models.size != 1:
            raise ValueError(f"batch {start}..{stop} spans {models.size} models")
        model = self.models[models[0]]
        cfg = self.config
        return dict(
            support=cfg.support, formulation=model.formulation, modes=model.modes,
            constant_strain=cfg.constant_strain, axial=model.axial, specialize=model.specialize,
            integrator=model.integrator,
            elements=cfg.elements if model.elements is None else model.elements,
            start=int(start), stop=int(stop), index=index,
            c_axial=self.c_axial[k], c_bending=self.c_bending[k],
            omega_s=np.asarray(cfg.omega_s)[i], T_s=np.asarray(cfg.T_s)[j],
            dt=self.scene_dt[index], stride=self.scene_stride[index], L=np.asarray(cfg.L)[k],
            n_out=self.n_out, record=cfg.history_interval is not None)

    def scene_labels(self, start, stop):
        """(formulation, omega_s, T_s, L) of the scenes at positions start..stop-1."""
        cfg = self.config
        return [(cfg.formulations[f], cfg.omega_s[i], cfg.T_s[j], cfg.L[k])
                for f, i, j, k in zip(*np.unravel_index(self.order[start:stop], self.shape))]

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
