"""Maps judged against the truth: sweep all four formulations, classify them against the exact
beam swept on the same grid, draw.

    python sweeps/truth_maps.py                 # PNGs docs/truth-map-*.png (docs/stability.md)
    python sweeps/truth_maps.py --all-maps      # every L and T_s map, not only the docs' ones

The full-resolution maps of sweeps/stability_maps.py judge against the converged proposed method
(or the cantilever's against the elastica: --reference elastica, with the exact beam on a sample
of their pixels: --exact-sample), since the exact beam on their 40 000 scenes a support would
take hours; these coarser grids are where "inaccurate" means wrong against the truth itself.

Each support is swept over (Omega_s, T_s, L) with RK4 at its default step, classified against
the exact beam swept on the same grid (sweepbeam.classify's default reference), and mapped
(sweepbeam.maps).
The classified datasets are kept in --work (resumable: rerunning reuses finished sweeps); the
same maps come from `sweepbeam plot WORK/<support>.nc --reference WORK/<support>-reference.nc`.
"""
import argparse
import pathlib

import numpy as np

import sweepbeam as sb
from sweepbeam.classify import classify, reference_sweep, status_fractions
from sweepbeam.maps import plot_maps
from sweepbeam.netcdf import write_netcdf

MATERIAL = dict(rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7)  # Table 1 of the paper
# Grids sized for a few minutes here: Omega_s spans both sides of every critical speed, L spans
# a factor ~2.5 (critical speeds ~ 1/L^2 then move by ~6x), T_s from fast to the paper's 15 s.
GRIDS = {
    "cantilever": dict(omega_s=list(np.arange(1.0, 11.0)), T_s=[5.0, 10.0, 15.0, 20.0],
                       L=[6.0, 8.0, 10.0, 12.0, 14.0]),
    "pinned": dict(omega_s=list(np.arange(1.0, 11.0)), T_s=[5.0, 10.0, 15.0, 20.0],
                   L=[10.0, 15.0, 20.0, 25.0, 30.0]),
}
T_END = 25.0  # s: at least 5 s of steady spin after the slowest spin-up
# The maps shown in docs/stability.md: the paper's beam length and spin-up time.
DOC_MAPS = {"cantilever": dict(lengths=[10.0], spin_up_times=[15.0]),
            "pinned": dict(lengths=[20.0], spin_up_times=[15.0])}


def config(support):
    return dict(support=support, formulations=list(sb.FORMULATIONS), integrator="rk4",
                dt="auto", t_end=T_END, output_interval=0.05, grid=GRIDS[support],
                material=MATERIAL)


def classified(support, work, workers):
    results = work / f"{support}.nc"
    ds = sb.sweep(config(support), out=results, workers=workers)
    ref_path = work / f"{support}-reference.nc"
    reference = reference_sweep(ds, out=ref_path, workers=workers)
    out = classify(ds, reference=reference)
    write_netcdf(out, work / f"{support}-classified.nc")
    return out


def report(support, ds):
    print(f"\n{support}: fractions of scenes by status")
    for formulation in ds.formulation.values:
        fractions = status_fractions(ds, formulation=formulation)
        print(f"  {formulation:9s} " + "  ".join(f"{k} {v:5.1%}" for k, v in fractions.items()))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--docs", default="docs", help="folder of the PNG maps")
    parser.add_argument("--work", default="scratch/truth", help="folder of the netCDF results")
    parser.add_argument("--workers", type=int, default=None, help="worker threads")
    parser.add_argument("--all-maps", action="store_true", help="every L and T_s map")
    parser.add_argument("--support", choices=("cantilever", "pinned"), action="append")
    args = parser.parse_args(argv)
    work, docs = pathlib.Path(args.work), pathlib.Path(args.docs)
    work.mkdir(parents=True, exist_ok=True)
    for support in args.support or ("cantilever", "pinned"):
        ds = classified(support, work, args.workers)
        report(support, ds)
        which = {} if args.all_maps else DOC_MAPS[support]
        for path in plot_maps(ds, str(docs / f"truth-map-{support}"), **which):
            print(f"  map -> {path}")


if __name__ == "__main__":
    main()
