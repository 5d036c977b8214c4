"""Classification of sweep scenes: ok, diverged, inaccurate, unstable_step, unverified.

A sweep (:func:`sweepbeam.sweep`) marks a scene ok or diverged.  :func:`classify` refines that
after the fact:

- ``unstable_step`` (3): the scene diverged because the integrator, not the physics, blew up:
  RK4 with dt * omega_max beyond its stability limit.  omega_max is the highest frequency of the
  modal model (linearized about its steady state, :mod:`sweepbeam.stability`), not an estimate.
- ``diverged`` (1): the remaining divergences, those of the model itself: the linear model above
  its first bending frequency, and transients beyond any model's range (a fast spin-up of a long
  beam deflects it by several lengths: every integrator and step then diverges alike, although
  the steady state at Omega_s is stable; ``stable_physics`` tells these apart).
- ``inaccurate`` (2): the scene ran but its probe history departs from a reference by more than
  a tolerance (relative to the reference's peak deflection): this is what shows the naive
  method's membrane locking, HDV's missing tension, and the proposed method's own model error
  where the von Karman strain no longer holds.  The default reference is the exact beam
  (``formulation="exact"``, sweepbeam/exact.py: nothing truncated, converged discretization),
  swept over the same grid.
- ``unverified`` (4): the scene ran but the reference diverged there, so nothing can be said of
  its accuracy (it is not counted ok).
"""
import json
import math

import numpy as np
import xarray as xr

from .formulations import EXACT
from .scenes import Beam, ConstantSpin, Scene
from .simulate import simulate
from .stability import settled_state, straight_state
from .status import STATUS_NAMES, Status
from ._variables import make_dataset, now, variable

OK, DIVERGED, INACCURATE, UNSTABLE_STEP, UNVERIFIED = Status

# Classical RK4 on an undamped oscillator (eigenvalues on the imaginary axis) is stable for
# dt * omega <= 2 sqrt(2) = 2.828 (|R(iy)|^2 = 1 - y^6/72 + y^8/576); 2.785 is its limit on the
# negative real axis, which only damping would reach.  step_limit() measures 2.8286 on the
# modal model (tests/test_stability_steps.py), so the imaginary-axis value is the one that applies.
RK4_STEP_LIMIT = 2.0 * math.sqrt(2.0)
# Mode counts of a proposed-method reference (reference_sweep(..., formulation="proposed")), and
# of the stand-in for the exact beam's steady-state analysis (linearized_dynamics): twice the
# paper's axial and bending modes.  Refining further to (6, 8, 6, 8) / (6, 8, 7, 8) moves the
# paper examples' probe histories by 0.04 % (cantilever) and 1.3 % (pinned) of their peak.
REFERENCE_MODES = {"cantilever": (4, 6, 4, 6), "pinned": (4, 6, 5, 6)}
# A scene is inaccurate when it departs from the reference by more than this fraction of the
# reference's peak deflection (:func:`probe_error`).  The reference is the truth (the exact beam,
# converged to ~1e-4 of its peak), so the tolerance only says how wrong is wrong: 5 % is what a
# plot of the history shows at a glance, and what the von Karman strain costs the proposed
# method where a 12 m beam swings 3 m (issue 11); the paper's own claims of agreement hold well
# inside it (its two examples: proposed 0.6 % and 0.2 % off the exact beam's peak), and its
# failures are far outside (naive locking, HDV on the held beam: tens of per cent).
DEFAULT_TOLERANCE = 0.05
# Reference peaks below this fraction of L count as "no deflection" (a beam at rest): the error
# is then measured against this floor instead of dividing by ~0.
DEFLECTION_FLOOR = 1e-6


CLASSIC_DIMS = ("formulation", "omega_s", "T_s", "L")


def require_classic(result, what):
    """Refuse, by a ValueError that says why, a sweep ``what`` cannot read: one over other
    dims than (formulation, omega_s, T_s, L), or with more of a scene set than the paper's
    spin-up (the reference sweep, the linearization and the maps know only those)."""
    dims = tuple(result["status"].dims) if "status" in result else ()
    scene = json.loads(result.attrs.get("config", "{}")).get("scene")
    if dims != CLASSIC_DIMS or scene:
        raise ValueError(f"{what} reads sweeps over (formulation, omega_s, T_s, L) of the "
                         f"paper's spin-up only; this one is over ({', '.join(dims)})"
                         + (f" with {', '.join(scene)} set in its [scene]" if scene else "")
                         + ": select a classic slice (ds.isel(tip_mass=0), say) and analyse "
                           "it with your own reference, or sweep the classic grid")


