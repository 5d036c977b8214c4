"""Stability maps of a classified sweep: where each formulation and integrator can be trusted.

One figure per beam length over (Omega_s, T_s) and one per spin-up time over (Omega_s, L), one
panel per formulation: the status of every scene as colours, contours of the peak deflection
(solid) and of the error against the reference (dashed), and the critical speeds of the linear
analysis overlaid (the linear model's loss of stability; on the pinned beam also the proposed
formulation's buckling speed), for the beam with the sweep's body (hub, tip body, bending plane).
An auto panel marks the scenes whose own error estimate exceeded auto's tolerance and those it
ran on the exact beam.  A traced boundary (:func:`sweepbeam.trace_boundaries`) can be drawn over
the pixels: the status change bisected to its resolution, not to the grid's spacing.  Every
figure's title says what judged it: the reference and the peak tolerance (classify's), and auto's
tolerance where auto chose the models.

Any sweep the engine writes is drawn (:func:`map_view`): an axis of (omega_s, T_s, L) fixed in
``[scene]`` (or missing from the spin: T_s of a constant spin, drawn as 0) is a one-value axis of
the maps, and a dim beyond them (tip_mass, hub_radius, ...) is drawn at the value ``select``
picks, or refused naming the dims to select.
"""
import numbers
import os
import textwrap
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from .auto import AUTO
from .body import body_of
from .classify import SweepScenes, as_sweep, listed
from .engine._grid import UNITS, make_scene
from .formulations import ELASTICA, EXACT
from .plots import new_figure
from .stability import critical_speed
from .status import STATUS_NAMES

if TYPE_CHECKING:
    import xarray
    from matplotlib.axes import Axes

# ok, diverged, inaccurate, unstable_step, unverified (the reference diverged)
STATUS_COLOURS = ("#cfe8cf", "#d7301f", "#fdae61", "#7b3294", "#bdbdbd")
ERROR_LEVELS = (0.05, 0.2, 0.5)
STEP_LIMIT_STYLE = {"color": "#2d004b", "ls": "--", "lw": 1.8}
# The critical-speed curves over L are computed at this many lengths and drawn through them by
# interpolating log(speed) against log(L): they are close to speed ~ 1/L^2 (the bending scale).
CURVE_POINTS = 6
DRAWN_POINTS = 60
BOUNDARY_STYLE = {"color": "#1f78b4", "lw": 1.4, "marker": "o", "ms": 3.0, "mfc": "white"}
# Marks on an auto panel: its estimate beyond its tolerance, a scene run on the exact beam.
BEYOND_STYLE = {"marker": "x", "color": "k", "s": 22, "linewidths": 0.9}
EXACT_STYLE = {"marker": ".", "color": "0.15", "s": 14}
MAP_DIMS = ("formulation", "omega_s", "T_s", "L")


