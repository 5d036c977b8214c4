"""Stability maps of a classified sweep: where each formulation and integrator can be trusted.

One figure per beam length over (Omega_s, T_s) and one per spin-up time over (Omega_s, L), one
panel per formulation: the status of every scene as colours, contours of the peak deflection
(solid) and of the error against the reference (dashed), and the critical speeds of the linear
analysis overlaid (the linear model's loss of stability; on the pinned beam also the proposed
formulation's buckling speed).  A traced boundary (:func:`sweepbeam.trace_boundaries`) can be
drawn over the pixels: the status change bisected to its resolution, not to the grid's spacing.
"""
import os

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from .plots import new_figure
from .scenes import Beam
from .status import STATUS_NAMES
from .stability import critical_speed

# ok, diverged, inaccurate, unstable_step, unverified (the reference diverged)
STATUS_COLOURS = ("#cfe8cf", "#d7301f", "#fdae61", "#7b3294", "#bdbdbd")
ERROR_LEVELS = (0.05, 0.2, 0.5)
STEP_LIMIT_STYLE = dict(color="#2d004b", ls="--", lw=1.8)
# The critical-speed curves over L are computed at this many lengths and drawn through them by
# interpolating log(speed) against log(L): they are close to speed ~ 1/L^2 (the bending scale).
CURVE_POINTS = 6
DRAWN_POINTS = 60
BOUNDARY_STYLE = dict(color="#1f78b4", lw=1.4, marker="o", ms=3.0, mfc="white")


def _critical_curve(ds, formulation, lengths):
    material = {name: float(ds.attrs[name]) for name in ("rho", "E", "A", "I")}
    modes = tuple(int(m) for m in ds.attrs["modes"])
    top = 1.5 * float(ds.omega_s.max())
    speeds = [critical_speed(Beam(L=float(length), **material), ds.attrs["support"], formulation,
                             top, modes, bool(ds.attrs.get("constant_strain", 1)))[0]
              for length in lengths]
    return np.array(speeds)


def _overlays(ds):
    """(label, style, formulation) of the critical-speed lines to draw."""
    lines = [("linear critical speed", dict(color="k", ls="-", lw=1.6), "linear")]
    if ds.attrs["support"] == "pinned":
        lines.append(("proposed buckling speed", dict(color="k", ls=":", lw=1.6), "proposed"))
    return lines


def _panel(ax, status, x, y, peak, error):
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


