"""Scenes: a beam, its support, the motion of the base and the end time (SI units throughout).

A scene is the paper's (beam, support, spin-up, t_end) plus what the people this tool is for
have: a hub radius, a tip body, material damping, flapwise bending, any spin history (constant,
spin-up, slew, ripple, tabulated) and a prescribed translation of the base.  The defaults are the
paper's scene.  Everything is validated where it is made, so a bad value is reported by name
before any work.
"""
import math
import os
import sys
from dataclasses import dataclass
from functools import lru_cache
from typing import Optional, Union

import numpy as np

from .modes import SUPPORTS
from ._validation import (ParameterTypeError, integer_in_range, non_negative_finite, one_of,
                          positive_finite)

# Mode counts are accurate well past this (tests check 16); more would only cost time.
MAX_MODES = 16


@dataclass(frozen=True)
class Beam:
    """rho: mass per length (kg/m), E: Young's modulus (Pa), A: area (m^2), I: second moment
    of area (m^4), L: length (m)."""

    rho: float
    E: float
    A: float
    I: float  # noqa: E741 (the physics' name)
    L: float

    def __post_init__(self):
        for name, unit in (("rho", "kg/m"), ("E", "Pa"), ("A", "m^2"), ("I", "m^4"), ("L", "m")):
            object.__setattr__(self, name, positive_finite(name, getattr(self, name), unit))
        self._check_scales()

    def _check_scales(self):
        """Each value may be finite while a scale the model runs on is not: L = 1e200 overflows
        L^4, rho = 1e-320 (subnormal) makes EA / rho infinite, E = 1e300 with A = 1e10 gives an
        infinite EA.  Refused here rather than as an OverflowError or a NaN history."""
        given = (f"rho = {self.rho!r} kg/m, E = {self.E!r} Pa, A = {self.A!r} m^2, "
                 f"I = {self.I!r} m^4, L = {self.L!r} m")
        for label, scale in (("EA", lambda: self.EA), ("EI", lambda: self.EI),
                             ("EA / (rho L^2)", lambda: self.c_axial),
                             ("EI / (rho L^4)", lambda: self.c_bending),
                             ("rho L^4", lambda: self.rho * self.L**4)):
            try:
                value = scale()
                shown = repr(value)
            except (OverflowError, ZeroDivisionError):
                value, shown = math.inf, "out of the float range"
            # Normal floats only: a subnormal scale has lost its digits already.
            if not (math.isfinite(value) and value >= sys.float_info.min):
                raise ValueError(
                    f"the beam's {label} is {shown} for {given}; rho, E, A, I and L must be of "
                    f"sizes whose products stay within [{sys.float_info.min:.3g}, "
                    f"{sys.float_info.max:.3g}]")

    @property
    def EA(self) -> float:
        return self.E * self.A

    @property
    def EI(self) -> float:
        return self.E * self.I

    @property
    def c_axial(self) -> float:
        """EA / (rho L^2) in rad^2/s^2: the scale of the axial stiffness per unit mass."""
        return self.EA / (self.rho * self.L**2)

    @property
    def c_bending(self) -> float:
        """EI / (rho L^4) in rad^2/s^2: the scale of the bending stiffness per unit mass."""
        return self.EI / (self.rho * self.L**4)


@dataclass(frozen=True)
class SpinUp:
    """omega(t) = (Omega_s/T_s) [t - (T_s/2pi) sin(2 pi t/T_s)] up to T_s, then Omega_s (eq. 42)."""

    omega_s: float
    T_s: float

    def __post_init__(self):
        object.__setattr__(self, "omega_s", positive_finite("omega_s", self.omega_s, "rad/s"))
        object.__setattr__(self, "T_s", positive_finite("T_s", self.T_s, "s"))

    kind = "spin_up"

    @property
    def omega_max(self) -> float:
        """The highest spin speed of the history (the step rules use it)."""
        return self.omega_s


@dataclass(frozen=True)
class ConstantSpin:
    """omega(t) = omega from t = 0 (omega = 0 is a beam at rest)."""

    omega: float

    def __post_init__(self):
        object.__setattr__(self, "omega", non_negative_finite("omega", self.omega, "rad/s"))

    @property
    def omega_s(self) -> float:
        return self.omega

    @property
    def T_s(self) -> float:
        return 0.0

    kind = "constant"

    @property
    def omega_max(self) -> float:
        return self.omega


