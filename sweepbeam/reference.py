"""Converged reference solutions of the paper's two examples (the yardstick of the speed chart).

``step_converged`` halves the RK4 step until the probe history changes by less than
``REFERENCE_TOLERANCE``; RK4 is fourth order, so the last history is then some 15x closer to the
exact solution of the modal model than that change.  ``mode_convergence`` refines the modes of the
same scene and reports how much each refinement moves the history: the truncation error of a mode
set, which no time integrator can remove.

Every reference is a few RK4 runs of one scene, so it is recomputed when asked for and
memoised in the process; nothing is written to disk.
"""
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .scenes import DEFAULT_MODES, paper_example
from .simulate import simulate

# Probe histories that change by less than this (m) under a refinement are called converged.
REFERENCE_TOLERANCE = 1e-7
MAX_HALVINGS = 8
# At least this many halvings, so that the change is seen to shrink at RK4's rate, not by chance.
MIN_HALVINGS = 2


@dataclass(frozen=True)
class Refinement:
    """One row of a convergence table: what was run and how far it moved the probe history."""

    label: str
    dt: float
    modes: tuple
    kernel_time: float  # the compiled loop's clock (simulate's kernel_time), s
    u2_peak: float
    change: float  # max |u2 - u2 of the previous row| over the run (m); nan on the first row


def peak(u2):
    """The extreme of a probe history: the sample of largest |u2| (m)."""
    u2 = np.asarray(u2)
    return float(u2[np.nanargmax(np.abs(u2))])


def max_change(a, b):
    """max |a - b| over a run; inf when either history has a NaN (a diverged run)."""
    d = np.abs(np.asarray(a) - np.asarray(b))
    return float(np.inf if np.isnan(d).any() else d.max())


def step_converged(scene, formulation="proposed", modes=None, tolerance=REFERENCE_TOLERANCE,
                   axial="dynamic"):
    """RK4 histories at the default step, then halved until they change by less than tolerance.

    Returns (final dataset, list of :class:`Refinement`).  Raises if MAX_HALVINGS do not suffice.
    """
    kwargs = dict(formulation=formulation, modes=modes, integrator="rk4")
    if axial != "dynamic":
        kwargs["axial"] = axial
    ds = simulate(scene, **kwargs)
    modes = tuple(int(m) for m in ds.attrs["modes"])
    rows = [Refinement("rk4", ds.attrs["dt"], modes, ds.attrs["kernel_time"], peak(ds.u2_probe),
                       np.nan)]
    for halving in range(1, MAX_HALVINGS + 1):
        dt = ds.attrs["dt"] / 2  # sampled as before: twice the steps an interval
        finer = simulate(scene, dt=dt, output_interval=ds.attrs["output_interval"], **kwargs)
        change = max_change(finer.u2_probe, ds.u2_probe)
        rows.append(Refinement("rk4", dt, modes, finer.attrs["kernel_time"], peak(finer.u2_probe),
                               change))
        ds = finer
        if change < tolerance and halving >= MIN_HALVINGS:
            return ds, rows
    raise RuntimeError(f"RK4 did not converge to {tolerance} m in {MAX_HALVINGS} halvings")


@lru_cache(maxsize=8)
def _reference(example, formulation, modes):
    return step_converged(paper_example(example), formulation, modes)


def reference_solution(example, formulation="proposed", modes=None):
    """(dataset, convergence rows) of paper example 1 or 2, converged in the step to 1e-7 m.

    ``modes`` default to the paper's: the reference is the exact solution of the model the paper
    runs, which every method in the speed chart solves.  The output interval is the default
    (10 ms), so the times match every ``simulate`` and baseline run that
    uses the same interval.
    """
    scene = paper_example(example)
    modes = DEFAULT_MODES[scene.support].as_tuple() if modes is None else tuple(modes)
    return _reference(example, formulation, modes)


def mode_ladder(support, largest=16):
    """Mode sets from one mode each to ``largest``: (mu1, mu2, nu1, nu2) with nu1 as the support
    needs (mu1 + 1 on the pinned beam, for the constant strain) and nu2 = mu2."""
    extra = 1 if support == "pinned" else 0
    counts = [1, 2, 3, 4, 6, 8, 12, 16]
    return [(m, m, m + extra, m) for m in counts if m + extra <= largest]


def mode_convergence(example, formulation="proposed", ladder=None):
    """RK4 at its default step over a ladder of mode sets; each row's change is against the
    previous row.  The default step keeps the time-integration error (checked by
    :func:`step_converged`) well below the changes shown."""
    scene = paper_example(example)
    rows, previous = [], None
    for modes in ladder or mode_ladder(scene.support):
        ds = simulate(scene, formulation=formulation, modes=modes)
        u2 = ds.u2_probe.values
        rows.append(Refinement("rk4", ds.attrs["dt"], modes, ds.attrs["kernel_time"], peak(u2),
                               np.nan if previous is None else max_change(u2, previous)))
        previous = u2
    return rows


def format_rows(rows):
    """A plain-text convergence table."""
    lines = [f"{'modes':>16} {'dt (s)':>11} {'kernel (s)':>10} {'u2 peak (m)':>14} "
             f"{'change (m)':>11}"]
    for r in rows:
        lines.append(f"{str(r.modes):>16} {r.dt:11.3e} {r.kernel_time:10.3f} {r.u2_peak:14.9f} "
                     f"{r.change:11.2e}")
    return "\n".join(lines)

