"""Automatic model choice at a tolerance (issue 12): the cheapest modal model that meets it.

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
  and all of it for a spin started at t = 0.  A bound, not a measure: on example 1 it gives
  8.8e-5 against the 2.6e-5 measured (1.5e-5 m of 0.577 m, formulations.py);
  sweeps/bench_auto.py prints it against dynamic runs.
- **strain model**: :func:`strain_model_error`.  Only the exact beam (the "Truth" issue) can
  tell how far the von Karman strain is off; until then the estimate is a first-order guess from
  the run's peak squared slope, *not calibrated*, and it is reported as such.

The relative error of a history u against a reference r is max_t |u - r| / max_t |r| on their
common samples: it bounds the error of the peak too (| max|u| - max|r| | <= max |u - r|).

Cost.  A decision runs candidates and their shadows, then the step ladder of the chosen mode
set (generic kernels, which need no compilation); the chosen run is one of those runs.  It is
cached under the scene's dimensionless numbers (:func:`scene_numbers`): a scene like one
decided before runs the choice once and reuses the decision's step and truncation estimates,
after checking that its peak deflection over L is the decision's to the tolerance (else it is
decided afresh).
"""
import math
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from .modes import SUPPORTS, clamped_free_roots
from .steps import RK4_STABILITY_LIMIT, highest_frequencies
from ._validation import positive_finite

AUTO = "auto"  # the formulation name that asks for a choice
# The integrator is RK4 throughout.  At a tolerance tau over N periods of the response, RK4's
# phase error N (omega dt)^4 / 120 allows omega dt ~ (120 tau / N)^(1/4), Newmark's
# N (omega dt)^2 / 12 only (12 tau / N)^(1/2): 0.3 against 0.035 at 1 % over 100 periods, and
# a Newmark step costs more (Newton iterations).  Newmark would win only where RK4's stability
# limit sits far below that accuracy step, i.e. with dynamic axial modes, whose vibration is
# then the motion to resolve (spins started at t = 0): not tried yet.
DEFAULT_TOLERANCE = 0.01
# Below 1e-6 the modal model's own fidelity (condensation, round-off over 1e5 steps) is the
# floor; above a half, "within tolerance" would not say the run resembles the beam at all.
TOLERANCE_RANGE = (1e-6, 0.5)
# Shares of the tolerance that each refinable source may spend.  Their sum, 0.8, leaves the
# run within tolerance when the estimate is optimistic by up to 1.25x.  (They were 0.25, 0.2,
# 0.05 until a first look at 8 validation scenes showed auto 10x dearer than the oracle with
# actual/estimate at most 1.5, and the axial share went to 0.1 when the condensation bound,
# 1e5-1e6 times the condensation error measured on smooth spin-ups, sent a 16 m beam at
# 12 rad/s to dynamic axial modes: say so when quoting the validation.)
STEP_SHARE = 0.3
MODES_SHARE = 0.4
AXIAL_SHARE = 0.1
# RK4 is fourth order: a run at dt / 2 is 2^4 = 16 times closer, so the error of u_dt is 16/15
# of u_dt - u_dt/2.
RICHARDSON_FACTOR = 2**4 / (2**4 - 1)
# The step ladder: the output interval times 2, 4 ... above it, divided by 1, 2, 3 ... below it
# (so the samples of every run are samples of the runs at half its step, and histories compare
# sample by sample).
MAX_STEP_DOUBLINGS = 2   # simulate may step up to 4 output intervals (0.04 s by default)
MAX_STEP_DIVISIONS = 4096
# RK4 steps beyond this fraction of its stability limit on the highest frequency are not tried.
# Near the limit RK4 damps the highest modes rather than amplifying them (|R(i omega dt)| < 1
# below 2.83), and they carry little of the probe's motion; step halving checks the rest.
RK4_STABILITY_SHARE = 0.9
# Mode counts are refined one direction at a time (axial or bending, whichever shadow moves the
# probe more), from FIRST_MODES up to MAX_COUNT each: on example 1 the axial count decides
# ((4,3,4,3) is 5.8e-4 from a 7,8,7,8 run, (2,5,2,5) 4.4e-3), on example 2 both do.
FIRST_MODES = (1, 2)
MAX_COUNT = 10
# The largest ratio of successive truncation moves trusted as a convergence rate: the tail
# bound move / (1 - r) is then at most 10 moves.
MAX_MODE_RATIO = 0.9
# The rate given to the first move (no previous one to measure it against).
FIRST_MODE_RATIO = 0.9
# A history smaller than this (times L) counts as zero: relative errors of a beam that barely
# moves are measured against this scale instead (1e-6 L is 10 um on a 10 m beam).
ZERO_DEFLECTION = 1e-6
# Compilation of kernels for one mode set costs about a minute (docs/speed.md; 143-178 s cold
# on this shared machine), and saves about 3 us per RK4 step of a condensed paper-size model
# (13 -> 5 ms kernel for 3000 steps, example 1, measured while others ran).  Specialize when the
# steps of the call save more than the compilation costs, or when it is compiled already.
COMPILE_COST = 60.0
SPECIALIZED_SAVING_PER_STEP = 3e-6
# Strain model (pending the exact formulation): von Karman drops relative terms of order
# slope^2 in the strain and the curvature (kappa = u2,xx / (1 + u2,x^2)^(3/2)).  The coefficient
# is a first-order guess awaiting calibration against formulation="exact".
STRAIN_MODEL_COEFFICIENT = 1.0
STRAIN_CALIBRATION = "pending the exact formulation (issue 12 item 6): uncalibrated guess"