def _scene_beams(result):
    material = {name: float(result.attrs[name]) for name in ("rho", "E", "A", "I")}
    return [Beam(L=float(length), **material) for length in result.L.values]


def _modes(result):
    return tuple(int(m) for m in result.attrs["modes"])


def linearized_dynamics(result):
    """Per (formulation, omega_s, L): the highest frequency omega_max (rad/s) of the linearized
    modal model over the spin range (at rest and at Omega_s; the axial frequencies that bound the
    step barely change with spin) and whether the state settled in at Omega_s is stable.  A sweep
    whose axial modes are condensed quasi-statically (attr ``axial``) has no axial frequencies:
    omega_max is then its highest bending frequency."""
    support, modes = result.attrs["support"], _modes(result)
    condensed = result.attrs.get("axial", "dynamic") == "condensed"

    def highest(state):
        f = state.modes.frequency
        return f[state.modes.bending_share > 0.5].max() if condensed else f.max()

    constant_strain = bool(result.attrs.get("constant_strain", 1))
    beams = _scene_beams(result)
    shape = (result.formulation.size, result.omega_s.size, result.L.size)
    omega_max = np.empty(shape)
    stable = np.empty(shape, np.int8)
    for i, formulation in enumerate(result.formulation.values):
        # The exact beam has no modal model: no step limit applies to its implicit integrator
        # (omega_max NaN), and the proposed method with converged modes stands in for its
        # steady states (the two linearizations agree to the order of the axial strain:
        # tests/test_exact_linear.py).
        exact = formulation == EXACT
        form, form_modes = ("proposed", REFERENCE_MODES[support]) if exact else (str(formulation), modes)
        for k, beam in enumerate(beams):
            at_rest = highest(straight_state(beam, support, form, 0.0, form_modes,
                                             constant_strain))
            for j, omega in enumerate(result.omega_s.values):
                settled = settled_state(beam, support, form, float(omega), form_modes,
                                        constant_strain)
                omega_max[i, j, k] = np.nan if exact else max(at_rest, highest(settled))
                stable[i, j, k] = settled.stable
    dims = ("formulation", "omega_s", "L")
    return make_dataset({"omega_max": variable("omega_max", omega_max, over=dims),
                         "stable_physics": variable("stable_physics", stable, over=dims)},
                        coords={name: result[name] for name in dims})


def reference_sweep(result, modes=None, formulation=EXACT, **sweep_options):
    """The default reference: the exact beam at its converged defaults on ``result``'s grid,
    spin profiles, material, end time and history interval.  ``formulation="proposed"`` gives the
    earlier reference, the proposed method with converged modes (``modes``, default
    REFERENCE_MODES) and RK4 at its default step."""
    from .engine import sweep

    if formulation not in (EXACT, "proposed"):
        raise ValueError(f"reference formulation must be 'exact' or 'proposed'; got {formulation!r}")
    support = result.attrs["support"]
    interval = result.attrs.get("history_interval", np.nan)
    config = dict(
        support=support, formulations=[formulation], t_end=float(result.attrs["t_end"]),
        grid={axis: [float(v) for v in result[axis].values] for axis in ("omega_s", "T_s", "L")},
        material={name: float(result.attrs[name]) for name in ("rho", "E", "A", "I")})
    if formulation == "proposed":  # a modal model's options (the exact beam takes none of them)
        config.update(integrator="rk4", dt="auto", modes=list(modes or REFERENCE_MODES[support]),
                      constant_strain=bool(result.attrs.get("constant_strain", 1)))
    if np.isfinite(interval):
        config["output_interval"] = float(interval)
    sweep_options.setdefault("progress", False)
    return sweep(config, **sweep_options)


