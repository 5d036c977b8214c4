"""Automatic model choice at a tolerance: the cheapest model that meets it.

Per scene the chooser picks the mode counts, the axial model ("condensed" or "dynamic"), the
integrator and its step, and whether to run kernels compiled for the mode counts, and it says
what it chose (:attr:`ModelChoice.name`) and how far it believes the run is from the converged
modal solution (:class:`ErrorEstimate`, relative to the probe's peak).

The error of a run has four sources; each has its own estimate here:

- **step** (RK4, fourth order): step halving.  The same model at dt / 2 is 16 times closer, so
  16/15 (u_dt - u_dt/2) is the run's error (Richardson).  The step is the largest stable one
  (RK4_STABILITY_SHARE of RK4's limit on the model's highest frequency), halved until that fits.
- **mode truncation**: two one-mode-richer shadow runs (one more axial mode, one more bending
  mode) against the candidate at the same step; the sum of what they move estimates what the
  missing modes carry, and the count whose shadow moves more is raised until it fits.
- **axial condensation**: the quasi-static axial modes miss the axial inertia, a relative error
  bounded by :func:`axial_condensation_error`: (omega_b / omega_a)^2 plus the spin-up's share,
  and for a load that starts abruptly (:func:`starts_abruptly`: a spin turning at t = 0, a base
  acceleration) the lateral swing its axial waves drive through the Coriolis force
  (:func:`step_ringing_deflection`) relative to the motion.  A bound, not a measure: on
  example 1 it gives 8.8e-5 against the 2.6e-5 measured (1.5e-5 m of 0.577 m, formulations.py);
  sweeps/bench_auto.py prints it against dynamic runs.  A step load's bound needs the motion,
  hence a run: decide_modal tries the condensed model there and keeps it if its whole estimate
  meets the tolerance (a spin from rest whose only motion is that swing, a few 1e-9 L, is
  3-5e-3 off against the 1e-6 L floor: condensed at 10-40 ms rather than dynamic at ~1 ms).
- **strain model**: :func:`strain_model_error`, from two measures of the chosen modal run: its
  peak squared slope (von Karman drops relative terms of that order) and the axial strain scale
  rho Omega_s^2 L^2 / 2EA over the peak deflection / L, weighted by the share of the load that
  sets axial waves ringing (the exact and the von Karman beams differ by terms of the order of
  the stretch, which matter where the lateral motion is that small: spins from t = 0).  Its
  coefficients are calibrated against the exact beam on the calibration grid of
  sweeps/bench_auto.py and validated on its validation grid, which they were not fitted on:
  the paper's beam, spun up or at constant speed.  Each kind a scene adds (:func:`scene_kinds`:
  a hub, a tip body, damping, flapwise bending, a slew, ripple or table, a moving base) has its
  own factor on that law, calibrated on the kind's calibration scenes (STRAIN_KIND_FACTORS); the
  law runs at the peak speed with a base acceleration's load added, and the attrs say which
  factors applied (``error_estimate_basis``).
  Where this estimate and the modal ones are over the tolerance (or the modal model diverges),
  no modal refinement can help: a cantilever runs the elastica (formulation "elastica",
  sweepbeam/elastica.py: exact kinematics, inextensible), its estimate a shadow with two modes
  fewer, the step by Richardson and the stretch it neglects (stretch_error; docs/elastica.md,
  "In auto"); where that fails too, or on a pinned beam, auto runs the exact beam (formulation
  "exact", sweepbeam/exact.py) and estimates its error by step halving (generalized-alpha is
  second order) plus its mesh error at the defaults (docs/exact.md).

The relative error of a history u against a reference r is max_t |u - r| / max_t |r| on their
common samples: it bounds the error of the peak too (| max|u| - max|r| | <= max |u - r|).

Cost.  A decision runs modal candidates and their shadows, then the step ladder of the chosen mode
set (generic kernels, which need no compilation); the chosen run is one of those runs.  It is
cached under the scene's dimensionless numbers (:func:`decision_key`: the spin-up's numbers over
the first frequencies with the tip body, the drive's (:func:`drive_numbers`) and the body): a
scene like one decided before runs the choice once and reuses the decision's step and truncation
estimates, after checking that its peak deflection over L is the decision's to the tolerance
(else it is decided afresh).
"""
import math
from dataclasses import replace  # noqa: F401 (tests replace a cached Decision's fields)

