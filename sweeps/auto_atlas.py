"""Build auto's error atlas: the proposed method's mode-truncation and step errors over a scene's
dimensionless numbers, written to sweepbeam/auto/atlas.json with its provenance.

    python sweeps/auto_atlas.py            # both supports, ~10 min on 2 cores
    python sweeps/auto_atlas.py --quick    # a 3 x 3 atlas of each, to try the script (not written)

A cell is a spin of the paper's beam (its material and length: cantilever L = 10 m, pinned
L = 20 m) to Omega = SPEED x omega_1 over a ramp of RAMP / omega_1 (the spin-up of eq. 42; 0 is a
constant spin from t = 0), omega_1 the first bending frequency at rest, run to (max RAMP +
HORIZONS[-1]) / omega_1.  In each cell:

- every candidate mode set (MODES: mu1 axial and mu2 bending modes, condensed axial modes,
  the exponential RK4 at a step of STEP_REFERENCE / omega_1) is compared with the REFERENCE set
  at that step: ``modes[cell][candidate][horizon]``, the history error (relative to the
  reference's peak, sweepbeam.accuracy.history_error) over the samples up to HORIZONS[h] /
  omega_1 after the ramp;
- the STEP_SET at each step of STEPS (dt omega_1) against itself at STEP_REFERENCE:
  ``steps[cell][step][horizon]``;
- the reference's peak deflection over L: ``peak[cell][horizon]`` (what the strain model's
  estimate reads a priori).

A diverged run's error is stored as null (inf).  sweepbeam/auto/_atlas.py reads it; the file
records the commit, the kernel-sources digest and this command, and tests/test_atlas.py
recomputes cells to fail when the kernels change under it.
"""
import argparse
import json
import math
import os
import subprocess
import time
import warnings

import numpy as np

import sweepbeam as sb
from sweepbeam.accuracy import relative_error
from sweepbeam.auto import first_frequencies
from sweepbeam.auto._atlas import ATLAS_FILE, SPEED, RAMP, HORIZONS, MODES, REFERENCE, \
    STEP_REFERENCE, STEP_SET, STEPS, SAMPLE, paper_beam
from sweepbeam.kernels.accelerate import KERNEL_SOURCES_DIGEST


def cell_scenes(support):
    beam = paper_beam(support)
    probe = sb.Scene(beam, support, sb.ConstantSpin(1.0), 1.0)
    w1 = first_frequencies(probe)[0]
    return beam, w1


def grid_histories(support, modes, dt_w, speeds, ramps, t_end_w, sample_w, workers):
    """u2 histories over (speed, ramp, time) of one mode set at the step dt_w / omega_1,
    sampled every max(sample_w, dt_w) / omega_1: one sweep of the whole grid."""
    beam, w1 = cell_scenes(support)
    dt = dt_w / w1
    interval = max(sample_w, dt_w) / w1
    steps_per_sample = max(1, round(interval / dt))
    interval = steps_per_sample * dt
    n_samples = math.ceil(t_end_w / w1 / interval)
    t_end = n_samples * interval
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = sb.sweep(support=support, formulations=["proposed"], modes=list(modes),
                      axial="condensed", integrator="etdrk4", dt=dt, t_end=t_end,
                      output_interval=interval, omega_s=[float(s * w1) for s in speeds],
                      T_s=[float(r / w1) for r in ramps], L=beam.L,
                      material=dict(rho=beam.rho, E=beam.E, A=beam.A, I=beam.I),
                      workers=workers, progress=False)
    u = ds.u2_probe.isel(formulation=0, L=0).values  # (speed, ramp, time)
    return u, interval * w1


