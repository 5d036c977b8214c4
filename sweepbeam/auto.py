"""Automatic model choice at a tolerance (issue 12): the cheapest modal model that meets it.

Per scene the chooser picks the mode counts, the axial model ("condensed" or "dynamic"), the
integrator and its step, and whether to run kernels compiled for the mode counts, and it says
what it chose (:attr:`ModelChoice.name`) and how far it believes the run is from the converged
modal solution (:class:`ErrorEstimate`, relative to the probe's peak).

The error of a run has four sources; each has its own estimate here:

- **step** (RK4, fourth order): step doubling.  The same model at 2 dt differs from the run at
  dt by about 15 times the run's own error (Richardson); (u_dt - u_2dt) / 15 is the estimate.
- **mode truncation**: two one-mode-richer shadow runs (one more axial mode, one more bending
  mode) against the candidate at the same step; the sum of what they move estimates what the
  missing modes carry, and the count whose shadow moves more is raised until it fits.
- **axial condensation**: the quasi-static axial modes miss the axial inertia, a relative error
  of order (omega_b / omega_a)^2 (first bending frequency at speed over the first axial one); on
  example 1 that is 2.5e-5 against the 2.6e-5 measured (1.5e-5 m of 0.577 m, formulations.py).
- **strain model**: :func:`strain_model_error`.  Only the exact beam (the "Truth" issue) can
  tell how far the von Karman strain is off; until then the estimate is a first-order guess from
  the run's peak squared slope, *not calibrated*, and it is reported as such.

The relative error of a history u against a reference r is max_t |u - r| / max_t |r| on their
common samples: it bounds the error of the peak too (| max|u| - max|r| | <= max |u - r|).

Cost.  A decision runs the candidate at its coarse step and its shadow (generic kernels, which
need no compilation), then the chosen run itself; it is cached under the scene's dimensionless
numbers (:func:`scene_numbers`), so a scene like one decided before skips the shadow and reuses
the truncation estimate of the scene that made the decision.  The step estimate is always the
run's own: one extra run at 2 dt, half the run's cost.
"""
import math
from dataclasses import dataclass, replace

import numpy as np

from .modes import SUPPORTS, clamped_free_roots
from .steps import RK4_STABILITY_LIMIT, highest_frequencies
from ._validation import positive_finite

AUTO = "auto"  # the formulation name that asks for a choice
DEFAULT_TOLERANCE = 0.01
# Below 1e-6 the modal model's own fidelity (condensation, round-off over 1e5 steps) is the
# floor; above a half, "within tolerance" would not say the run resembles the beam at all.
TOLERANCE_RANGE = (1e-6, 0.5)
# Shares of the tolerance that each refinable source may spend.  Their sum stays at half the
# tolerance, so that an estimate optimistic by up to 2x still leaves the run within tolerance.
STEP_SHARE = 0.25
MODES_SHARE = 0.2
AXIAL_SHARE = 0.05
# RK4 is fourth order: a run at 2 dt is 2^4 = 16 times further off, so u_dt - u_2dt is 15 times
# the error of u_dt.
RICHARDSON_DIVISOR = 2**4 - 1
# The step ladder: the output interval times powers of two (the samples of every run are then
# samples of the finer ones, so histories compare sample by sample).
MAX_STEP_DOUBLINGS = 2   # simulate may step up to 4 output intervals (0.04 s by default)
MAX_STEP_HALVINGS = 12
# The first RK4 step tried: the phase error of RK4 on an oscillator, omega T (omega dt)^4 / 120,
# at the frequency that carries the response, set to the step's share of the tolerance.
RK4_PHASE_ERROR_DIVISOR = 120.0
# RK4 steps beyond this fraction of its stability limit on the highest frequency are not tried
# (the coarse run at 2 dt included).  Near the limit RK4 damps the highest modes rather than
# amplifying them (|R(i omega dt)| < 1 below 2.83), and they carry little of the probe's motion.
RK4_STABILITY_SHARE = 0.9
# Mode counts are refined one direction at a time (axial or bending, whichever shadow moves the
# probe more), from FIRST_MODES up to MAX_COUNT each: on example 1 the axial count decides
# (4,3,4,3) is 5.8e-4 from a 7,8,7,8 run and (2,5,2,5) 4.4e-3), on example 2 both do.
FIRST_MODES = (1, 2)
MAX_COUNT = 10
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
    """Relative error of condensed axial modes: (omega_b / omega_a)^2, omega_b the first bending
    frequency at speed (at most sqrt(omega_1^2 + Omega_s^2): centrifugal stiffening)."""
    w_b, w_a = first_frequencies(scene)
    return (w_b**2 + scene.spin.omega_s**2) / w_a**2


