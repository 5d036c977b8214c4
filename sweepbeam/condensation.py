"""The axial model the proposed method runs when none is given.

Condensed axial modes follow the bending quasi-statically, so that the default step is set by the
bending modes alone: on the paper's spin-ups that is 17x fewer steps and a whole call 5-13x
cheaper, with the same error against the exact beam to two digits (sweeps/bench_fixed_defaults.py,
docs/benchmarks.md).  But a load that starts abruptly (a spin already turning at t = 0, a base
acceleration) sets axial waves ringing whose Coriolis force swings the beam sideways, a motion
condensed modes cannot carry: there their error is all of the motion.  No setting fixed before
the scene is seen can serve both, so the default is decided per scene by the bound auto reads
before any run (sweepbeam.auto.axial_condensation_error).
"""
from .auto._estimates import axial_condensation_error
from .exponential import EXPONENTIAL_RK4
from .formulations import PROPOSED

# The largest condensation bound (relative to the peak) at which the proposed method condenses by
# default: below the default model's own error against the exact beam on every scene measured
# (2.9e-4 to 1e-2 of the peak: sweeps/bench_fixed_defaults.py), so that condensing leaves the
# default as accurate as the dynamic modes would be.
CONDENSED_BY_DEFAULT = 1e-4


def default_axial(scene, formulation, integrator, initial_state=None):
    """"condensed" or "dynamic": the axial model of ``scene`` run by ``formulation`` when none is
    given.  The exponential RK4 runs condensed modes only; a given initial state holds axial
    coordinates and rates, which only the dynamic modes carry; the bound is the proposed
    method's (derived and validated on it, docs/auto.md): the paper's other formulations, whose
    failures the stability maps show, keep the dynamic modes they are known by."""
    if integrator == EXPONENTIAL_RK4:
        return "condensed"
    if initial_state is not None or formulation != PROPOSED:
        return "dynamic"
    return "condensed" if axial_condensation_error(scene) <= CONDENSED_BY_DEFAULT else "dynamic"