@dataclass(frozen=True)
class Slew:
    """Accelerate-coast-brake, a spacecraft's slew: the spin-up of eq. 42 to omega_s over T_s,
    omega_s for T_coast, then the mirror image of the spin-up down to rest over T_s (and rest
    after).  The acceleration is smooth (1 - cos) in both ramps, as in the paper's spin-up."""

    omega_s: float
    T_s: float
    T_coast: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "omega_s", positive_finite("omega_s", self.omega_s, "rad/s"))
        object.__setattr__(self, "T_s", positive_finite("T_s", self.T_s, "s"))
        object.__setattr__(self, "T_coast", non_negative_finite("T_coast", self.T_coast, "s"))

    kind = "slew"

    @property
    def omega_max(self) -> float:
        return self.omega_s

    @property
    def T_stop(self) -> float:
        """The time the base comes to rest."""
        return 2.0 * self.T_s + self.T_coast


# A ripple's relative amplitude below 1 keeps the spin one-signed: the step rules and the
# dimensionless numbers take the peak omega_s (1 + amplitude) as the spin's scale, and a spin
# that reverses is a different scene (a slew), not a ripple.
MAX_RIPPLE_AMPLITUDE = 1.0


@dataclass(frozen=True)
class Ripple:
    """A rotor's speed ripple: omega(t) = s(t) [1 + amplitude sin(frequency t)], where s(t) is
    the spin-up of eq. 42 to omega_s over T_s (T_s = 0: omega_s from t = 0).  The spin-up
    factor starts the ripple from rest without a shock; the steady state is the ripple about
    omega_s that excites parametric resonance near frequency = 2 omega_n / k."""

    omega_s: float
    amplitude: float
    frequency: float
    T_s: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "omega_s", positive_finite("omega_s", self.omega_s, "rad/s"))
        amplitude = non_negative_finite("amplitude", self.amplitude)
        if not amplitude < MAX_RIPPLE_AMPLITUDE:
            raise ValueError(f"amplitude must be a finite number in [0, {MAX_RIPPLE_AMPLITUDE:g})"
                             f" (a relative ripple of 1 or more reverses the spin); got "
                             f"{self.amplitude!r}")
        object.__setattr__(self, "amplitude", amplitude)
        object.__setattr__(self, "frequency",
                           non_negative_finite("frequency", self.frequency, "rad/s"))
        object.__setattr__(self, "T_s", non_negative_finite("T_s", self.T_s, "s"))

    kind = "ripple"

    @property
    def omega_max(self) -> float:
        return self.omega_s * (1.0 + self.amplitude)


@dataclass(frozen=True, eq=False)
class TabulatedSpin:
    """omega(t) from a table (times strictly increasing from 0, omega in rad/s, >= 0), by the
    not-a-knot cubic spline through it: omega, omega' and the angle are that one spline, its
    derivative and its integral, so they are consistent.  After the last time, omega stays at
    its last value.  :meth:`from_csv` reads two columns (t in s, omega in rad/s)."""

    times: np.ndarray
    omega: np.ndarray

    def __post_init__(self):
        times = _table("times", self.times)
        omega = _table("omega", self.omega)
        if times.shape != omega.shape:
            raise ValueError(f"times and omega must be of one length; got {times.size} and "
                             f"{omega.size}")
        if times.size < 4:
            raise ValueError(f"a tabulated spin needs at least 4 points (a cubic spline); got "
                             f"{times.size}")
        if times[0] != 0.0:
            raise ValueError(f"times must start at 0 s; got {times[0]!r}")
        if not np.all(np.diff(times) > 0.0):
            bad = int(np.argmin(np.diff(times) > 0.0))
            raise ValueError(f"times must be strictly increasing; times[{bad + 1}] = "
                             f"{float(times[bad + 1])!r} s follows {float(times[bad])!r} s")
        if np.any(omega < 0.0):
            raise ValueError(f"omega must be >= 0 rad/s at every time; got {float(omega.min())!r}")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "omega", omega)

    kind = "tabulated"

    @classmethod
    def from_csv(cls, path: "str | os.PathLike[str]") -> "TabulatedSpin":
        """Two columns, t (s) and omega (rad/s); a header line is skipped."""
        try:
            table = np.loadtxt(path, delimiter=",", ndmin=2,
                               skiprows=_header_lines(path))
        except (OSError, ValueError) as err:
            raise ValueError(f"spin table {path}: {err}") from None
        if table.shape[1] != 2:
            raise ValueError(f"spin table {path} must have two columns (t in s, omega in "
                             f"rad/s); got {table.shape[1]}")
        return cls(table[:, 0], table[:, 1])

    @property
    def omega_s(self) -> float:
        """The final speed: the table's steady value."""
        return float(self.omega[-1])

    @property
    def T_s(self) -> float:
        """The table's end: the spin is steady after it."""
        return float(self.times[-1])

    @property
    def omega_max(self) -> float:
        # A spline can overshoot its data between points; 1.5x bounds any overshoot of a
        # monotone-ish table and only lowers the step a little.
        return 1.5 * float(self.omega.max())

    def __eq__(self, other):
        return (isinstance(other, TabulatedSpin) and np.array_equal(self.times, other.times)
                and np.array_equal(self.omega, other.omega))

    def __hash__(self):
        return hash((self.times.tobytes(), self.omega.tobytes()))


