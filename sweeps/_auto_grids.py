"""The scenes auto is calibrated and validated on (sweeps/bench_auto.py): every kind of scene
``simulate`` accepts, on two grids disjoint in every value but the spin from t = 0 (which both
must hold) and the supports.  No random draw, so no seed: the grids are the whole record.

- the paper's beam spun up or at constant speed, over (Omega_s, T_s, L) of both supports;
- the same beam with each of the additions a scene may carry, one at a time (a hub, a tip body,
  damping, flapwise bending, a slew, a speed ripple, a tabulated spin, a base acceleration),
  on a few (Omega_s, L) of each support that carries it (a tip body only on the cantilever).

t_end = the spin's settling time + AFTER_SPIN_UP on both.
"""
import numpy as np

from sweepbeam import (BaseAcceleration, Beam, ConstantSpin, Ripple, Scene, Slew, SpinUp,
                       TabulatedSpin)
from sweepbeam.drive import steady_time
from sweepbeam.scenes import PAPER_MATERIAL

AFTER_SPIN_UP = 10.0
SUPPORTS = ("cantilever", "pinned")

# The paper's scenes: both supports over these.
BARE = dict(validation=dict(omegas=(0.5, 4.0, 12.0), t_ss=(0.0, 12.0, 30.0),
                            lengths=(4.0, 9.0, 16.0)),
            calibration=dict(omegas=(2.0, 7.0), t_ss=(0.0, 6.0, 20.0), lengths=(6.0, 12.0)))
# The kinds beyond the paper's, each on (Omega_s, T_s, L) of its grid; its settings per grid.
KIND_CELLS = dict(validation=dict(omegas=(1.0, 5.0), t_s=12.0, lengths=(9.0, 16.0)),
                  calibration=dict(omegas=(2.0, 7.0), t_s=6.0, lengths=(6.0, 12.0)))
KINDS = {
    "hub": dict(validation=dict(hub_ratio=0.5), calibration=dict(hub_ratio=0.25)),
    "tip body": dict(validation=dict(tip_mass_ratio=0.5, tip_inertia_ratio=0.01),
                     calibration=dict(tip_mass_ratio=0.2, tip_inertia_ratio=0.004)),
    "damping": dict(validation=dict(damping_ratio=0.05), calibration=dict(damping_ratio=0.02)),
    "flapwise": dict(validation={}, calibration={}),
    "slew": dict(validation=dict(T_coast=10.0), calibration=dict(T_coast=4.0)),
    "ripple": dict(validation=dict(amplitude=0.1, frequency=3.0),
                   calibration=dict(amplitude=0.05, frequency=1.5)),
    "table": dict(validation=dict(shape=(0.0, 1.0, 1.0, 0.6)),
                  calibration=dict(shape=(0.0, 1.0, 0.8, 0.8))),
    "base": dict(validation=dict(ay=1.0, frequency=2.0), calibration=dict(ax=0.5, frequency=0.7)),
}


def beam(length):
    return Beam(L=length, **PAPER_MATERIAL)


def _scene(support, length, spin, **body):
    return Scene(beam(length), support, spin, steady_time(spin) + AFTER_SPIN_UP, **body)


def bare_scenes(grid):
    cells = BARE[grid]
    for support in SUPPORTS:
        for omega in cells["omegas"]:
            for t_s in cells["t_ss"]:
                for length in cells["lengths"]:
                    spin = SpinUp(omega, t_s) if t_s > 0 else ConstantSpin(omega)
                    yield "bare", _scene(support, length, spin)


def kind_scene(kind, grid, support, omega, t_s, length):
    """The scene of one kind on one cell of a grid, or None where the support cannot carry it."""
    settings = KINDS[kind][grid]
    spin = SpinUp(omega, t_s)
    mass = PAPER_MATERIAL["rho"] * length
    if kind == "hub":
        return _scene(support, length, spin, hub_radius=settings["hub_ratio"] * length)
    if kind == "tip body":
        if support != "cantilever":
            return None
        return _scene(support, length, spin, tip_mass=settings["tip_mass_ratio"] * mass,
                      tip_inertia=settings["tip_inertia_ratio"] * mass * length**2)
    if kind == "damping":
        return _scene(support, length, spin, damping_ratio=settings["damping_ratio"])
    if kind == "flapwise":
        return _scene(support, length, spin, bending="flapwise")
    if kind == "slew":
        return _scene(support, length, Slew(omega, t_s, settings["T_coast"]))
    if kind == "ripple":
        return _scene(support, length, Ripple(omega, settings["amplitude"],
                                              settings["frequency"], t_s))
    if kind == "table":
        # A spin-up over t_s, then the shape's later speeds (per omega) over t_s each.
        shape = np.array(settings["shape"])
        times = np.arange(shape.size) * t_s
        return _scene(support, length, TabulatedSpin(times, omega * shape))
    if kind == "base":
        base = BaseAcceleration(ax=settings.get("ax", 0.0), ay=settings.get("ay", 0.0),
                                frequency=settings["frequency"])
        return _scene(support, length, spin, base=base)
    raise ValueError(f"unknown kind {kind!r}")


def kind_scenes(grid):
    cells = KIND_CELLS[grid]
    for kind in KINDS:
        for support in SUPPORTS:
            for omega in cells["omegas"]:
                for length in cells["lengths"]:
                    scene = kind_scene(kind, grid, support, omega, cells["t_s"], length)
                    if scene is not None:
                        yield kind, scene


def scenes(grid, quick=False):
    """(kind, Scene) of ``grid`` ("validation" or "calibration"); ``quick``: every 7th."""
    every = list(bare_scenes(grid)) + list(kind_scenes(grid))
    return every[::7] if quick else every
