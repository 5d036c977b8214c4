"""One scene, one formulation: ``simulate`` checks the call against the table of options
(sweepbeam/_options.py) and returns the probe history as an xarray Dataset (the modal
formulations run in sweepbeam/modal.py, the exact beam in sweepbeam/exact.py, the elastica in
sweepbeam/elastica.py, "auto" chooses among them in sweepbeam/auto/)."""
import math
import time
import warnings
from typing import TYPE_CHECKING

from . import auto, elastica, exact
from .body import body_of
from .condensation import default_axial
from .drive import drive_frequency
from .exponential import check_axial
from .formulations import ELASTICA, EXACT
from .modal import INTEGRATORS, simulate_checked
from .scenes import Scene, as_modes
from .steps import default_step, dividing_step, scene_step_frequencies, step_rule
from ._options import (AUTO, MODAL, SIMULATE_OPTIONS, check_formulation, docstring, resolve,
                       warn_deprecated)
from ._validation import ParameterTypeError, max_steps_setting, whole_intervals, whole_steps

if TYPE_CHECKING:
    from collections.abc import Sequence

    import xarray
    from numpy.typing import ArrayLike

    from .scenes import Modes

__all__ = ["INTEGRATORS", "simulate"]

# A stride in steps (output_every, deprecated) may shorten the default step to fit a whole number
# of samples into t_end by at most this factor: beyond it the run would take many times the steps
# its model needs (output_every = 10**9 shortened the step to 2e-9 s, a run of hours).
MAX_STEP_SHORTENING = 2.0


def simulate(scene: Scene, formulation: str = "auto", *,
             modes: "Modes | Sequence[int] | None" = None, integrator: str | None = None,
             dt: float | None = None, output_interval: float | None = None,
             constant_strain: bool | None = None, initial_state: "ArrayLike | None" = None,
             axial: str | None = None, specialize: bool | None = None,
             max_steps: int | None = None, elements: int | None = None,
             quadrature: int | None = None, tolerance: float | None = None,
             output_every: int | None = None) -> "xarray.Dataset":
    """Integrate ``scene`` with one formulation and return its probe history.

    formulation : "auto" (the default: the cheapest model meeting ``tolerance``, the proposed
        method with the modes, axial model, step and specialization it chooses, or the exact beam
        where the von Karman strain cannot meet it; it says what it chose in the attrs ``model``
        and ``error_estimate``, and in ``error_estimate_basis`` whether the scene lies within
        the strain model's calibration) | "linear" | "hdv" | "naive" | "proposed" | "exact" (the
        fully nonlinear beam of cable elements, sweepbeam/exact.py) | "elastica" (the reduced
        geometrically exact cantilever on tangent-angle modes, inextensible, sweepbeam/
        elastica.py: ``modes`` is one count, ``quadrature`` its Gauss points)

    Every other option is keyword-only, and None (its default) means not given: the
    formulation's own default applies.  An option given to a formulation it does not apply to
    is refused by name.  The table of every option (default, unit, accepted values, the
    formulations it applies to) is docs/options.md, generated from sweepbeam/_options.py; in
    short:

    {options}

    t_end must be a whole number of output intervals: the run ends exactly at t_end or is
    refused, never rounded to a nearby end time.  A fixed RK4 step past the stability limit of
    the model's highest frequency is warned about, and a run that then diverges has status
    "unstable_step" (the integrator, not the physics, blew up).  The scene's spin history and
    base translation drive every formulation (kernels/drive.py).

    Returns an ``xarray.Dataset`` over ``time`` with ``u2_probe``, ``u1_probe`` (m) and ``omega``
    (rad/s, the spin history); attrs record what ran (formulation, modes, integrator, axial
    model, ``dt``, ``output_every`` the stride in steps and ``output_interval`` the time between
    samples, the spin's kind and parameters, ``t_steady`` the time the spin is steady from, the
    base acceleration, the kernel digest and Numba version), the outcome by the names a sweep
    uses (``status`` "ok", "diverged" or "unstable_step", ``steps``, ``t_diverged``,
    ``kernel_time`` the compiled loop's clock) and ``wall_time``, the whole call.
    """
    started = time.perf_counter()
    if not isinstance(scene, Scene):
        raise ParameterTypeError(f"scene must be a sweepbeam.Scene; got {scene!r}")
    check_formulation(formulation)
    if output_every is not None:
        warn_deprecated("output_every")
        if output_interval is not None:
            raise ValueError(f"give output_interval (s) or output_every (steps), not both; got "
                             f"output_interval = {output_interval!r} and output_every = "
                             f"{output_every!r}")
    given = dict(modes=modes, integrator=integrator, dt=dt, output_interval=output_interval,
                 constant_strain=constant_strain, initial_state=initial_state, axial=axial,
                 specialize=specialize, max_steps=max_steps, elements=elements,
                 quadrature=quadrature, tolerance=tolerance, output_every=output_every)
    # Called here, not inside the preparation: a warning of the run (an RK4 step past its
    # limit) points at the caller's line, two frames up from the run.
    run, arguments = _RUNS[formulation](scene, formulation, resolve(formulation, given), started)
    ds = run(**arguments)
    # The time between samples as it ran (a given interval, or the default's 10 ms, or auto's
    # max(dt, interval)).
    ds.attrs["output_interval"] = ds.attrs["dt"] * ds.attrs["output_every"]
    return ds