def _table(name, values):
    try:
        array = np.array(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterTypeError(f"{name} must be a sequence of finite numbers; got "
                                 f"{values!r}") from None
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must hold finite numbers only")
    return array


def _header_lines(path):
    with open(path) as f:
        first = f.readline()
    try:
        [float(v) for v in first.split(",")]
        return 0
    except ValueError:
        return 1


Spin = Union[SpinUp, ConstantSpin, Slew, Ripple, TabulatedSpin]
SPINS = (SpinUp, ConstantSpin, Slew, Ripple, TabulatedSpin)


@dataclass(frozen=True)
class BaseAcceleration:
    """A prescribed translation of the base: its acceleration in the inertial frame,
    a(t) = (ax, ay, az) cos(frequency t) (frequency = 0: constant from t = 0), in m/s^2.

    (ax, ay) lie in the spin plane; az is along the spin axis and loads only flapwise bending
    (gravity on a horizontal rotor is az = -9.81).  Chordwise bending (the paper's, in the spin
    plane) carries ax, ay; flapwise bending carries az and the radial part of (ax, ay) through
    the axial modes, its chordwise part taken rigid."""

    ax: float = 0.0
    ay: float = 0.0
    az: float = 0.0
    frequency: float = 0.0

    def __post_init__(self):
        for name in ("ax", "ay", "az"):
            object.__setattr__(self, name, _finite(name, getattr(self, name), "m/s^2"))
        object.__setattr__(self, "frequency",
                           non_negative_finite("frequency", self.frequency, "rad/s"))

    @property
    def is_rest(self) -> bool:
        return self.ax == 0.0 and self.ay == 0.0 and self.az == 0.0


def _finite(name, value, unit):
    from ._validation import _finite_real

    return _finite_real(name, value, unit, "", lambda v: True)


@dataclass(frozen=True)
class Modes:
    """(mu1, mu2, nu1, nu2): axial modes, bending modes, axial strain and curvature functions."""

    mu1: int
    mu2: int
    nu1: int
    nu2: int

    def __post_init__(self):
        for name in ("mu1", "mu2", "nu1", "nu2"):
            integer_in_range(name, getattr(self, name), 1, MAX_MODES)

    def check_for(self, support: str, constant_strain: bool = True) -> "Modes":
        """span{psi1} must contain span{phi1,x} (else axial modes lose their stiffness), and
        span{psi2} the curvatures of the bending modes."""
        need = SUPPORTS[support].min_axial_strain_count(self.mu1, constant_strain)
        if not need <= self.nu1 <= MAX_MODES:
            raise ValueError(
                f"nu1 must be an integer in [{need}, {MAX_MODES}] for mu1 = {self.mu1} on a "
                f"{support} beam{' with the constant strain' if need > self.mu1 else ''}; "
                f"got {self.nu1}")
        if not self.mu2 <= self.nu2 <= MAX_MODES:
            raise ValueError(
                f"nu2 must be an integer in [{self.mu2}, {MAX_MODES}] for mu2 = {self.mu2}; "
                f"got {self.nu2}")
        return self

    def as_tuple(self) -> tuple[int, int, int, int]:
        return (self.mu1, self.mu2, self.nu1, self.nu2)


# The paper's mode counts for each support (Figs. 3 and 5).
DEFAULT_MODES = {"cantilever": Modes(2, 3, 2, 3), "pinned": Modes(2, 3, 3, 3)}


def as_modes(modes, support, constant_strain=True):
    if modes is None:
        modes = DEFAULT_MODES[support]
    elif not isinstance(modes, Modes):
        try:
            values = tuple(modes)
        except TypeError:
            raise ValueError(f"modes must be (mu1, mu2, nu1, nu2); got {modes!r}") from None
        if len(values) != 4:
            raise ValueError(f"modes must be four integers (mu1, mu2, nu1, nu2); got {modes!r}")
        if all(type(value) is int for value in values):
            return _checked_modes(values, support, bool(constant_strain))
        modes = Modes(*values)
    return modes.check_for(support, constant_strain)


@lru_cache(maxsize=256)
def _checked_modes(values, support, constant_strain):
    # Warm simulate calls name the same few mode sets again and again.  Plain ints only (the
    # caller's test): 3.0 and True are equal keys to 3 and 1 but must still be refused.
    return Modes(*values).check_for(support, constant_strain)


BENDING_PLANES = ("chordwise", "flapwise")


@dataclass(frozen=True)
class Scene:
    """A beam on a moving base.

    hub_radius : R (m), the root clamped (or pinned) at distance R from the spin axis; probe
        displacements stay relative to the undeformed position in the spinning frame
    tip_mass, tip_inertia : a rigid body at the free end of a cantilever, m_t (kg) and its
        moment of inertia J_t (kg m^2) about the tip, for rotation in the bending plane
    damping_ratio : zeta of the first bending mode at rest; the damping is stiffness
        proportional (Kelvin-Voigt on the curvature rate, zeta_n = zeta omega_n / omega_1),
        so that a rigid rotation dissipates nothing and the exact beam can carry it too
    bending : "chordwise" (in the spin plane, the paper's) | "flapwise" (along the spin axis:
        centrifugal stiffening without the in-plane -Omega^2 softening, no Coriolis coupling)
    base : a prescribed translation of the base (BaseAcceleration); None is a fixed axis
    """

    beam: Beam
    support: str
    spin: Spin
    t_end: float
    hub_radius: float = 0.0
    tip_mass: float = 0.0
    tip_inertia: float = 0.0
    damping_ratio: float = 0.0
    bending: str = "chordwise"
    base: Optional[BaseAcceleration] = None

    def __post_init__(self):
        if not isinstance(self.beam, Beam):
            raise ParameterTypeError(f"beam must be a sweepbeam.Beam; got {self.beam!r}")
        one_of("support", self.support, tuple(SUPPORTS))
        if not isinstance(self.spin, SPINS):
            raise ParameterTypeError(f"spin must be SpinUp(omega_s, T_s), ConstantSpin(omega), "
                             f"Slew(omega_s, T_s, T_coast), Ripple(omega_s, amplitude, "
                             f"frequency, T_s) or TabulatedSpin(times, omega); got {self.spin!r}")
        object.__setattr__(self, "t_end", positive_finite("t_end", self.t_end, "s"))
        object.__setattr__(self, "hub_radius",
                           non_negative_finite("hub_radius", self.hub_radius, "m"))
        object.__setattr__(self, "tip_mass", non_negative_finite("tip_mass", self.tip_mass, "kg"))
        object.__setattr__(self, "tip_inertia",
                           non_negative_finite("tip_inertia", self.tip_inertia, "kg m^2"))
        if (self.tip_mass or self.tip_inertia) and self.support != "cantilever":
            raise ValueError(f"tip_mass and tip_inertia need a free end (support "
                             f"'cantilever'); got tip_mass = {self.tip_mass!r} kg, tip_inertia "
                             f"= {self.tip_inertia!r} kg m^2 on a {self.support} beam")
        self._check_tip_body()
        object.__setattr__(self, "damping_ratio",
                           non_negative_finite("damping_ratio", self.damping_ratio))
        if not self.damping_ratio < MAX_DAMPING_RATIO:
            raise ValueError(f"damping_ratio must be a finite number in [0, "
                             f"{MAX_DAMPING_RATIO:g}); got {self.damping_ratio!r}")
        one_of("bending", self.bending, BENDING_PLANES)
        if self.base is not None:
            if not isinstance(self.base, BaseAcceleration):
                raise ParameterTypeError(f"base must be a sweepbeam.BaseAcceleration or None; got "
                                 f"{self.base!r}")
            if self.bending == "chordwise" and self.base.az != 0.0:
                raise ValueError(f"base.az = {self.base.az!r} m/s^2 loads the beam along the "
                                 f"spin axis, which chordwise bending does not carry; use "
                                 f"bending='flapwise' or az = 0")

    def _check_tip_body(self):
        """A tip body heavier than MAX_TIP_MASS_RATIO (or with more inertia than
        MAX_TIP_INERTIA_RATIO) times the beam's is refused: the modal masses would be too ill
        conditioned to solve (see the constants)."""
        beam = self.beam
        mass, inertia = beam.rho * beam.L, beam.rho * beam.L**3
        for name, value, scale, ratio, unit, words in (
                ("tip_mass", self.tip_mass, mass, MAX_TIP_MASS_RATIO, "kg",
                 "the beam's mass rho L"),
                ("tip_inertia", self.tip_inertia, inertia, MAX_TIP_INERTIA_RATIO, "kg m^2",
                 "the beam's inertia about its root rho L^3")):
            if value > ratio * scale:
                raise ValueError(
                    f"{name} must be in [0, {ratio * scale:.4g}] {unit} for this beam, "
                    f"{ratio:g} times {words} = {scale:.4g} {unit}; got {value!r} {unit} "
                    f"(a heavier tip body makes the modal mass matrix too ill "
                    f"conditioned, its condition number past {MAX_MASS_CONDITION:.0e}, to "
                    f"solve for the motion; it is then a point body on a massless spring, "
                    f"not a beam)")

    @property
    def probe_xi(self) -> float:
        return SUPPORTS[self.support].probe_xi

    @property
    def hub_ratio(self) -> float:
        """delta = R / L, the rotating-beam literature's hub radius ratio."""
        return self.hub_radius / self.beam.L

    @property
    def tip_mass_ratio(self) -> float:
        """m_t / (rho L): the tip body's mass per the beam's."""
        return self.tip_mass / (self.beam.rho * self.beam.L)

    @property
    def tip_inertia_ratio(self) -> float:
        """J_t / (rho L^3): the tip body's inertia per the beam's about its root."""
        return self.tip_inertia / (self.beam.rho * self.beam.L**3)

    @property
    def is_paper_scene(self) -> bool:
        """True when nothing beyond the paper's scene is set (the kernels' fast paths)."""
        return (self.hub_radius == 0.0 and self.tip_mass == 0.0 and self.tip_inertia == 0.0
                and self.damping_ratio == 0.0 and self.bending == "chordwise"
                and (self.base is None or self.base.is_rest)
                and isinstance(self.spin, (SpinUp, ConstantSpin)))


# The tip body adds rank-one terms to the modal masses (sweepbeam/body.py): with the modes
# normalized to unit modal mass, m22 = I + mu t t^T with t = phi2(1) (|phi2_n(1)| = 2 for every
# clamped-free mode, so |t|^2 = 4 mu2) and m11 = I/2 + mu s s^T (|phi1_n(1)| = 1, |s|^2 = mu1), and
# the tip inertia adds j r r^T, r = phi2'(1) (|r|^2 = 5.4e4 for MAX_MODES = 16 bending modes).
# Their condition numbers are 1 + 4 mu2 mu, 1 + 2 mu1 mu and 1 + |r|^2 j.  Kept below
# MAX_MASS_CONDITION for the largest mode set (mu <= 1e8 / 64, j <= 1e8 / 5.4e4), the Cholesky
# reductions and solves of the model keep about half of the float's 16 digits; a 1e300 kg tip
# mass made m22 singular in floats (tests/test_bad_input.py holds the bounds to the matrices).
MAX_MASS_CONDITION = 1e8
MAX_TIP_MASS_RATIO = 1e6  # m_t / (rho L)
MAX_TIP_INERTIA_RATIO = 1e3  # J_t / (rho L^3)


# Above critical damping of the first mode the response is a creep, not a vibration; the
# stiffness-proportional higher modes are then overdamped many times over.
MAX_DAMPING_RATIO = 1.0


# Table 1 of the seed paper.
PAPER_MATERIAL = dict(rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7)
PAPER_SPIN = SpinUp(omega_s=6.0, T_s=15.0)
PAPER_T_END = 20.0


def paper_example(number: int, t_end: float = PAPER_T_END) -> Scene:
    """Example 1: cantilever, L = 10 m; example 2: pinned-pinned, L = 20 m; spin-up 6 rad/s in 15 s."""
    integer_in_range("example", number, 1, 2)
    support, length = (("cantilever", 10.0), ("pinned", 20.0))[number - 1]
    return Scene(Beam(L=length, **PAPER_MATERIAL), support, PAPER_SPIN, t_end)
