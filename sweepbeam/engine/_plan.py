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
        self._check_work(self.n_steps, max_steps, f"dt down to {float(self.dt.min()):.3g} s")

    def _check_work(self, n_steps, max_steps, steps, at_least=False):
        auto = self.config.dt == "auto"
        check_work(n_steps, max_steps, f"this sweep of {self.n_scenes} scenes",
                   f"t_end = {self.config.t_end:g} s" + (f", {steps}" if steps else "")
                   + (" (the default step, set by grid.L, the material, grid.omega_s and the "
                      "modes)" if auto and steps else ""), at_least)

    @property
    def n_steps(self):
        """Integration steps of the whole sweep (a T_s does not change a scene's step)."""
        n_t = self.shape[2]
        return int(n_t * (self.n_out - 1) * self.stride.astype(object).sum())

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
