"""Scenes: a beam, its support, the spin of the base and the end time (SI units throughout).

Everything is validated where it is made, so a bad value is reported by name before any work.
"""
import math
import sys
from dataclasses import dataclass
from typing import Union

from .modes import SUPPORTS
from ._validation import integer_in_range, non_negative_finite, one_of, positive_finite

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
    def EA(self):
        return self.E * self.A

    @property
    def EI(self):
        return self.E * self.I

    @property
    def c_axial(self):
        """EA / (rho L^2) in rad^2/s^2: the scale of the axial stiffness per unit mass."""
        return self.EA / (self.rho * self.L**2)

    @property
    def c_bending(self):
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


@dataclass(frozen=True)
class ConstantSpin:
    """omega(t) = omega from t = 0 (omega = 0 is a beam at rest)."""

    omega: float

    def __post_init__(self):
        object.__setattr__(self, "omega", non_negative_finite("omega", self.omega, "rad/s"))

    @property
    def omega_s(self):
        return self.omega

    @property
    def T_s(self):
        return 0.0


Spin = Union[SpinUp, ConstantSpin]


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

    def check_for(self, support, constant_strain=True):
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

    def as_tuple(self):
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
        modes = Modes(*values)
    return modes.check_for(support, constant_strain)


@dataclass(frozen=True)
class Scene:
    beam: Beam
    support: str
    spin: Spin
    t_end: float

    def __post_init__(self):
        if not isinstance(self.beam, Beam):
            raise ValueError(f"beam must be a sweepbeam.Beam; got {self.beam!r}")
        one_of("support", self.support, tuple(SUPPORTS))
        if not isinstance(self.spin, (SpinUp, ConstantSpin)):
            raise ValueError(f"spin must be SpinUp(omega_s, T_s) or ConstantSpin(omega); "
                             f"got {self.spin!r}")
        object.__setattr__(self, "t_end", positive_finite("t_end", self.t_end, "s"))

    @property
    def probe_xi(self):
        return SUPPORTS[self.support].probe_xi


# Table 1 of the seed paper.
PAPER_MATERIAL = dict(rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7)
PAPER_SPIN = SpinUp(omega_s=6.0, T_s=15.0)
PAPER_T_END = 20.0


def paper_example(number, t_end=PAPER_T_END):
    """Example 1: cantilever, L = 10 m; example 2: pinned-pinned, L = 20 m; spin-up 6 rad/s in 15 s."""
    integer_in_range("example", number, 1, 2)
    support, length = (("cantilever", 10.0), ("pinned", 20.0))[number - 1]
    return Scene(Beam(L=length, **PAPER_MATERIAL), support, PAPER_SPIN, t_end)