def _reference(result, reference, sweep_options):
    if reference is None:
        reference = reference_sweep(result, **sweep_options)
    if isinstance(reference, str):
        if reference not in result.formulation.values:
            raise ValueError(f"reference formulation {reference!r} is not in the sweep "
                             f"({', '.join(result.formulation.values)})")
        return result.sel(formulation=reference)
    if not isinstance(reference, xr.Dataset):
        raise ValueError("reference must be None, a formulation of the sweep, or a sweep Dataset")
    if "formulation" in reference.dims:
        names = list(reference.formulation.values)
        preferred = next((name for name in (EXACT, "proposed") if name in names), None)
        if preferred is None and len(names) != 1:
            raise ValueError(f"reference sweep has formulations {names}: give one, or one "
                             f"with 'exact' or 'proposed'")
        reference = reference.sel(formulation=preferred or names[0])
    for axis in ("omega_s", "T_s", "L"):
        if not np.array_equal(reference[axis].values, result[axis].values):
            raise ValueError(f"reference sweep's {axis} grid differs from the result's")
    return reference


def _blew_up(status):
    """Scenes that did not run to the end (a classified file may be classified again)."""
    return status.isin([DIVERGED, UNSTABLE_STEP])


def probe_error(result, reference):
    """The probe's departure from the reference, as a fraction of the reference's peak |u2|.

    The larger of: the history error max |u2 - u2_ref| during the spin-up (t <= T_s; needs
    histories), and the error of the statistics that describe the rest of the run: the extremes
    u2_min, u2_max and the mean and standard deviation for t >= T_s.  After the spin-up the beam
    oscillates undamped, and a frequency error of 1 % shifts the phase by a whole period every
    100 periods: a point-by-point comparison would then call two runs of the same amplitude and
    mean different, while the statistics see what changes the outcome (a lower amplitude, a
    buckled beam staying in one well or snapping between both).  NaN where either run diverged.
    Returns (error, error_spin_up, error_steady).
    """
    floor = DEFLECTION_FLOOR * result.L
    peak = np.maximum(np.maximum(abs(reference.u2_min), abs(reference.u2_max)), floor)
    statistics = [abs(result[name] - reference[name]) for name in
                  ("u2_min", "u2_max", "steady_mean", "steady_std")]
    steady = statistics[0]
    for term in statistics[1:]:
        steady = np.maximum(steady, term)
    steady = steady / peak
    if "u2_probe" in result and "u2_probe" in reference:
        ref = reference.u2_probe
        if not np.array_equal(ref.time.values, result.time.values):
            ref = ref.interp(time=result.time)
        during = result.time <= result.T_s
        spin_up = abs(result.u2_probe - ref).where(during).max("time") / peak
        spin_up = spin_up.fillna(0.0)  # T_s = 0: constant spin, no spin-up window
    else:
        spin_up = xr.zeros_like(steady)
    ran = ~_blew_up(result.status)
    return (variable("error", np.maximum(spin_up, steady).where(ran)),
            variable("error_spin_up", spin_up.where(ran)),
            variable("error_steady", steady.where(ran)))


def classify(result, reference=None, tolerance=DEFAULT_TOLERANCE, rk4_limit=RK4_STEP_LIMIT,
             dynamics=None, **sweep_options):
    """A copy of the sweep ``result`` with ``status`` set to ok / diverged / inaccurate /
    unstable_step / unverified, and the variables that decided it.

    reference : None (sweep the exact beam at its converged defaults; keyword ``sweep_options``
        such as ``scheduler``, ``workers`` go to that sweep), the name of a formulation in
        ``result``, or a sweep Dataset on the same grid (its "exact" row if it has one, else
        its "proposed" row, else its only one).
    tolerance : largest accepted probe error, as a fraction of the reference's peak deflection.
    rk4_limit : dt * omega_max beyond which RK4 is unstable.
    dynamics : :func:`linearized_dynamics` of ``result`` if already at hand (e.g. computed on a
        coarser grid and interpolated, for a map of 10^4-10^5 scenes); default computed here.

    Adds ``error``, ``error_spin_up``, ``error_steady`` (see :func:`probe_error`),
    ``peak_deflection`` (m), ``omega_max`` (rad/s),
    ``dt_omega_max``, ``stable_physics``; attrs record the tolerance and the reference.
    """
    if not 0 < tolerance < np.inf:
        raise ValueError(f"tolerance must be a number > 0 (fraction of the peak); got {tolerance!r}")
    require_classic(result, "classify")
    ref = _reference(result, reference, sweep_options)
    out = result.copy()
    dynamics = linearized_dynamics(result) if dynamics is None else dynamics
    out.update(dynamics)
    out["dt_omega_max"] = variable("dt_omega_max", result.dt * dynamics.omega_max)
    out["peak_deflection"] = variable("peak_deflection",
                                      np.maximum(abs(result.u2_min), abs(result.u2_max)))
    out["error"], out["error_spin_up"], out["error_steady"] = probe_error(result, ref)
    diverged = _blew_up(result.status)
    step_limited = (out.dt_omega_max > rk4_limit) if result.attrs["integrator"] == "rk4" else False
    # Only the step decides: a diverged scene whose steady state is stable is not evidence of
    # the integrator (measured: the proposed 14 m cantilever spun up to 6 rad/s in 5 s reaches
    # u2 = -45 m at t = 3.6 s with RK4 at 0.83 and 0.2 ms and with Newmark at 2 and 1 ms).
    integrator_failed = diverged & step_limited
    status = xr.where(out.error > tolerance, INACCURATE, OK)
    status = xr.where(out.error.isnull(), UNVERIFIED, status)  # ran, but the reference did not
    status = xr.where(diverged, DIVERGED, status)
    status = xr.where(integrator_failed, UNSTABLE_STEP, status)
    out["status"] = variable("status", status.transpose(*result.status.dims)).assign_attrs(
        comment="classified by sweepbeam.classify")
    # xr.where keeps no attrs, not even its coordinates', and assigning its result replaced them.
    out = out.assign_coords({name: result[name] for name in result.coords})
    history = result.attrs.get("history", "")
    out.attrs.update(
        history=(history + "\n" if history else "") + f"{now()} sweepbeam classify "
                f"(tolerance {tolerance:g}, rk4_step_limit {rk4_limit:g})",
        classification_tolerance=tolerance, rk4_step_limit=rk4_limit,
        reference=(reference if isinstance(reference, str) else _reference_name(ref)))
    return out