def map_view(ds: "xarray.Dataset | str | os.PathLike[str]",
             select: Mapping[str, float] | None = None,
             ) -> "tuple[xarray.Dataset, SweepScenes, dict[str, float]]":
    """(view, scenes, selected): the part of the sweep ``ds`` the maps draw, over exactly
    (formulation, omega_s, T_s, L); the :class:`~sweepbeam.classify.SweepScenes` of that part;
    and the values ``select`` (dim -> value) fixed, for the titles.

    A dim beyond the maps' is drawn at the value ``select`` gives it, or refused by a ValueError
    that names the dims to select; omega_s, T_s or L fixed in the sweep's [scene] is a one-value
    axis (T_s = 0 where the spin has none: constant spin); a spin without omega_s (a table) is
    refused.
    """
    ds = as_sweep("ds", ds)
    if select is not None and not isinstance(select, Mapping):
        raise TypeError(f"select must be a mapping of dim -> value (e.g. {{'tip_mass': 1.0}}); "
                        f"got {type(select).__name__}")
    select = dict(select or {})
    dims = [d for d in ds.status.dims if d != "formulation"]
    picked = {}
    for dim, value in select.items():
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise TypeError(f"select[{dim!r}] must be a number (a value of the dim); got "
                            f"{type(value).__name__} {value!r}")
        if dim not in dims:
            raise ValueError(f"select names {dim!r}, not a dim of the sweep (its dims: "
                             f"{', '.join(dims)})")
        values = ds[dim].values
        hit = np.flatnonzero(np.isclose(values, float(value), rtol=1e-9, atol=0.0))
        if hit.size == 0:
            raise ValueError(f"select {dim} = {value!r} is not on the sweep's grid ({dim}: "
                             f"{listed(values)} {UNITS.get(dim, '')})")
        picked[dim] = int(hit[0])
    # A dim of one value has one slice: drawn without asking.
    picked.update({d: 0 for d in dims if d not in MAP_DIMS and ds[d].size == 1})
    part = ds.isel(picked)
    extra = [d for d in part.status.dims if d not in MAP_DIMS]
    if extra:
        example = {d: float(part[d].values[0]) for d in extra}
        flags = " ".join(f"--select {d}={v:g}" for d, v in example.items())
        raise ValueError(f"the maps are drawn over (omega_s, T_s) and (omega_s, L); this sweep is "
                         f"also over {', '.join(extra)}: choose one value of each, e.g. "
                         f"select={example!r} (sweepbeam plot: {flags})")
    scenes = SweepScenes(part, "ds")
    spin = scenes.config.spin
    for axis in ("omega_s", "T_s", "L"):
        if axis in part.dims:
            continue
        if axis in scenes.fixed:
            value = scenes.fixed[axis]
        elif axis == "T_s" and spin == "constant":
            value = 0.0  # the maps' constant spin
        else:
            raise ValueError(f"the maps are drawn over omega_s; a sweep with spin = {spin!r} has "
                             f"no omega_s (its spin history is the table): classify it and draw "
                             f"it over its own axes, or sweep a spin with omega_s (spin_up, "
                             f"constant, slew, ripple)")
        part = (part.expand_dims(axis) if axis in part.coords else
                part.expand_dims({axis: [value]}))
    view = part.transpose(*MAP_DIMS, ...)
    selected = {dim: float(ds[dim].values[i]) for dim, i in picked.items()}
    return view, scenes, selected


def _critical_curve(ds, scenes, formulation, lengths):
    """The critical speed of ``formulation`` for each length, on the beam and body of the
    view's scenes (the other scalars at their first value)."""
    cfg = scenes.config
    values = scenes.grid.values((0,) * len(scenes.axes))
    modes = tuple(cfg.modes)  # the config's: an auto or exact sweep records none that ran
    top = 1.5 * float(ds.omega_s.max())
    speeds = []
    for length in lengths:
        scene = make_scene(cfg.support, cfg.t_end, cfg.spin, cfg.spin_table, cfg.bending,
                           {**values, "L": float(length)})
        speeds.append(critical_speed(scene.beam, cfg.support, formulation, top, modes,
                                     bool(ds.attrs.get("constant_strain", 1)),
                                     body_of(scene))[0])
    return np.array(speeds)


def _overlays(ds):
    """(label, style, formulation) of the critical-speed lines to draw."""
    lines = [("linear critical speed", {"color": "k", "ls": "-", "lw": 1.6}, "linear")]
    if ds.attrs["support"] == "pinned":
        lines.append(("proposed buckling speed", {"color": "k", "ls": ":", "lw": 1.6}, "proposed"))
    return lines