from ..accuracy import ZERO_DEFLECTION, history_error, relative_error
from ..accuracy import peak_deflection as _peak  # noqa: F401
from .._validation import check_work, max_steps_setting, positive_finite
from ..steps import (DEFAULT_OUTPUT_INTERVAL, MAX_STEP_DIVISIONS, MAX_STEP_DOUBLINGS,
                     RK4_STABILITY_SHARE, largest_dividing_step, on_ladder, stable_step)
from ._attrs import auto_attrs, estimate_values
from ._batch import decide_batch
from ._cache import PROCESS_DECISIONS, DecisionCache
from ._choice import (AUTO, DEFAULT_TOLERANCE, EXACT, TOLERANCE_RANGE, Decision, ErrorEstimate,
                      ModelChoice, check_tolerance, mode_set)
from ._estimates import (RICHARDSON_FACTOR, STRAIN_CALIBRATION, STRAIN_KIND_FACTORS,
                         STRAIN_FLOOR, STRAIN_QUARTIC_COEFFICIENT, STRAIN_SLOPE_COEFFICIENT,
                         STRAIN_STEP_LOAD_COEFFICIENT, axial_condensation_error,
                         axial_strain_scale, calibration_basis, estimate, kind_factor,
                         load_ramp_time, scene_kinds,
                         peak_slope, scene_strain_error, starts_abruptly, step_error,
                         step_load_share, step_ringing_deflection, strain_measures,
                         strain_model_error, stretch_error, oscillating_share,
                         write_strain_calibration)
from ._estimates import _oscillating_load_share  # noqa: F401
from ._numbers import decision_key, drive_numbers, first_frequencies, scene_numbers
from ._flow import stride
from ._propose import propose
from ._search import (AXIAL_SHARE, EXACT_LARGE_SWING, EXACT_LARGE_SWING_ELEMENTS,
                      EXACT_MESH_ERROR, MODES_SHARE, STEP_SHARE, choose, decide, decide_exact,
                      decide_modal)
from ._specialize import (COMPILE_COST, SPECIALIZED_SAVING_PER_STEP, should_specialize,
                          specialized_loop_ready)


# The model of a sweep's auto scenes that the atlas cannot decide: they are decided by runs in
# their batch's task (sweepbeam/auto/_batch.py).
BY_RUNS = ModelChoice(AUTO, (), "decided by runs", "", float("nan"))


def simulate_auto(scene, tolerance=DEFAULT_TOLERANCE, output_interval=None, specialize=None,
                  decisions=None, max_steps=None):
    """``simulate(scene, formulation="auto", ...)``: decide, run, estimate (see the module).

    ``output_interval`` (s; default DEFAULT_OUTPUT_INTERVAL) is the interval the step ladder
    divides: the steps tried are it times 2 and 4 above it and it over 1, 2, 3 ... below, so the
    samples are max(dt, output_interval) apart.  ``decisions``: the DecisionCache to consult and
    fill (default the process's; a decision is kept under its interval too: its ladder is the
    interval's).
    ``max_steps``: refuse a scene whose longest step (the ladder's top) already takes more
    steps than this, before anything runs; then it bounds each run of the decision, which is
    refused before it starts if it would take more (the default: DEFAULT_MAX_STEPS)."""
    tolerance = check_tolerance(tolerance)
    interval = (DEFAULT_OUTPUT_INTERVAL if output_interval is None
                else positive_finite("output_interval", output_interval, "s"))
    max_dt = largest_dividing_step(scene.t_end, interval)
    check_work(math.ceil(scene.t_end / max_dt), max_steps, "this simulation",
               f"t_end = {scene.t_end:g} s in steps of at most {max_dt:g} s, the top of auto's "
               f"step ladder", at_least=True)
    choice, ds, est, cost, cached = choose(scene, tolerance, max_dt, interval, specialize,
                                           decisions, max_steps_setting(max_steps))
    ds.attrs.update(auto_attrs(choice, est, tolerance, cost, cached, calibration_basis(scene)))
    ds.attrs["formulation_requested"] = "auto"
    return ds


def clear_decisions():
    """Forget every decision of the process's cache (tests and benchmarks that time a cold
    decision)."""
    PROCESS_DECISIONS.clear()