def draw_boundary(ax, bounds, formulation, x="omega_s", y="L", **selection):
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
    fig, axes = new_figure(rows, cols, figsize=(4.2 * cols + 0.5, 3.4 * rows + 0.6),
                           squeeze=False, sharex=True, sharey=True)
    for ax, (name, status, peak, error) in zip(axes.flat, panels):
        _panel(ax, status, x, y, peak, error)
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
                Line2D([], [], color="tab:blue", ls="--", lw=1.0, label="error vs reference")]
    handles += [Line2D([], [], label=label, **style) for label, style, _ in _overlays(ds)]
    if _step_limited(ds):
        handles.append(Line2D([], [], label="RK4 step limit", **STEP_LIMIT_STYLE))
    if boundary_label:
        handles.append(Line2D([], [], label=boundary_label, **BOUNDARY_STYLE))
    fig.legend(handles=handles, loc="outside lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=11)
    fig.savefig(path, dpi=100)
    return path


def _step_limited(ds):
    """Whether to draw where dt * omega_max crosses the RK4 limit (a classified RK4 sweep)."""
    return ds.attrs.get("integrator") == "rk4" and "dt_omega_max" in ds and "rk4_step_limit" in ds.attrs


def _spacing(v):
    return float(np.min(np.diff(v))) if v.size > 1 else 1.0


def _panels(ds, **selection):
    sub = ds.sel(**selection)
    peak = np.maximum(abs(sub.u2_min), abs(sub.u2_max))
    return [(str(f), sub.status.sel(formulation=f).values,
             peak.sel(formulation=f).values,
             sub.error.sel(formulation=f).values if "error" in sub else None)
            for f in sub.formulation.values]


def _title(ds, what):
    a = ds.attrs
    modes = " ".join(str(int(m)) for m in a["modes"])
    step = "auto dt" if a.get("dt_rule", "auto") == "auto" else f"dt = {a['dt_setting']:.3g} s"
    return f"{a['support']} beam, {what}: {a['integrator']}, {step}, modes ({modes})"


def _boundary_label(bounds):
    if bounds is None:
        return None
    a = bounds.attrs
    return (f"traced {a['traced_status']} boundary "
            f"(\u00b1{0.5 * a['resolution']:.1g} {bounds.boundary.attrs['units']})")


def plot_maps(ds, prefix, lengths=None, spin_up_times=None, boundaries=None):
    """Write the stability maps of the (classified) sweep ``ds``; returns the PNG paths.

    ``prefix``: path prefix; files are PREFIX-L{L}.png over (Omega_s, T_s) for each L (when
    T_s has several values) and PREFIX-Ts{T_s}.png over (Omega_s, L) for each T_s (when L has
    several values).  ``lengths``, ``spin_up_times``: draw only these of the maps (default all).
    ``boundaries``: a Dataset of :func:`sweepbeam.trace_boundaries` to draw on every panel whose
    formulation, axes and third-axis value it covers (:func:`draw_boundary`).
    """
    folder = os.path.dirname(os.path.abspath(prefix))
    os.makedirs(folder, exist_ok=True)
    omega = ds.omega_s.values
    paths = []
    if ds.T_s.size > 1:
        for length in (ds.L.values if lengths is None else lengths):
            speeds = {f: _critical_curve(ds, f, [length])[0] for _, _, f in _overlays(ds)}

            def overlay(ax, formulation, speeds=speeds, length=length):
                for _, style, f in _overlays(ds):
                    if np.isfinite(speeds[f]):
                        ax.axvline(speeds[f], **style)
                if boundaries is not None:
                    draw_boundary(ax, boundaries, formulation, "omega_s", "T_s", L=length)

            paths.append(_figure(ds, _panels(ds, L=length), omega, ds.T_s.values,
                                 "final spin speed Omega_s (rad/s)", "spin-up time T_s (s)",
                                 _title(ds, f"L = {length:g} m"), f"{prefix}-L{length:g}.png",
                                 overlay, _boundary_label(boundaries)))
    if ds.L.size > 1:
        low, high = ds.L.values.min(), ds.L.values.max()
        computed = np.geomspace(low, high, CURVE_POINTS)
        drawn = np.geomspace(low, high, DRAWN_POINTS)
        curves = {}
        for _, _, f in _overlays(ds):
            speeds = _critical_curve(ds, f, computed)
            with np.errstate(divide="ignore", invalid="ignore"):
                curves[f] = np.exp(np.interp(np.log(drawn), np.log(computed), np.log(speeds)))

        def overlay(ax, formulation, t_s):
            for _, style, f in _overlays(ds):
                ax.plot(curves[f], drawn, **style)
            if _step_limited(ds):
                # dt * omega_max does not depend on T_s: one line per formulation over (Omega_s, L).
                ratio = ds.dt_omega_max.sel(formulation=formulation).transpose("omega_s", "L")
                if float(ratio.min()) < ds.attrs["rk4_step_limit"] < float(ratio.max()):
                    ax.contour(omega, ds.L.values, ratio.values.T, levels=[ds.attrs["rk4_step_limit"]],
                               colors=STEP_LIMIT_STYLE["color"], linewidths=STEP_LIMIT_STYLE["lw"])
            if boundaries is not None:  # on top: it refines the pixels and the linear curve
                draw_boundary(ax, boundaries, formulation, "omega_s", "L", T_s=t_s)

        for t_s in (ds.T_s.values if spin_up_times is None else spin_up_times):
            what = f"T_s = {t_s:g} s" if t_s > 0 else "constant spin"
            paths.append(_figure(ds, _panels(ds, T_s=t_s), omega, ds.L.values,
                                 "final spin speed Omega_s (rad/s)", "beam length L (m)",
                                 _title(ds, what), f"{prefix}-Ts{t_s:g}.png",
                                 lambda ax, f, t_s=t_s: overlay(ax, f, t_s),
                                 _boundary_label(boundaries)))
    if not paths:
        raise ValueError("the sweep needs several values of T_s or of L (and of omega_s) to map")
    return paths
