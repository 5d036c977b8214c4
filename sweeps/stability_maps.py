"""Stability maps of both supports at full resolution: sweep all four formulations, classify,
trace the divergence boundaries, draw.

    python sweeps/stability_maps.py                  # 200 x 200 (Omega_s x L) per formulation
    python sweeps/stability_maps.py --resolution 40  # a quick look (40 x 40)
    python sweeps/stability_maps.py --support cantilever --reference elastica --exact-sample 20

Each support is swept over 200 x 200 (Omega_s, L) at the paper's spin-up time T_s = 15 s (40 000
scenes per formulation) and over 200 x 50 (Omega_s, T_s) at the paper's beam length, with RK4
at its default step (the naive formulation at a fixed, smaller one: NAIVE_DT says why), axial
modes condensed (their frequencies sit two decades above the bending ones: condensing them lets
the step follow the bending modes) and the step loops compiled for the mode counts.  Every
scene is classified against the proposed formulation with converged modes, swept the same way
(sweepbeam.classify), or with --reference elastica against the elastica at its defaults (the
cantilever's maps: geometrically exact, so it sees where the von Karman strain fails; the pinned
maps keep the proposed method, docs/stability.md says why); the linearized dynamics that
classify needs per (Omega_s, L) come from a coarser grid, interpolated (they are smooth there
and only decide unstable_step, which the default step never reaches).  On each (Omega_s, L) map
the divergence boundary of each formulation is traced by bisection (sweepbeam.trace_boundaries, the
same scenes as the pixels) to 1e-3 rad/s on a subset of the lengths.  The script prints the time
of every stage and the fractions of scenes by status.  With --exact-sample POINTS the exact beam
runs on a sub-grid of each map (POINTS values per axis, ends included) and says how far the
reference is from it there (sweepbeam.classify.reference_agreement): the peaks' difference and
the pixels whose status against the reference is not their status against the exact beam.

The classified datasets (summaries, no histories) are written to --work; with --keep the sweeps
too, with their histories (resumable: rerunning reuses finished sweeps).  The same maps come from
`sweepbeam plot WORK/<support>-Ts200-classified.nc --no-classify` (and -L200- for T_s;
-classified-elastica.nc against the elastica; -agreement-elastica.nc holds the sample).
"""
import argparse
import os
import pathlib
import shlex
import sys

import numpy as np
import xarray as xr

import sweepbeam as sb
from sweepbeam.classify import (DEFAULT_PEAK_TOLERANCE, INACCURATE, OK, REFERENCE_MODES, classify,
                                linearized_dynamics, reference_agreement, reference_sweep,
                                status_fractions)
from sweepbeam.elastica import REFUSED_SUPPORTS
from sweepbeam.formulations import ELASTICA
from sweepbeam.maps import plot_maps
from sweepbeam.netcdf import write_netcdf
from sweepbeam.status import STATUS_NAMES

import _harness as harness

MATERIAL = dict(rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7)  # Table 1 of the paper
# Omega_s spans both sides of every critical speed; L spans a factor ~2.5 (critical speeds
# ~ 1/L^2 then move by ~6x); T_s runs from fast spin-ups to slower than the paper's 15 s.
RANGES = {"cantilever": dict(omega_s=(1.0, 10.0), L=(6.0, 14.0)),
          "pinned": dict(omega_s=(1.0, 10.0), L=(10.0, 30.0))}
