"""The error atlas: the proposed method's mode-truncation and step errors, and the reference's
peak deflection, over a scene's dimensionless numbers, computed once by sweeps/auto_atlas.py
and shipped as data (atlas.json, its provenance inside).

A scene's numbers are those of a spin (sweepbeam/auto/_propose.atlas_numbers): its peak speed
over omega_1 (the first bending frequency at rest, with the tip body), the duration of its ramp
times omega_1 (0 for a load that starts abruptly) and how long it runs after the ramp, times
omega_1.  A lookup (:func:`interpolate`) reads the first tabulated horizon at or past the
scene's own (errors grow with the time run) and interpolates bilinearly between the four atlas
cells around its speed and ramp, in the logarithms of the numbers and of the errors: the errors
vary as powers of the speed and the ramp (the truncated modes' share of a quasi-static
deflection, a residual vibration's amplitude), which that interpolation follows exactly.  A
cell with a diverged run (inf) makes the lookup inf.  Numbers outside the atlas give None: the
caller then decides by runs.
"""
import json
import math
import os
from functools import lru_cache

import numpy as np

from ..scenes import Beam, PAPER_MATERIAL
from ._choice import mode_set

ATLAS_FILE = os.path.join(os.path.dirname(__file__), "atlas.json")

# The atlas's axes: the peak speed over omega_1; the ramp times omega_1 (0: a spin from t = 0);
# the time run after the ramp, times omega_1.  Up to 6 omega_1 the cantilever swings by most of
# its length (the validity grid reaches 4.1 omega_1 at 0.87 L), far past the von Karman
# strain's depth; 0.05 omega_1 deflects it by ~1e-4 of L, where every model agrees.
SPEED = tuple(float(v) for v in np.geomspace(0.05, 6.0, 10))
RAMP = (0.0, 3.0, 10.0, 30.0, 100.0, 300.0)
HORIZONS = (10.0, 30.0, 100.0, 300.0)
# Candidate mode counts (mu1 axial, mu2 bending; the strain functions each support needs,
# mode_set) and the reference they are measured against, two more of each than the richest
# candidate: (4, 6, 4, 6) moves the paper examples' histories by 0.04 % and 1.3 % of their peak
# from (6, 8, 6, 8) (sweepbeam/classify.REFERENCE_MODES) against 4-9e-3 for the paper's own
# counts.  Scenes that need more than the richest candidate are decided by runs.
MODE_COUNTS = tuple((m1, m2) for m1 in range(1, 5) for m2 in range(1, 6))
MODES = {support: tuple(mode_set(support, m1, m2) for m1, m2 in MODE_COUNTS)
         for support in ("cantilever", "pinned")}
REFERENCE = {support: mode_set(support, 6, 8) for support in ("cantilever", "pinned")}
# Steps dt omega_1 of the exponential RK4 whose errors are tabulated, measured on STEP_SET
# against the same model at STEP_REFERENCE (where its error is below 1e-8 of the peak on every
# smooth ramp of the atlas), at which the mode candidates are also compared; samples every
# SAMPLE.
STEPS = (0.04, 0.08, 0.16, 0.32, 0.64)
STEP_REFERENCE = 0.02
STEP_SET = {support: mode_set(support, 3, 4) for support in ("cantilever", "pinned")}
SAMPLE = 0.02
# The paper's beam of each support: the atlas's scenes differ in their spin only.
PAPER_LENGTH = {"cantilever": 10.0, "pinned": 20.0}


def paper_beam(support):
    return Beam(L=PAPER_LENGTH[support], **PAPER_MATERIAL)


