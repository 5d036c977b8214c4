"""The search: the cheapest model meeting a tolerance on a scene, found by runs (a modal
candidate and its one-mode-richer shadows, the step ladder of the chosen mode set, the exact beam
where the von Karman strain is out of its depth), and ``choose``, which reuses the decision of
a scene with the same dimensionless numbers."""
import time
from dataclasses import replace
from functools import lru_cache

import numpy as np

from .. import exact
from ..accuracy import history_error, peak_deflection as _peak
from ..exponential import EXPONENTIAL_RK4
from ..exact import simulate_exact
from ..modal import simulate_checked
from ..scenes import as_modes
from ..steps import MAX_STEP_DIVISIONS, stable_step
from .._validation import DEFAULT_MAX_STEPS
from ._cache import PROCESS_DECISIONS
from ._choice import DEFAULT_TOLERANCE, EXACT, Decision, ModelChoice, check_tolerance, mode_set
from ._estimates import (axial_condensation_error, estimate, scene_strain_error,
                         starts_abruptly, step_error, step_load_share)
from ._numbers import decision_key
from ._propose import AXIAL_SHARE, MODES_SHARE, STEP_SHARE, check, propose, strain_beyond_depth
from ._specialize import should_specialize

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
# The exact beam: its defaults (16 elements, a step of 0.025 rad of the first bending frequency at
# speed) are within 5.4e-5 of a 4x finer mesh and step where the beam swings less than ~0.6 L,
# and a 14 m cantilever swinging 0.87 L is 4e-4 off at 16 elements (docs/exact.md): beyond
# EXACT_LARGE_SWING of L it runs EXACT_LARGE_SWING_ELEMENTS, whose order ~5 convergence puts the
# mesh error near 1e-5 there.  A spin from t = 0 (step_load_share over a half) runs them too: the
# axial waves of its step load are resolved differently by 16 and 32 elements, up to 6 % of the
# tiny lateral motion they drive apart (a 6 m cantilever at 7 rad/s, measured).
# EXACT_MESH_ERROR bounds the mesh's part of the error otherwise.
EXACT_LARGE_SWING = 0.5
EXACT_LARGE_SWING_ELEMENTS = 32
EXACT_MESH_ERROR = 1e-4
# generalized-alpha is second order: a run at dt / 2 is 4 times closer, so the error of u_dt is
# 4/3 of u_dt - u_dt/2.
EXACT_RICHARDSON_FACTOR = 2**2 / (2**2 - 1)
# Halvings of the exact beam's default step tried before the estimate stands as it is.
EXACT_MAX_HALVINGS = 3


def _run(scene, choice, output_every):
    if choice.formulation == EXACT:
        return simulate_exact(scene, elements=choice.elements, dt=choice.dt,
                              output_every=output_every)
    # A choice is made of checked values: its run skips simulate's checks (a share of a warm
    # call).
    return simulate_checked(scene, choice.formulation, as_modes(choice.modes, scene.support),
                            choice.integrator, float(choice.dt), int(output_every), True,
                            choice.axial, bool(choice.specialize), DEFAULT_MAX_STEPS)


def _stride(dt, output_interval):
    """Output stride in steps: one sample per output interval (one per step above it)."""
    return max(1, int(round(output_interval / dt)))


def decide(scene, tolerance=DEFAULT_TOLERANCE, max_dt=0.04, output_interval=0.01,
           allow_exact=True):
    """The cheapest model meeting ``tolerance`` on ``scene`` and the runs that show it: the
    cheapest modal one (:func:`decide_modal`), or the exact beam where the modal model's whole
    estimate (step, modes, axial and strain model) is over the tolerance or it diverges
    (``allow_exact=False``: the modal one regardless, as the calibration needs).

    Returns (Decision, main, fine): ``main`` the chosen run (a Dataset), ``fine`` the same model
    at dt / 2 (its step estimate).
    """
    tolerance = check_tolerance(tolerance)
    started = time.perf_counter()
    decision, main, fine = decide_modal(scene, tolerance, max_dt, output_interval)
    meets, strain = _whole_estimate_meets(scene, main, decision, tolerance)
    if not allow_exact or meets:
        return replace(decision, modal_strain=strain), main, fine
    exact_decision, main, fine = decide_exact(scene, tolerance, output_interval,
                                              decision.peak)
    cost = time.perf_counter() - started - main.attrs["wall_time"]
    return replace(exact_decision, cost=cost, modal_strain=strain), main, fine


