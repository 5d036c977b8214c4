"""The sweep's results: flat per-scene arrays while it runs, one CF-annotated Dataset at the end."""
import numpy as np

from ..kernels.batch import N_SUMMARY, STEADY_MEAN, STEADY_STD, T_U2_MIN, U2_MAX, U2_MIN
from ..modes import SUPPORTS
from ..auto import AUTO
from ..status import Status

# within_tolerance of a fixed formulation's scene (its flags: no, yes, not_auto).
NOT_AUTO = 2
from .._variables import dataset_attrs, make_dataset, variable


# Columns of the kernels' summary array, by variable name.
SUMMARIES = {"u2_min": U2_MIN, "u2_max": U2_MAX, "t_u2_min": T_U2_MIN,
             "steady_mean": STEADY_MEAN, "steady_std": STEADY_STD}


class SceneResults:
    """Outputs of every scene by flat index, and which scenes are done."""

    def __init__(self, plan):
        n, n_hist = plan.n_scenes, plan.n_out if plan.config.history_interval is not None else 0
        self.plan = plan
        self.done = np.zeros(n, bool)
        self.summary = np.full((n, N_SUMMARY), np.nan)
        self.status = np.zeros(n, np.int8)
        self.steps = np.zeros(n, np.int64)
        self.kernel_time = np.full(n, np.nan)
        self.u2_probe = np.full((n, n_hist), np.nan)
        self.u1_probe = np.full((n, n_hist), np.nan)
        # What each scene ran: the plan's for fixed formulations, an auto scene's from its batch.
        self.model = plan.model_names().astype(object)
        self.dt = plan.scene_dt.copy()
        self.error_estimate = np.full(n, np.nan)
        self.error_estimate_strain = np.full(n, np.nan)
        self.within_tolerance = np.full(n, NOT_AUTO, np.int8)
        self.decision_kernel_time = np.full(n, np.nan)

    def store(self, out):
        """Keep one batch's outputs; a ValueError if they do not fit (a foreign checkpoint).
        start..stop are positions in the plan's order (grouped by model)."""
        start, stop = out["start"], out["stop"]
        if not 0 <= start < stop <= self.done.size:
            raise ValueError(f"batch {start}..{stop} is outside the sweep's "
                             f"{self.done.size} scenes")
        index = self.plan.order[start:stop]
        for name in ("summary", "status", "steps", "kernel_time", "u2_probe", "u1_probe"):
            target = getattr(self, name)
            if out[name].shape != target[index].shape:
                raise ValueError(f"batch {start}..{stop}: {name} has shape {out[name].shape}, "
                                 f"expected {target[index].shape}")
            target[index] = out[name]
        if "model" in out:  # an auto batch: what its decisions chose
            self.model[index] = out["model"]
            for name in ("dt", "error_estimate", "error_estimate_strain", "within_tolerance",
                         "decision_kernel_time"):
                getattr(self, name)[index] = out[name]
        self.done[index] = True

    @property
    def n_diverged(self):
        return int(np.count_nonzero(self.status[self.done] == Status.DIVERGED))

    def to_dataset(self, created=None):
        # Over the config's dims; the step's variables over the plan's step dims (the step
        # does not depend on T_s).
        plan, cfg = self.plan, self.plan.config
        shape = plan.shape
        grid = lambda a: a.reshape(shape)  # noqa: E731
        over_grid = lambda name, a: variable(name, grid(a), over=plan.dims)  # noqa: E731
        over_step = lambda name, a: variable(name, a, over=plan.step_dims)  # noqa: E731
        step_dt = grid(self.dt)
        diverged = grid(self.status) == Status.DIVERGED
        has_auto = AUTO in cfg.formulations
        variables = {name: over_grid(name, self.summary[:, col]) for name, col in SUMMARIES.items()}
        variables.update(
            status=over_grid("status", self.status),
            t_diverged=over_grid("t_diverged", np.where(diverged, grid(self.steps) * step_dt,
                                                        np.nan)),
            steps=over_grid("steps", self.steps),
            kernel_time=over_grid("kernel_time", self.kernel_time),
            # auto chooses a step per scene; fixed formulations' steps do not depend on T_s
            dt=over_grid("dt", self.dt) if has_auto else over_step("dt", plan.dt),
            omega_axial_max=over_step("omega_axial_max", plan.omega_axial_max),
            omega_bending_max=over_step("omega_bending_max", plan.omega_bending_max),
        )
        if has_auto:
            variables.update(
                model=over_grid("model", self.model.astype(str)),
                **{name: over_grid(name, getattr(self, name))
                   for name in ("error_estimate", "error_estimate_strain", "within_tolerance",
                                "decision_kernel_time")})
        coords = {"formulation": list(cfg.formulations),
                  **{axis: np.array(values) for axis, values in cfg.axes.items()}}
        if cfg.history_interval is not None:
            coords["time"] = plan.times
            for name in ("u2_probe", "u1_probe"):
                variables[name] = variable(name, getattr(self, name).reshape(shape + (plan.n_out,)),
                                           over=plan.dims)
        attrs = dataset_attrs(f"sweepbeam sweep: {cfg.support} beam, {cfg.n_scenes} scenes",
                              f"sweep (config_hash {cfg.hash})", created)
        return make_dataset(variables, coords, {**settings_attrs(cfg), **attrs})


def settings_attrs(cfg):
    """Every setting as netCDF-storable attributes (no None or bool), plus the config itself."""
    return dict(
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
        spin=SPIN_ATTRS[cfg.spin],
        # What else the scenes share (not the paper's), by name: bending, the fixed scalars.
        **{name: value for name, value in cfg.canonical().get("scene", {}).items()
           if name not in ("spin", "spin_table")},
        config=cfg.to_json(), config_hash=cfg.hash,
    )


SPIN_ATTRS = {
    "spin_up": "spin-up of eq. 42 for T_s > 0; constant spin at omega_s from t = 0 for T_s = 0 "
               "(steady_* then cover the whole run)",
    "constant": "constant spin at omega_s from t = 0 (steady_* cover the whole run)",
    "slew": "slew: spin-up of eq. 42 to omega_s over T_s, coast for T_coast, its mirror image "
            "down to rest over T_s (sweepbeam.Slew)",
    "ripple": "speed ripple omega_s (1 + ripple_amplitude sin(ripple_frequency t)) after a "
              "spin-up over T_s (sweepbeam.Ripple)",
    "tabulated": "tabulated spin (sweepbeam.TabulatedSpin: a cubic spline through the config's "
                 "spin_table; steady after its last time)",
}
