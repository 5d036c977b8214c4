"""Where the von Karman strain stops holding: every formulation's error against the exact beam
versus how far the beam swings.

    python sweeps/validity.py                  # ~2 min on 2 cores; docs/validity.png
    python sweeps/validity.py --workers 1

Sweeps fast and slow spin-ups of cantilevers (Table 1 material) with the four modal formulations
(RK4, default steps, the paper's modes) and the exact beam, measures each scene's error against
the exact beam (sweepbeam.classify.probe_error: the larger of the history error during the
spin-up and the error of the extremes and steady statistics after it, as a fraction of the
exact peak), and plots it against the exact beam's peak tip deflection / L.  Prints, per
formulation, the largest peak deflection / L below which every scene stays within 1 % and 5 %:
for the proposed method that is the validity limit of its von Karman strain.  Diverged scenes
are drawn at the top of the plot.
"""
import argparse
import pathlib

import numpy as np

import sweepbeam as sb
from sweepbeam.classify import probe_error
from sweepbeam.plots import new_figure

GRID = dict(omega_s=[1.0, 2.0, 3.0, 4.0, 6.0, 8.0], T_s=[5.0, 15.0],
            L=[6.0, 8.0, 10.0, 12.0, 14.0])
T_END = 20.0
LIMITS = (0.01, 0.05)
DIVERGED_AT = 3.0  # where diverged scenes are drawn (error axis)


def errors(workers):
    config = dict(support="cantilever", formulations=list(sb.FORMULATIONS) + ["exact"],
                  t_end=T_END, history_interval=0.05, grid=GRID)
    result = sb.sweep(config, workers=workers, progress=False)
    truth = result.sel(formulation="exact")
    error, _, _ = probe_error(result, truth)
    swing = (np.maximum(abs(truth.u2_min), abs(truth.u2_max)) / truth.L)
    return result, error, swing


def validity_limit(error, swing, limit):
    """The largest swing below which every scene of the formulation is within ``limit``
    (diverged scenes count as beyond it); NaN if even the smallest fails."""
    order = np.argsort(swing)
    bad = ~(error[order] <= limit)
    if not bad.any():
        return float(swing[order][-1])
    first = np.argmax(bad)
    return float(swing[order][first - 1]) if first > 0 else float("nan")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", default=str(pathlib.Path(__file__).parent.parent / "docs"
                                             / "validity.png"))
    args = parser.parse_args(argv)
    result, error, swing = errors(args.workers)
    x = swing.values.reshape(-1)
    fig, ax = new_figure(figsize=(7.5, 4.6))
    print(f"{result.sizes['omega_s'] * result.sizes['T_s'] * result.sizes['L']} cantilever "
          f"spin-ups; exact peak deflection / L from {x.min():.3g} to {x.max():.3g}")
    print(f"{'formulation':12s} {'max swing/L within 1 %':>24s} {'within 5 %':>12s} "
          f"{'diverged':>9s}")
    for formulation in sb.FORMULATIONS:
        e = error.sel(formulation=formulation).values.reshape(-1)
        diverged = ~np.isfinite(e)
        ax.scatter(x[~diverged], np.maximum(e[~diverged], 1e-5), s=14, label=formulation)
        if diverged.any():
            ax.scatter(x[diverged], np.full(diverged.sum(), DIVERGED_AT), s=24, marker="x",
                       color=ax.collections[-1].get_facecolor()[0])
        limits = [validity_limit(e, x, limit) for limit in LIMITS]
        print(f"{formulation:12s} {limits[0]:>24.3g} {limits[1]:>12.3g} {diverged.sum():>9d}")
    for limit in LIMITS:
        ax.axhline(limit, color="0.5", lw=0.8, ls="--")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("peak tip deflection / L of the exact beam")
    ax.set_ylabel("error against the exact beam / its peak")
    ax.set_title(f"cantilever spin-ups (x: diverged, drawn at {DIVERGED_AT:g}); "
                 "dashed: 1 % and 5 %")
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="lower right")
    fig.savefig(args.out, dpi=120)
    print(f"chart -> {args.out}")


if __name__ == "__main__":
    main()