def check_tolerance(tolerance):
    low, high = TOLERANCE_RANGE
    value = positive_finite("tolerance", tolerance)
    if not low <= value <= high:
        raise ValueError(f"tolerance must be a relative error in [{low:g}, {high:g}]; "
                         f"got {tolerance!r}")
    return value


def mode_set(support, mu1, mu2):
    """(mu1, mu2, nu1, nu2) with the strain functions each support needs (nu2 = mu2; nu1 = mu1
    on the cantilever, mu1 + 1 on the pinned beam for its constant strain)."""
    return (mu1, mu2, mu1 + (1 if support == "pinned" else 0), mu2)


@dataclass(frozen=True)
class ModelChoice:
    formulation: str
    modes: tuple
    axial: str
    integrator: str
    dt: float
    specialize: bool = False

    @property
    def name(self):
        """e.g. 'proposed modes=2,3,2,3 axial=condensed rk4 dt=0.02'; specialization is how it
        runs (same bits), not which model it is, so it is not in the name."""
        return (f"{self.formulation} modes={','.join(map(str, self.modes))} axial={self.axial} "
                f"{self.integrator} dt={self.dt:.6g}")

    def simulate_options(self):
        return dict(formulation=self.formulation, modes=self.modes, axial=self.axial,
                    integrator=self.integrator, dt=self.dt, specialize=self.specialize)


@dataclass(frozen=True)
class ErrorEstimate:
    """Relative error estimates of one run (to its probe's peak)."""

    step: float
    modes: float
    axial: float
    strain: float
    modes_source: str  # "shadow run" or "decision cache"

    @property
    def modal(self):
        """What a richer modal model at a finer step would remove: step + modes + axial."""
        return self.step + self.modes + self.axial

    @property
    def total(self):
        return self.modal + self.strain


# --- the scene's dimensionless numbers --------------------------------------------------------

def _first_bending_root(support):
    return float(clamped_free_roots(1)[0]) if support == "cantilever" else math.pi


def _first_axial_wavenumber(support):
    return math.pi / 2 if support == "cantilever" else math.pi


def first_frequencies(scene):
    """(first bending at rest, first axial) frequencies of the scene (rad/s)."""
    beam = scene.beam
    w_b = _first_bending_root(scene.support) ** 2 * math.sqrt(beam.c_bending)
    w_a = _first_axial_wavenumber(scene.support) * math.sqrt(beam.c_axial)
    return w_b, w_a


def scene_numbers(scene):
    """(Omega_s/omega_1, T_s omega_1, t_end omega_1, omega_a1/omega_1): with the support, the
    numbers that fix the dimensionless problem (the deflection over L then follows)."""
    w_b, w_a = first_frequencies(scene)
    return (scene.spin.omega_s / w_b, scene.spin.T_s * w_b, scene.t_end * w_b, w_a / w_b)


