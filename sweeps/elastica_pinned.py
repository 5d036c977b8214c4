"""Why the elastica refuses the pinned beam: how far the held beam swings, measured with the exact
beam, and how close the proposed method (von Karman, converged modes) stays to it there.

    python sweeps/elastica_pinned.py            # ~40 min on 2 busy cores; docs/elastica.md
    python sweeps/elastica_pinned.py --workers 1 --work out/elastica-pinned

The inextensible elastica cannot carry a beam held at both ends: its load goes through the
membrane tension of the held ends.  This sweeps the range of the validity and stability grids
(Omega_s 1-12 rad/s, L 4-20 m, T_s 0-30 s; Table 1 material) with the exact beam and the
proposed method (axial modes condensed, MODES: converged in the deep post-buckling of long beams,
where classify's (4, 6, 5, 6) are 3-9 % off), and prints the largest midpoint swing per L of
the exact beam and the proposed method's error against it (sweepbeam.classify.probe_error, a
fraction of the exact peak), overall and per L.  Constant spins from rest (T_s = 0: below the
buckling speed the exact beam's axial waves move its midpoint by at
most ~1e-5 L, the modal beams not at all; past the buckling speed the exact beam buckles and
the modal one stays on the unstable straight state) are counted apart.
"""
import argparse
import pathlib

import numpy as np

import sweepbeam as sb
from sweepbeam.classify import probe_error

GRID = dict(omega_s=[float(w) for w in range(1, 13)], T_s=[0.0, 5.0, 15.0, 30.0],
            L=[4.0, 8.0, 12.0, 16.0, 20.0])
T_END = 35.0  # s: 5 s of steady spin after the slowest spin-up


MODES = (6, 10, 7, 10)


def config(formulation):
    # Modes and the axial model are the proposed method's (a sweep config refuses them for the
    # exact beam alone).
    modal = dict(modes=list(MODES), axial="condensed") if formulation == "proposed" else {}
    return dict(support="pinned", formulations=[formulation], t_end=T_END, output_interval=0.05,
                grid=GRID, **modal)


def swept(formulation, work, workers):
    """The sweep of one formulation, kept in ``work`` (rerunning reuses it)."""
    name = formulation + ("-" + "-".join(map(str, MODES)) if formulation == "proposed" else "")
    out = work / f"pinned-{name}.nc"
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
    # A constant spin from rest (T_s = 0) leaves the modal beam exactly straight: nothing breaks
    # its symmetry, so past the buckling speed it stays on the unstable straight state, while the
    # exact beam's axial waves seed the buckling.  Those scenes compare no strain models.
    constant = swing.T_s == 0.0
    print(f"T_s = 0 (constant spin from rest): the exact beam's swing up to "
          f"{float(swing.where(constant).max()):.4f} L, the proposed method's "
          f"{float((np.maximum(abs(proposed.u2_min), abs(proposed.u2_max)) / proposed.L).where(constant).max()):.1e} L")
    spun_up = ~constant
    e = error.where(spun_up).values.reshape(-1)
    e = e[np.isfinite(e)]
    print(f"spin-ups (T_s > 0), {e.size} scenes: the exact beam's swing up to "
          f"{float(swing.where(spun_up).max()):.4f} L; proposed {MODES} condensed against it: "
          f"diverged {int((proposed.status != 0).sum())}; error median {np.median(e):.1e}, 90th "
          f"percentile {np.percentile(e, 90):.1e}, max {e.max():.1e}; within 1 % in "
          f"{np.mean(e <= 0.01):.1%}")
    print(f"{'L (m)':>6s} {'max swing/L':>12s} {'max error':>10s} {'within 1 %':>11s}")
    for length in GRID["L"]:
        s = swing.where(spun_up).sel(L=length).values
        err = error.where(spun_up).sel(L=length).values
        err = err[np.isfinite(err)]
        print(f"{length:6g} {np.nanmax(s):12.4f} {err.max():10.1e} {np.mean(err <= 0.01):11.1%}")
    worst = error.where(spun_up)
    at = worst.fillna(-1.0).argmax(...)
    print(f"largest error {float(worst.max()):.1e} at Omega_s = "
          f"{float(worst.omega_s[at['omega_s']]):g} rad/s, T_s = {float(worst.T_s[at['T_s']]):g} "
          f"s, L = {float(worst.L[at['L']]):g} m; its swing / L {float(swing.isel(at)):.4f}")


if __name__ == "__main__":
    main()
