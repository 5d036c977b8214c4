"""How close the elastica stays to the exact beam, converged, on the validity grid: its error
against the swing, for several mode counts and Gauss points (docs/elastica.md quotes the tables).

    python sweeps/elastica_validity.py                       # ~10 min on 2 busy cores
    python sweeps/elastica_validity.py --work out/elastica-validity --workers 1

The 60 cantilever spin-ups of sweeps/validity.py (L 6-14 m, Omega_s 1-8 rad/s, T_s 5 and 15 s,
t_end 20 s, Table 1 material).  The reference is the exact beam at REFERENCE_ELEMENTS elements
(its default 16 is 4e-4 off at swings of about L, docs/exact.md); a second exact run at twice
those on the largest swings says how converged it is.  Errors are
sweepbeam.classify.probe_error's (the history during the spin-up, the extremes and steady
statistics after it, as a fraction of the exact peak), against the exact beam's peak tip
deflection / L.  The sweeps are kept in --work (rerunning reuses them).
"""
import argparse
import pathlib

import numpy as np

import sweepbeam as sb
from sweepbeam.classify import probe_error

GRID = dict(omega_s=[1.0, 2.0, 3.0, 4.0, 6.0, 8.0], T_s=[5.0, 15.0],
            L=[6.0, 8.0, 10.0, 12.0, 14.0])
T_END = 20.0
REFERENCE_ELEMENTS = 32
# (mode count, Gauss points or None for the default) of the elastica runs
RUNS = [(4, None), (6, None), (8, None), (8, 22), (10, None)]
SWINGS = (0.25, 0.5, 0.75, 1.0)  # the swing / L bounds of the table's columns


def config(formulation, **options):
    return dict(support="cantilever", formulations=[formulation], t_end=T_END,
                output_interval=0.05, grid=GRID, **options)


def swept(name, cfg, work, workers):
    return sb.sweep(cfg, out=work / f"{name}.nc", workers=workers,
                    progress=False).isel(formulation=0)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--work", default="out/elastica-validity")
    args = parser.parse_args(argv)
    work = pathlib.Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    exact = swept(f"exact-{REFERENCE_ELEMENTS}",
                  config("exact", elements=REFERENCE_ELEMENTS), work, args.workers)
    swing = (np.maximum(abs(exact.u2_min), abs(exact.u2_max)) / exact.L)
    x = swing.values.reshape(-1)
    print(f"{x.size} cantilever spin-ups; exact ({REFERENCE_ELEMENTS} elements) peak swing / L "
          f"from {x.min():.3g} to {x.max():.3g}")
    # The reference's own convergence, on the grid's largest swings (L = 14 m).
    finer = swept(f"exact-{2 * REFERENCE_ELEMENTS}-L14",
                  dict(config("exact", elements=2 * REFERENCE_ELEMENTS),
                       grid=dict(GRID, L=[14.0])), work, args.workers)
    self_error, _, _ = probe_error(exact.sel(L=[14.0]), finer)
    print(f"reference against {2 * REFERENCE_ELEMENTS} elements at L = 14 m (swings up to "
          f"{float(swing.sel(L=14.0).max()):.2f} L): error up to "
          f"{float(self_error.max()):.1e} of the peak")
    header = " | ".join(f"swing <= {s:g} L" for s in SWINGS)
    print(f"\n| modes | points | {header} | diverged | kernel (ms, mean) |")
    print("|" + "---|" * (len(SWINGS) + 4))
    for modes, points in RUNS:
        options = dict(elastica_modes=modes, **({} if points is None else {"quadrature": points}))
        name = f"elastica-{modes}" + ("" if points is None else f"-{points}")
        result = swept(name, config("elastica", **options), work, args.workers)
        error, _, _ = probe_error(result, exact)
        e = error.values.reshape(-1)
        cells = [f"{np.nanmax(np.where(x <= s, e, np.nan)):.1e}" for s in SWINGS]
        shown = points or sb.elastica.default_quadrature(modes)
        print(f"| {modes} | {shown} | " + " | ".join(cells)
              + f" | {int(np.sum(~np.isfinite(e)))} | {1e3 * float(result.kernel_time.mean()):.2f} |")


if __name__ == "__main__":
    main()