def decision_key(scene, tolerance, max_dt):
    """Scenes whose numbers agree to 3 significant digits share a decision."""
    rounded = tuple(float(f"{v:.3g}") for v in scene_numbers(scene))
    return (scene.support, rounded, float(f"{tolerance:.3g}"), max_dt)


# --- the error sources -------------------------------------------------------------------------

def relative_error(u, reference, length, every=1):
    """max |u - reference| / max |reference| where both are sampled (u at every ``every``-th
    sample of the reference, over the samples both have); inf if u has a NaN (diverged)."""
    u, reference = np.asarray(u), np.asarray(reference)
    r = reference[::every]
    n = min(u.size, r.size)
    scale = max(float(np.nanmax(np.abs(reference))), ZERO_DEFLECTION * length)
    d = np.abs(u[:n] - r[:n])
    return float(np.inf if np.isnan(d).any() else d.max() / scale)


def history_error(run, reference, length):
    """relative_error of two simulate Datasets whose sample intervals are multiples."""
    every = int(round(_sample_interval(run) / _sample_interval(reference)))
    if every < 1:
        raise ValueError("the reference must be sampled at least as often as the run")
    return relative_error(run.u2_probe.values, reference.u2_probe.values, length, every)


def _sample_interval(ds):
    return ds.attrs["dt"] * ds.attrs["output_every"]


def axial_condensation_error(scene):
    """Relative error bound of condensed axial modes (quasi-static: no axial inertia).

    Two ways the axial modes leave the quasi-static state: the bending motion drives them at
    its own frequency, (omega_b / omega_a)^2 of their static response (omega_b the first bending
    frequency at speed, at most sqrt(omega_1^2 + Omega_s^2)); and the spin-up loads them at
    its own rate, a smooth ramp of duration T_s that leaves (2 pi / (omega_a T_s))^2 of it as
    vibration.  A spin at Omega_s from t = 0 (T_s = 0) is a step load: the axial vibration it
    starts, through the Coriolis force, is the whole lateral motion of a beam started at rest,
    which condensed modes cannot carry at all (error 1).
    """
    w_b, w_a = first_frequencies(scene)
    driven = (w_b**2 + scene.spin.omega_s**2) / w_a**2
    if scene.spin.T_s <= 0:
        return 1.0 if scene.spin.omega_s > 0 else driven
    return driven + (2 * math.pi / (w_a * scene.spin.T_s)) ** 2


def peak_slope(support, u2_peak, length):
    """The largest slope of the beam when its first bending mode puts u2_peak at the probe."""
    return _slope_per_probe_deflection(support) * abs(u2_peak) / length


@lru_cache(maxsize=None)
def _slope_per_probe_deflection(support):
    """max |phi_1,xi| / |phi_1(probe)| of the first bending mode (1.38 cantilever, pi pinned)."""
    xi = np.linspace(0.0, 1.0, 401)
    shape = SUPPORTS[support]
    slope = np.abs(shape.bending(xi, 1, derivative=1)[:, 0]).max()
    return slope / abs(float(shape.bending(np.array([shape.probe_xi]), 1)[0, 0]))


def strain_model_error(peak_squared_slope):
    """Relative error of the von Karman strain model at a rotation measure (peak slope^2).

    PENDING CALIBRATION against formulation="exact": this is the order of the terms von Karman
    drops (STRAIN_MODEL_COEFFICIENT x slope^2), not a measured error.  It is the function the
    exact-beam work replaces with a fitted one; the chooser only reports it, since no modal
    refinement can reduce it.
    """
    return STRAIN_MODEL_COEFFICIENT * float(peak_squared_slope)


# --- the step and the specialisation -----------------------------------------------------------

def on_ladder(limit, max_dt, output_interval):
    """The largest step <= limit that keeps samples on the output interval's grid: max_dt / 2^j
    above the interval, the interval / k (k = 1, 2, 3 ...) below it; never below the smallest,
    output_interval / MAX_STEP_DIVISIONS."""
    if limit >= output_interval:
        dt = max_dt
        while dt > limit and dt > output_interval:
            dt /= 2
        return max(dt, output_interval)
    k = min(math.ceil(output_interval / limit * (1 - 1e-12)), MAX_STEP_DIVISIONS)
    return output_interval / k


