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

from ..accuracy import ZERO_DEFLECTION, relative_error
from ..body import body_of
from ..drive import drive_frequency
from ..steps import on_ladder, stable_step
from ._atlas import MODE_COUNTS, bound, cell_indices, load_atlas
from ._choice import ErrorEstimate, ModelChoice, mode_set
from ._estimates import (axial_condensation_error, load_ramp_time, scene_strain_error,
                         starts_abruptly)
from ._numbers import first_frequencies

# Shares of the tolerance that each refinable source may spend (their sum, 0.8, leaves the run
# within tolerance when the estimate is optimistic by up to 1.25x); the strain model may spend
# what they leave.  docs/auto.md says how they were set.
STEP_SHARE = 0.3
MODES_SHARE = 0.4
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
    shadow: object  # ModelChoice with a mode fewer of each kind, or None for (1, 1)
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
    if mu1 == 1 and mu2 == 1:
        return None
    return (max(mu1 - 1, 1), max(mu2 - 1, 1))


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
        if counts[0] < at_least[0] or counts[1] < at_least[1]:
            continue
        error = bound(tables["modes"][_full(scene.support, counts)], cell)
        if error <= MODES_SHARE * tolerance:
            fits.append((_cost(counts), counts, error))
    if not fits:
        return None
    _, counts, modes_prior = min(fits)
    shadow_counts = _shadow_counts(counts)
    ratio = 1.0
    if shadow_counts is not None:
        mine = tables["modes"][_full(scene.support, counts)]
        theirs = tables["modes"][_full(scene.support, shadow_counts)]
        i, j, h, _ = cell
        ratios = [mine[a, b, h] / theirs[a, b, h] for a in i for b in j if theirs[a, b, h] > 0]
        ratio = min(1.0, max(ratios)) if ratios else 1.0
    axial = axial or _axial(scene, tolerance)
    modes = mode_set(scene.support, *counts)
    dt, integrator, step_error = _step(scene, modes, axial, tables, cell, tolerance, max_dt,
                                       output_interval)
    choice = ModelChoice("proposed", modes, axial, integrator, dt)
    shadow = None if shadow_counts is None else ModelChoice(
        "proposed", mode_set(scene.support, *shadow_counts), axial, integrator, dt)
    i, j, h, _ = cell
    peak_least = float(min(tables["peak"][a, b, h] for a in i for b in j))
    return Proposal(choice, shadow, modes_prior, ratio, step_error, peak_least,
                    (speed, ramp, horizon))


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
    """(dt, integrator, its error bound): the longest ladder step whose atlas bound meets the
    step's share and which resolves the drive's frequencies; RK4 where that is within its
    stable step or the exponential RK4 would not pay, the exponential RK4 past it (condensed
    only)."""
    w1 = first_frequencies(scene)[0]
    stable = stable_step(scene, modes, axial, max_dt, output_interval)
    frequency = drive_frequency(scene)
    limit = max_dt if frequency == 0.0 else min(max_dt, DRIVE_PHASE / frequency)
    steps = sorted(tables["steps"])
    best = None
    for dt_w in steps:  # the errors grow with the step: the first one over its share ends it
        error = bound(tables["steps"][dt_w], cell)
        if not error <= STEP_SHARE * tolerance:
            break
        best = (dt_w, error)
    if best is None:
        dt_atlas, step_error = on_ladder(min(limit, steps[0] / w1), max_dt, output_interval), \
            bound(tables["steps"][steps[0]], cell)
    else:
        dt_atlas = on_ladder(min(limit, best[0] / w1), max_dt, output_interval)
        step_error = best[1]
    if axial == "condensed" and dt_atlas > EXPONENTIAL_STEP_COST * stable:
        return dt_atlas, "etdrk4", step_error
    dt = min(stable, dt_atlas)
    # The step error of a step below the atlas's shortest is bounded by the shortest's.
    return dt, "rk4", _step_bound(tables, cell, dt * w1, step_error)


def _step_bound(tables, cell, dt_w, fallback):
    """The atlas bound at the first tabulated step at or above dt omega_1."""
    for step in sorted(tables["steps"]):
        if step >= dt_w * (1 - 1e-9):
            return bound(tables["steps"][step], cell)
    return fallback


def check(scene, proposal, choice, main_u2, shadow_u2, peak, condensed):
    """The :class:`ErrorEstimate` of a run of ``choice`` (its probe history main_u2, peak |u2|
    ``peak`` in m) checked against its shadow's history (None: the atlas's bound stands)."""
    length = scene.beam.L
    if shadow_u2 is None:
        modes, source = proposal.modes_prior, "atlas (no shadow below one mode of each kind)"
    else:
        modes = proposal.modes_ratio * relative_error(main_u2, shadow_u2, length)
        source = "shadow run scaled by the atlas"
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