SPIN_UP_TIMES = (5.0, 20.0)
PAPER = {"cantilever": dict(L=10.0, T_s=15.0), "pinned": dict(L=20.0, T_s=15.0)}
T_END = 25.0  # s: at least 5 s of steady spin after the slowest spin-up
HISTORY_INTERVAL = 0.05  # s: the spin-up histories classify compares
RUN = dict(integrator="rk4", dt="auto", axial="condensed", specialize=True)
# The naive formulation locks: deflected, its condensed axial stiffness acts laterally, far above
# the straight beam's bending frequencies that set the default step.  Measured (cantilever): at
# the default step (25 ms for 13.6 m at a 0.05 s output interval, dt * omega_bending = 1.1) the
# 13.6 m beam spun up to 6.2 rad/s in 15 s diverges at t = 6 s; at 12.5 ms it runs (the peak
# |u2| of the dynamic-axial run at 0.77 ms to 1e-5 m), but fast spin-ups still diverge there
# (10 m, 10 rad/s in 5 s, at t = 2.4 s); at 6.25 ms every corner of the grid runs (8-14 m,
# T_s = 5-20 s, 10 rad/s).  The naive scenes take that fixed step: it is below the default
# step of the other formulations' shortest beams (7.1 ms at 6 m), so it is stable for bending.
NAIVE_DT = HISTORY_INTERVAL / 8
STEP_GROUPS = ((("linear", "hdv", "proposed"), "auto"), (("naive",), NAIVE_DT))
# The (Omega_s, T_s) maps use a quarter of the T_s resolution: T_s moves the picture less.
T_S_SHARE = 4
# Linearized dynamics on this many values of each axis (ends included), interpolated between.
DYNAMICS_POINTS = 11
# Traced boundaries: this many lengths, a scan of BOUNDARY_SCAN speeds, then bisection.
BOUNDARY_LINES = 25
BOUNDARY_SCAN = 12
BOUNDARY_RESOLUTION = 1e-3  # rad/s


