"""Why the elastica refuses the pinned beam: how far the held beam swings, measured with the exact
beam, and how close the proposed method (von Karman, converged modes) stays to it there.

    python sweeps/elastica_pinned.py            # ~10 min on 2 cores; docs/elastica.md quotes it
    python sweeps/elastica_pinned.py --workers 1

The inextensible elastica cannot carry a beam held at both ends: its load goes through the
membrane tension of the held ends.  This sweeps the range of the validity and stability grids
(Omega_s 1-12 rad/s, L 4-20 m, T_s 0-30 s; Table 1 material) with the exact beam and the
proposed method (axial modes condensed, classify's reference modes (4, 6, 5, 6)), and prints the
largest midpoint swing per L of the exact beam and the proposed method's error against it
(sweepbeam.classify.probe_error, a fraction of the exact peak), overall and per L.
"""
import argparse

import numpy as np

import sweepbeam as sb
from sweepbeam.classify import REFERENCE_MODES, probe_error

GRID = dict(omega_s=[float(w) for w in range(1, 13)], T_s=[0.0, 5.0, 15.0, 30.0],
            L=[4.0, 8.0, 12.0, 16.0, 20.0])
T_END = 35.0  # s: 5 s of steady spin after the slowest spin-up


def config(formulation):
    return dict(support="pinned", formulations=[formulation], t_end=T_END, history_interval=0.05,
                grid=GRID, modes=list(REFERENCE_MODES["pinned"]), axial="condensed")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args(argv)
    exact = sb.sweep(config("exact"), workers=args.workers, progress=False).isel(formulation=0)
    proposed = sb.sweep(config("proposed"), workers=args.workers,
                        progress=False).isel(formulation=0)
    error, _, _ = probe_error(proposed, exact)
    swing = np.maximum(abs(exact.u2_min), abs(exact.u2_max)) / exact.L
    n = swing.size
    print(f"{n} pinned spin-ups (Omega_s 1-12 rad/s, T_s 0-30 s, L 4-20 m), t_end {T_END:g} s")
    print(f"exact beam: diverged {int((exact.status != 0).sum())}; largest midpoint swing / L "
          f"{float(swing.max()):.4f} (at {swing.where(swing == swing.max(), drop=True).squeeze().coords})")
    e = error.values.reshape(-1)
    print(f"proposed {REFERENCE_MODES['pinned']} condensed against it: diverged "
          f"{int(np.sum(~np.isfinite(e)))}; error median {np.nanmedian(e):.2e}, 95th percentile "
          f"{np.nanpercentile(e, 95):.2e}, max {np.nanmax(e):.2e}; within 1 % in "
          f"{np.mean(e <= 0.01):.1%} of the scenes")
    print(f"{'L (m)':>6s} {'max swing/L':>12s} {'max error':>10s} {'within 1 %':>11s}")
    for length in GRID["L"]:
        s = swing.sel(L=length).values
        err = error.sel(L=length).values
        print(f"{length:6g} {np.nanmax(s):12.4f} {np.nanmax(err):10.2e} {np.mean(err <= 0.01):11.1%}")
    worst = error.where(error == error.max(), drop=True).squeeze()
    print(f"largest error at {worst.coords}; its swing / L "
          f"{float(swing.sel(omega_s=worst.omega_s, T_s=worst.T_s, L=worst.L)):.4f}")


if __name__ == "__main__":
    main()
