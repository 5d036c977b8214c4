"""The scenes of a sweep: their flat numbering, their steps, and the batches that cover them.

Scenes are numbered in C order over (formulation, omega_s, T_s, L).  Per-scene inputs are derived
from that number when a batch is made, so a sweep of any size holds only per-axis tables here.
The step of a scene depends on its formulation, omega_s and L (not on T_s): it is computed once
per such triple, with the same rules as ``simulate``.
"""
import numpy as np

from .. import exact
from ..formulations import EXACT, build_model
from ..scenes import Beam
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
        """One single-scene job of each formulation with scenes left: what warms the kernels."""
        per_formulation = self.n_scenes // self.shape[0]
        for f in range(self.shape[0]):
            todo = np.flatnonzero(~done[f * per_formulation:(f + 1) * per_formulation])
            if todo.size:
                start = f * per_formulation + int(todo[0])
                yield self.job(start, start + 1)

    @property
    def n_scenes(self):
        return int(np.prod(self.shape))

    @property
    def times(self):
        return np.arange(self.n_out) * self.sample_interval

    def job(self, start, stop):
        """The integration job of scenes start..stop-1 (all of one formulation)."""
        f, i, j, k = np.unravel_index(np.arange(start, stop), self.shape)
        if f[0] != f[-1]:
            raise ValueError(f"batch {start}..{stop} spans two formulations")
        cfg = self.config
        return dict(
            support=cfg.support, formulation=cfg.formulations[f[0]], modes=cfg.modes,
            constant_strain=cfg.constant_strain, axial=cfg.axial, specialize=cfg.specialize,
            integrator=cfg.integrator, elements=cfg.elements,
            start=int(start), stop=int(stop),
            c_axial=self.c_axial[k], c_bending=self.c_bending[k],
            omega_s=np.asarray(cfg.omega_s)[i], T_s=np.asarray(cfg.T_s)[j],
            dt=self.dt[f, i, k], stride=self.stride[f, i, k], L=np.asarray(cfg.L)[k],
            n_out=self.n_out, record=cfg.history_interval is not None)

    def scene_labels(self, start, stop):
        """(formulation, omega_s, T_s, L) of scenes start..stop-1, for error reports."""
        cfg = self.config
        return [(cfg.formulations[f], cfg.omega_s[i], cfg.T_s[j], cfg.L[k])
                for f, i, j, k in zip(*np.unravel_index(np.arange(start, stop), self.shape))]

    def batches(self, done, batch_size):
        """(start, stop) ranges of at most batch_size scenes covering every scene not yet done;
        a batch never crosses a formulation (one batch, one modal model)."""
        per_formulation = self.n_scenes // self.shape[0]
        for f in range(self.shape[0]):
            base = f * per_formulation
            todo = np.flatnonzero(~done[base:base + per_formulation]) + base
            if todo.size == 0:
                continue
            # Split into runs of consecutive scenes, then into pieces of batch_size.
            breaks = np.flatnonzero(np.diff(todo) != 1) + 1
            for run in np.split(todo, breaks):
                for first in range(0, run.size, batch_size):
                    piece = run[first:first + batch_size]
                    yield int(piece[0]), int(piece[-1]) + 1