def horizon_errors(u, reference, every, ramps, sample_w, length):
    """errors[speed, ramp, horizon] of u (sampled every ``every`` reference samples)."""
    out = np.full(u.shape[:2] + (len(HORIZONS),), np.inf)
    for i in range(u.shape[0]):
        for j, ramp in enumerate(ramps):
            for h, horizon in enumerate(HORIZONS):
                n_ref = int(math.floor((ramp + horizon) / sample_w)) + 1
                ref = reference[i, j, :n_ref]
                run = u[i, j, :(n_ref - 1) // every + 1]
                out[i, j, h] = relative_error(run, ref, length, every)
    return out


def horizon_peaks(reference, ramps, sample_w, length):
    out = np.empty(reference.shape[:2] + (len(HORIZONS),))
    for j, ramp in enumerate(ramps):
        for h, horizon in enumerate(HORIZONS):
            n_ref = int(math.floor((ramp + horizon) / sample_w)) + 1
            out[:, j, h] = np.nanmax(np.abs(reference[:, j, :n_ref]), axis=1) / length
    return out


def build(support, speeds, ramps, candidates, steps, workers):
    beam, _ = cell_scenes(support)
    t_end_w = max(ramps) + HORIZONS[-1]
    started = time.perf_counter()
    reference, sample_w = grid_histories(support, REFERENCE[support], STEP_REFERENCE, speeds,
                                         ramps, t_end_w, SAMPLE, workers)
    print(f"{support}: reference {REFERENCE[support]} in {time.perf_counter() - started:.0f} s",
          flush=True)
    modes = {}
    for counts in candidates:
        u, _ = grid_histories(support, counts, STEP_REFERENCE, speeds, ramps, t_end_w, SAMPLE,
                              workers)
        modes[",".join(map(str, counts))] = horizon_errors(u, reference, 1, ramps, sample_w,
                                                            beam.L)
        print(f"  modes {counts}: max error {np.nanmax(np.where(np.isinf(modes[','.join(map(str, counts))]), np.nan, modes[','.join(map(str, counts))])):.2g}",
              flush=True)
    fine, _ = grid_histories(support, STEP_SET[support], STEP_REFERENCE, speeds, ramps, t_end_w,
                             SAMPLE, workers)
    step_errors = {}
    for dt_w in steps:
        u, interval_w = grid_histories(support, STEP_SET[support], dt_w, speeds, ramps, t_end_w,
                                       SAMPLE, workers)
        every = round(interval_w / sample_w)
        step_errors[f"{dt_w:g}"] = horizon_errors(u, fine, every, ramps, sample_w, beam.L)
        print(f"  step {dt_w:g}: done", flush=True)
    return dict(modes=modes, steps=step_errors,
                peak=horizon_peaks(reference, ramps, sample_w, beam.L))


def as_json(array):
    return [[[None if not np.isfinite(v) else float(f"{v:.3g}") for v in row] for row in plane]
            for plane in array]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="a 3 x 3 atlas of each support (not written)")
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args(argv)
    started = time.perf_counter()
    speeds, ramps = (SPEED[::6], RAMP[::4]) if args.quick else (SPEED, RAMP)
    atlas = dict(speed=list(speeds), ramp=list(ramps), horizons=list(HORIZONS),
                 steps=list(STEPS), supports={})
    for support in ("cantilever", "pinned"):
        candidates = MODES[support][:3] if args.quick else MODES[support]
        steps = STEPS[:2] if args.quick else STEPS
        cells = build(support, speeds, ramps, candidates, steps, args.workers)
        atlas["supports"][support] = dict(
            modes={k: as_json(v) for k, v in cells["modes"].items()},
            steps={k: as_json(v) for k, v in cells["steps"].items()},
            peak=as_json(cells["peak"]))
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    dirty = bool(subprocess.run(["git", "status", "--porcelain", "--", "kernels", "sweepbeam"],
                                capture_output=True, text=True).stdout.strip())
    atlas["provenance"] = dict(
        command="python sweeps/auto_atlas.py", commit=commit + ("+dirty" if dirty else ""),
        kernel_sources_sha256=KERNEL_SOURCES_DIGEST, software=sb.__version__,
        seconds=round(time.perf_counter() - started))
    if args.quick:
        print(json.dumps(atlas)[:2000])
        return
    temporary = ATLAS_FILE + ".tmp"
    with open(temporary, "w") as f:
        json.dump(atlas, f, separators=(",", ":"))
        f.write("\n")
    os.replace(temporary, ATLAS_FILE)
    print(f"wrote {ATLAS_FILE} in {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
