"""PNG figures: probe histories (more figures live with the analyses that make them)."""
import os
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

from matplotlib.figure import Figure

if TYPE_CHECKING:
    import numpy as np
    import xarray
    from matplotlib.axes import Axes


def new_figure(nrows: int = 1, ncols: int = 1, figsize: tuple[float, float] = (7.5, 4.2),
               **subplots: object) -> "tuple[Figure, Axes | np.ndarray]":
    """A figure outside pyplot: it needs no GUI backend, switches none (a notebook's inline
    backend keeps working), holds no global state (safe in worker threads) and is freed with its
    last reference.  Returns (figure, axes) like ``plt.subplots``."""
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.subplots(nrows, ncols, **subplots)


def plot_histories(datasets: "Iterable[xarray.Dataset]", path: "str | os.PathLike[str]",
                   title: str | None = None,
                   labels: Sequence[str] | None = None) -> "str | os.PathLike[str]":
    """Plot u2_probe against time for one or more ``simulate`` datasets into ``path``.

    A diverged run is drawn up to where it left the plot's range and labelled as diverged.
    """
    datasets = list(datasets)
    labels = labels or [ds.attrs["formulation"] for ds in datasets]
    fig, ax = new_figure()
    finite = [ds.u2_probe.where(ds.attrs["status"] == "ok") for ds in datasets]
    span = max((float(abs(f).max()) for f in finite if f.notnull().any()), default=1.0)
    for ds, label in zip(datasets, labels):
        u2 = ds.u2_probe
        if ds.attrs["status"] != "ok":
            label = f"{label} (diverged)"
            u2 = u2.where(abs(u2) <= 1.5 * span)
        ax.plot(ds.time, u2, label=label, lw=1.4)
    ax.set_ylim(-1.15 * span, 1.15 * span)
    ax.set_xlabel("time t (s)")
    first = datasets[0].attrs
    probe = "free end" if first["support"] == "cantilever" else "midpoint"
    ax.set_ylabel(f"lateral deflection u2 at the {probe} (m)")
    ax.axhline(0.0, color="0.7", lw=0.6)
    ax.grid(alpha=0.3)
    ax.legend(loc="best")
    ax.set_title(title or f"{first['support']}, L = {first['L']:g} m, "
                 f"Omega_s = {first['omega_s']:g} rad/s, T_s = {first['T_s']:g} s")
    fig.savefig(path, dpi=120)
    return path
