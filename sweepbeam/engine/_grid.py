"""The scalars of a scene that a sweep may vary (``[grid]``) or fix (``[scene]``), and the
:class:`~sweepbeam.scenes.Scene` at a point of the grid.

A sweep's scenes share their support, end time, spin kind (and table), bending plane; every other
property of a scene is one of the scalars of :data:`SCALARS`, each with its unit and the paper's
value as its default.  A scene is made from its scalars by :func:`make_scene`, so that every
value goes through the Scene's own validation (sweepbeam/scenes.py) and a sweep's scene is the
very Scene a user would give ``simulate``.
"""
import itertools

from .._variables import VARIABLES
from ..scenes import (PAPER_MATERIAL, PAPER_SPIN, BaseAcceleration, Beam, ConstantSpin, Ripple,
                      Scene, Slew, SpinUp, TabulatedSpin, paper_example)

# Every scalar, in the order the docs list them; units and long names are the variable table's.
SCALARS = ("omega_s", "T_s", "L", "rho", "E", "A", "I", "hub_radius", "tip_mass", "tip_inertia",
           "damping_ratio", "T_coast", "ripple_amplitude", "ripple_frequency", "base_ax",
           "base_ay", "base_az", "base_frequency")
UNITS = {name: VARIABLES[name].units for name in SCALARS}
MATERIAL = ("rho", "E", "A", "I")
BEAM = MATERIAL + ("L",)
BASE = ("base_ax", "base_ay", "base_az", "base_frequency")

# The scalars of each spin history; a scalar of another history does not exist in its scenes.
SPIN_SCALARS = {
    "spin_up": ("omega_s", "T_s"),  # T_s = 0 (or omega_s = 0): constant spin, as ever
    "constant": ("omega_s",),
    "slew": ("omega_s", "T_s", "T_coast"),
    "ripple": ("omega_s", "T_s", "ripple_amplitude", "ripple_frequency"),
    "tabulated": (),  # the table sets the whole history
}
SPIN_KINDS = tuple(SPIN_SCALARS)
# Every grid has had these dims, in this order (a value not given is the paper's, a one-value
# dim): they stay dims unless fixed in [scene], so today's configs keep their datasets.
CLASSIC_AXES = ("omega_s", "T_s", "L")
# The spin's scalars, which exist in no other history.
SPIN_ONLY = ("omega_s", "T_s", "T_coast", "ripple_amplitude", "ripple_frequency")


def applicable(spin):
    """The scalars that scenes with this spin kind have."""
    return tuple(name for name in SCALARS
                 if name not in SPIN_ONLY or name in SPIN_SCALARS[spin])


def defaults(support):
    """Every scalar's default: the paper's spin-up, material and length for the support, and
    nothing beyond the paper's scene."""
    values = dict.fromkeys(SCALARS, 0.0)
    values.update(PAPER_MATERIAL, omega_s=PAPER_SPIN.omega_s, T_s=PAPER_SPIN.T_s,
                  L=paper_example(1 if support == "cantilever" else 2).beam.L)
    return values


def make_spin(kind, values, table):
    omega, t_s = values.get("omega_s"), values.get("T_s")
    if kind == "spin_up":
        # A spin-up to rest, or over no time, is a constant spin (the grid's rule since T_s = 0
        # first meant constant spin).
        return SpinUp(omega, t_s) if omega > 0 and t_s > 0 else ConstantSpin(omega)
    if kind == "constant":
        return ConstantSpin(omega)
    if kind == "slew":
        return Slew(omega, t_s, values["T_coast"])
    if kind == "ripple":
        return Ripple(omega, values["ripple_amplitude"], values["ripple_frequency"], t_s)
    return table


def make_scene(support, t_end, kind, table, bending, values, beam=None):
    """The Scene of these scalar ``values`` (a mapping with every applicable scalar);
    ``beam``: the Beam of values' material and L, if made already."""
    if beam is None:
        beam = Beam(*(values[name] for name in BEAM))
    base = (None if all(values[name] == 0.0 for name in BASE)
            else BaseAcceleration(*(values[name] for name in BASE)))
    return Scene(beam, support, make_spin(kind, values, table), t_end,
                 hub_radius=values["hub_radius"], tip_mass=values["tip_mass"],
                 tip_inertia=values["tip_inertia"], damping_ratio=values["damping_ratio"],
                 bending=bending, base=base)


def first_bad_scalar(support, t_end, kind, table, bending, values):
    """(name, error) of the first scalar whose value, set on the paper's scene in turn, makes
    the scene invalid; (None, error) if only the combination (or the spin or bending) is."""
    trial = defaults(support)
    for name in values:
        trial[name] = values[name]
        try:
            make_scene(support, t_end, kind, table, bending, trial)
        except ValueError as err:
            return name, err
    try:
        make_scene(support, t_end, kind, table, bending, values)
    except ValueError as err:
        return None, err
    return None, None


def load_table(key, spec):
    """A TabulatedSpin from a CSV path or from {times, omega} (the canonical form)."""
    if isinstance(spec, str):
        return TabulatedSpin.from_csv(spec)
    if isinstance(spec, dict) and set(spec) == {"times", "omega"}:
        return TabulatedSpin(spec["times"], spec["omega"])
    raise ValueError(f"{key} must be the path of a CSV file (t in s, omega in rad/s); got "
                     f"{spec!r}")


class SceneGrid:
    """The scenes of one support over ``axes`` (name -> values, in dims order) with the
    ``fixed`` scalars; the flat index of a scene is its C-order position over the axes."""

    def __init__(self, support, t_end, spin, table, bending, fixed, axes):
        self.support, self.t_end, self.spin, self.table, self.bending = (
            support, t_end, spin, table, bending)
        self.fixed, self.axes = dict(fixed), {k: tuple(v) for k, v in axes.items()}
        self.names = tuple(self.axes)
        self.shape = tuple(len(v) for v in self.axes.values())
        self._beams = {}

    def values(self, index):
        """Every scalar of the scene at ``index`` (one integer per axis)."""
        return {**self.fixed, **{name: self.axes[name][i] for name, i in zip(self.names, index)}}

    def scene(self, index):
        values = self.values(index)
        key = tuple(values[name] for name in BEAM)
        beam = self._beams.get(key)
        if beam is None:  # beams repeat across every other axis: made once each
            beam = self._beams[key] = Beam(*key)
        return make_scene(self.support, self.t_end, self.spin, self.table, self.bending, values,
                          beam)

    def probes(self):
        """The points that see every value of every axis: each axis through its values with
        the others at their first, and the corners of the beam's axes (its scales are monotonic
        in each of rho, E, A, I and L, so the corners bound them).  The Scene's checks and
        ``is_paper_scene`` are conditions on single scalars or on the beam, so these scenes
        pass them exactly when every scene of the grid does.  Yields (axis, index): the axis
        whose value the point shows (None for the first point, "beam" for a corner)."""
        first = (0,) * len(self.names)
        yield None, first
        for a, name in enumerate(self.names):
            for i in range(1, self.shape[a]):
                yield name, first[:a] + (i,) + first[a + 1:]
        ends = {a: (min(range(n), key=self.axes[name].__getitem__),
                    max(range(n), key=self.axes[name].__getitem__))
                for a, (name, n) in enumerate(zip(self.names, self.shape))
                if name in BEAM and n > 1}
        for corner in itertools.product(*ends.values()):
            index = list(first)
            for a, i in zip(ends, corner):
                index[a] = i
            yield "beam", tuple(index)