def _panel(ax, status, x, y, peak, error, marks):
    cmap = ListedColormap(STATUS_COLOURS)
    norm = BoundaryNorm(np.arange(-0.5, len(STATUS_NAMES)), cmap.N)
    ax.pcolormesh(x, y, status.T, cmap=cmap, norm=norm, shading="nearest")
    if x.size > 1 and y.size > 1:
        finite = np.isfinite(peak)
        if finite.sum() > 3 and np.nanmax(peak) > np.nanmin(peak):
            cs = ax.contour(x, y, peak.T, levels=5, colors="0.25", linewidths=0.8)
            ax.clabel(cs, fmt="%.2g m", fontsize=7)
        if error is not None and np.isfinite(error).sum() > 3:
            levels = [v for v in ERROR_LEVELS if np.nanmin(error) < v < np.nanmax(error)]
            if levels:
                ce = ax.contour(x, y, error.T, levels=levels, colors="tab:blue", linewidths=1.0,
                                linestyles="--")
                ax.clabel(ce, fmt=lambda v: f"{100 * v:.0f} %", fontsize=7)
    gx, gy = np.meshgrid(x, y, indexing="ij")
    for mask, style in ((marks.get("exact"), EXACT_STYLE), (marks.get("beyond"), BEYOND_STYLE)):
        if mask is not None and mask.any():
            ax.scatter(gx[mask], gy[mask], zorder=3, **style)


def draw_boundary(ax: "Axes", bounds: "xarray.Dataset", formulation: str, x: str = "omega_s",
                  y: str = "L", **selection: float) -> Line2D | None:
    """Draw the traced boundary of ``formulation`` on a map panel over (x, y).

    ``bounds``: a Dataset of :func:`sweepbeam.trace_boundaries` traced along x or y; ``selection``
    gives the value of its third axis (e.g. ``T_s=15``: a boundary traced at another T_s is not this
    map's).  Lines without a boundary leave a gap.  Returns the drawn line, or None when the
    formulation, the axes or the third axis's value do not match.
    """
    along = bounds.attrs["along"]
    if formulation not in bounds.formulation.values or along not in (x, y):
        return None
    other = y if along == x else x
    line = bounds.boundary.sel(formulation=formulation)
    try:
        line = line.sel(selection)
    except KeyError:
        return None
    if set(line.dims) != {other}:
        return None
    values = line[other].values
    xs, ys = (line.values, values) if along == x else (values, line.values)
    return ax.plot(xs, ys, **BOUNDARY_STYLE)[0]


def _figure(ds, panels, x, y, xlabel, ylabel, title, path, overlay, boundary_label=None):
    n = len(panels)
    cols = min(n, 2 if n == 4 else n)
    rows = int(np.ceil(n / cols))
    fig, axes = new_figure(rows, cols, figsize=(4.2 * cols + 0.5, 3.4 * rows + 0.9),
                           squeeze=False, sharex=True, sharey=True)
    for ax, (name, status, peak, error, marks) in zip(axes.flat, panels):
        _panel(ax, status, x, y, peak, error, marks)
        overlay(ax, name)
        ax.set_title(name, fontsize=10)
        ax.set_xlim(x.min() - 0.5 * _spacing(x), x.max() + 0.5 * _spacing(x))
        ax.set_ylim(y.min() - 0.5 * _spacing(y), y.max() + 0.5 * _spacing(y))
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel(xlabel)
    for ax in axes[:, 0]:
        ax.set_ylabel(ylabel)
    handles = [Patch(color=c, label=s) for c, s in zip(STATUS_COLOURS, STATUS_NAMES)]
    handles += [Line2D([], [], color="0.25", lw=0.8, label="peak |u2| (m)"),
                Line2D([], [], color="tab:blue", ls="--", lw=1.0,
                       label=f"error vs {ds.attrs.get('reference', 'reference')}")]
    handles += [Line2D([], [], label=label, **style) for label, style, _ in _overlays(ds)]
    if _step_limited(ds):
        handles.append(Line2D([], [], label="RK4 step limit", **STEP_LIMIT_STYLE))
    handles += _mark_handles(ds, panels)
    if boundary_label:
        handles.append(Line2D([], [], label=boundary_label, **BOUNDARY_STYLE))
    fig.legend(handles=handles, loc="outside lower center", ncol=min(4, 2 * cols), fontsize=8,
               frameon=False)
    fig.suptitle(_wrapped(title, fig.get_figwidth()), fontsize=10)
    fig.savefig(path, dpi=100)
    return path