def config(support, n, over, formulations=sb.FORMULATIONS, dt="auto"):
    """(Omega_s x L) at the paper's T_s, or (Omega_s x T_s) at the paper's L."""
    omega = RANGES[support]["omega_s"]
    grid = dict(omega_s={"start": omega[0], "stop": omega[1], "num": n})
    if over == "L":
        length = RANGES[support]["L"]
        grid.update(L={"start": length[0], "stop": length[1], "num": n}, T_s=PAPER[support]["T_s"])
    else:
        grid.update(T_s={"start": SPIN_UP_TIMES[0], "stop": SPIN_UP_TIMES[1],
                         "num": max(2, n // T_S_SHARE)}, L=PAPER[support]["L"])
    return dict(support=support, formulations=list(formulations), t_end=T_END,
                output_interval=HISTORY_INTERVAL, grid=grid, material=MATERIAL, **{**RUN, "dt": dt})


def grouped(run, support, n, over):
    """``run(config, tag)`` for each step group, joined over formulation in FORMULATIONS order
    (the attrs are the first group's: the default step)."""
    parts = [run(config(support, n, over, formulations, dt), "-".join(formulations))
             for formulations, dt in STEP_GROUPS]
    joined = xr.concat(parts, dim="formulation", combine_attrs="override", data_vars="minimal",
                       coords="minimal", compat="override")
    return joined.sel(formulation=[f for f in sb.FORMULATIONS if f in joined.formulation])


def sub_grid(ds, points, axes):
    """Indices of at most ``points`` values along each of ``axes``, evenly spread, both ends
    included (the corners of the map, where the largest swings are)."""
    return {axis: np.unique(np.linspace(0, ds[axis].size - 1, min(points, ds[axis].size))
                            .round().astype(int)) for axis in axes}


def coarse_dynamics(ds):
    """classify's linearized dynamics on a coarse (Omega_s, L) grid, interpolated onto ds's."""
    coarse = linearized_dynamics(ds.isel(**sub_grid(ds, DYNAMICS_POINTS, ("omega_s", "L"))))
    if ds.L.size == 1:
        omega_max = coarse.omega_max.interp(omega_s=ds.omega_s)
    else:
        omega_max = coarse.omega_max.interp(omega_s=ds.omega_s, L=ds.L)
    stable = coarse.stable_physics.sel(omega_s=ds.omega_s, L=ds.L, method="nearest")
    stable = stable.assign_coords(omega_s=ds.omega_s, L=ds.L)
    return xr.Dataset({"omega_max": omega_max.assign_attrs(coarse.omega_max.attrs),
                       "stable_physics": stable.assign_attrs(coarse.stable_physics.attrs)})


def traced(support, n, work, workers):
    """Divergence boundaries along Omega_s on BOUNDARY_LINES lengths of the (Omega_s, L) map."""
    length = RANGES[support]["L"]
    grid = dict(omega_s={"start": RANGES[support]["omega_s"][0],
                         "stop": RANGES[support]["omega_s"][1], "num": BOUNDARY_SCAN},
                L={"start": length[0], "stop": length[1], "num": min(n, BOUNDARY_LINES)},
                T_s=PAPER[support]["T_s"])

    def trace(cfg, _tag):
        return sb.trace_boundaries({**cfg, "grid": grid}, status="diverged",
                                   resolution=BOUNDARY_RESOLUTION, workers=workers)

    bounds = grouped(trace, support, n, "L")
    write_netcdf(bounds, work / f"{support}-boundaries.nc")
    return bounds


def reference_of(support, asked):
    """The formulation that judges ``support``'s maps: the one asked for, but the converged
    proposed method where the elastica refuses the support (the held beam: docs/stability.md)."""
    if asked == ELASTICA and support in REFUSED_SUPPORTS:
        print(f"{support}: judged against the converged proposed method (the elastica refuses "
              f"it: {REFUSED_SUPPORTS[support]})")
        return "proposed"
    return asked


def classified(support, over, judge, args, clock):
    """Sweep, judge against the reference ``judge`` (and, given --exact-sample, a sample of the
    pixels against the exact beam too), write the classified summaries; (classified, scenes
    run)."""
    n, work, workers = args.resolution, pathlib.Path(args.work), args.workers
    name = f"{support}-{'Ts' if over == 'L' else 'L'}{n}"
    suffix = "" if judge == "proposed" else f"-{judge}"

    def kept(tag):
        return work / f"{name}-{tag}.nc" if args.keep else None

    ds = grouped(lambda cfg, tag: sb.sweep(cfg, out=kept(tag), workers=workers, progress=False),
                 support, n, over)
    clock(f"{name}: sweep of {ds.status.size} scenes")
    # The converged proposed method or the elastica: the exact beam on 40 000 scenes would take
    # hours (--exact-sample judges the reference by it on a sample of the pixels).
    how = RUN if judge == "proposed" else {}  # the elastica runs its own integrator and step
    reference = reference_sweep(ds, out=kept(f"reference-{judge}"), workers=workers,
                                formulation=judge, **how)
    # The largest swing says whether the reference's modes hold there (docs/elastica.md).
    swing = float((np.maximum(abs(reference.u2_min), abs(reference.u2_max)) / reference.L).max())
    clock(f"{name}: reference ({judge}) sweep of {reference.status.size} scenes (largest swing "
          f"{swing:.3f} L)")
    dynamics = coarse_dynamics(ds)
    clock(f"{name}: linearized dynamics on {DYNAMICS_POINTS} x {min(DYNAMICS_POINTS, ds.L.size)} points")
    out = classify(ds, reference=reference, dynamics=dynamics)
    if judge == "proposed":
        out.attrs["reference"] = (f"proposed, modes {' '.join(map(str, REFERENCE_MODES[support]))}, "
                                  "condensed axial")
    # The histories have served the classification; the maps need the summaries only.
    write_netcdf(out.drop_vars(["u2_probe", "u1_probe"], errors="ignore"),
                 work / f"{name}-classified{suffix}.nc")
    clock(f"{name}: classification")
    scenes = ds.status.size + reference.status.size
    if args.exact_sample:
        agreement = sampled(ds, reference, dynamics, out, args.exact_sample, kept, workers)
        write_netcdf(agreement.assign(same_status=agreement.same_status.astype(np.int8)),
                     work / f"{name}-agreement{suffix}.nc")
        clock(f"{name}: exact beam on {agreement.peak_difference.size} sampled pixels")
        report_agreement(name, agreement)
        scenes += agreement.peak_difference.size
    return out, scenes


def sampled(ds, reference, dynamics, out, points, kept, workers):
    """The exact beam on a sub-grid of ``points`` values per axis of the map, and the result
    classified against it there: reference_agreement of the map's reference with the truth."""
    pick = sub_grid(ds, points, ("omega_s", "T_s", "L"))
    part = ds.isel(pick)
    truth = reference_sweep(part, out=kept(f"exact{points}"), workers=workers)
    on_pick = {axis: i for axis, i in pick.items() if axis in dynamics.dims}  # it has no T_s
    by_truth = classify(part, reference=truth, dynamics=dynamics.isel(on_pick))
    return reference_agreement(reference.isel(pick), truth, out.isel(pick), by_truth)


def report_agreement(name, agreement, listed=6):
    """The sample's figures: the peaks' difference, the statuses by formulation, the pixels
    where the two judgements disagree (the first ``listed`` of each formulation)."""
    difference = agreement.peak_difference
    axes = [d for d in difference.dims if agreement[d].size > 1]

    def at_most(values):
        """The largest value and the pixel it is at."""
        flat = values.stack(pixel=values.dims)
        top = flat.isel(pixel=int(np.nanargmax(flat.values)))
        return f"{float(top):.2e} (at {', '.join(f'{d} {float(top[d]):g}' for d in axes)})"

    print(f"{name}: {agreement.reference} against {agreement.truth} on {difference.size} sampled "
          f"pixels ({int(difference.notnull().sum())} where both ran): peak |u2| differs by at "
          f"most {at_most(difference)}, median {float(difference.median()):.2e}; probe error at "
          f"most {at_most(agreement.reference_error)}, median "
          f"{float(agreement.reference_error.median()):.2e}, beyond the {DEFAULT_PEAK_TOLERANCE:.0%} "
          f"tolerance on {int((agreement.reference_error > DEFAULT_PEAK_TOLERANCE).sum())}")
    for formulation in agreement.formulation.values:
        row = agreement.sel(formulation=formulation).stack(pixel=difference.dims)
        counts = ", ".join(f"{status} {int((row.status == code).sum())}"
                           for code, status in enumerate(STATUS_NAMES) if (row.status == code).any())
        wrong = row.isel(pixel=np.flatnonzero(~row.same_status.values))
        print(f"  {formulation:9s} sample by status ({counts}); {wrong.pixel.size} disagree with "
              f"the exact beam's judgement" + (f": {borderline(wrong, axes)}" if wrong.pixel.size else ""))
        for i in range(min(listed, wrong.pixel.size)):
            at = wrong.isel(pixel=i)
            where = ", ".join(f"{d} {float(at[d]):g}" for d in axes)
            print(f"    {where}: {STATUS_NAMES[int(at.status)]} (error {float(at.error):.2%}) vs "
                  f"{STATUS_NAMES[int(at.status_truth)]} ({float(at.error_truth):.2%})")


def borderline(wrong, axes, within=0.01):
    """Where the disagreeing pixels are (the range of each of ``axes``) and how many of them are
    borderline: both errors within ``within`` of classify's tolerance (either judgement a toss)."""
    near = ((abs(wrong.error - DEFAULT_PEAK_TOLERANCE) < within)
            & (abs(wrong.error_truth - DEFAULT_PEAK_TOLERANCE) < within))
    def spread(values, form):
        return f"{float(values.min()):{form}}-{float(values.max()):{form}}"

    ranges = ", ".join(f"{d} {spread(wrong[d], 'g')}" for d in axes)
    passed = int(((wrong.status == OK) & (wrong.status_truth == INACCURATE)).sum())
    return (f"{ranges}; errors {spread(wrong.error, '.1%')} against the reference, "
            f"{spread(wrong.error_truth, '.1%')} against the exact beam; {passed} ok that the "
            f"exact beam calls inaccurate; {int(near.sum())} with both within {within:.0%} of "
            f"the {DEFAULT_PEAK_TOLERANCE:.0%} tolerance")


def report(what, ds):
    print(f"{what}: fractions of the {ds.status.sel(formulation='linear').size} scenes per "
          f"formulation by status, against {ds.attrs['reference']}")
    swing = ds.peak_deflection / ds.L
    for formulation in ds.formulation.values:
        fractions = status_fractions(ds, formulation=formulation)
        # where its error sets in: the smallest swing (its own peak / L) it is inaccurate at
        first = float(swing.sel(formulation=formulation).where(
            ds.status.sel(formulation=formulation) == INACCURATE).min())
        largest = float(ds.error.sel(formulation=formulation).max())
        print(f"  {formulation:9s} " + "  ".join(f"{k} {v:5.1%}" for k, v in fractions.items())
              + f"  (largest error {largest:.1%}"
              + (f", inaccurate from a swing of {first:.3f} L)" if first == first else ")"))


class Clock:
    """Prints the time of each stage and keeps the total."""

    def __init__(self):
        self.start = self.last = harness.CLOCK()

    def __call__(self, what):
        now = harness.CLOCK()
        print(f"  {now - self.last:7.1f} s  {what}", flush=True)
        self.last = now

    @property
    def total(self):
        return harness.CLOCK() - self.start


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--docs", default="docs", help="folder of the PNG maps")
    parser.add_argument("--work", default="scratch/stability", help="folder of the netCDF results")
    parser.add_argument("--workers", type=int, default=None, help="worker threads")
    parser.add_argument("--resolution", type=int, default=200,
                        help="scenes along Omega_s and along L (T_s: a quarter of it)")
    parser.add_argument("--support", choices=("cantilever", "pinned"), action="append")
    parser.add_argument("--keep", action="store_true",
                        help="write every sweep with its histories to --work (resumable; "
                             "~1 GB per support at full resolution, and the writing takes time)")
    parser.add_argument("--reference", choices=("proposed", ELASTICA), default="proposed",
                        help="what judges the maps: the proposed method with converged modes, or "
                             "the elastica (geometrically exact; the cantilever only, the pinned "
                             "maps keep the proposed method); maps docs/elastica-map-*.png")
    parser.add_argument("--exact-sample", type=int, default=0, metavar="POINTS",
                        help="judge the reference by the exact beam on a sub-grid of POINTS "
                             "values per axis of each map (ends included; 0: none)")
    args = parser.parse_args(argv)
    if args.resolution < 4:
        parser.error("--resolution must be at least 4")
    if args.exact_sample and args.exact_sample < 2:
        parser.error("--exact-sample must be 0 (none) or at least 2 (the ends of each axis)")
    docs = pathlib.Path(args.docs)
    pathlib.Path(args.work).mkdir(parents=True, exist_ok=True)
    # The machine is shared: the times below mean little without the load they ran under.
    print("\n".join(harness.header(harness.provenance(), shlex.join(sys.argv))[:3]), flush=True)
    clock = Clock()
    scenes = 0
    for support in args.support or ("cantilever", "pinned"):
        judge = reference_of(support, args.reference)
        over_length, n_length = classified(support, "L", judge, args, clock)
        bounds = traced(support, args.resolution, pathlib.Path(args.work), args.workers)
        clock(f"{support}: {int(bounds.scenes.sum())} scenes to trace {bounds.L.size} x "
              f"{bounds.formulation.size} divergence boundaries")
        over_spin_up, n_spin_up = classified(support, "T_s", judge, args, clock)
        scenes += n_length + n_spin_up + int(bounds.scenes.sum())
        prefix = str(docs / f"{'stability' if judge == 'proposed' else judge}-map-{support}")
        paths = plot_maps(over_length, prefix, boundaries=bounds)
        paths += plot_maps(over_spin_up, prefix)
        clock(f"{support}: maps " + ", ".join(paths))
        report(f"{support} over (Omega_s, L)", over_length)
        report(f"{support} over (Omega_s, T_s)", over_spin_up)
    print(f"total {clock.total:.1f} s for {scenes} scenes (with the references), "
          f"{1e3 * clock.total / scenes:.3f} ms a scene; load average "
          f"{' / '.join(f'{x:.2f}' for x in os.getloadavg())} at the end")


if __name__ == "__main__":
    main()