def stable_step(scene, modes, axial, max_dt, output_interval, formulation="proposed"):
    """The largest ladder step inside RK4_STABILITY_SHARE of RK4's stability limit."""
    from .formulations import build_model

    model = build_model(scene.support, formulation, *modes, True, axial=axial)
    w_axial, w_bend = highest_frequencies(model, scene.beam.c_axial, scene.beam.c_bending,
                                          scene.spin.omega_s, scene.support, modes, True)
    w_max = w_bend if axial == "condensed" else max(w_bend, w_axial)
    return on_ladder(RK4_STABILITY_SHARE * RK4_STABILITY_LIMIT / w_max, max_dt, output_interval)


_COMPILED = {}


def specialized_loop_ready(choice, support):
    """True if the loop compiled for the choice's mode counts is loaded in this process or in
    the disk cache (then it costs a load, not a compilation)."""
    key = (support, choice.formulation, choice.modes, choice.axial, choice.integrator)
    if key not in _COMPILED:
        _COMPILED[key] = _in_cache(support, choice)
    return _COMPILED[key]


def _in_cache(support, choice):
    import numba

    from .formulations import build_model
    from .kernels import batch
    from .kernels.integrators import scheme
    from .kernels.workspace import Workspace
    from .simulate import INTEGRATORS

    model = build_model(support, choice.formulation, *choice.modes, True, axial=choice.axial,
                        specialize=True)
    method = INTEGRATORS[choice.integrator]
    drive = batch._DRIVERS[scheme(method, model), True]
    one, index, none = np.zeros(1), np.zeros(1, np.int64), np.zeros((1, 0))
    # The workspace's type does not depend on the counts; make_workspace would compile per mode
    # set (2 s) just to tell.
    workspace = Workspace(*(np.empty((1, 1)) if name in ("jac", "hq") else np.empty(1)
                            for name in Workspace._fields))
    args = (model, workspace, np.zeros(2), one, one, np.zeros((1, 1)), np.zeros((1, 1)), one,
            index, one,
            np.zeros((1, 2)), 2, none, none, np.zeros((1, batch.N_SUMMARY)),
            np.zeros(1, np.int8), index, one)
    try:
        signature = tuple(numba.typeof(a) for a in args)
        if signature in drive.overloads:
            return True
        return drive._cache.load_overload(signature, drive.targetctx) is not None
    except Exception:  # a Numba internal moved: fall back to the workload rule
        return False


def should_specialize(choice, support, n_steps):
    """Compile for the mode counts when the steps to run save more than a compilation costs, or
    when the compiled loop is there already."""
    if n_steps * SPECIALIZED_SAVING_PER_STEP > COMPILE_COST:
        return True
    return specialized_loop_ready(choice, support)


# --- the decision --------------------------------------------------------------------------------

@dataclass(frozen=True)
class Decision:
    choice: ModelChoice
    modes_error: float  # the shadow runs' truncation estimate of the choice
    step_error: float  # the step-halving estimate of the choice
    peak: float  # max |u2| / L of the chosen run: what a scene reusing the decision must match
    cost: float  # s of runs the decision took (the chosen run excluded)


_DECISIONS = {}


def _run(scene, choice, output_every):
    from .simulate import simulate

    ds = simulate(scene, output_every=output_every, **choice.simulate_options())
    return ds


def _stride(dt, output_interval):
    """Output stride in steps: one sample per output interval (one per step above it)."""
    return max(1, int(round(output_interval / dt)))