def _wrapped(title, width_inches):
    """The title's lines wrapped to the figure's width (~14 characters an inch at 10 pt)."""
    width = max(40, int(14 * width_inches))
    return "\n".join(textwrap.fill(line, width) for line in title.split("\n"))


def _mark_handles(ds, panels):
    shown = {kind for *_, marks in panels for kind, mask in marks.items() if mask.any()}
    handles = []
    if "beyond" in shown:
        handles.append(Line2D([], [], ls="", marker="x", color="k",
                              label=f"auto: estimate > its tolerance {ds.attrs['tolerance']:g}"))
    if "exact" in shown:
        handles.append(Line2D([], [], ls="", marker=".", color="0.15",
                              label="auto ran the exact beam"))
    return handles


def _step_limited(ds):
    """Whether to draw where dt * omega_max crosses the RK4 limit (a classified sweep with a
    fixed modal row on RK4)."""
    return (ds.attrs.get("integrator") == "rk4" and "dt_omega_max" in ds
            and "rk4_step_limit" in ds.attrs and any(map(_fixed_modal, ds.formulation.values)))


def _fixed_modal(formulation):
    """A row whose scenes all ran the config's integrator at the config's step rule."""
    return str(formulation) not in (AUTO, EXACT, ELASTICA)


def _spacing(v):
    return float(np.min(np.diff(v))) if v.size > 1 else 1.0


def _marks(sub, formulation):
    """Boolean masks of the marks of an auto panel (none on a fixed formulation's)."""
    if formulation != AUTO:
        return {}
    marks = {}
    if "within_tolerance" in sub:
        marks["beyond"] = sub.within_tolerance.sel(formulation=formulation).values == 0
    if "model" in sub:
        names = sub.model.sel(formulation=formulation).values.astype(str)
        marks["exact"] = np.char.startswith(names, EXACT + " ")
    return marks


def _panels(ds, **selection):
    sub = ds.sel(**selection)
    peak = np.maximum(abs(sub.u2_min), abs(sub.u2_max))
    return [(str(f), sub.status.sel(formulation=f).values,
             peak.sel(formulation=f).values,
             sub.error.sel(formulation=f).values if "error" in sub else None,
             _marks(sub, str(f)))
            for f in sub.formulation.values]


def judged_by(ds):
    """What the statuses of ``ds`` were judged by: the reference and classify's peak tolerance,
    and auto's own tolerance where it chose the models (a line of a title)."""
    a = ds.attrs
    tolerance = a.get("peak_tolerance", a.get("classification_tolerance"))
    if tolerance is None:
        text = "statuses as the sweep stored them (ok / diverged, not classified)"
    else:
        reference = a.get("reference", "a reference")
        reference = "the exact beam" if reference == EXACT else reference
        text = (f"judged against {reference}: inaccurate beyond "
                f"{100 * float(tolerance):g} % of its peak |u2| (peak_tolerance)")
    if AUTO in ds.formulation.values:
        text += (f"; auto chose each model for tolerance {float(a['tolerance']):g} of the "
                 f"history (its estimate)")
    return text


def _setting(name, value):
    if isinstance(value, str):
        return f"{name} = {value}"
    return f"{name} = {value:g} {UNITS.get(name, '')}".rstrip()


def _title(ds, what, selected=None):
    """What the figure shows (its slice, the scenes' settings beyond the paper's, how the rows
    ran) and what judged it."""
    a = ds.attrs
    shared = SweepScenes(ds, "ds").config.canonical().get("scene", {})
    where = ", ".join([what] + [_setting(name, value) for name, value in
                                {**shared, **(selected or {})}.items()
                                if name not in ("omega_s", "T_s", "L", "spin_table")])
    runs = []
    if any(map(_fixed_modal, ds.formulation.values)):
        modes = " ".join(str(int(m)) for m in a["modes"])
        step = "auto dt" if a.get("dt_rule", "auto") == "auto" else f"dt = {a['dt_setting']:.3g} s"
        runs.append(f"{a['integrator']}, {step}, modes ({modes})")
    if EXACT in ds.formulation.values:
        runs.append("exact beam at its defaults")
    if AUTO in ds.formulation.values:
        runs.append("auto: a model per scene")
    return f"{a['support']} beam, {where}: {'; '.join(runs)}\n{judged_by(ds)}"