@lru_cache(maxsize=1)
def load_atlas(path=ATLAS_FILE):
    """The atlas as arrays: {support: {"modes": {counts: (speed, ramp, horizon)}, "steps":
    {dt omega_1: ...}, "peak": ...}} with inf where a run diverged; None if there is no file."""
    if not os.path.exists(path):
        return None
    with open(path) as f:
        data = json.load(f)

    def array(nested):
        return np.array([[[np.inf if v is None else v for v in row] for row in plane]
                         for plane in nested], dtype=float)

    tables = {}
    for support, cells in data["supports"].items():
        tables[support] = dict(
            modes={tuple(int(c) for c in key.split(",")): array(v)
                   for key, v in cells["modes"].items()},
            steps={float(key): array(v) for key, v in cells["steps"].items()},
            peak=array(cells["peak"]))
    return dict(speed=np.array(data["speed"]), ramp=np.array(data["ramp"]),
                horizons=np.array(data["horizons"]), tables=tables,
                provenance=data["provenance"])


def _bracket(axis, value):
    """The indices of the axis values around ``value`` (one index on a node), or None outside."""
    if value < axis[0] * (1 - 1e-9) or value > axis[-1] * (1 + 1e-9):
        return None
    upper = int(np.searchsorted(axis, value * (1 - 1e-9)))
    upper = min(upper, axis.size - 1)
    if math.isclose(axis[upper], value, rel_tol=1e-9) or upper == 0:
        return (upper,)
    return (upper - 1, upper)


def cell_indices(speed, ramp, horizon, atlas=None):
    """(speed indices, ramp indices, horizon index, horizon scale, (speed weight, ramp weight))
    of a scene's numbers, or None outside the atlas.  A ramp of 0 (an abrupt start) reads the
    ramp-0 row only, a ramp quicker than the quickest smooth one reads that one; a horizon past
    the last one reads the last, scaled up in proportion (an error that grows with time grows
    at most linearly: a phase error).  The weights place the numbers between the indices, in
    the logarithm of each axis."""
    atlas = atlas or load_atlas()
    i = _bracket(atlas["speed"], speed)
    if i is None:
        return None
    ramps = atlas["ramp"]
    if ramp <= 0.0:
        j = (0,)
    else:
        ramp = max(ramp, ramps[1])
        j = _bracket(ramps[1:], ramp)
        if j is None:
            return None
        j = tuple(k + 1 for k in j)
    horizons = atlas["horizons"]
    h = int(np.searchsorted(horizons, horizon * (1 - 1e-9)))
    scale = 1.0
    if h >= horizons.size:
        h = horizons.size - 1
        scale = horizon / horizons[-1]
    return i, j, h, scale, (_weight(atlas["speed"], i, speed), _weight(ramps, j, ramp))


def _weight(axis, index, value):
    if len(index) == 1:
        return 0.0
    low, high = axis[index[0]], axis[index[1]]
    return float(np.log(value / low) / np.log(high / low))


def bound(table, cell):
    """The largest value of a (speed, ramp, horizon) table over the cell's corners."""
    i, j, h, scale, _ = cell
    return float(max(table[a, b, h] for a in i for b in j)) * scale


def least(table, cell):
    """The smallest value of a (speed, ramp, horizon) table over the cell's corners."""
    i, j, h, _, _ = cell
    return float(min(table[a, b, h] for a in i for b in j))


# Errors below this count as this in the logarithms (0 is a cell that did not move at all).
LOG_FLOOR = 1e-16


def interpolate(table, cell):
    """The value of a (speed, ramp, horizon) table at the scene's numbers: bilinear in the
    logarithms of the speed, the ramp and the value between the cell's corners (module doc)."""
    i, j, h, scale, (wi, wj) = cell
    corners = np.array([[table[a, b, h] for b in j] for a in i])
    if not np.isfinite(corners).all():
        return np.inf
    logs = np.log(np.maximum(corners, LOG_FLOOR))
    across = logs[0] if len(i) == 1 else (1 - wi) * logs[0] + wi * logs[1]
    value = across[0] if len(j) == 1 else (1 - wj) * across[0] + wj * across[1]
    return float(np.exp(value)) * scale