def decide(scene, tolerance=DEFAULT_TOLERANCE, max_dt=0.04, output_interval=0.01):
    """The cheapest modal model meeting ``tolerance`` on ``scene`` and the runs that show it.

    Returns (Decision, main, fine): ``main`` the chosen run (a Dataset), ``fine`` the same model
    at dt / 2 (its step estimate), sampled every max(dt, output_interval) and max(dt / 2,
    output_interval).  Generic kernels throughout: the specialized ones give the same bits, so
    the caller may rerun the choice specialized and get the same history.
    """
    import time

    tolerance = check_tolerance(tolerance)
    started = time.perf_counter()
    formulation = "proposed"  # the strain-model part (exact where needed) plugs in here
    axial = "condensed" if axial_condensation_error(scene) <= AXIAL_SHARE * tolerance else "dynamic"
    length = scene.beam.L
    runs = {}

    def run(counts, dt):
        """The candidate's run at one step (each run at most once per decision)."""
        choice = ModelChoice(formulation, mode_set(scene.support, *counts), axial, "rk4", dt)
        if (counts, dt) not in runs:
            runs[counts, dt] = _run(scene, choice, _stride(dt, output_interval))
        return choice, runs[counts, dt]

    def stable(counts):
        return stable_step(scene, mode_set(scene.support, *counts), axial, max_dt,
                           output_interval, formulation)

    counts = FIRST_MODES
    # Modes first: a shadow with one more axial mode and one with one more bending mode, each
    # against the candidate at the same step (the largest stable for both); what they move,
    # summed, is the next refinement's share of the truncation error, and the count whose
    # shadow moves more is raised.  The whole tail of refinements is bounded as a geometric
    # series from the ratio of successive moves: move / (1 - r), r clamped to MAX_MODE_RATIO
    # (a move that does not shrink is not trusted to be the whole error).
    modes_error, previous = np.inf, None
    while True:
        # Shadows may reach MAX_COUNT + 1: a direction left unchecked would be a blind spot.
        richer = [(counts[0] + 1, counts[1]), (counts[0], counts[1] + 1)]
        moves = []
        for c in richer:
            h = min(stable(counts), stable(c))
            candidate = run(counts, h)[1]
            if candidate.attrs["status"] != "ok":
                break  # diverged at a stable step: the scene itself runs away
            moves.append(history_error(candidate, run(c, h)[1], length))
        if len(moves) < len(richer):
            modes_error = np.inf
            break
        move = sum(moves)
        # the first move has no rate yet: it is given FIRST_MODE_RATIO
        ratio = FIRST_MODE_RATIO if not previous else min(move / previous, MAX_MODE_RATIO)
        modes_error = move / (1 - ratio)
        if modes_error <= MODES_SHARE * tolerance:
            break
        if move == 0.0:  # nothing moves (a beam at rest): no refinement can matter
            modes_error = 0.0
            break
        previous = move
        best = richer[int(np.argmax(moves))]
        if max(best) > MAX_COUNT:
            break  # the counts are exhausted: the estimate stands, above its share
        counts = best
    # Then the step: the largest stable one, halved until a run at half of it says the error is
    # within the step's share (each halving costs one run: the fine run becomes the candidate).
    # Two halvings that do not cut the estimate 4x (RK4 should cut it 256x) say the step is
    # not what limits the history (the motion is too sensitive to be followed): the halvings
    # stop there and the estimate stands, above its share.  (One halving is too few to judge:
    # before the asymptotic range an estimate may even grow.)
    dt, errors = stable(counts), []
    while True:
        choice, main = run(counts, dt)
        fine = run(counts, dt / 2)[1]
        errors.append(step_error(main, fine, length))
        if (errors[-1] <= STEP_SHARE * tolerance
                or (len(errors) >= 3 and errors[-1] > errors[-3] / 4)
                or dt <= output_interval / MAX_STEP_DIVISIONS):
            break
        dt /= 2
    cost = time.perf_counter() - started - main.attrs["wall_time"]
    decision = Decision(choice, modes_error, step_error(main, fine, length),
                        _peak(main) / length, cost)
    return decision, main, fine


def _peak(ds):
    u2 = ds.u2_probe.values
    return float(np.nanmax(np.abs(u2))) if np.isfinite(u2).any() else np.inf


def step_error(main, fine, length):
    """Richardson: RK4 at dt / 2 is 16 times closer, so main's error is 16/15 of the change."""
    return history_error(main, fine, length) * RICHARDSON_FACTOR


def estimate(scene, main, decision, source):
    """The ErrorEstimate of a run ``main`` of ``decision``'s choice: the decision's step and
    truncation estimates, the condensation bound and the strain measure of this run."""
    axial = axial_condensation_error(scene) if main.attrs["axial"] == "condensed" else 0.0
    strain = strain_model_error(peak_slope(scene.support, _peak(main), scene.beam.L) ** 2)
    return ErrorEstimate(decision.step_error, decision.modes_error, axial, strain, source)


