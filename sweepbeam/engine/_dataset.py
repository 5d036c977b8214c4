"""The sweep's results: flat per-scene arrays while it runs, one CF-annotated Dataset at the end."""
import datetime as _dt

import numpy as np
import xarray as xr

from ..kernels.batch import (N_SUMMARY, STATUS_DIVERGED, STEADY_MEAN, STEADY_STD, T_U2_MIN,
                            U2_MAX, U2_MIN)
from ..modes import SUPPORTS
from ..auto import AUTO
from ..simulate import STATUS_NAMES
from .._version import __version__

DIMS = ("formulation", "omega_s", "T_s", "L")
STEP_DIMS = ("formulation", "omega_s", "L")  # the step does not depend on T_s

SUMMARIES = {
    "u2_min": (U2_MIN, "m", "minimum lateral deflection of the probe"),
    "u2_max": (U2_MAX, "m", "maximum lateral deflection of the probe"),
    "t_u2_min": (T_U2_MIN, "s", "time of the minimum lateral deflection of the probe"),
    "steady_mean": (STEADY_MEAN, "m", "mean lateral deflection of the probe for t >= T_s"),
    "steady_std": (STEADY_STD, "m",
                   "standard deviation of the lateral deflection of the probe for t >= T_s"),
}


class SceneResults:
    """Outputs of every scene by flat index, and which scenes are done."""

    def __init__(self, plan):
        n, n_hist = plan.n_scenes, plan.n_out if plan.config.history_interval is not None else 0
        self.plan = plan
        self.done = np.zeros(n, bool)
        self.summary = np.full((n, N_SUMMARY), np.nan)
        self.status = np.zeros(n, np.int8)
        self.steps = np.zeros(n, np.int64)
        self.wall_time = np.full(n, np.nan)
        self.u2_probe = np.full((n, n_hist), np.nan)
        self.u1_probe = np.full((n, n_hist), np.nan)

    def store(self, out):
        """Keep one batch's outputs; a ValueError if they do not fit (a foreign checkpoint).
        start..stop are positions in the plan's order (grouped by model)."""
        start, stop = out["start"], out["stop"]
        if not 0 <= start < stop <= self.done.size:
            raise ValueError(f"batch {start}..{stop} is outside the sweep's "
                             f"{self.done.size} scenes")
        index = self.plan.order[start:stop]
        for name in ("summary", "status", "steps", "wall_time", "u2_probe", "u1_probe"):
            target = getattr(self, name)
            if out[name].shape != target[index].shape:
                raise ValueError(f"batch {start}..{stop}: {name} has shape {out[name].shape}, "
                                 f"expected {target[index].shape}")
            target[index] = out[name]
        self.done[index] = True

    @property
    def n_diverged(self):
        return int(np.count_nonzero(self.status[self.done] == STATUS_DIVERGED))

    def to_dataset(self, created=None):
        plan, cfg = self.plan, self.plan.config
        shape = plan.shape
        grid = lambda a: a.reshape(shape)  # noqa: E731
        variables = {name: (DIMS, grid(self.summary[:, col]), {"units": units, "long_name": long})
                     for name, (col, units, long) in SUMMARIES.items()}
        step_dt = grid(plan.scene_dt)
        diverged = grid(self.status) == STATUS_DIVERGED
        has_auto = AUTO in cfg.formulations
        variables.update(
            status=(DIMS, grid(self.status), {
                "units": "1", "long_name": "outcome of the scene",
                "flag_values": np.arange(len(STATUS_NAMES), dtype=np.int8),
                "flag_meanings": " ".join(STATUS_NAMES),
                "comment": "inaccurate, unstable_step and unverified are set by the stability "
                           "classification; a sweep itself sets ok or diverged"}),
            t_diverged=(DIMS, np.where(diverged, grid(self.steps) * step_dt, np.nan), {
                "units": "s", "long_name": "time at which the scene was found diverged "
                                           "(NaN if it did not diverge)"}),
            steps=(DIMS, grid(self.steps), {"units": "1", "long_name": "time steps taken"}),
            wall_time=(DIMS, grid(self.wall_time), {
                "units": "s", "long_name": "wall time of the scene's integration (measured: "
                                           "differs between runs)"}),
            dt=((DIMS, grid(plan.scene_dt)) if has_auto else (STEP_DIMS, plan.dt))
            + ({"units": "s", "long_name": "time step"},),
            omega_axial_max=(STEP_DIMS, plan.omega_axial_max, {
                "units": "rad/s", "long_name": "upper estimate of the highest axial frequency "
                                           "(0 with condensed axial modes)"}),
            omega_bending_max=(STEP_DIMS, plan.omega_bending_max, {
                "units": "rad/s", "long_name": "upper estimate of the highest bending frequency "
                                               "at omega_s"}),
        )
        if has_auto:
            variables.update(
                model=(DIMS, grid(plan.model_names()).astype(str), {
                    "long_name": "the model each scene ran (formulation, modes, axial model, "
                                 "integrator, dt); auto's choice at the tolerance"}),
                error_estimate=(DIMS, grid(plan.error_estimate), {
                    "units": "1", "long_name": "a posteriori estimate of the relative error of "
                    "the probe history (auto only; NaN for fixed formulations)",
                    "comment": "step + mode truncation + axial condensation + strain model "
                               "(the strain part uncalibrated, pending the exact formulation)",
                    "tolerance": cfg.tolerance}),
                error_estimate_strain=(DIMS, grid(plan.error_estimate_strain), {
                    "units": "1", "long_name": "strain-model part of error_estimate (rotation "
                    "measure, pending calibration against the exact formulation)"}),
            )
        coords = {
            "formulation": ("formulation", list(cfg.formulations),
                            {"long_name": "elastic formulation"}),
            "omega_s": ("omega_s", np.array(cfg.omega_s),
                        {"units": "rad/s", "long_name": "final spin speed Omega_s"}),
            "T_s": ("T_s", np.array(cfg.T_s), {
                "units": "s", "long_name": "spin-up time T_s (0: constant spin at omega_s "
                                           "from t = 0)"}),
            "L": ("L", np.array(cfg.L), {"units": "m", "long_name": "beam length"}),
        }
        if cfg.history_interval is not None:
            coords["time"] = ("time", plan.times, {"units": "s", "long_name": "time"})
            hist = lambda a: a.reshape(shape + (plan.n_out,))  # noqa: E731
            variables["u2_probe"] = (DIMS + ("time",), hist(self.u2_probe), {
                "units": "m", "long_name": "lateral deflection of the probe"})
            variables["u1_probe"] = (DIMS + ("time",), hist(self.u1_probe), {
                "units": "m", "long_name": "axial deflection of the probe"})
        ds = xr.Dataset(variables, coords=coords)
        ds.attrs.update(settings_attrs(cfg))
        created = created or _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
        ds.attrs.update(software="sweepbeam " + __version__, created=created)
        return ds


