"""auto's decision for one scene, written once as a flow of runs that any driver can serve.

A flow is a generator: it yields the :class:`~sweepbeam.auto._choice.ModelChoice` it needs run
next, is sent that run (anything with :class:`Run`'s attributes), and returns, through
StopIteration, ``(Decision, main run, ErrorEstimate)`` or None where it has no answer (the
scene's numbers lie outside the atlas, or its escalations are exhausted: the caller then
decides by runs, sweepbeam/auto/_search.decide).  ``simulate`` drives one flow, running each
request as it comes (sweepbeam/auto/_search.py); a sweep's task drives a whole batch of flows
in lockstep, running each round's requests grouped by model, one kernel call per model
(sweepbeam/auto/_batch.py).  The same flow on the same scene asks for the same runs in both, so
a sweep's scene equals its simulate call to the bit.

The rungs: the proposed method from the atlas (its model, one shadow run, the checks of
sweepbeam/auto/_propose.py, escalations); where the von Karman strain is out of its depth or
the modal model runs away, the elastica on a cantilever (exact kinematics, inextensible:
:func:`elastica_flow`, its own estimate of modes, step and the neglected stretch), and the
exact beam where the elastica's estimate fails too (or the beam is held at both ends).
"""
from dataclasses import dataclass, replace

import numpy as np

from .. import elastica, exact
from ..accuracy import relative_error
from ..body import body_of
from ..drive import drive_frequency
from ._choice import ELASTICA, EXACT, Decision, ModelChoice
from ._estimates import (ELASTICA_SHADOW_MODES, estimate, oscillating_share, scene_strain_error,
                         starts_abruptly, step_load_share, stretch_error)
from ._propose import (AXIAL_SHARE, MODES_SHARE, STEP_SHARE, check, propose,
                       strain_beyond_depth)

# Escalations of an atlas decision (more modes, dynamic axial modes, RK4 for a diverged
# exponential step) before the scene is decided by runs instead.
MAX_ESCALATIONS = 3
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
# Halvings of the exact beam's default step tried before the estimate stands as it is.
EXACT_MAX_HALVINGS = 3


@dataclass(frozen=True)
class Run:
    """What a flow reads of a run: the probe's u2 history on the output interval's samples (m),
    its peak |u2| (m; of a diverged run, of what it ran) and whether it ran to the end."""

    u2: np.ndarray
    peak: float
    ok: bool
    interval: float  # s between the samples of u2


def atlas_flow(scene, tolerance, max_dt, output_interval):
    """The decision of ``scene`` read from the atlas and checked by its runs (module doc)."""
    proposal = propose(scene, tolerance, max_dt, output_interval)
    if proposal is None:
        return None
    length = scene.beam.L
    if strain_beyond_depth(scene, proposal, tolerance):
        modal_strain = scene_strain_error(scene, proposal.peak_least * length)
        return (yield from beyond_modal_flow(scene, tolerance, output_interval,
                                             proposal.peak_least, modal_strain))
    for _ in range(MAX_ESCALATIONS + 1):
        choice = proposal.choice
        main = yield choice
        if not main.ok:
            if choice.integrator == "etdrk4":  # the step, not the model, may have failed
                proposal = propose(scene, tolerance, max_dt, output_interval, _counts(choice),
                                   "dynamic")
                if proposal is None:
                    return None
                continue
            # the von Karman model itself runs away (a swing past its depth): the next rung
            return (yield from beyond_modal_flow(scene, tolerance, output_interval, np.inf,
                                                 np.inf))
        # The strain model's estimate at the run's own peak, with the atlas's step estimate,
        # already over the tolerance: no count of modes the shadow could vouch for meets it, so
        # the next rung runs without the shadow's run.
        strain = scene_strain_error(scene, main.peak)
        if strain + proposal.step_error > tolerance:
            return (yield from beyond_modal_flow(scene, tolerance, output_interval,
                                                 main.peak / length, strain))
        shadow = yield proposal.shadow
        est = check(scene, proposal, main, shadow, choice.axial == "condensed")
        if est.modes > MODES_SHARE * tolerance:
            mu1, mu2 = _counts(choice)
            proposal = propose(scene, tolerance, max_dt, output_interval, (mu1 + 1, mu2 + 1),
                               choice.axial)
            if proposal is None:
                return None
            continue
        # A load that starts abruptly: the condensation's bound is relative to the motion, and a
        # beam that barely moves (a spin from rest, whose only motion is its axial waves'
        # ringing) may spend on it what the other estimates leave, as long as the whole
        # estimate meets the tolerance; elsewhere it keeps to its share.
        abrupt_ok = starts_abruptly(scene) and est.total <= tolerance
        if (est.axial > AXIAL_SHARE * tolerance and choice.axial == "condensed"
                and not abrupt_ok):
            proposal = propose(scene, tolerance, max_dt, output_interval, _counts(choice),
                               "dynamic")
            if proposal is None:
                return None
            continue
        if est.modal + est.strain > tolerance:
            return (yield from beyond_modal_flow(scene, tolerance, output_interval,
                                                 main.peak / length, est.strain))
        return Decision(choice, est.modes, est.step, main.peak / length, 0.0, est.strain), \
            main, est
    return None


