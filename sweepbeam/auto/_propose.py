"""A decision read from the atlas before any run, and the checks its run must pass.

:func:`propose` picks, for a scene and a tolerance, the proposed method's cheapest mode set whose
atlas bound of the truncation error is within MODES_SHARE of the tolerance, the longest step
of the ladder whose bound is within STEP_SHARE (RK4 where the step is within its stability
limit, the exponential RK4 past it), the axial model (condensed where the condensation bound
allows it before any run) and a shadow: the same model with one mode fewer of each kind.
:func:`check` then reads the run and its shadow: the truncation estimate is the difference of
the two histories scaled by the atlas's ratio of their errors (so a scene that converges as the
atlas's scenes do gets the atlas's estimate, and one whose modes move more than the atlas says
gets a larger one), the condensation bound and the strain model's estimate at the run's own
peak.  What fails its share is escalated (sweepbeam/auto/_search.py): more modes, dynamic axial
modes, a shorter step, or the next rung.
"""
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..accuracy import ZERO_DEFLECTION, relative_error
from ..body import body_of
from ..drive import drive_frequency
from ..steps import MAX_STEP_DIVISIONS, on_ladder, stable_step
from ._atlas import MODE_COUNTS, STEPS, cell_indices, interpolate, least, load_atlas
from ._choice import ErrorEstimate, ModelChoice, mode_set
from ._estimates import (axial_condensation_error, load_ramp_time, scene_strain_error,
                         starts_abruptly)
from ._numbers import first_frequencies

# Shares of the tolerance that each refinable source may spend; the strain model, which no
# refinement of the modal model reduces, may spend what they leave (at least half).  The step's
# is the smallest: a shorter step costs a few runs' time, a tolerance spent on it may send the
# scene to a dearer rung.  docs/auto.md says how they were set.
STEP_SHARE = 0.1
MODES_SHARE = 0.3
AXIAL_SHARE = 0.1
# The exponential RK4 costs 1.41x RK4's step (docs/benchmarks.md): it runs only where its step is
# longer than RK4's stable one by more than that.
EXPONENTIAL_STEP_COST = 1.41
# A drive's frequency f (a ripple's, the base's, a table's pieces) is resolved when dt f is at
# most this: RK4's phase error (f dt)^4 / 120 is then 7e-7 a radian, and the exponential RK4
# treats the drive explicitly, as RK4 does.
DRIVE_PHASE = 0.1


@dataclass(frozen=True)
class Proposal:
    """The atlas's model for a scene and what checking its run needs."""

    choice: ModelChoice
    shadow: ModelChoice  # the choice with a mode fewer of each kind
    modes_prior: float  # the atlas's bound of choice's truncation error
    modes_ratio: float  # its bound of e(choice) / e(shadow): scales the measured difference
    step_error: float  # the atlas's bound of the step's error
    peak_least: float  # the smallest reference peak / L around the scene (a priori strain)
    numbers: tuple  # (speed / omega_1, ramp omega_1, horizon omega_1)


def atlas_numbers(scene):
    """(peak speed / omega_1, ramp duration x omega_1, run after the ramp x omega_1) with the
    scene's first bending frequency at rest omega_1 (its tip body included); the ramp is 0 for a
    load that starts abruptly (a spin from t = 0, a base acceleration)."""
    w1 = first_frequencies(scene)[0]
    speed = scene.spin.omega_max / w1
    ramp = 0.0 if starts_abruptly(scene) else float(load_ramp_time(scene))
    ramp = 0.0 if not math.isfinite(ramp) else ramp
    return speed, ramp * w1, max(scene.t_end - ramp, 0.0) * w1


def _cost(counts):
    """A step's cost, up to a constant: the lateral block's products (mu2^2) times the stage's
    work per bending pair (the axial coordinates and the strain's A122 contraction, ~2 + mu1)."""
    mu1, mu2 = counts
    return mu2 * mu2 * (2 + mu1), mu1 + mu2


def _shadow_counts(counts):
    mu1, mu2 = counts
    return (mu1 - 1, mu2 - 1)


