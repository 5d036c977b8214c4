"""Where the integrator, not the physics, fails: one fixed step over a grid of beam lengths.

    python sweeps/stability_steps.py        # PNGs into docs/

With a fixed dt, dt * omega_max grows as 1/L (the highest, axial, frequency is ~ sqrt(EA/rho)/L):
RK4 blows up on the short beams, beyond its limit 2 sqrt(2) (classified ``unstable_step``),
while Newmark's average-acceleration rule runs the same grid with the same step to the end.
"""
import argparse
import pathlib

import numpy as np

import sweepbeam as sb
from sweepbeam.classify import status_fractions
from sweepbeam.maps import plot_maps

DT = 8e-4  # s: at the 10 m beam dt * omega_max = 1.8; the RK4 limit is crossed at L = 6.4 m
# output_interval: a whole number of steps (50), so that t_end is a whole number of samples.
CONFIG = dict(support="cantilever", formulations=["linear", "proposed"], dt=DT, t_end=15.0,
              output_interval=0.04,
              grid=dict(omega_s=list(np.arange(1.0, 11.0)), T_s=[10.0],
                        L=[3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 14.0]))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--docs", default="docs", help="folder of the PNG maps")
    parser.add_argument("--workers", type=int, default=None, help="worker threads")
    args = parser.parse_args(argv)
    docs = pathlib.Path(args.docs)
    runs = {name: sb.sweep(dict(CONFIG, integrator=name), workers=args.workers, progress=False)
            for name in ("rk4", "newmark")}
    # Both integrators are judged against the RK4 run at the default step of the proposed method.
    reference = sb.sweep(dict(CONFIG, formulations=["proposed"], dt="auto", integrator="rk4"),
                         workers=args.workers, progress=False)
    for name, result in runs.items():
        ds = sb.classify(result, reference=reference)
        for formulation in ds.formulation.values:
            fractions = status_fractions(ds, formulation=formulation)
            print(f"{name:8s} {formulation:9s} " + "  ".join(f"{k} {v:5.1%}" for k, v in fractions.items()))
        limited = ds.dt_omega_max.sel(formulation="proposed", omega_s=1.0)
        print("  dt * omega_max by L: " + ", ".join(f"{l:g} m: {r:.2f}" for l, r in
                                                    zip(limited.L.values, limited.values)))
        for path in plot_maps(ds, str(docs / f"stability-steps-{name}")):
            print(f"  map -> {path}")


if __name__ == "__main__":
    main()