def auto_attrs(choice, est, tolerance, decision_cost, cached):
    """The attrs that say what auto chose and how far off it believes the run is."""
    modal_ok = est.modal <= tolerance
    strain_ok = est.strain <= tolerance
    if strain_ok:
        strain_note = (f"von Karman strain within tolerance by the rotation measure "
                       f"(calibration {STRAIN_CALIBRATION})")
    else:
        strain_note = (f"von Karman strain OUT OF ITS DEPTH: rotation measure gives "
                       f"{est.strain:.3g} > tolerance {tolerance:g}; only the exact "
                       f"formulation (not yet available) can meet it (calibration "
                       f"{STRAIN_CALIBRATION})")
    return dict(
        model=choice.name, tolerance=tolerance, error_estimate=est.total,
        error_estimate_modal=est.modal, error_estimate_step=est.step,
        error_estimate_modes=est.modes, error_estimate_axial=est.axial,
        error_estimate_strain=est.strain, error_estimate_modes_source=est.modes_source,
        within_tolerance=int(modal_ok and strain_ok), strain_model_check=strain_note,
        decision_cost=decision_cost, decision_cached=int(cached),
    )


def choose(scene, tolerance=DEFAULT_TOLERANCE, max_dt=0.04, output_interval=0.01,
           specialize=None, decisions=None):
    """(choice, main run, ErrorEstimate, decision cost in s, cached?) of one scene.

    A scene whose numbers were decided before runs that choice once (specialized when it pays,
    ``specialize=None``) and reuses the decision's step and truncation estimates, provided its
    peak deflection over L matches the decision's to the tolerance (the check that the two
    scenes are the same dimensionless problem); otherwise it is decided afresh.  ``decisions``
    is the cache to use (default the process's; a sweep passes its own, so that its results
    depend on its config only, not on what the process decided before).
    """
    import time

    tolerance = check_tolerance(tolerance)
    key = decision_key(scene, tolerance, max_dt)
    started = time.perf_counter()
    decisions = _DECISIONS if decisions is None else decisions
    decision = decisions.get(key)
    if decision is not None:
        choice = decision.choice
        n_steps = scene.t_end / choice.dt
        spec = (should_specialize(choice, scene.support, n_steps) if specialize is None
                else specialize)
        choice = replace(choice, specialize=bool(spec))
        main = _run(scene, choice, _stride(choice.dt, output_interval))
        if abs(_peak(main) / scene.beam.L - decision.peak) <= tolerance * decision.peak:
            est = estimate(scene, main, decision, "decision cache (a scene with the same "
                                                  "numbers and peak)")
            return choice, main, est, time.perf_counter() - started - main.attrs["wall_time"], True
    fresh, main, _ = decide(scene, tolerance, max_dt, output_interval)
    if decision is None:
        decisions[key] = fresh
    choice = fresh.choice
    if specialize:
        # asked for: the chosen run again, specialized (the same bits; compiled once per mode
        # set, then on disk), so that the next scene like it finds the loop ready
        choice = replace(choice, specialize=True)
        main = _run(scene, choice, _stride(choice.dt, output_interval))
    return choice, main, estimate(scene, main, fresh, "this run's own decision"), \
        time.perf_counter() - started - main.attrs["wall_time"], False


def simulate_auto(scene, tolerance=DEFAULT_TOLERANCE, output_every=None, specialize=None):
    """``simulate(scene, formulation="auto", ...)``: decide, run, estimate (see the module)."""
    from .steps import DEFAULT_OUTPUT_INTERVAL

    tolerance = check_tolerance(tolerance)
    if output_every is not None:
        raise ValueError("output_every cannot be set with formulation='auto': the samples follow "
                         "the chosen step (one per max(dt, 10 ms))")
    max_dt = (2**MAX_STEP_DOUBLINGS) * DEFAULT_OUTPUT_INTERVAL
    choice, ds, est, cost, cached = choose(scene, tolerance, max_dt, DEFAULT_OUTPUT_INTERVAL,
                                           specialize)
    ds.attrs.update(auto_attrs(choice, est, tolerance, cost, cached))
    ds.attrs["formulation_requested"] = "auto"
    return ds


def clear_decisions():
    """Forget every cached decision (tests and benchmarks that time a cold decision)."""
    _DECISIONS.clear()