def beyond_modal_flow(scene, tolerance, output_interval, modal_peak, modal_strain):
    """The rungs past the modal models: the elastica where it takes the scene (a cantilever),
    the exact beam where it does not or its estimate fails.  ``modal_peak``: the modal run's
    peak / L (inf where it diverged), ``modal_strain`` its strain estimate."""
    if scene.support not in elastica.REFUSED_SUPPORTS:
        return (yield from elastica_flow(scene, tolerance, output_interval, modal_peak,
                                         modal_strain))
    return (yield from exact_flow(scene, tolerance, output_interval, modal_peak, modal_strain))


# The elastica's mode count by the swing (the probe's peak / L) that the modal run showed:
# (largest swing, modes).  Measured on the large-swing cantilever spin-ups of
# sweeps/elastica_convergence.py (docs/elastica.md, "In auto"): at a swing of 0.58 L, 4 modes
# are 1.2e-2 off the converged exact beam, 6 modes 3.8e-3 and 8 modes 2.6e-3 (the rest of that
# the stretch); below 0.35 L 4 modes are within 0.6 % (issue 24's prototype), but what the
# rung can show of them is their difference from a 2-mode shadow, 8-10x their error: past a
# swing of 0.08 L that difference exceeded the tolerance's share on about two thirds of the
# elastica scenes of sweeps/bench_default_path.py's grids, whose 4-mode start was then two
# runs spent on the way to 6 modes.  Where the modal run diverged its swing is unknown: the
# most.  Each escalation adds ELASTICA_MODES_STEP modes,
# up to ELASTICA_MAX_MODES (past which the modes converge no further than the stretch lets
# the history: the exact beam runs instead).
ELASTICA_MODES_BY_SWING = ((0.08, 4), (0.6, 6), (np.inf, 8))
ELASTICA_MODES_STEP = 2
ELASTICA_MAX_MODES = 12
# The exponential Adams-Bashforth scheme is third order (measured on those scenes: a run at
# twice the step is 6.6-7.1 times as far off as the run, against 2^3 - 1 = 7): the difference
# of a run at twice the step is 7 times the run's error; a run at half the step, where twice
# it would not sample on the run's grid, differs by 7/8 of it.
ELASTICA_ORDER = 3
# Halvings of the elastica's default step tried where its step estimate exceeds STEP_SHARE of
# the tolerance (on the measured scenes it is 1e-6-1e-5: never).
ELASTICA_MAX_HALVINGS = 2


def elastica_modes_for(swing):
    return next(n for bound, n in ELASTICA_MODES_BY_SWING if swing <= bound)


