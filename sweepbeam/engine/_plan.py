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

from .. import auto
from ..formulations import build_model
from ..scenes import Beam, ConstantSpin, Scene, SpinUp
from ..steps import step_and_stride, step_frequencies


class ScenePlan:
    def __init__(self, config):
        self.config = config
        self.shape = config.shape
        n_f, n_om, _, n_l = self.shape
        beams = [Beam(L=length, **config.material) for length in config.L]
        self.c_axial = np.array([b.c_axial for b in beams])
        self.c_bending = np.array([b.c_bending for b in beams])
        self.dt = np.empty((n_f, n_om, n_l))
        self.stride = np.empty((n_f, n_om, n_l), np.int64)
        self.omega_axial_max = np.empty((n_f, n_om, n_l))
        self.omega_bending_max = np.empty((n_f, n_om, n_l))
        for f, formulation in enumerate(config.formulations):
            if formulation == auto.AUTO:
                continue  # its steps are per scene (_decide)
            model = build_model(config.support, formulation, *config.modes,
                                config.constant_strain, axial=config.axial)
            for i, omega in enumerate(config.omega_s):
                for k in range(n_l):
                    w_a, w_b = step_frequencies(model, self.c_axial[k], self.c_bending[k], omega,
                                                config.support, config.modes,
                                                config.constant_strain, config.axial)
                    self.omega_axial_max[f, i, k], self.omega_bending_max[f, i, k] = w_a, w_b
                    self.dt[f, i, k], self.stride[f, i, k] = step_and_stride(
                        config.integrator, None if config.dt == "auto" else config.dt, w_a, w_b,
                        config.output_interval)
        # Samples are dt * stride apart: exactly the interval for "auto", the nearest whole
        # number of configured steps otherwise (the same for every scene either way).
        self.sample_interval = (config.output_interval if config.dt == "auto"
                                else config.dt * int(self.stride.flat[0]))
        self.n_out = int(round(config.t_end / self.sample_interval)) + 1
        if self.n_out < 2:
            raise ValueError(f"t_end = {config.t_end} s is shorter than one output interval "
                             f"({self.sample_interval} s)")
        self._decide(beams)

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
