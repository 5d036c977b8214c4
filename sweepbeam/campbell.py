"""Campbell diagrams and critical speeds: the xarray face of :mod:`sweepbeam.stability`.

``campbell`` follows the state a beam settles in (straight, then post-buckled where it buckles)
over a range of constant spin speeds and returns its rotating-frame frequencies; ``critical_speeds``
puts each formulation's loss of stability of the straight state side by side over beam lengths.
"""
import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from .body import as_body
from .formulations import FORMULATIONS
from .modes import SUPPORTS, clamped_free_roots
from .scenes import PAPER_MATERIAL, Beam, as_modes
from .stability import (BUCKLED, INSTABILITY_NAMES, NONE, critical_speed, settled_branch)
from ._validation import ParameterTypeError, one_of, positive_finite
from ._variables import dataset_attrs, make_dataset, variable

if TYPE_CHECKING:
    import xarray
    from numpy.typing import ArrayLike

    from .body import Body
    from .scenes import Modes

# The paper's beams: the default length of each support (docs/model.md, Table 1).
PAPER_LENGTH = {"cantilever": 10.0, "pinned": 20.0}
# A mode counts as bending when most of its modal mass is in the bending coordinates.
BENDING_SHARE = 0.5

def first_bending_frequency(beam, support):
    """The first bending frequency at rest (rad/s): (beta_1 L)^2 sqrt(EI / rho L^4) for the
    cantilever, pi^2 sqrt(EI / rho L^4) for the pinned beam.  The linear model loses stability at
    exactly this spin speed (its stiffness K22 - Omega^2 m22 turns indefinite there)."""
    root = clamped_free_roots(1)[0] if support == "cantilever" else np.pi
    return root**2 * np.sqrt(beam.c_bending)


def _numbers(name, values, unit):
    """``values`` as a float array; a TypeError naming ``name`` for what is no number."""
    try:
        return np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ParameterTypeError(f"{name} must be a sequence of numbers ({unit}); got "
                                 f"{values!r}") from None


def _beam(beam, support):
    """The beam of a diagram, its support and type checked first (by name, not a KeyError or an
    AttributeError from inside)."""
    one_of("support", support, tuple(SUPPORTS))
    if beam is None:
        return Beam(L=PAPER_LENGTH[support], **PAPER_MATERIAL)
    if not isinstance(beam, Beam):
        raise ParameterTypeError(f"beam must be a sweepbeam.Beam or None (the paper's); got "
                                 f"{beam!r}")
    return beam


def campbell(formulation: str = "proposed", support: str = "cantilever",
             omega: "ArrayLike | None" = None, beam: Beam | None = None,
             modes: "Modes | Sequence[int] | None" = None, constant_strain: bool = True,
             path: "str | os.PathLike[str] | None" = None,
             body: "Body | None" = None) -> "xarray.Dataset":
    """Rotating-frame frequencies of ``formulation`` against constant spin speed.

    Parameters
    ----------
    omega : spin speeds (rad/s); default 0 ... 3 omega_1 in 121 steps (omega_1 the first bending
        frequency at rest)
    beam : a :class:`~sweepbeam.Beam`; default the paper's beam of this support (L = 10 m
        cantilever, 20 m pinned)
    modes, constant_strain : as for :func:`~sweepbeam.simulate`
    body : the beam's :class:`~sweepbeam.body.Body` (hub, tip body, damping, bending plane;
        ``sweepbeam.body.body_of(scene)``); default the paper's
    path : if given, a PNG Campbell diagram is written there

    Returns a Dataset over (omega, mode) with ``frequency`` (rad/s), ``growth_rate`` (1/s),
    ``bending_share``, and over omega the state followed (``branch``, ``u1_static``,
    ``u2_static``) and its ``instability``; attrs ``critical_speed`` (rad/s; NaN if the straight
    state stays stable in the range) and how the diagram was made.
    """
    beam = _beam(beam, support)
    modes = as_modes(modes, support, constant_strain)
    omega_1 = first_bending_frequency(beam, support)
    omega = (np.linspace(0.0, 3.0 * omega_1, 121) if omega is None
             else np.sort(_numbers("omega", omega, "rad/s")))
    if omega.ndim != 1 or omega.size < 1 or not np.all(np.isfinite(omega)) or omega[0] < 0:
        raise ValueError("omega must be a 1-d array of finite spin speeds >= 0 (rad/s)")
    states = settled_branch(beam, support, formulation, omega, modes, constant_strain, body)
    w_max = float(omega[-1]) if omega[-1] > 0 else omega_1
    w_crit, kind = critical_speed(beam, support, formulation, w_max, modes, constant_strain, body)
    per_mode = {name: np.array([getattr(s.modes, name) for s in states])
                for name in ("frequency", "growth_rate", "bending_share")}
    ds = make_dataset(
        {**per_mode,
         "branch": [s.branch for s in states],
         "instability": [s.modes.instability for s in states],
         "u1_static": [s.u1_probe for s in states],
         "u2_static": [s.u2_probe for s in states]},
        coords={"omega": variable("omega", omega, dims=("omega",)),
                "mode": np.arange(1, per_mode["frequency"].shape[1] + 1)},
        attrs=dataset_attrs(f"sweepbeam Campbell diagram: {formulation}, {support} beam, "
                            f"L = {beam.L:g} m", f"campbell(formulation={formulation!r})"),
    )
    ds.attrs.update(
        formulation=formulation, support=support, modes=np.array(modes.as_tuple(), np.int32),
        constant_strain=int(bool(constant_strain)), rho=beam.rho, E=beam.E, A=beam.A, I=beam.I,
        L=beam.L, omega_1=omega_1, critical_speed=w_crit, critical_instability=INSTABILITY_NAMES[kind],
        **as_body(body)._asdict(),
    )
    if path is not None:
        plot_campbell(ds, path)
    return ds


