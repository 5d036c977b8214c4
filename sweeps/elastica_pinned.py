"""Why the elastica refuses the pinned beam: how far the held beam swings, measured with the exact
beam, and how close the proposed method (von Karman, converged modes) stays to it there.

    python sweeps/elastica_pinned.py            # ~40 min on 2 busy cores; docs/elastica.md
    python sweeps/elastica_pinned.py --workers 1 --work out/elastica-pinned

The inextensible elastica cannot carry a beam held at both ends: its load goes through the
membrane tension of the held ends.  This sweeps the range of the validity and stability grids
(Omega_s 1-12 rad/s, L 4-20 m, T_s 0-30 s; Table 1 material) with the exact beam and the
proposed method (axial modes condensed, classify's reference modes (4, 6, 5, 6)), and prints the
largest midpoint swing per L of the exact beam and the proposed method's error against it
(sweepbeam.classify.probe_error, a fraction of the exact peak), overall and per L.
"""
import argparse
import pathlib

import numpy as np

import sweepbeam as sb
from sweepbeam.classify import REFERENCE_MODES, probe_error

GRID = dict(omega_s=[float(w) for w in range(1, 13)], T_s=[0.0, 5.0, 15.0, 30.0],
            L=[4.0, 8.0, 12.0, 16.0, 20.0])
T_END = 35.0  # s: 5 s of steady spin after the slowest spin-up


def config(formulation):
    return dict(support="pinned", formulations=[formulation], t_end=T_END, history_interval=0.05,
                grid=GRID, modes=list(REFERENCE_MODES["pinned"]), axial="condensed")


def swept(formulation, work, workers):
    """The sweep of one formulation, kept in ``work`` (rerunning reuses it)."""
    out = work / f"pinned-{formulation}.nc"
    return sb.sweep(config(formulation), out=out, workers=workers,
                    progress=False).isel(formulation=0)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--work", default="out/elastica-pinned",
                        help="folder for the two sweeps (reused when rerun)")
    args = parser.parse_args(argv)
    work = pathlib.Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    exact = swept("exact", work, args.workers)
    proposed = swept("proposed", work, args.workers)
    error, _, _ = probe_error(proposed, exact)
    swing = np.maximum(abs(exact.u2_min), abs(exact.u2_max)) / exact.L
    print(f"{swing.size} pinned spin-ups (Omega_s 1-12 rad/s, T_s 0-30 s, L 4-20 m), "
          f"t_end {T_END:g} s")
    at = swing.argmax(...)
    print(f"exact beam: diverged {int((exact.status != 0).sum())}; largest midpoint swing / L "
          f"{float(swing.max()):.4f} (Omega_s = {float(swing.omega_s[at['omega_s']]):g} rad/s, "
          f"T_s = {float(swing.T_s[at['T_s']]):g} s, L = {float(swing.L[at['L']]):g} m)")
    # Past its buckling speed the held beam settles in one of two mirror-image wells, and which
    # one is decided by the spin-up's history: a run in the other well is "wrong" by twice its
    # amplitude whatever its strain model, so those are counted apart.
    settled = proposed.T_s < T_END
    mirrored = (np.sign(proposed.steady_mean) != np.sign(exact.steady_mean)) & settled & (
        abs(exact.steady_mean) > 0.5 * np.maximum(abs(exact.u2_min), abs(exact.u2_max)))
    e = error.values.reshape(-1)
    same = ~mirrored.values.reshape(-1)
    print(f"proposed {REFERENCE_MODES['pinned']} condensed against it: diverged "
          f"{int(np.sum(~np.isfinite(e)))}; settled in the mirror-image well "
          f"{int(np.sum(~same))} scenes")
    for label, pick in (("all scenes", np.ones_like(same)), ("same well", same)):
        err = e[pick]
        print(f"  {label:10s} ({pick.sum():3d}): error median {np.nanmedian(err):.2e}, 90th "
              f"percentile {np.nanpercentile(err, 90):.2e}, max {np.nanmax(err):.2e}; within "
              f"1 % in {np.mean(err <= 0.01):.1%}")
    print(f"{'L (m)':>6s} {'max swing/L':>12s} {'max error, same well':>21s} {'within 1 %':>11s}")
    for length in GRID["L"]:
        s = swing.sel(L=length).values
        err = error.where(~mirrored).sel(L=length).values
        print(f"{length:6g} {np.nanmax(s):12.4f} {np.nanmax(err):21.2e} "
              f"{np.mean(err[np.isfinite(err)] <= 0.01):11.1%}")
    worst = error.where(~mirrored)
    at = worst.fillna(-1.0).argmax(...)
    print(f"largest same-well error {float(worst.max()):.2e} at Omega_s = "
          f"{float(worst.omega_s[at['omega_s']]):g} rad/s, T_s = {float(worst.T_s[at['T_s']]):g} "
          f"s, L = {float(worst.L[at['L']]):g} m; its swing / L "
          f"{float(swing.isel(at)):.4f}")


if __name__ == "__main__":
    main()
