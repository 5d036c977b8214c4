"""Where the von Karman strain stops holding: every formulation's error against the exact beam
versus how far the beam swings.

    python sweeps/validity.py                  # ~2 min on 2 cores; docs/validity.png
    python sweeps/validity.py --workers 1

Sweeps fast and slow spin-ups of cantilevers (Table 1 material) with the four modal formulations
(RK4, default steps, the paper's modes), the elastica (its defaults) and the exact beam
(EXACT_ELEMENTS elements: its default 16 is 4e-4 off at swings of about L, docs/exact.md, which
the elastica's row would show as its own error), measures each scene's error against
the exact beam (sweepbeam.classify.probe_error: the larger of the history error during the
spin-up and the error of the extremes and steady statistics after it, as a fraction of the
exact peak), and plots it against the exact beam's peak tip deflection / L and its peak tip
rotation.  Prints, per formulation, the largest peak deflection / L (and rotation) below which
every scene stays within 1 % and 5 %: for the proposed method that is the validity limit of its
von Karman strain.  Diverged scenes are drawn at the top of the plot.
"""
import argparse
import pathlib

import numpy as np

import sweepbeam as sb
from sweepbeam import exact
from sweepbeam.classify import probe_error, validity_limit
from sweepbeam.engine import resolve_config
from sweepbeam.engine._plan import ScenePlan
from sweepbeam.plots import new_figure

GRID = dict(omega_s=[1.0, 2.0, 3.0, 4.0, 6.0, 8.0], T_s=[5.0, 15.0],
            L=[6.0, 8.0, 10.0, 12.0, 14.0])
T_END = 20.0
LIMITS = (0.01, 0.05)
EXACT_ELEMENTS = 32
# The rows of the table and chart: every modal formulation and the elastica.
COMPARED = tuple(sb.FORMULATIONS) + ("elastica",)
DIVERGED_AT = 3.0  # where diverged scenes are drawn (error axis)


def config():
    return dict(support="cantilever", formulations=list(COMPARED) + ["exact"],
                t_end=T_END, output_interval=0.05, grid=GRID, elements=EXACT_ELEMENTS)


def errors(workers):
    result = sb.sweep(config(), workers=workers, progress=False)
    truth = result.sel(formulation="exact")
    error, _, _ = probe_error(result, truth)
    swing = (np.maximum(abs(truth.u2_min), abs(truth.u2_max)) / truth.L)
    return result, error, swing


def peak_rotations():
    """The exact beam's peak tip rotation (deg) of every scene, in the sweep's scene order (the
    sweep's dataset does not carry it: one batch through the exact kernel here)."""
    plan = ScenePlan(resolve_config(config()))
    per_formulation = plan.n_scenes // plan.shape[0]
    start = (plan.shape[0] - 1) * per_formulation  # exact is the last formulation
    job = plan.job(start, start + per_formulation)
    out = exact.integrate_exact(exact.build_mesh("cantilever", EXACT_ELEMENTS), job["c_axial"],
                                job["c_bending"], job["drive"], job["table"], job["dt"],
                                job["stride"], job["L"], job["n_out"], record=False)
    return np.degrees(out["rotation_peak"])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", default=str(pathlib.Path(__file__).parent.parent / "docs"
                                             / "validity.png"))
    args = parser.parse_args(argv)
    result, error, swing = errors(args.workers)
    x = swing.values.reshape(-1)
    rotation = peak_rotations()
    fig, axes = new_figure(1, 2, figsize=(11.0, 4.6), sharey=True)
    print(f"{x.size} cantilever spin-ups; exact peak deflection / L from {x.min():.3g} to "
          f"{x.max():.3g}, peak tip rotation from {rotation.min():.3g} to {rotation.max():.3g} deg")
    print(f"{'formulation':12s} {'within 1 % up to swing/L':>25s} {'(rotation)':>11s} "
          f"{'within 5 % up to':>17s} {'(rotation)':>11s} {'diverged':>9s}")
    for formulation in COMPARED:
        e = error.sel(formulation=formulation).values.reshape(-1)
        diverged = ~np.isfinite(e)
        for ax, abscissa in zip(axes, (x, rotation)):
            ax.scatter(abscissa[~diverged], np.maximum(e[~diverged], 1e-5), s=14,
                       label=formulation)
            if diverged.any():
                ax.scatter(abscissa[diverged], np.full(diverged.sum(), DIVERGED_AT), s=24,
                           marker="x", color=ax.collections[-1].get_facecolor()[0])
        cells = []
        for limit in LIMITS:
            cells += [validity_limit(e, x, limit), validity_limit(e, rotation, limit)]
        print(f"{formulation:12s} {cells[0]:>25.3g} {cells[1]:>9.3g} d {cells[2]:>17.3g} "
              f"{cells[3]:>9.3g} d {diverged.sum():>9d}")
    for ax in axes:
        for limit in LIMITS:
            ax.axhline(limit, color="0.5", lw=0.8, ls="--")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.grid(alpha=0.3, which="both")
    axes[0].set_xlabel("peak tip deflection / L of the exact beam")
    axes[1].set_xlabel("peak tip rotation of the exact beam (deg)")
    axes[0].set_ylabel("error against the exact beam / its peak")
    axes[1].legend(loc="lower right")
    fig.suptitle(f"cantilever spin-ups (x: diverged, drawn at {DIVERGED_AT:g}); "
                 "dashed: 1 % and 5 %")
    fig.savefig(args.out, dpi=120)
    print(f"chart -> {args.out}")


if __name__ == "__main__":
    main()