def decide_exact(scene, tolerance, output_interval, modal_peak):
    """The exact beam at its default step, halved until step halving (generalized-alpha is
    second order) puts its step error within STEP_SHARE of the tolerance (at most
    EXACT_MAX_HALVINGS times); EXACT_LARGE_SWING_ELEMENTS elements where the modal run swung
    beyond EXACT_LARGE_SWING of L (or diverged) or the load starts abruptly (step_load_share over
    a half).  The default step is the exact beam's own for the scene (exact.string_speed: the
    peak speed, raised by a hub's and a tip mass's tension).  Returns (Decision, main, fine) as
    decide."""
    started = time.perf_counter()
    length = scene.beam.L
    elements = (EXACT_LARGE_SWING_ELEMENTS
                if not modal_peak <= EXACT_LARGE_SWING or step_load_share(scene) > 0.5
                else exact.DEFAULT_ELEMENTS)
    dt, _ = exact.step_and_stride(None, scene.beam, scene.support, exact.string_speed(scene),
                                  output_interval)
    runs = {}

    def run(h):
        if h not in runs:
            choice = ModelChoice(EXACT, (), "exact", "generalized_alpha", h, elements=elements)
            runs[h] = choice, _run(scene, choice, _stride(h, output_interval))
        return runs[h]

    for halving in range(EXACT_MAX_HALVINGS + 1):
        choice, main = run(dt)
        fine = run(dt / 2)[1]
        error = history_error(main, fine, length) * EXACT_RICHARDSON_FACTOR
        if error <= STEP_SHARE * tolerance or halving == EXACT_MAX_HALVINGS:
            break
        dt /= 2
    cost = time.perf_counter() - started - main.attrs["wall_time"]
    return Decision(choice, EXACT_MESH_ERROR, error, _peak(main) / length, cost), main, fine


def _whole_estimate_meets(scene, main, decision, tolerance):
    """(whether the modal run ``main`` of ``decision`` ran and its whole estimate, modal and
    strain model, meets ``tolerance``; its strain-model estimate)."""
    est = estimate(scene, main, decision, "")  # its strain term is scene_strain_error's
    return main.attrs["status"] == "ok" and est.modal + est.strain <= tolerance, est.strain


def decide_modal(scene, tolerance=DEFAULT_TOLERANCE, max_dt=0.04, output_interval=0.01):
    """The cheapest modal model meeting ``tolerance`` on ``scene`` and the runs that show it.

    Condensed axial modes where their bound is within AXIAL_SHARE of the tolerance before any
    run.  A step load's bound is relative to the motion (axial_condensation_error), which only
    a run tells: there the condensed decision is made and kept if its whole estimate (modal and
    strain model, at its own peak) meets the tolerance, which the shares would otherwise keep
    from a beam that barely moves (its step and mode estimates are then nil and the
    condensation may spend what they leave); else the dynamic one.

    Returns (Decision, main, fine): ``main`` the chosen run (a Dataset), ``fine`` the same model
    at dt / 2 (its step estimate), sampled every max(dt, output_interval) and max(dt / 2,
    output_interval).  Generic kernels throughout: the specialized ones give the same bits, so
    the caller may rerun the choice specialized and get the same history.
    """
    tolerance = check_tolerance(tolerance)
    if axial_condensation_error(scene) <= AXIAL_SHARE * tolerance:
        return _decide_modal(scene, tolerance, max_dt, output_interval, "condensed")
    if starts_abruptly(scene):
        condensed = _decide_modal(scene, tolerance, max_dt, output_interval, "condensed")
        decision, main, _ = condensed
        if _whole_estimate_meets(scene, main, decision, tolerance)[0]:
            return condensed
        dynamic = _decide_modal(scene, tolerance, max_dt, output_interval, "dynamic")
        # the condensed attempt is part of what the decision cost
        return (replace(dynamic[0], cost=dynamic[0].cost + decision.cost
                        + main.attrs["wall_time"]),) + dynamic[1:]
    return _decide_modal(scene, tolerance, max_dt, output_interval, "dynamic")


def _decide_modal(scene, tolerance, max_dt, output_interval, axial):
    """decide_modal with the axial model given."""
    started = time.perf_counter()
    formulation = "proposed"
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



# Escalations of an atlas decision (more modes, dynamic axial modes, RK4 for a diverged
# exponential step) before the scene is decided by runs instead.
MAX_ESCALATIONS = 3