def _boundary_label(bounds):
    if bounds is None:
        return None
    a = bounds.attrs
    return (f"traced {a['traced_status']} boundary "
            f"(\u00b1{0.5 * a['resolution']:.1g} {bounds.boundary.attrs['units']})")


def plot_maps(ds: "xarray.Dataset | str | os.PathLike[str]", prefix: str,
              lengths: Sequence[float] | None = None,
              spin_up_times: Sequence[float] | None = None,
              boundaries: "xarray.Dataset | None" = None,
              select: Mapping[str, float] | None = None) -> list[str]:
    """Write the stability maps of the (classified) sweep ``ds``; returns the PNG paths.

    ``prefix``: path prefix; files are PREFIX-L{L}.png over (Omega_s, T_s) for each L (when
    T_s has several values) and PREFIX-Ts{T_s}.png over (Omega_s, L) for each T_s (when L has
    several values); a grid with a single T_s and a single L is drawn as the peak deflection over
    Omega_s (PREFIX-omega_s.png, :func:`plot_line`).  ``lengths``, ``spin_up_times``: draw only
    these of the maps (default all).  ``boundaries``: a Dataset of
    :func:`sweepbeam.trace_boundaries` to draw on every panel whose formulation, axes and
    third-axis value it covers (:func:`draw_boundary`).  ``select``: the value of each dim beyond
    (omega_s, T_s, L) to draw (:func:`map_view`).
    """
    ds, scenes, selected = map_view(ds, select)
    folder = os.path.dirname(os.path.abspath(prefix))
    os.makedirs(folder, exist_ok=True)
    lengths = _on_grid(ds, "L", "lengths", lengths)
    spin_up_times = _on_grid(ds, "T_s", "spin_up_times", spin_up_times)
    if ds.T_s.size == 1 and ds.L.size == 1:
        if ds.omega_s.size == 1:
            raise ValueError("the sweep needs several values of omega_s, T_s or L to map")
        return [plot_line(ds, f"{prefix}-omega_s.png", selected)]
    omega = ds.omega_s.values
    paths = []
    if ds.T_s.size > 1:
        for length in lengths:
            speeds = {f: _critical_curve(ds, scenes, f, [length])[0] for _, _, f in _overlays(ds)}

            def overlay(ax, formulation, speeds=speeds, length=length):
                for _, style, f in _overlays(ds):
                    if np.isfinite(speeds[f]):
                        ax.axvline(speeds[f], **style)
                if boundaries is not None:
                    draw_boundary(ax, boundaries, formulation, "omega_s", "T_s", L=length)

            paths.append(_figure(ds, _panels(ds, L=length), omega, ds.T_s.values,
                                 "final spin speed Omega_s (rad/s)", "spin-up time T_s (s)",
                                 _title(ds, f"L = {length:g} m", selected),
                                 f"{prefix}-L{length:g}.png", overlay,
                                 _boundary_label(boundaries)))
    if ds.L.size > 1:
        low, high = ds.L.values.min(), ds.L.values.max()
        computed = np.geomspace(low, high, CURVE_POINTS)
        drawn = np.geomspace(low, high, DRAWN_POINTS)
        curves = {}
        for _, _, f in _overlays(ds):
            speeds = _critical_curve(ds, scenes, f, computed)
            with np.errstate(divide="ignore", invalid="ignore"):
                curves[f] = np.exp(np.interp(np.log(drawn), np.log(computed), np.log(speeds)))

        def overlay(ax, formulation, t_s):
            for _, style, f in _overlays(ds):
                ax.plot(curves[f], drawn, **style)
            if _step_limited(ds) and _fixed_modal(formulation):
                # dt * omega_max does not depend on T_s: one line per formulation over (Omega_s, L).
                ratio = ds.dt_omega_max.sel(formulation=formulation)
                ratio = ratio.sel(T_s=t_s) if "T_s" in ratio.dims else ratio
                ratio = ratio.transpose("omega_s", "L")
                limit = ds.attrs["rk4_step_limit"]
                if float(ratio.min()) < limit < float(ratio.max()):
                    ax.contour(omega, ds.L.values, ratio.values.T, levels=[limit],
                               colors=STEP_LIMIT_STYLE["color"], linewidths=STEP_LIMIT_STYLE["lw"])
            if boundaries is not None:  # on top: it refines the pixels and the linear curve
                draw_boundary(ax, boundaries, formulation, "omega_s", "L", T_s=t_s)

        for t_s in spin_up_times:
            what = f"T_s = {t_s:g} s" if t_s > 0 else "constant spin"
            paths.append(_figure(ds, _panels(ds, T_s=t_s), omega, ds.L.values,
                                 "final spin speed Omega_s (rad/s)", "beam length L (m)",
                                 _title(ds, what, selected), f"{prefix}-Ts{t_s:g}.png",
                                 lambda ax, f, t_s=t_s: overlay(ax, f, t_s),
                                 _boundary_label(boundaries)))
    return paths


