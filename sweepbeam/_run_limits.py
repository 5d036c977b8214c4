"""What every formulation's ``simulate`` refuses or warns about before it integrates: the run
must end exactly at t_end, stay within a step budget and within memory, and a fixed RK4 step
past its stability limit is flagged."""
import warnings

from .steps import RK4_STABILITY_LIMIT
from ._validation import check_memory, check_work, whole_intervals


def rk4_step_too_long(integrator, dt, omega_max):
    """Whether a fixed RK4 step is past the stability limit of the model's highest frequency
    (docs/model.md: dt * omega_max < 2.785); Newmark's rule has no such limit."""
    return integrator == "rk4" and dt * omega_max > RK4_STABILITY_LIMIT


def check_run(scene, integrator, dt, stride, omega_max, n_series, max_steps=None,
              dt_given=True, warn=True):
    """The number of output samples of a run of ``scene`` with steps ``dt`` every ``stride``
    of which is recorded, after refusing what would not be the run asked for: an end time that
    is not a whole number of output intervals, more than ``max_steps`` steps, or ``n_series``
    float histories larger than memory allows.  Warns when a fixed RK4 step is past its
    stability limit at ``omega_max`` (rad/s), unless ``warn`` is False (the caller warns on each
    call of a remembered plan).  Shared by every formulation's ``simulate``."""
    interval = dt * stride
    n_intervals = whole_intervals(scene.t_end, interval, "dt * output_every")
    n_steps = n_intervals * stride
    rule = "" if dt_given or omega_max <= 0 else (
        f", the default step for the model's highest frequency {omega_max:.3g} rad/s, which L, "
        f"the material, omega_s and the modes set")
    check_work(n_steps, max_steps, "this simulation",
               f"t_end = {scene.t_end:g} s in steps of dt = {dt:.3g} s{rule}")
    n_out = n_intervals + 1
    check_memory(n_series * 8 * n_out, f"the history of t_end = {scene.t_end:g} s every "
                 f"{interval:.3g} s ({n_out:.3g} samples)",
                 "use a larger output_every (or dt), or a shorter t_end")
    if warn:
        warn_if_step_too_long(integrator, dt, omega_max, stacklevel=4)
    return n_out


def warn_if_step_too_long(integrator, dt, omega_max, stacklevel=3):
    """Warn (at the user's line, ``stacklevel`` frames up from here) when a fixed RK4 step is
    past its stability limit at ``omega_max``."""
    if rk4_step_too_long(integrator, dt, omega_max):
        warnings.warn(
            f"dt = {dt:.3g} s is past RK4's stability limit: dt * omega_max = "
            f"{dt * omega_max:.3g} > {RK4_STABILITY_LIMIT} (omega_max = {omega_max:.4g} rad/s, "
            f"the model's highest frequency); the run will blow up numerically (status "
            f"'unstable_step'). Use dt < {RK4_STABILITY_LIMIT / omega_max:.3g} s, "
            f"axial='condensed' or integrator='newmark'", RuntimeWarning, stacklevel=stacklevel)