def decide_by_atlas(scene, tolerance, max_dt, output_interval):
    """The atlas's model for ``scene`` (sweepbeam/auto/_propose.py), run with its shadow and
    checked, escalated where a check fails: (Decision, main run, ErrorEstimate), or None where the
    atlas has no answer (numbers outside it, or escalations exhausted)."""
    started = time.perf_counter()
    proposal = propose(scene, tolerance, max_dt, output_interval)
    if proposal is None:
        return None
    length = scene.beam.L
    if strain_beyond_depth(scene, proposal, tolerance):
        return _exact_rung(scene, tolerance, output_interval, np.inf, started,
                           scene_strain_error(scene, proposal.peak_least * length))
    runs = {}

    def run(choice):
        if choice not in runs:
            runs[choice] = _run(scene, choice, _stride(choice.dt, output_interval))
        return runs[choice]

    for _ in range(MAX_ESCALATIONS + 1):
        choice = proposal.choice
        main = run(choice)
        if main.attrs["status"] != "ok":
            if choice.integrator == EXPONENTIAL_RK4:  # the step, not the model, may have failed
                proposal = propose(scene, tolerance, max_dt, output_interval,
                                   _counts(choice), "dynamic")
                if proposal is None:
                    return None
                continue
            # the von Karman model itself runs away (a swing past its depth): the next rung
            return _exact_rung(scene, tolerance, output_interval, np.inf, started, np.inf)
        shadow = None if proposal.shadow is None else run(proposal.shadow)
        peak = _peak(main)
        est = check(scene, proposal, choice, main.variables["u2_probe"].values,
                    None if shadow is None else shadow.variables["u2_probe"].values, peak,
                    choice.axial == "condensed")
        if est.modes > MODES_SHARE * tolerance:
            mu1, mu2 = _counts(choice)
            proposal = propose(scene, tolerance, max_dt, output_interval, (mu1 + 1, mu2 + 1),
                               choice.axial)
            if proposal is None:
                return None
            continue
        if est.axial > AXIAL_SHARE * tolerance and choice.axial == "condensed":
            proposal = propose(scene, tolerance, max_dt, output_interval, _counts(choice),
                               "dynamic")
            if proposal is None:
                return None
            continue
        if est.modal + est.strain > tolerance:
            return _exact_rung(scene, tolerance, output_interval, peak / length, started,
                               est.strain)
        cost = time.perf_counter() - started - main.attrs["wall_time"]
        decision = Decision(choice, est.modes, est.step, peak / length, cost, est.strain)
        return decision, main, est
    return None


def _counts(choice):
    return choice.modes[0], choice.modes[1]


def _exact_rung(scene, tolerance, output_interval, modal_peak, started, modal_strain):
    """The exact beam, where the von Karman strain cannot meet the tolerance."""
    decision, main, _ = decide_exact(scene, tolerance, output_interval, modal_peak)
    cost = time.perf_counter() - started - main.attrs["wall_time"]
    decision = replace(decision, cost=cost, modal_strain=modal_strain)
    return decision, main, estimate(scene, main, decision, "this run's own decision")


def choose(scene, tolerance=DEFAULT_TOLERANCE, max_dt=0.04, output_interval=0.01,
           specialize=None, decisions=None):
    """(choice, main run, ErrorEstimate, decision cost in s, cached?) of one scene.

    The atlas decides first (:func:`decide_by_atlas`: its model, one shadow run, escalations
    where a check fails); where it has no answer the scene is decided by runs
    (:func:`decide`).  A scene whose numbers were decided before runs that choice once
    (specialized when it pays, ``specialize=None``) and reuses the decision's step and
    truncation estimates, provided its peak deflection over L matches the decision's to the
    tolerance (the check that the two scenes are the same dimensionless problem); otherwise it
    is decided afresh.  ``decisions`` is the cache to use (default the process's; a sweep
    passes its own, so that its results depend on its config only, not on what the process
    decided before).
    """
    tolerance = check_tolerance(tolerance)
    key = decision_key(scene, tolerance, max_dt)
    started = time.perf_counter()
    decisions = PROCESS_DECISIONS if decisions is None else decisions
    decision = decisions.get(key)
    if decision is not None:
        choice = decision.choice
        n_steps = scene.t_end / choice.dt
        spec = (should_specialize(choice, scene.support, n_steps) if specialize is None
                else specialize and choice.formulation != EXACT)
        choice = _specialized(choice, bool(spec))
        main = _run(scene, choice, _stride(choice.dt, output_interval))
        peak = _peak(main)
        if abs(peak / scene.beam.L - decision.peak) <= tolerance * decision.peak:
            est = estimate(scene, main, decision, "decision cache (a scene with the same "
                                                  "numbers and peak)", peak)
            return choice, main, est, time.perf_counter() - started - main.attrs["wall_time"], True
    by_atlas = decide_by_atlas(scene, tolerance, max_dt, output_interval)
    if by_atlas is not None:
        fresh, main, est = by_atlas
    else:
        fresh, main, _ = decide(scene, tolerance, max_dt, output_interval)
        est = estimate(scene, main, fresh, "this run's own decision")
    if decision is None:
        decisions[key] = fresh
    choice = fresh.choice
    if specialize and choice.formulation != EXACT:
        # asked for: the chosen run again, specialized (the same bits; compiled once per mode
        # set, then on disk), so that the next scene like it finds the loop ready
        choice = _specialized(choice, True)
        main = _run(scene, choice, _stride(choice.dt, output_interval))
    return choice, main, est, time.perf_counter() - started - main.attrs["wall_time"], False


@lru_cache(maxsize=256)
def _specialized(choice, specialize):
    """The choice with ``specialize`` set (one object per choice: a warm call builds none)."""
    return replace(choice, specialize=specialize)