def elastica_flow(scene, tolerance, output_interval, modal_peak, modal_strain=0.0):
    """The elastica at the modes the swing asks for (ELASTICA_MODES_BY_SWING), its default
    quadrature and step (fitted to the output interval); its estimate (docs/elastica.md, "In
    auto"): modes and quadrature by a shadow run with ELASTICA_SHADOW_MODES modes fewer (each at
    its own default quadrature) at the same step, their difference standing for the run's error
    (the measured ratio of the run's error to that difference is 0.1-0.5 where the modes
    converge); the step by Richardson against a run at twice the step (or half, where twice does
    not sample on the run's grid); the neglected stretch (stretch_error).  A run that swings
    further than the modal run did takes the modes its own swing asks for.  Where the whole
    estimate exceeds the tolerance: ELASTICA_MODES_STEP more modes while the modes' part is the
    larger refinable one (at once, before the step's run, where the modes' and the stretch's
    parts alone exceed it), a halved step while the step's is over its share, else (or where the
    stretch alone exceeds the tolerance, which no refinement reduces) the exact beam.
    ``modal_peak``, ``modal_strain``: the modal run's peak / L and its strain estimate
    (reported with the decision)."""
    length = scene.beam.L
    n, dt, halvings = elastica_modes_for(modal_peak), None, 0
    while True:
        choice = elastica_choice(scene, n, output_interval, dt)
        main = yield choice
        if not main.ok:
            break  # the integrator ran away at the default step: the exact beam
        wanted = elastica_modes_for(main.peak / length)
        if wanted > n:  # it swung further than the modal run did
            n, dt = wanted, None
            continue
        oscillation = oscillating_share(scene, main.u2, main.interval)
        stretch = stretch_error(scene, main.peak, oscillation)
        if stretch > tolerance:
            break  # no refinement of the elastica reduces it: no shadow or step run either
        shadow = yield elastica_choice(scene, n - ELASTICA_SHADOW_MODES, output_interval,
                                       choice.dt)
        modes_error = (relative_error(shadow.u2, main.u2, length) if shadow.ok else np.inf)
        if (modes_error + stretch > tolerance
                and n + ELASTICA_MODES_STEP <= ELASTICA_MAX_MODES):
            # more modes whatever the step's part: its run is spent on the model that stands
            n, dt = n + ELASTICA_MODES_STEP, None
            continue
        step_error = yield from _elastica_step_error(scene, choice, main, output_interval)
        total = modes_error + step_error + stretch
        if total <= tolerance:
            decision = Decision(choice, modes_error, step_error, main.peak / length, 0.0,
                                modal_strain)
            return decision, main, estimate(scene, None, decision, "this run's own decision",
                                            main.peak, oscillation)
        if modes_error >= step_error and n + ELASTICA_MODES_STEP <= ELASTICA_MAX_MODES:
            n, dt = n + ELASTICA_MODES_STEP, None
            continue
        if step_error > STEP_SHARE * tolerance and halvings < ELASTICA_MAX_HALVINGS:
            dt, halvings = choice.dt / 2, halvings + 1
            continue
        break
    peak = main.peak / length if main.ok else np.inf
    return (yield from exact_flow(scene, tolerance, output_interval, peak, modal_strain))


def elastica_choice(scene, n, output_interval, dt=None):
    """The elastica at ``n`` modes and their default quadrature, its default integrator at
    ``dt`` (None: its default step fitted to the output interval); the generic kernels (a
    specialized loop is a compilation per mode count: sweepbeam/auto/_specialize.py)."""
    if dt is None:
        model = elastica.build_model(n, None, body_of(scene))
        dt, _ = elastica.step_and_stride(model, scene.beam, scene.spin.omega_max,
                                         elastica.DEFAULT_INTEGRATOR, None, None, scene.t_end,
                                         output_interval)
    return ModelChoice(ELASTICA, (n, elastica.default_quadrature(n)), elastica.AXIAL,
                       elastica.DEFAULT_INTEGRATOR, dt, specialize=False)


