"""What every formulation's ``simulate`` refuses or warns about before it integrates: the run
must end exactly at t_end, stay within a step budget and within memory, and a fixed RK4 step
past its stability limit is flagged."""
import os
import sys
import warnings

from .steps import RK4_STABILITY_LIMIT
from ._validation import check_memory, check_work, whole_intervals


def rk4_step_too_long(integrator, dt, omega_max):
    """Whether a fixed RK4 step is past the stability limit of the model's highest frequency
    (docs/model.md: dt * omega_max < 2.785); Newmark's rule has no such limit."""
    return integrator == "rk4" and dt * omega_max > RK4_STABILITY_LIMIT


def check_run(scene, integrator, dt, stride, omega_max, n_series, max_steps=None,
              dt_given=True, warn=True, drive_frequency=None):
    """The number of output samples of a run of ``scene`` with steps ``dt`` every ``stride``
    of which is recorded, after refusing what would not be the run asked for: an end time that
    is not a whole number of output intervals, more than ``max_steps`` steps, or ``n_series``
    float histories larger than memory allows.  Warns when a fixed RK4 step is past its
    stability limit at ``omega_max`` (rad/s), unless ``warn`` is False (the caller warns on each
    call of a remembered plan).  ``drive_frequency``: the drive's frequency (rad/s) where it,
    not the model, set the default step.  Shared by every formulation's ``simulate``."""
    interval = dt * stride
    n_intervals = whole_intervals(scene.t_end, interval, "dt * output_every")
    n_steps = n_intervals * stride
    rule = "" if dt_given or omega_max <= 0 else (
        f", the default step for the model's highest frequency {omega_max:.3g} rad/s, which L, "
        f"the material, omega_s and the modes set")
    if not dt_given and drive_frequency:  # the drive, not the model, set the step
        rule = (f", the default step for the drive's frequency {drive_frequency:.3g} rad/s "
                f"(its ripple, base or table)")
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


# A run predicted to take longer than this is announced before it starts: simulate shows no
# progress while the compiled loop runs, and a minute is where a user starts to wonder.
LONG_RUN_SECONDS = 60.0
# Seconds a step, on one quiet core, of the modal loop per 5 coordinates (mu1 + mu2; the
# paper's 2 + 3 take ~250 ns, docs/speed.md, and 16 + 16 about 6 times that) and of the exact
# beam per 16 elements (~2.5 us, ten times the modal loop's, measured side by side): a
# prediction to the factor of 2 that says minutes from hours, not a benchmark.
MODAL_STEP_SECONDS = 250e-9
EXACT_STEP_SECONDS = 2.5e-6


def step_seconds(formulation, size):
    """The predicted seconds of one step: ``size`` the modal coordinates mu1 + mu2, or the
    exact beam's elements."""
    if formulation == "exact":
        return EXACT_STEP_SECONDS * max(1.0, size / 16)
    return MODAL_STEP_SECONDS * max(1.0, size / 5)


def describe_duration(seconds):
    if seconds < 3600:
        return f"{seconds / 60:.2g} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.2g} h"
    return f"{seconds / 86400:.2g} days"


def warn_if_long(n_steps, seconds_a_step, dt, t_end):
    """Warn (at the user's line: the first frame outside sweepbeam) before a run predicted to
    take over LONG_RUN_SECONDS: its steps, its predicted time, and what sets them."""
    seconds = n_steps * seconds_a_step
    if seconds <= LONG_RUN_SECONDS:
        return
    frame, stacklevel = sys._getframe(1), 2
    while frame is not None and frame.f_code.co_filename.startswith(_PACKAGE):
        frame, stacklevel = frame.f_back, stacklevel + 1
    warnings.warn(
        f"this simulation will take {n_steps:.3g} integration steps (t_end = {t_end:g} s in "
        f"steps of dt = {dt:.3g} s), about {describe_duration(seconds)} on one core at ~"
        f"{seconds_a_step * 1e9:.3g} ns a step, with no progress shown until it ends; a "
        f"shorter t_end, a lower spin or a longer dt (the step's rules: docs/options.md) cut it",
        RuntimeWarning, stacklevel=stacklevel)


_PACKAGE = os.path.dirname(os.path.abspath(__file__)) + os.sep