def _on_grid(ds, axis, name, values):
    """The values of ``axis`` to draw (default all), each one of the grid's."""
    grid = ds[axis].values
    if values is None:
        return grid
    chosen = [float(v) for v in np.atleast_1d(values)]
    missing = [v for v in chosen if not np.isclose(grid, v, rtol=1e-9, atol=0.0).any()]
    if missing:
        raise ValueError(f"{name} = {missing[0]:g} is not on the sweep's {axis} grid "
                         f"({listed(grid)} {UNITS[axis]})")
    return chosen


def plot_line(ds: "xarray.Dataset", path: "str | os.PathLike[str]",
              selected: Mapping[str, float] | None = None) -> "str | os.PathLike[str]":
    """The peak deflection of each formulation over Omega_s, marked by status: the map of a
    view (:func:`map_view`) with a single T_s and a single L."""
    fig, ax = new_figure(figsize=(7.5, 4.6))
    sub = ds.isel(T_s=0, L=0)
    peak = np.maximum(abs(sub.u2_min), abs(sub.u2_max))
    omega = sub.omega_s.values
    for f in sub.formulation.values:
        values = peak.sel(formulation=f).values
        line, = ax.plot(omega, values, lw=1.2, label=str(f))
        fill = np.array([STATUS_COLOURS[int(code)] for code in sub.status.sel(formulation=f).values])
        finite = np.isfinite(values)
        ax.scatter(omega[finite], values[finite], c=fill[finite], edgecolors=line.get_color(),
                   zorder=3, s=36)
        # A run that blew up has no peak: marked on the top edge, not at a made-up value.
        ax.scatter(omega[~finite], np.full((~finite).sum(), 0.97), c=fill[~finite], marker="X",
                   edgecolors=line.get_color(), zorder=3, s=60, transform=ax.get_xaxis_transform())
    for code, name in enumerate(STATUS_NAMES):
        ax.scatter([], [], c=STATUS_COLOURS[code], edgecolors="0.3", label=name)
    ax.set_xlabel("final spin speed Omega_s (rad/s)")
    ax.set_ylabel("peak |u2| of the probe (m); X on top: blew up")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    t_s = float(sub.T_s)
    spin = f"T_s = {t_s:g} s" if t_s > 0 else "constant spin"
    ax.set_title(_wrapped(_title(ds, f"L = {float(sub.L):g} m, {spin}", selected),
                          1.2 * fig.get_figwidth()), fontsize=9)
    fig.savefig(path, dpi=100)
    return path