def peak_slope(support, u2_peak, length):
    """The largest slope of the beam when its first bending mode puts u2_peak at the probe."""
    xi = np.linspace(0.0, 1.0, 401)
    shape = SUPPORTS[support]
    slope = np.abs(shape.bending(xi, 1, derivative=1)[:, 0]).max()
    at_probe = abs(float(shape.bending(np.array([shape.probe_xi]), 1)[0, 0]))
    return slope / at_probe * abs(u2_peak) / length


def strain_model_error(peak_squared_slope):
    """Relative error of the von Karman strain model at a rotation measure (peak slope^2).

    PENDING CALIBRATION against formulation="exact": this is the order of the terms von Karman
    drops (STRAIN_MODEL_COEFFICIENT x slope^2), not a measured error.  It is the function the
    exact-beam work replaces with a fitted one; the chooser only reports it, since no modal
    refinement can reduce it.
    """
    return STRAIN_MODEL_COEFFICIENT * float(peak_squared_slope)


# --- the step and the specialisation -----------------------------------------------------------

def step_ladder(max_dt):
    """Candidate steps, largest first: max_dt / 2^k."""
    return [max_dt / 2**k for k in range(MAX_STEP_HALVINGS + 1)]


def _on_ladder(limit, max_dt):
    """The largest ladder step <= limit (the smallest one if none is)."""
    ladder = step_ladder(max_dt)
    return next((dt for dt in ladder if dt <= limit), ladder[-1])


def accurate_step(scene, tolerance, max_dt):
    """The ladder step whose predicted RK4 phase error is the step's share of the tolerance."""
    w_b, _ = first_frequencies(scene)
    w_r = math.sqrt(w_b**2 + scene.spin.omega_s**2)
    budget = STEP_SHARE * tolerance
    return _on_ladder((RK4_PHASE_ERROR_DIVISOR * budget / (w_r * scene.t_end)) ** 0.25 / w_r,
                      max_dt)