@lru_cache(maxsize=4096)
def propose(scene, tolerance, max_dt, output_interval, at_least=(1, 1), axial=None):
    """The :class:`Proposal` for ``scene`` at ``tolerance`` (steps on the ladder of max_dt and
    output_interval), with mode counts at least ``at_least`` (an escalation's floor) and the
    ``axial`` model given (None: chosen here); None where the scene's numbers lie outside the
    atlas or no candidate meets the share."""
    atlas = load_atlas()
    if atlas is None:
        return None
    speed, ramp, horizon = atlas_numbers(scene)
    cell = cell_indices(max(speed, atlas["speed"][0]), min(ramp, atlas["ramp"][-1]), horizon,
                        atlas)
    if cell is None:
        return None
    tables = atlas["tables"][scene.support]
    fits = []
    for counts in MODE_COUNTS:
        if counts[0] < max(at_least[0], 2) or counts[1] < max(at_least[1], 2):
            # a shadow checks the choice only where it has fewer modes of each kind
            continue
        error = interpolate(tables["modes"][_full(scene.support, counts)], cell)
        if error <= MODES_SHARE * tolerance:
            fits.append((_cost(counts), counts, error))
    if not fits:
        return None
    _, counts, modes_prior = min(fits)
    shadow_counts = _shadow_counts(counts)
    # The choice's error per its shadow's in the atlas: the measured difference, about the
    # shadow's error, scaled by it is the choice's.  Where the atlas's shadow is exact (a cell
    # that does not move) or no further off than the choice, the difference itself stands.
    ratio = 1.0
    theirs = interpolate(tables["modes"][_full(scene.support, shadow_counts)], cell)
    if theirs > 0:
        ratio = min(1.0, modes_prior / theirs)
    axial = axial or _axial(scene, tolerance)
    modes = mode_set(scene.support, *counts)
    dt, integrator, step_bound = _step(scene, modes, axial, tables, cell, tolerance, max_dt,
                                       output_interval)
    choice = ModelChoice("proposed", modes, axial, integrator, dt)
    shadow_modes = mode_set(scene.support, *shadow_counts)
    double_error = step_error(tables, cell, 2 * dt * first_frequencies(scene)[0])
    shadow = ModelChoice("proposed", shadow_modes, axial, integrator,
                         _shadow_step(scene, shadow_modes, axial, integrator, dt, max_dt,
                                      output_interval, double_error, tolerance))
    peak_least = least(tables["peak"], cell)
    return Proposal(choice, shadow, modes_prior, ratio, step_bound, peak_least,
                    (speed, ramp, horizon))


# The shadow may take twice the choice's step where the atlas puts that step's error below this
# share of the truncation's budget: it then adds at most a tenth to the difference that
# measures the truncation (an overestimate, never a hidden error).
SHADOW_STEP_SHARE = 0.1


def _shadow_step(scene, modes, axial, integrator, dt, max_dt, output_interval, double_error,
                 tolerance):
    """The shadow's step: twice the choice's for RK4, which halves its cost, where that step's
    error (``double_error``, the atlas's) is within SHADOW_STEP_SHARE of the truncation's
    budget, the step is on the ladder (its samples every other one of the choice's, or the same
    ones) and within the shadow's own stable step (it has lower frequencies).  The exponential
    RK4 runs at steps its step error chose: its shadow keeps the step."""
    if integrator != "rk4" or not double_error <= SHADOW_STEP_SHARE * MODES_SHARE * tolerance:
        return dt
    double = 2 * dt
    if double > max_dt * (1 + 1e-9):
        return dt
    if double < output_interval * (1 - 1e-9):
        steps = round(output_interval / dt)
        if steps % 2:
            return dt
    if double > stable_step(scene, modes, axial, max_dt, output_interval) * (1 + 1e-9):
        return dt
    return double


def _full(support, counts):
    return mode_set(support, *counts)


def _axial(scene, tolerance):
    """Condensed where the condensation bound (relative to the floor of a beam at rest, the
    largest it can be) is within its share before any run, or where the load starts abruptly
    (its bound is relative to the motion, which the run shows: check() escalates); dynamic
    otherwise."""
    if axial_condensation_error(scene) <= AXIAL_SHARE * tolerance or starts_abruptly(scene):
        return "condensed"
    return "dynamic"