def _elastica_step_error(scene, choice, main, output_interval):
    """The step's part of the elastica's estimate (Richardson at ELASTICA_ORDER): against a run
    at twice the step where its samples fall on the run's (twice the step divides the output
    interval, or the run samples every step and twice it divides t_end) and it runs to the end,
    else against a run at half the step."""
    length, dt = scene.beam.L, choice.dt
    every = stride(dt, output_interval)
    richardson = 2**ELASTICA_ORDER - 1
    if every % 2 == 0 or (every == 1 and _divides(2 * dt, scene.t_end)):
        coarse = yield replace(choice, dt=2 * dt)
        if coarse.ok:
            ratio = int(round(coarse.interval / main.interval))
            return relative_error(coarse.u2, main.u2, length, ratio) / richardson
    fine = yield replace(choice, dt=dt / 2)
    ratio = int(round(main.interval / fine.interval))
    return relative_error(main.u2, fine.u2, length, ratio) * (richardson + 1) / richardson


def _divides(step, span):
    count = span / step
    return abs(count - round(count)) <= 1e-9 * max(1.0, count)


def _counts(choice):
    return choice.modes[0], choice.modes[1]


def exact_flow(scene, tolerance, output_interval, modal_peak, modal_strain=0.0):
    """The exact beam at its default step (rounded to an even number of steps per output
    interval), its step error by Richardson against the same mesh at twice the step (half its
    cost: generalized-alpha is second order, so the coarse run is 4 times as far off and their
    difference 3 times the fine run's error), halved until that error is within STEP_SHARE of
    the tolerance (at most EXACT_MAX_HALVINGS times; each halving one run, the last fine run
    becoming the coarse one).  EXACT_LARGE_SWING_ELEMENTS elements where the modal run swung
    beyond EXACT_LARGE_SWING of L (or diverged) or the load starts abruptly (step_load_share over
    a half).  The default step is the exact beam's own for the scene (exact.string_speed: the
    peak speed, raised by a hub's and a tip mass's tension).  ``modal_strain``: the modal
    model's strain estimate that sent the scene here (reported with the decision)."""
    length = scene.beam.L
    elements = (EXACT_LARGE_SWING_ELEMENTS
                if not modal_peak <= EXACT_LARGE_SWING or step_load_share(scene) > 0.5
                else exact.DEFAULT_ELEMENTS)
    dt, steps = exact.step_and_stride(None, scene.beam, scene.support, exact.string_speed(scene),
                                      output_interval, drive_frequency(scene))
    steps += steps % 2  # an even count, so that twice the step divides the interval too
    dt = output_interval / steps
    coarse = yield exact_choice(2 * dt, elements)
    for halving in range(EXACT_MAX_HALVINGS + 1):
        choice = exact_choice(dt, elements)
        main = yield choice
        every = int(round(coarse.interval / main.interval))
        # second order: the coarse run is 4 times as far off, so their difference is 3 times
        # the fine run's error
        error = relative_error(coarse.u2, main.u2, length, every) / 3
        if error <= STEP_SHARE * tolerance or halving == EXACT_MAX_HALVINGS:
            break
        coarse, dt = main, dt / 2
    decision = Decision(choice, EXACT_MESH_ERROR, error, main.peak / length, 0.0, modal_strain)
    return decision, main, estimate(scene, None, decision, "this run's own decision")


def exact_choice(dt, elements):
    return ModelChoice(EXACT, (), "exact", "generalized_alpha", dt, elements=elements)


def stride(dt, output_interval):
    """Output stride in steps: one sample per output interval (one per step above it)."""
    return max(1, int(round(output_interval / dt)))


def with_cost(decision, cost):
    return replace(decision, cost=cost)