def _reference_name(ref):
    if "formulation" in ref.coords and str(ref.formulation.values) == EXACT:
        return "exact"
    return "proposed, modes " + " ".join(map(str, _modes(ref) if "modes" in ref.attrs else ()))


def validity_limit(error, measure, limit):
    """The largest ``measure`` (e.g. peak deflection / L, over scenes) below which every scene's
    ``error`` is within ``limit``; a scene that diverged (NaN error) counts as beyond it.  NaN if
    even the scene of the smallest measure fails; the largest measure if none does."""
    error, measure = np.asarray(error).reshape(-1), np.asarray(measure).reshape(-1)
    order = np.argsort(measure)
    bad = ~(error[order] <= limit)
    if not bad.any():
        return float(measure[order][-1])
    first = int(np.argmax(bad))
    return float(measure[order][first - 1]) if first > 0 else float("nan")


def status_fractions(classified, **selection):
    """Fraction of scenes of each status over the selected part of the grid (dims as in sel)."""
    status = classified.status.sel(**selection)
    return {name: float((status == code).mean()) for code, name in enumerate(STATUS_NAMES)}


def step_limit(beam=None, support="cantilever", steps=20000, low=2.6, high=3.0, rtol=1e-4,
                   integrator="rk4"):
    """Measure the step limit: the smallest dt * omega_max (bisected in [low, high]) at which the
    beam at rest, perturbed in every mode, diverges within ``steps`` steps.

    The linear formulation at rest is an undamped linear system, so this isolates the integrator.
    With ``steps`` steps, divergence (amplitude x 1e4) is seen once the per-step growth exceeds
    ~9 / steps; for RK4 that is within 2e-4 above the true limit at 20000 steps.
    Returns (limit, omega_max); limit is nan if no divergence up to ``high`` (e.g. Newmark).
    """
    beam = beam or Beam(L=10.0, rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7)
    at_rest = straight_state(beam, support, "linear", 0.0)
    omega_max = float(at_rest.modes.frequency.max())
    n = at_rest.q.size
    y0 = np.zeros(2 * n)
    y0[:n] = 1e-3 * beam.L  # every coordinate a thousandth of L: all modes move

    def diverges(ratio):
        dt = ratio / omega_max
        scene = Scene(beam, support, ConstantSpin(0.0), steps * dt)
        run = simulate(scene, "linear", integrator=integrator, dt=dt, output_interval=steps * dt,
                       initial_state=y0)
        return run.attrs["status"] != "ok"

    if not diverges(high):
        return float("nan"), omega_max
    if diverges(low):
        raise ValueError(f"already unstable at dt * omega_max = {low}; lower 'low'")
    while high - low > rtol * high:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if diverges(mid) else (mid, high)
    return 0.5 * (low + high), omega_max