def _run_modal(scene, formulation, options, started):
    """(the run, its arguments) of a modal formulation's options."""
    integrator, axial, constant_strain = (options["integrator"], options["axial"],
                                          options["constant_strain"])
    if axial is None:
        axial = default_axial(scene, formulation, integrator, options["initial_state"])
    check_axial(integrator, axial)
    modes = as_modes(options["modes"], scene.support, constant_strain)
    dt, every, interval = options["dt"], options["output_every"], options["output_interval"]
    rule = None
    if interval is not None or (every is not None and dt is None):
        beam = scene.beam
        w_axial, w_bend = scene_step_frequencies(
            scene.support, formulation, modes.as_tuple(), constant_strain, axial, beam.c_axial,
            beam.c_bending, scene.spin.omega_max, body_of(scene))
        w_drive = drive_frequency(scene)
        if interval is not None:
            whole_intervals(scene.t_end, interval, "output_interval")
            if dt is None:  # the default step, shortened to divide the interval
                rule = step_rule(integrator, w_axial, w_bend, w_drive)
                dt, every = dividing_step(rule[0], interval)
                warn_if_shortened(rule[0], dt, interval)
            else:
                every = whole_steps(interval, dt)
        else:
            _check_shortening(scene, every, default_step(integrator, w_axial, w_bend, w_drive))
    return simulate_checked, dict(
        scene=scene, formulation=formulation, modes=modes, integrator=integrator, dt=dt,
        output_every=every, constant_strain=constant_strain, axial=axial,
        specialize=options["specialize"], max_steps=max_steps_setting(options["max_steps"]),
        initial_state=options["initial_state"], started=started, dt_rule=rule)


def _check_shortening(scene, every, dt_max):
    """Refuse a stride that would shorten the default step ``dt_max`` by more than
    MAX_STEP_SHORTENING to end at t_end (kernel: sweepbeam/modal.py shortens it so)."""
    samples = max(1, math.ceil(scene.t_end / (every * dt_max) - 1e-9))
    factor = samples * every * dt_max / scene.t_end
    if factor <= MAX_STEP_SHORTENING:
        return
    largest = math.floor(MAX_STEP_SHORTENING * scene.t_end / dt_max)
    fits = (f"use output_every <= {largest}, or" if largest >= 1 else
            f"t_end = {scene.t_end:g} s is shorter than half a default step: use")
    raise ValueError(f"output_every = {every} steps would shorten the default step dt = "
                     f"{dt_max:.3g} s {factor:.3g}x, to {scene.t_end / (samples * every):.3g} s, "
                     f"to fit a whole number of samples into t_end = {scene.t_end:g} s; {fits} "
                     f"output_interval (s) in place of output_every, or give dt")


def warn_if_shortened(dt_max, dt, interval):
    """Warn where an output interval shortens the default step ``dt_max`` to ``dt`` by more
    than MAX_STEP_SHORTENING (samples closer than the step the model needs): the run takes that
    many times the steps, and the intervals that would not are said."""
    if dt * MAX_STEP_SHORTENING >= dt_max * (1 - 1e-12):
        return
    warnings.warn(f"output_interval = {interval:g} s shortens the default step dt = "
                  f"{dt_max:.3g} s {dt_max / dt:.3g}x, to {dt:.3g} s (the samples are closer "
                  f"than the step the model needs): the run takes {dt_max / dt:.3g} times the "
                  f"steps; output_interval >= {dt_max / MAX_STEP_SHORTENING:.3g} s shortens it "
                  f"{MAX_STEP_SHORTENING:g}x at most, a multiple of {dt_max:.3g} s not at all",
                  RuntimeWarning, stacklevel=4)


def _run_exact(scene, formulation, options, started):
    """(the run, its arguments) of the exact beam's options."""
    dt, every, interval = options["dt"], options["output_every"], options["output_interval"]
    from_default = False
    if interval is not None:
        whole_intervals(scene.t_end, interval, "output_interval")
        beam, omega_ref = scene.beam, exact.string_speed(scene)
        if dt is None:
            w_drive = drive_frequency(scene)
            dt, every = exact.step_and_stride(None, beam, scene.support, omega_ref, interval,
                                              w_drive)
            warn_if_shortened(exact.default_step(beam, scene.support, omega_ref, w_drive), dt,
                              interval)
            from_default = True
        else:
            every = whole_steps(interval, exact.check_step(dt, beam, scene.support, omega_ref))
    return exact.simulate_exact, dict(scene=scene, elements=options["elements"], dt=dt,
                                      output_every=every, max_steps=options["max_steps"],
                                      dt_from_default=from_default)


def _run_elastica(scene, formulation, options, started):
    """(the run, its arguments) of the elastica's options (its steps and samples are fitted by
    sweepbeam/elastica.py, which knows the model the default step depends on)."""
    names = ("modes", "quadrature", "integrator", "dt", "output_every", "output_interval",
             "specialize", "max_steps")
    return elastica.simulate_elastica, dict(scene=scene, started=started,
                                            **{name: options[name] for name in names})


def _run_auto(scene, formulation, options, started):
    """(the run, its arguments) of auto's options."""
    return auto.simulate_auto, dict(scene=scene, tolerance=options["tolerance"],
                                    output_interval=options["output_interval"],
                                    specialize=options["specialize"],
                                    max_steps=options["max_steps"])


# How each formulation's options become its run (a new formulation: its rows in
# sweepbeam/_options.py and a line here).
_RUNS = {**{name: _run_modal for name in MODAL}, EXACT: _run_exact, ELASTICA: _run_elastica,
         AUTO: _run_auto}

if simulate.__doc__:  # python -OO drops docstrings
    simulate.__doc__ = simulate.__doc__.replace("{options}", docstring(SIMULATE_OPTIONS, "    "))