def plot_campbell(ds: "xarray.Dataset", path: "str | os.PathLike[str]") -> "str | os.PathLike[str]":
    """Bending frequencies (bottom) and axial frequencies (top) against spin speed, the unstable
    range shaded, the critical speed and the buckling of the followed state marked."""
    from .plots import new_figure

    bending = (ds.bending_share > BENDING_SHARE).any("omega")
    fig, (ax_axial, ax_bend) = new_figure(
        2, 1, sharex=True, figsize=(7.0, 6.0), gridspec_kw=dict(height_ratios=(1, 2.2)))
    for ax, selected in ((ax_bend, bending), (ax_axial, ~bending)):
        for mode in ds.mode.values[selected.values]:
            line, = ax.plot(ds.omega, ds.frequency.sel(mode=mode), lw=1.5, label=f"mode {mode}")
            growth = ds.growth_rate.sel(mode=mode)
            if bool((growth > 0).any()):
                ax.plot(ds.omega, growth.where(growth > 0), ls="--", lw=1.2, color=line.get_color(),
                        label=f"mode {mode} growth rate (1/s)")
        ax.grid(alpha=0.3)
    ax_bend.plot(ds.omega, ds.omega, color="0.5", ls=":", lw=1, label="1 x spin speed")
    unstable = (ds.instability != NONE).values
    for ax in (ax_bend, ax_axial):
        ax.fill_between(ds.omega, 0, 1, where=unstable, transform=ax.get_xaxis_transform(),
                        color="tab:red", alpha=0.12, lw=0,
                        label="unstable" if ax is ax_bend and unstable.any() else None)
    w_crit = ds.attrs["critical_speed"]
    if np.isfinite(w_crit):
        buckles = bool((ds.branch == BUCKLED).any())
        label = (f"buckling speed {w_crit:.3g} rad/s" if buckles
                 else f"critical speed {w_crit:.3g} rad/s ({ds.attrs['critical_instability']})")
        for ax in (ax_bend, ax_axial):
            ax.axvline(w_crit, color="tab:red", ls="--", lw=1.2, label=label if ax is ax_bend else None)
    ax_bend.axvline(ds.attrs["omega_1"], color="k", ls=":", lw=0.8,
                    label=f"omega_1 at rest {ds.attrs['omega_1']:.3g} rad/s")
    bend_top = float(ds.frequency.where(bending).max()) if bool(bending.any()) else 1.0
    ax_bend.set_ylim(0, 1.08 * max(bend_top, float(ds.omega.max())))
    ax_bend.set_xlabel("spin speed Omega (rad/s)")
    ax_bend.set_ylabel("bending frequency (rad/s)")
    ax_axial.set_ylabel("axial (rad/s)")
    ax_bend.legend(loc="upper left", fontsize=8)
    a = ds.attrs
    ax_axial.set_title(f"Campbell diagram (spinning frame): {a['formulation']}, {a['support']}, "
                       f"L = {a['L']:g} m, modes {tuple(int(m) for m in a['modes'])}", fontsize=10)
    fig.savefig(path, dpi=110)
    return path


def critical_speeds(support: str = "cantilever", lengths: "ArrayLike" = (5.0, 10.0, 20.0),
                    formulations: Sequence[str] = FORMULATIONS,
                    modes: "Modes | Sequence[int] | None" = None,
                    material: Mapping[str, float] | None = None, constant_strain: bool = True,
                    search_up_to: float = 4.0, body: "Body | None" = None) -> "xarray.Dataset":
    """Each formulation's critical speed of the straight state, side by side over beam lengths.

    ``search_up_to``: the search range in multiples of omega_1(L), the first bending frequency at
    rest.  Returns a Dataset over (formulation, L) with ``critical_speed`` (rad/s, NaN where the
    straight state stays stable), its ``instability`` kind and ``ratio`` = critical_speed / omega_1,
    plus ``omega_1`` over L (of the bare beam: ``body``'s tip body lowers the frequencies).
    """
    if material is not None and not isinstance(material, Mapping):
        raise ParameterTypeError(f"material must be a mapping of rho, E, A, I (SI units) or None "
                                 f"(the paper's); got {material!r}")
    material = dict(PAPER_MATERIAL if material is None else material)
    one_of("support", support, tuple(SUPPORTS))
    search_up_to = positive_finite("search_up_to", search_up_to, "omega_1")
    lengths = _numbers("lengths", lengths, "m")
    beams = [Beam(L=float(length), **material) for length in lengths]
    omega_1 = np.array([first_bending_frequency(b, support) for b in beams])
    speed = np.full((len(formulations), lengths.size), np.nan)
    kind = np.zeros(speed.shape, np.int8)
    for i, formulation in enumerate(formulations):
        for j, beam in enumerate(beams):
            speed[i, j], kind[i, j] = critical_speed(beam, support, formulation,
                                                     search_up_to * omega_1[j], modes,
                                                     constant_strain, body)
    over = lambda name, data: variable(name, data, over=("formulation",))  # noqa: E731
    ds = make_dataset(
        {"critical_speed": over("critical_speed", speed),
         "instability": variable("instability", kind, dims=("formulation", "L")),
         "ratio": over("ratio", speed / omega_1), "omega_1": omega_1},
        coords={"formulation": list(formulations), "L": lengths},
        attrs=dataset_attrs(f"sweepbeam critical speeds: {support} beam",
                            f"critical_speeds(support={support!r})"),
    )
    ds.attrs.update(support=support, search_up_to=search_up_to,
                    modes=np.array(as_modes(modes, support, constant_strain).as_tuple(), np.int32),
                    **material)
    return ds