def _step(scene, modes, axial, tables, cell, tolerance, max_dt, output_interval):
    """(dt, integrator, its error): the longest ladder step whose atlas error meets the step's
    share and which resolves the drive's frequencies; RK4 where that is within its stable step
    or the exponential RK4 would not pay, the exponential RK4 past it (condensed only)."""
    w1 = first_frequencies(scene)[0]
    stable = stable_step(scene, modes, axial, max_dt, output_interval)
    frequency = drive_frequency(scene)
    limit = max_dt if frequency == 0.0 else min(max_dt, DRIVE_PHASE / frequency)
    dt = on_ladder(limit, max_dt, output_interval)
    while True:
        error = step_error(tables, cell, dt * w1)
        smallest = dt <= output_interval / MAX_STEP_DIVISIONS * (1 + 1e-9)
        if error <= STEP_SHARE * tolerance or smallest:
            break
        dt = on_ladder(dt * (1 - 1e-9), max_dt, output_interval)
    if axial == "condensed" and dt > EXPONENTIAL_STEP_COST * stable:
        return dt, "etdrk4", error
    dt = min(stable, dt)
    return dt, "rk4", step_error(tables, cell, dt * w1)


def step_error(tables, cell, dt_w):
    """The atlas's step error at dt omega_1: interpolated in the logarithms between the
    tabulated steps, below the shortest as its fourth power (RK4 and the exponential RK4 are
    fourth order), past the longest inf (not tabulated, so not taken)."""
    steps = np.array(STEPS)
    if dt_w > steps[-1] * (1 + 1e-9):
        return np.inf
    if dt_w <= steps[0]:
        return interpolate(tables["steps"][steps[0]], cell) * (dt_w / steps[0]) ** 4
    k = int(np.searchsorted(steps, dt_w * (1 - 1e-9)))
    high = interpolate(tables["steps"][steps[k]], cell)
    if math.isclose(steps[k], dt_w, rel_tol=1e-9):
        return high
    low = interpolate(tables["steps"][steps[k - 1]], cell)
    if not (np.isfinite(low) and np.isfinite(high)):
        return np.inf
    weight = math.log(dt_w / steps[k - 1]) / math.log(steps[k] / steps[k - 1])
    logs = np.log(np.maximum([low, high], 1e-16))
    return float(np.exp((1 - weight) * logs[0] + weight * logs[1]))


def check(scene, proposal, main, shadow, condensed):
    """The :class:`ErrorEstimate` of the proposal's run ``main`` checked against its shadow's
    (sweepbeam/auto/_flow.Run, each)."""
    every = int(round(shadow.interval / main.interval))
    modes = proposal.modes_ratio * relative_error(shadow.u2, main.u2, scene.beam.L, every)
    source = "shadow run scaled by the atlas"
    peak = main.peak
    axial = axial_condensation_error(scene, peak) if condensed else 0.0
    strain = scene_strain_error(scene, peak)
    return ErrorEstimate(proposal.step_error, modes, axial, strain, source)


def strain_beyond_depth(scene, proposal, tolerance):
    """True where the strain model's estimate at the smallest peak the atlas has around the
    scene already exceeds what the modal estimates leave of the tolerance: no modal run can
    meet it, and the next rung runs at once."""
    floor = max(proposal.peak_least, ZERO_DEFLECTION) * scene.beam.L
    return (scene_strain_error(scene, floor) + proposal.modes_prior + proposal.step_error
            > tolerance)


def is_body_or_drive(scene):
    """Whether the scene has more than the atlas's spins of the bare beam (then only the shadow
    check, not the atlas, vouches for the truncation estimate)."""
    return body_of(scene)[:4] != (0.0, 0.0, 0.0, 0.0) or scene.bending != "chordwise" or \
        scene.spin.kind not in ("spin_up", "constant") or (scene.base is not None
                                                           and not scene.base.is_rest)
