"""The search: the cheapest model meeting a tolerance on a scene, found by runs (a modal
candidate and its one-mode-richer shadows, the step ladder of the chosen mode set, the exact beam
where the von Karman strain is out of its depth), and ``choose``, which reuses the decision of
a scene with the same dimensionless numbers."""
import time
from dataclasses import replace
from functools import lru_cache

import numpy as np

from ..accuracy import history_error, peak_deflection as _peak
from ..elastica import simulate_elastica
from ..exact import simulate_exact
from ..modal import simulate_checked
from ..scenes import as_modes
from ..steps import MAX_STEP_DIVISIONS, stable_step
from .._validation import DEFAULT_MAX_STEPS
from ._cache import PROCESS_DECISIONS
from ._choice import (DEFAULT_TOLERANCE, ELASTICA, EXACT, Decision, ModelChoice, check_tolerance,
                      mode_set)
from ._estimates import (axial_condensation_error, estimate, scene_strain_error, starts_abruptly,
                         step_error)
from ._numbers import decision_key
from ._flow import (EXACT_LARGE_SWING, EXACT_LARGE_SWING_ELEMENTS, EXACT_MESH_ERROR,  # noqa: F401
                    Run, atlas_flow, beyond_modal_flow, exact_flow, stride)
from ._propose import AXIAL_SHARE, MODES_SHARE, STEP_SHARE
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


def _run(scene, choice, output_every, max_steps=DEFAULT_MAX_STEPS):
    """The run of ``choice``; ``max_steps`` bounds each run of a decision, as simulate's does
    a run (a run past it is refused before it starts)."""
    if choice.formulation == EXACT:
        return simulate_exact(scene, elements=choice.elements, dt=choice.dt,
                              output_every=output_every, max_steps=max_steps)
    if choice.formulation == ELASTICA:
        n, points = choice.modes
        return simulate_elastica(scene, modes=n, quadrature=points, integrator=choice.integrator,
                                 dt=float(choice.dt), output_every=int(output_every),
                                 specialize=bool(choice.specialize))
    # A choice is made of checked values: its run skips simulate's checks (a share of a warm
    # call).
    return simulate_checked(scene, choice.formulation, as_modes(choice.modes, scene.support),
                            choice.integrator, float(choice.dt), int(output_every), True,
                            choice.axial, bool(choice.specialize), max_steps)


def decide(scene, tolerance=DEFAULT_TOLERANCE, max_dt=0.04, output_interval=0.01,
           allow_exact=True, max_steps=DEFAULT_MAX_STEPS):
    """The cheapest model meeting ``tolerance`` on ``scene`` and the runs that show it: the
    cheapest modal one (:func:`decide_modal`), or past it where the modal model's whole
    estimate (step, modes, axial and strain model) is over the tolerance or it diverges: the
    elastica on a cantilever where its own estimate meets the tolerance, else the exact beam
    (sweepbeam/auto/_flow.beyond_modal_flow; ``allow_exact=False``: the modal one regardless,
    as the calibration needs).

    Returns (Decision, main, fine): ``main`` the chosen run (a Dataset), ``fine`` the same model
    at dt / 2 (its step estimate).
    """
    tolerance = check_tolerance(tolerance)
    started = time.perf_counter()
    if allow_exact:
        beyond = _beyond_at_once(scene, tolerance, max_dt, output_interval, max_steps)
        if beyond is not None:
            return _decide_beyond(scene, tolerance, output_interval, *beyond, started, max_steps)
    decision, main, fine = decide_modal(scene, tolerance, max_dt, output_interval, max_steps)
    meets, strain = _whole_estimate_meets(scene, main, decision, tolerance)
    if not allow_exact or meets:
        return replace(decision, modal_strain=strain), main, fine
    return _decide_beyond(scene, tolerance, output_interval, decision.peak, strain, started,
                          max_steps)


