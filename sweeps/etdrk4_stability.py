"""The exponential RK4's stability check (sweepbeam/exponential_stability.py) against what runs:
a grid around example 1 (Omega_s 3-9 rad/s, L 9-10.75 m, T_s = 15 s, t_end = 20 s) swept at
dt = 0.1 s with condensed axial modes and integrator etdrk4, each scene's check beside its status.

    python sweeps/etdrk4_stability.py            # 64 x 64 = 4096 scenes (~1-2 min a part)
    python sweeps/etdrk4_stability.py --n 16     # 256 scenes, seconds

Prints the scenes that diverged, those the check flags (numerical growth past GROWTH_LIMIT
e-folds), and the diverged ones it does not flag (the check's misses; the goal is none), with
the growth's range in each class and the time the checks took; then the history error, against
condensed RK4 at its default step, of flagged scenes that ran to the end and of unflagged ones
(what a flag that did not diverge means: the amplified error is there, short of a blow-up).  Then auto on a few flagged
scenes: the model it chooses, which must not be the exponential RK4 at a step the check flags.
The statuses are the sweep's own: a diverged etdrk4 scene the check flags is unstable_step.
"""
import argparse
import time
import warnings

import numpy as np

import sweepbeam as sb
from sweepbeam.exponential_stability import GROWTH_LIMIT, step_growth
from sweepbeam.status import Status

DT = 0.1


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=64, help="values of each axis")
    parser.add_argument("--auto", type=int, default=4, help="flagged scenes to run auto on")
    parser.add_argument("--errors", type=int, default=40,
                        help="scenes of each class whose history error is measured")
    args = parser.parse_args(argv)
    omega_s, lengths = np.linspace(3.0, 9.0, args.n), np.linspace(9.0, 10.75, args.n)
    config = {"support": "cantilever", "formulations": ["proposed"], "t_end": 20.0, "dt": DT,
              "integrator": "etdrk4", "axial": "condensed",
              "grid": {"omega_s": omega_s.tolist(), "T_s": [15.0], "L": lengths.tolist()}}
    started = time.perf_counter()
    ds = sb.sweep(config, progress=False)
    swept = time.perf_counter() - started
    status = ds.status.sel(formulation="proposed", T_s=15.0).values
    blew_up = np.isin(status, [Status.DIVERGED, Status.UNSTABLE_STEP])
    started = time.perf_counter()
    growth = np.empty(status.shape)
    for i, w in enumerate(omega_s):
        for j, length in enumerate(lengths):
            scene = sb.Scene(sb.Beam(L=float(length), **sb.scenes.PAPER_MATERIAL), "cantilever",
                             sb.SpinUp(float(w), 15.0), 20.0)
            growth[i, j] = step_growth(scene, "proposed", (2, 3, 2, 3), True, DT)
    checked = time.perf_counter() - started
    flagged = growth > GROWTH_LIMIT
    print(f"{status.size} scenes, swept in {swept:.1f} s, checked in {checked:.1f} s "
          f"({1e3 * checked / status.size:.2f} ms a scene)")
    print(f"diverged: {int(blew_up.sum())} (statuses: unstable_step "
          f"{int((status == Status.UNSTABLE_STEP).sum())}, diverged "
          f"{int((status == Status.DIVERGED).sum())})")
    print(f"flagged (growth > {GROWTH_LIMIT:g} e-folds): {int(flagged.sum())}")
    print(f"diverged and not flagged: {int((blew_up & ~flagged).sum())}")
    for label, where in (("diverged", blew_up), ("flagged, ran", flagged & ~blew_up),
                         ("not flagged", ~flagged)):
        if where.any():
            print(f"  growth of {label}: {growth[where].min():.3g} .. {growth[where].max():.3g}")
    if args.errors:
        # The history's error (to its peak) against condensed RK4 at its default step, sampled
        # at the same 0.1 s, for up to --errors scenes of each class that ran to the end.
        rng = np.random.default_rng(0)
        for label, where in (("flagged, ran", flagged & ~blew_up), ("not flagged", ~flagged)):
            cells = np.argwhere(where)
            cells = cells[rng.permutation(len(cells))[:args.errors]]
            errors = []
            for i, j in cells:
                scene = sb.Scene(sb.Beam(L=float(lengths[j]), **sb.scenes.PAPER_MATERIAL),
                                 "cantilever", sb.SpinUp(float(omega_s[i]), 15.0), 20.0)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    run = sb.simulate(scene, "proposed", dt=DT, integrator="etdrk4",
                                      axial="condensed")
                    ref = sb.simulate(scene, "proposed", axial="condensed", output_interval=DT)
                peak = float(abs(ref.u2_probe).max())
                errors.append(float(abs(run.u2_probe - ref.u2_probe).max()) / peak)
            if errors:
                print(f"  history error of {label} ({len(errors)} scenes, against RK4): median "
                      f"{np.median(errors):.2g}, max {np.max(errors):.2g}")
    picked = np.argwhere(flagged)[:: max(1, int(flagged.sum()) // max(args.auto, 1))][:args.auto]
    for i, j in picked:
        scene = sb.Scene(sb.Beam(L=float(lengths[j]), **sb.scenes.PAPER_MATERIAL), "cantilever",
                         sb.SpinUp(float(omega_s[i]), 15.0), 20.0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            run = sb.simulate(scene, "auto")
        chosen = run.attrs["model"]
        note = ""
        if "etdrk4" in chosen:
            gained = step_growth(scene, "proposed", tuple(run.attrs["modes"]), True,
                                 run.attrs["dt"])
            note = f", its growth {gained:.3g} e-folds"
        print(f"auto at omega_s = {omega_s[i]:.3f} rad/s, L = {lengths[j]:.3f} m: {chosen}, "
              f"status {run.attrs['status']}{note}")


if __name__ == "__main__":
    main()