def stable_step(scene, modes, axial, max_dt, formulation="proposed"):
    """The largest ladder step inside RK4_STABILITY_SHARE of RK4's stability limit."""
    from .formulations import build_model

    model = build_model(scene.support, formulation, *modes, True, axial=axial)
    w_axial, w_bend = highest_frequencies(model, scene.beam.c_axial, scene.beam.c_bending,
                                          scene.spin.omega_s, scene.support, modes, True)
    w_max = w_bend if axial == "condensed" else max(w_bend, w_axial)
    return _on_ladder(RK4_STABILITY_SHARE * RK4_STABILITY_LIMIT / w_max, max_dt)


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
    from .kernels.workspace import make_workspace
    from .simulate import INTEGRATORS

    model = build_model(support, choice.formulation, *choice.modes, True, axial=choice.axial,
                        specialize=True)
    method = INTEGRATORS[choice.integrator]
    drive = batch._DRIVERS[scheme(method, model), True]
    one, index, none = np.zeros(1), np.zeros(1, np.int64), np.zeros((1, 0))
    args = (model, make_workspace(model), np.zeros(2), one, one, one, one, one, index, one,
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
    modes_error: float  # the shadow run's truncation estimate of the choice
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

    Returns (Decision, main, coarse): ``main`` the chosen run (a Dataset), ``coarse`` the same
    model at 2 dt (the step estimate); both sampled every max(dt, output_interval) (coarse
    every 2 dt when that is coarser).  Generic kernels throughout: the specialized ones give the
    same bits, so the caller may rerun the choice specialized and get the same history.
    """
    tolerance = check_tolerance(tolerance)
    import time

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

    def step_for(counts):
        # the coarse run at 2 dt must be stable too
        stable = stable_step(scene, mode_set(scene.support, *counts), axial, 2 * max_dt,
                             formulation)
        return min(dt_accurate, stable / 2)

    dt_accurate = accurate_step(scene, tolerance, max_dt)
    counts = FIRST_MODES
    # Modes first: a shadow with one more axial mode and one with one more bending mode, each
    # against the candidate at the same step (2 dt, or the shadow's stable step if smaller);
    # the truncation estimate is the sum of what each moves, and the count whose shadow moves
    # more is raised.
    while True:
        dt = step_for(counts)
        richer = [c for c in ((counts[0] + 1, counts[1]), (counts[0], counts[1] + 1))
                  if max(c) <= MAX_COUNT]
        if not richer:
            break
        moves = []
        for c in richer:
            h = min(2 * dt, stable_step(scene, mode_set(scene.support, *c), axial, 2 * max_dt,
                                        formulation))
            moves.append(history_error(run(counts, h)[1], run(c, h)[1], length))
        modes_error = sum(moves)
        if modes_error <= MODES_SHARE * tolerance:
            break
        counts = richer[int(np.argmax(moves))]
    # Then the step, by doubling: each halving costs one run (the last run becomes the coarse).
    choice, main = run(counts, dt)
    coarse = run(counts, 2 * dt)[1]
    while (history_error(coarse, main, length) / RICHARDSON_DIVISOR > STEP_SHARE * tolerance
           and dt > step_ladder(max_dt)[-1]):
        dt, coarse = dt / 2, main
        choice, main = run(counts, dt)
    cost = time.perf_counter() - started - main.attrs["wall_time"]
    return Decision(choice, modes_error, cost), main, coarse


def estimate(scene, main, coarse, modes_error, modes_source):
    """The ErrorEstimate of a run ``main`` from its coarse twin and a truncation estimate."""
    length = scene.beam.L
    u2 = main.u2_probe.values
    step_error = history_error(coarse, main, length) / RICHARDSON_DIVISOR
    axial = axial_condensation_error(scene) if main.attrs["axial"] == "condensed" else 0.0
    u2_peak = float(np.nanmax(np.abs(u2))) if np.isfinite(u2).any() else np.inf
    strain = strain_model_error(peak_slope(scene.support, u2_peak, length) ** 2)
    return ErrorEstimate(step_error, modes_error, axial, strain, modes_source)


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
           specialize=None):
    """(choice, main run, ErrorEstimate, decision cost in s, cached?) of one scene.

    A scene whose numbers were decided before reuses that choice and its truncation estimate and
    runs only the choice and its coarse twin; ``specialize=None`` specializes when it pays.
    """
    import time

    tolerance = check_tolerance(tolerance)
    key = decision_key(scene, tolerance, max_dt)
    started = time.perf_counter()
    decision = _DECISIONS.get(key)
    if decision is None:
        decision, main, coarse = decide(scene, tolerance, max_dt, output_interval)
        _DECISIONS[key] = decision
        est = estimate(scene, main, coarse, decision.modes_error, "shadow run")
        return decision.choice, main, est, decision.cost, False
    choice = decision.choice
    n_steps = scene.t_end / choice.dt
    spec = should_specialize(choice, scene.support, n_steps) if specialize is None else specialize
    choice = replace(choice, specialize=bool(spec))
    stride = _stride(choice.dt, output_interval)
    main = _run(scene, choice, stride)
    coarse = _run(scene, replace(choice, dt=2 * choice.dt), max(1, stride // 2))
    est = estimate(scene, main, coarse, decision.modes_error,
                   "decision cache (shadow run of a scene with the same numbers)")
    cost = time.perf_counter() - started - main.attrs["wall_time"]
    return choice, main, est, cost, True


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