def _decide_beyond(scene, tolerance, output_interval, modal_peak, modal_strain, started,
                   max_steps=DEFAULT_MAX_STEPS):
    """decide's result past the modal models (beyond_modal_flow, its runs made here)."""
    beyond, main, _ = drive(beyond_modal_flow(scene, tolerance, output_interval, modal_peak,
                                              modal_strain), scene, output_interval, max_steps)
    cost = time.perf_counter() - started - main.attrs["wall_time"]
    return replace(beyond, cost=cost, modal_strain=modal_strain), main, None


def _beyond_at_once(scene, tolerance, max_dt, output_interval, max_steps=DEFAULT_MAX_STEPS):
    """(the modal peak / L, its strain estimate) where one run of the first candidate (its
    axial model by the condensation bound, at its stable step) already puts the scene past
    the modal models: it diverges, or the strain model's estimate at its peak alone exceeds
    the tolerance, which no modal refinement reduces (the search of decide_modal, dozens of runs
    down the step ladder of a scene that swings far, costs minutes for nothing); else None."""
    axial = ("condensed" if axial_condensation_error(scene) <= AXIAL_SHARE * tolerance
             else "dynamic")
    modes = mode_set(scene.support, *FIRST_MODES)
    dt = stable_step(scene, modes, axial, max_dt, output_interval)
    probe = _run(scene, ModelChoice("proposed", modes, axial, "rk4", dt),
                 stride(dt, output_interval), max_steps)
    if probe.attrs["status"] != "ok":
        return np.inf, np.inf
    peak = _peak(probe)
    strain = scene_strain_error(scene, peak)
    return (peak / scene.beam.L, strain) if strain > tolerance else None


def decide_exact(scene, tolerance, output_interval, modal_peak, max_steps=DEFAULT_MAX_STEPS):
    """The exact beam's decision (sweepbeam/auto/_flow.exact_flow), its runs made here: returns
    (Decision, main, None) as decide (the half-step run is the flow's own)."""
    started = time.perf_counter()
    decision, main, _ = drive(exact_flow(scene, tolerance, output_interval, modal_peak), scene,
                              output_interval, max_steps)
    cost = time.perf_counter() - started - main.attrs["wall_time"]
    return replace(decision, cost=cost), main, None


def _whole_estimate_meets(scene, main, decision, tolerance):
    """(whether the modal run ``main`` of ``decision`` ran and its whole estimate, modal and
    strain model, meets ``tolerance``; its strain-model estimate)."""
    est = estimate(scene, main, decision, "")  # its strain term is scene_strain_error's
    return main.attrs["status"] == "ok" and est.modal + est.strain <= tolerance, est.strain


def decide_modal(scene, tolerance=DEFAULT_TOLERANCE, max_dt=0.04, output_interval=0.01,
                 max_steps=DEFAULT_MAX_STEPS):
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
        return _decide_modal(scene, tolerance, max_dt, output_interval, "condensed", max_steps)
    if starts_abruptly(scene):
        condensed = _decide_modal(scene, tolerance, max_dt, output_interval, "condensed",
                                  max_steps)
        decision, main, _ = condensed
        if _whole_estimate_meets(scene, main, decision, tolerance)[0]:
            return condensed
        dynamic = _decide_modal(scene, tolerance, max_dt, output_interval, "dynamic", max_steps)
        # the condensed attempt is part of what the decision cost
        return (replace(dynamic[0], cost=dynamic[0].cost + decision.cost
                        + main.attrs["wall_time"]),) + dynamic[1:]
    return _decide_modal(scene, tolerance, max_dt, output_interval, "dynamic", max_steps)


def _decide_modal(scene, tolerance, max_dt, output_interval, axial, max_steps=DEFAULT_MAX_STEPS):
    """decide_modal with the axial model given."""
    started = time.perf_counter()
    formulation = "proposed"
    length = scene.beam.L
    runs = {}

    def run(counts, dt):
        """The candidate's run at one step (each run at most once per decision)."""
        choice = ModelChoice(formulation, mode_set(scene.support, *counts), axial, "rk4", dt)
        if (counts, dt) not in runs:
            runs[counts, dt] = _run(scene, choice, stride(dt, output_interval), max_steps)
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



