"""One scene, one formulation: ``simulate`` checks the call and returns the probe history as an
xarray Dataset (the modal formulations run in sweepbeam/modal.py, the exact beam in
sweepbeam/exact.py, "auto" chooses among them in sweepbeam/auto/)."""
import time

import numpy as np

from . import auto
from .exact import simulate_exact
from .exponential import check_axial
from .formulations import ALL_FORMULATIONS, AXIAL_MODELS, EXACT
from .modal import INTEGRATORS, simulate_checked
from .scenes import Scene, as_modes
from ._validation import boolean, integer_in_range, max_steps_setting, one_of, positive_finite


def simulate(scene, formulation="auto", modes=None, integrator="rk4", dt=None,
             output_every=None, constant_strain=True, initial_state=None, axial="dynamic",
             specialize=None, max_steps=None, elements=None, tolerance=None):
    """Integrate ``scene`` with one formulation and return its probe history.

    Parameters
    ----------
    scene : Scene
    formulation : "auto" (the default; sweepbeam/auto.py: the cheapest model meeting
        ``tolerance``, the proposed method with the modes, axial model, step and specialization
        it chooses, or the exact beam where the von Karman strain cannot meet it; ``modes``,
        ``dt``, ``output_every``, ``initial_state``, ``elements`` and an ``integrator`` or
        ``axial`` other than the defaults are refused; it takes every scene, hub, tip body,
        damping, flapwise bending, spin history and base included; it says what it chose in
        the attrs ``model`` and ``error_estimate``, and in ``error_estimate_basis`` whether the
        scene lies within the strain model's calibration ("calibrated") or beyond it
        ("extrapolated: <what>", the strain estimate then widened)) | "linear" | "hdv" | "naive" | "proposed" | "exact"
        (the fully nonlinear beam of cable elements, sweepbeam/exact.py: modes, integrator,
        axial, specialize and constant_strain do not apply to it)
    tolerance : relative error of the probe's peak and history for "auto" (default 0.01)
    modes : (mu1, mu2, nu1, nu2); default the paper's, (2, 3, 2, 3) cantilever, (2, 3, 3, 3) pinned
    integrator : "rk4" (fixed-step classical Runge-Kutta) | "newmark" (average acceleration) |
        "etdrk4" (exponential RK4, with ``axial="condensed"`` only: the bending modes'
        linearization at the highest spin rate is integrated exactly, so a step past RK4's
        stability limit stays stable and its accuracy is that of the slow motion;
        kernels/exponential.py)
    dt : step in s; default from the model's highest frequency (stability for RK4, and the same
        step for etdrk4, whose gain is the longer step one gives it; accuracy of the stiffest
        bending mode for Newmark), rounded down to divide the output interval
    output_every : output stride in steps; default one sample per 10 ms (with output_every and
        no dt, the default step is shortened to fit a whole number of samples into t_end)
    constant_strain : keep the constant axial strain function of the pinned beam (ablation switch)
    initial_state : optional (q1, q2, q1', q2') in m and m/s; default the beam at rest, undeformed
    axial : "dynamic" (axial modes with inertia) | "condensed" (axial modes follow the bending
        quasi-statically: q1 solves the axial equation without inertia and q1' is its rate, so
        the default RK4 step is set by the bending frequencies alone; q1, q1' of
        ``initial_state`` are then ignored)
    specialize : compile the step loop for this model's mode counts (kernels/model.py): the same
        results to the last bit, a cheaper scene (constant loop lengths, unrolled small
        loops; measured gain in docs/speed.md), and one compilation (then cached on disk) per
        mode set, axial model and integrator.  None (the default) is False, or for "auto": when
        the compilation pays (sweepbeam.auto.should_specialize)
    max_steps : refuse a run of more integration steps than this (default
        ``DEFAULT_MAX_STEPS``, hours of computing: a typo in t_end, dt or L should cost a
        message, not days)
    elements : number of cable elements of the exact beam (formulation "exact" only); default
        converged (sweepbeam/exact.py)

    t_end must be a whole number of output intervals (dt * output_every): the run ends exactly
    at t_end or is refused, never rounded to a nearby end time.  A fixed RK4 step past the
    stability limit of the model's highest frequency is warned about, and a run that then
    diverges has status "unstable_step" (the integrator, not the physics, blew up).

    The scene's spin history and base translation drive every formulation (kernels/drive.py).

    Returns an ``xarray.Dataset`` over ``time`` with ``u2_probe``, ``u1_probe`` (m) and ``omega``
    (rad/s, the spin history); attrs record how it was made (the spin's kind and parameters,
    ``t_steady`` the time the spin is steady from, the base acceleration) (with the kernel digest and Numba version), the
    outcome by the names a sweep uses (``status`` "ok", "diverged" or "unstable_step", ``steps``,
    ``t_diverged``, ``kernel_time`` the compiled loop's clock) and ``wall_time``, the whole call.
    """
    started = time.perf_counter()
    if not isinstance(scene, Scene):
        raise ValueError(f"scene must be a sweepbeam.Scene; got {scene!r}")
    one_of("formulation", formulation, ALL_FORMULATIONS + ("auto",))
    if elements is not None and formulation != EXACT:
        raise ValueError(f"elements applies to formulation 'exact' only; got elements = "
                         f"{elements!r} with formulation {formulation!r}")
    if formulation == "auto":
        max_steps_setting(max_steps)
        return _simulate_auto(scene, modes, dt, output_every, constant_strain, initial_state,
                              specialize, tolerance, integrator, axial)
    if tolerance is not None:
        raise ValueError("tolerance applies to formulation='auto' only")
    if formulation == EXACT:
        return simulate_exact(scene, elements=elements, dt=dt, output_every=output_every,
                              initial_state=initial_state, max_steps=max_steps)
    specialize = False if specialize is None else specialize
    one_of("integrator", integrator, tuple(INTEGRATORS))
    one_of("axial", axial, AXIAL_MODELS)
    check_axial(integrator, axial)
    specialize = boolean("specialize", specialize)
    constant_strain = boolean("constant_strain", constant_strain)
    if dt is not None:
        dt = positive_finite("dt", dt, "s")
    if output_every is not None:
        output_every = integer_in_range("output_every", output_every, 1, 10**9)
    max_steps = max_steps_setting(max_steps)
    modes = as_modes(modes, scene.support, constant_strain)
    return simulate_checked(scene, formulation, modes, integrator, dt, output_every,
                            constant_strain, axial, specialize, max_steps, initial_state, started)


def _simulate_auto(scene, modes, dt, output_every, constant_strain, initial_state, specialize,
                   tolerance, integrator, axial):
    for name, value in (("modes", modes), ("dt", dt), ("initial_state", initial_state)):
        if value is not None:
            raise ValueError(f"{name} cannot be set with formulation='auto' (it chooses the "
                             f"model and runs from rest; name a formulation, e.g. "
                             f"formulation='proposed', to fix it); got {value!r}")
    for name, value, default in (("integrator", integrator, "rk4"), ("axial", axial, "dynamic")):
        if value != default:
            raise ValueError(f"{name} cannot be set with formulation='auto' (it chooses it; name "
                             f"a formulation, e.g. formulation='proposed', to fix it); got "
                             f"{value!r}")
    if constant_strain is not True:
        raise ValueError("constant_strain=False is an ablation of a fixed model, not for 'auto'")
    if specialize is not None and not isinstance(specialize, (bool, np.bool_)):
        raise ValueError(f"specialize must be True, False or None (decide); got {specialize!r}")
    return auto.simulate_auto(scene, auto.DEFAULT_TOLERANCE if tolerance is None else tolerance,
                              output_every, specialize)