def settings_attrs(cfg):
    """Every setting as netCDF-storable attributes (no None or bool), plus the config itself."""
    return dict(
        title=f"sweepbeam sweep: {cfg.support} beam, {cfg.n_scenes} scenes",
        Conventions="CF-1.8",
        support=cfg.support, probe_xi=SUPPORTS[cfg.support].probe_xi,
        formulations=" ".join(cfg.formulations), integrator=cfg.integrator,
        dt_rule="auto" if cfg.dt == "auto" else "fixed",
        dt_setting=np.nan if cfg.dt == "auto" else cfg.dt,
        t_end=cfg.t_end, modes=np.array(cfg.modes, np.int32),
        mu1=cfg.modes[0], mu2=cfg.modes[1], nu1=cfg.modes[2], nu2=cfg.modes[3],
        constant_strain=int(cfg.constant_strain), axial=cfg.axial,
        history_interval=np.nan if cfg.history_interval is None else cfg.history_interval,
        output_interval=cfg.output_interval,
        **({"tolerance": cfg.tolerance} if AUTO in cfg.formulations else {}),
        **{name: value for name, value in cfg.material.items()},
        spin="spin-up of eq. 42 for T_s > 0; constant spin at omega_s from t = 0 for T_s = 0 "
             "(steady_* then cover the whole run)",
        config=cfg.to_json(), config_hash=cfg.hash,
    )