def drive(flow, scene, output_interval, max_steps=DEFAULT_MAX_STEPS):
    """Run a decision flow (sweepbeam/auto/_flow.py) for one scene, each request as it comes
    (each choice at most once): its result, with the main run as a simulate Dataset."""
    runs = {}
    try:
        request = next(flow)
        while True:
            if request not in runs:
                ds = _run(scene, request, stride(request.dt, output_interval), max_steps)
                runs[request] = ds, Run(ds.variables["u2_probe"].values, _peak(ds),
                                        ds.attrs["status"] == "ok",
                                        ds.attrs["dt"] * ds.attrs["output_every"])
            request = flow.send(runs[request][1])
    except StopIteration as stop:
        result = stop.value
    if result is None:
        return None
    decision, main, est = result
    return decision, next(ds for ds, run in runs.values() if run is main), est


def decide_by_atlas(scene, tolerance, max_dt, output_interval, max_steps=DEFAULT_MAX_STEPS):
    """(Decision, main run, ErrorEstimate) of ``scene`` by the atlas (sweepbeam/auto/_flow.py
    atlas_flow), or None where it has no answer."""
    started = time.perf_counter()
    result = drive(atlas_flow(scene, tolerance, max_dt, output_interval), scene,
                   output_interval, max_steps)
    if result is None:
        return None
    decision, main, est = result
    return replace(decision, cost=time.perf_counter() - started - main.attrs["wall_time"]), \
        main, est


def choose(scene, tolerance=DEFAULT_TOLERANCE, max_dt=0.04, output_interval=0.01,
           specialize=None, decisions=None, max_steps=DEFAULT_MAX_STEPS):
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
    key = (decision_key(scene, tolerance, max_dt), output_interval)
    started = time.perf_counter()
    decisions = PROCESS_DECISIONS if decisions is None else decisions
    decision = decisions.get(key)
    if decision is not None:
        choice = decision.choice
        n_steps = scene.t_end / choice.dt
        spec = (should_specialize(choice, scene.support, n_steps) if specialize is None
                else specialize and choice.formulation not in (EXACT, ELASTICA))
        choice = _specialized(choice, bool(spec))
        main = _run(scene, choice, stride(choice.dt, output_interval), max_steps)
        peak = _peak(main)
        if abs(peak / scene.beam.L - decision.peak) <= tolerance * decision.peak:
            est = estimate(scene, main, decision, "decision cache (a scene with the same "
                                                  "numbers and peak)", peak)
            return choice, main, est, time.perf_counter() - started - main.attrs["wall_time"], True
    by_atlas = decide_by_atlas(scene, tolerance, max_dt, output_interval, max_steps)
    if by_atlas is not None:
        fresh, main, est = by_atlas
    else:
        fresh, main, _ = decide(scene, tolerance, max_dt, output_interval, max_steps=max_steps)
        est = estimate(scene, main, fresh, "this run's own decision")
    if decision is None:
        decisions[key] = fresh
    choice = fresh.choice
    if specialize and choice.formulation not in (EXACT, ELASTICA):
        # asked for: the chosen run again, specialized (the same bits; compiled once per mode
        # set, then on disk), so that the next scene like it finds the loop ready
        choice = _specialized(choice, True)
        main = _run(scene, choice, stride(choice.dt, output_interval), max_steps)
    return choice, main, est, time.perf_counter() - started - main.attrs["wall_time"], False


@lru_cache(maxsize=256)
def _specialized(choice, specialize):
    """The choice with ``specialize`` set (one object per choice: a warm call builds none)."""
    return replace(choice, specialize=specialize)
