"""Throughput as a user meets it: whole calls and whole sweeps, one core against one core.

Example 1 of the paper (proposed formulation, paper modes) with t_end = 30 s, every method at a max
error of the probe history <= 1e-4 m against the step-converged RK4 reference of the same model
(sweepbeam.reference.step_converged: the step halved until the history moves < 1e-7 m):

- sweepbeam: the whole ``simulate`` call (model, plan, kernel and Dataset), warm, best of several;
  the fastest of a few settings that meets the target (the exponential RK4 past RK4's stability
  limit, and RK4 below it); and the overhead outside the kernel
  (the call's time minus the kernel's own clock), split into its parts, each timed alone: the
  model (``build_model``), the plan (step frequencies and step), the Dataset (the omega history,
  the attrs and the Dataset itself) and the rest (validation, arrays, the kernel's dispatch);
- the RK4 step's cost against the arithmetic bounds (and the exponential step's against RK4's):
  the floating-point instructions of the compiled
  loop (counted in its machine code with objdump; scalar, no FMA: the kernels are compiled
  without fastmath) at the machine's measured scalar rate (sweeps/machine_limits.py), and at that
  rate times the doubles a vector register holds (what scenes in SIMD lanes could reach at
  best: issue 13 item 1);
- SciPy: the whole ``solve_scene`` call (``solve_ivp`` with the analytic Jacobian), the fastest
  solver and rtol that meets the target, tried from loose tolerances down;
- JAX + diffrax (when installed: ``pip install -e '.[peers]'``): Tsit5 (explicit) and Kvaerno5
  (implicit) over rtol, one scene (compiled, warm) and vmapped batches (256 scenes for Tsit5,
  16 for Kvaerno5), time per scene; what a Python user who wants batched ODE sweeps would reach for;
- a whole ``sweep`` of 4096 scenes around example 1 (Omega_s x T_s, 64 x 64) with one worker, time
  per scene including the cluster's start, for RK4 in SIMD lanes and for the exponential RK4;
  then with two workers, reported separately (the two vCPUs of this machine share one physical
  core).

JAX is held to one thread (sweeps/peers.py) so that every peer uses one core.

    python sweeps/bench_whole_calls.py            # about 10 min (diffrax's stiff runs dominate)
    python sweeps/bench_whole_calls.py --no-jax   # sweepbeam and SciPy only
"""
import argparse
import glob
import os
import pickle
import re
import subprocess
import sys
import tempfile
import time
from dataclasses import replace

import numba
import numpy as np

import sweepbeam as sb
from sweepbeam._variables import dataset_attrs, history_dataset
from sweepbeam.baseline import solve_scene
from sweepbeam.reference import max_change, step_converged
from sweepbeam.scenes import as_modes

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import machine_limits  # noqa: E402 (a sibling script)
import peers  # noqa: E402 (a sibling script)
from peers import best_of  # noqa: E402

T_END = 30.0
TARGET = 1e-4  # m
REPEATS = 7
ROUNDS = 5  # of sweepbeam's whole calls over its settings
# Candidate sweepbeam settings, cheapest first: condensed axial modes (the step is then held by the
# bending modes), kernels compiled for the mode counts.  The exponential RK4 takes steps past
# RK4's stability limit (39 ms here: 2.785 / omega_max); RK4's steps are multiples of the
# reference's 10 ms samples, 30 ms the longest below its limit.  Every step samples the history.
CONDENSED = dict(formulation="proposed", axial="condensed", specialize=True)
SWEEPBEAM_SETTINGS = [
    dict(CONDENSED, integrator="etdrk4", dt=0.2),
    dict(CONDENSED, integrator="etdrk4", dt=0.15),
    dict(CONDENSED, integrator="etdrk4", dt=0.1),
    dict(CONDENSED, integrator="etdrk4", dt=0.05),
    dict(CONDENSED, dt=0.04),
    dict(CONDENSED, dt=0.03),
    dict(CONDENSED, dt=0.02),
    dict(CONDENSED, dt=0.01),
    dict(formulation="proposed", specialize=True),
]
# From loose to tight: the loosest tolerance that still meets the target is each solver's
# fastest (Radau at rtol 1e-2 and 3e-3 meets 1e-4 m on example 1; 3e-2 does not).  BDF and
# LSODA stay 50-100x slower than Radau at every rtol tried (BDF at 1e-3: 32 s), so one setting
# each is timed.
SCIPY_SETTINGS = [("Radau", 3e-2), ("Radau", 1e-2), ("Radau", 3e-3), ("Radau", 1e-3),
                  ("Radau", 1e-4), ("BDF", 1e-4), ("LSODA", 1e-5)]
# (solver, rtol, scenes per vmapped batch): the implicit solver's batches are kept small, since a
# batch of 256 did not finish in 4 minutes here.
DIFFRAX_SETTINGS = [("Tsit5", 1e-4, 256), ("Tsit5", 1e-6, 256), ("Kvaerno5", 1e-4, 16)]
SWEEP_SIDE = 64
# The sweep's settings: RK4's fastest above that meets the target, run 4 scenes at a time in SIMD
# lanes (30 ms holds dt omega_max <= 2.2 for every scene of the grid: omega_max rises 1 % from
# Omega_s 6 to 6.5 rad/s, inside the limit 2.785), and the exponential RK4's, a scene at a time.
SWEEP_SETTINGS = {"RK4 in lanes": dict(integrator="rk4", dt=0.03),
                  "exponential RK4": dict(integrator="etdrk4", dt=0.15)}
# The setting whose whole call is split into its parts (issue 13: <= 0.1 ms outside the kernel).
SPLIT_SETTING = dict(CONDENSED, integrator="etdrk4", dt=0.15)


def scene():
    return sb.paper_example(1, t_end=T_END)


def history_error(times, u2, ref):
    """max |u2 - u2_ref| over the run's own samples (a step longer than the reference's 10 ms
    output interval samples every step); inf if it diverged."""
    ref_u2 = ref.u2_probe.sel(time=np.asarray(times), method="nearest", tolerance=1e-9)
    return max_change(u2, ref_u2.values)


# The parts of a warm simulate call, each timed alone by overhead_split ("dataset": the omega
# history's copy, the attrs and the Dataset), and what a scene not seen before costs outside the
# kernel ("new_scene": its plan too: model, step frequencies, step, drive, spin history).
SPLIT_PARTS = ("dataset", "kernel", "new_scene")
# The compiled loop of the condensed, specialized RK4 scheme (kernels/batch.py), whose machine
# code step_flops counts.
CONDENSED_LOOP = "_rk4_condensed_scenes_inlined"


def _best(call, repeats=REPEATS):
    return best_of(call, repeats)[0]


def whole_calls(sc, setting, repeats=REPEATS):
    """Warm ``simulate(sc, **setting)`` calls (after one that compiles or loads the kernels and
    fills the caches): the best whole call, the best kernel clock, the best of whole call less
    its own kernel clock (s; each a best of ``repeats``) and the last Dataset."""
    sb.simulate(sc, **setting)
    whole, kernel, outside = np.inf, np.inf, np.inf
    for _ in range(repeats):
        started = time.perf_counter()
        ds = sb.simulate(sc, **setting)
        seconds = time.perf_counter() - started
        whole = min(whole, seconds)
        kernel = min(kernel, ds.attrs["kernel_time"])
        outside = min(outside, seconds - ds.attrs["kernel_time"])  # of one and the same call
    return whole, kernel, outside, ds


def overhead_split(sc, setting, repeats=REPEATS):
    """Best times (s) of a warm ``simulate(sc, **setting)``: "whole", its "kernel" (the loop's
    own clock), "outside" the kernel (the whole call less its kernel's clock, per call), the
    "dataset" part of it timed alone (the omega history's copy, the attrs and the Dataset;
    "rest" is what "outside" holds beyond it: the checks, the remembered plan's lookup, the
    kernel's arrays and its dispatch), and "new_scene": outside the kernel for a scene not seen
    before (L changed by 1e-9 relative for each call: its plan and step frequencies are made
    afresh, as in a user's loop over scenes)."""
    whole, kernel, outside, ds = whole_calls(sc, setting, repeats)
    times = ds.time.values.copy()
    u2, u1, omega = ds.u2_probe.values, ds.u1_probe.values, ds.omega.values

    def dataset():
        return history_dataset({"u2_probe": u2, "u1_probe": u1, "omega": omega.copy()}, times,
                               dataset_attrs("title", "action"))

    new_scene = np.inf
    for k in range(1, repeats + 1):
        other = replace(sc, beam=replace(sc.beam, L=sc.beam.L * (1 + k * 1e-9)))
        started = time.perf_counter()
        fresh = sb.simulate(other, **setting)
        new_scene = min(new_scene, time.perf_counter() - started - fresh.attrs["kernel_time"])
    parts = dict(dataset=_best(dataset, repeats))
    return dict(parts, kernel=kernel, whole=whole, outside=outside, new_scene=new_scene,
                rest=outside - sum(parts.values()))


def vector_lanes():
    """Doubles a vector register of this CPU holds: 8 with AVX-512, 4 with AVX2, else 2."""
    try:
        with open("/proc/cpuinfo") as f:
            flags = set(next(line for line in f if line.startswith("flags")).split())
    except (OSError, StopIteration):
        return 2
    return 8 if "avx512f" in flags else 4 if "avx2" in flags else 2


def step_flops(model, loop=CONDENSED_LOOP, module="batch", lanes=None):
    """Floating-point operations in the machine code of the compiled function ``loop`` of
    kernels/``module`` for ``model`` (its Numba type picks the entry of the cache index), read
    from Numba's disk cache with objdump (Numba does not disassemble cached code): (flops,
    counts by instruction), or None where the cache entry or objdump is missing.

    A static count of the whole function: for a batch loop, the step (inlined, its small loops
    unrolled for the mode counts) and the once-a-scene and once-a-sample code around it.  The
    RK4 step holds its state derivative once, in a loop over its four stages
    (kernels/integrators.rk4_step), which LLVM may unroll or not: :func:`rk4_step_flops` counts it
    four times either way.  An FMA would
    count twice and a packed instruction once per lane; the kernels have no FMA (no fastmath,
    so LLVM does not contract), and the lane loops of kernels/lanes.py (``module="lanes"``,
    ``lanes`` their width W) are packed, W scenes a step."""
    folder = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.path.dirname(sb.kernels.batch.__file__), "__pycache__")
    model_type = numba.typeof(model)
    raw = None
    for index in glob.glob(os.path.join(folder, "**", f"{module}.{loop}-*.nbi"), recursive=True):
        with open(index, "rb") as f:
            pickle.load(f)  # Numba's version
            overloads = pickle.loads(f.read())[1]
        for key, name in overloads.items():
            # the first argument: the driver's owned tuple (model, workspace, state) or a
            # scheme function's model
            first = key[0][0]
            owned = first.types[0] if isinstance(first, numba.types.BaseTuple) and not \
                isinstance(first, numba.types.NamedTuple) else first
            if owned == model_type and (lanes is None or key[0][4].count == lanes):
                with open(os.path.join(os.path.dirname(index), name), "rb") as f:
                    raw = f.read()
    if raw is None:
        return None
    start = raw.find(b"\x7fELF")  # the object code inside the pickled cache entry
    if start < 0:
        return None
    with tempfile.NamedTemporaryFile(suffix=".o") as obj:
        obj.write(raw[start:])
        obj.flush()
        try:
            listing = subprocess.run(["objdump", "-d", "--no-show-raw-insn", obj.name],
                                     capture_output=True, text=True, check=True).stdout
        except (OSError, subprocess.CalledProcessError):
            return None
    return count_flops(listing, loop)


def rk4_step_flops(model):
    """Flops of one condensed RK4 step of ``model`` (specialized) with the scene loop around it,
    or None if the loop or kernels/integrators.condensed_settle (one derivative, and the spin
    rates and base loads at one time, compiled for the same model as the loop's start) is not
    in the cache.  kernels/integrators.rk4_step calls the derivative once, in a loop over the
    four stages, which LLVM may keep or unroll: a loop whose static count is below twice the
    derivative's kept it, and the other three evaluations are added (seen both ways: 722 + 3 x
    516 and 2448 flops for example 1's model)."""
    step = step_flops(model)
    settle = step_flops(model, "condensed_settle", module="integrators")
    if step is None or settle is None:
        return None
    if step[0] >= 2 * settle[0]:
        return step
    counts = dict(step[1])
    for name, count in settle[1].items():
        counts[name] = counts.get(name, 0) + 3 * count
    return step[0] + 3 * settle[0], counts


def count_flops(listing, function):
    """(flops, counts by instruction) of ``function`` in an objdump listing, or None if it has
    none: a scalar instruction is one flop a lane, a packed one one per lane of its register
    (xmm 2, ymm 4, zmm 8), a fused multiply-add two."""
    body = next((part for part in re.split(r"\n(?=[0-9a-f]+ <)", listing)
                 if function in part.split("\n", 1)[0]), "")
    counts, flops = {}, 0
    for name, kind, operand in re.findall(r"^\s+[0-9a-f]+:\s+(v?(?:fn?m(?:add|sub)\d+|add|"
                                          r"sub|mul|div|sqrt)([sp])d)\s+(\S+)", body, re.M):
        counts[name] = counts.get(name, 0) + 1
        lanes = 1 if kind == "s" else 8 if "zmm" in operand else 4 if "ymm" in operand else 2
        flops += lanes * (2 if name.lstrip("v").startswith("f") else 1)
    return (flops, counts) if flops else None


def measured_step(sc, setting, repeats=REPEATS):
    """One step's cost (s): the kernel's clock per step of ``simulate(sc, **setting)``, best of
    ``repeats``."""
    step = np.inf
    for _ in range(repeats):
        ds = sb.simulate(sc, **setting)
        step = min(step, ds.attrs["kernel_time"] / ds.attrs["steps"])
    return step


def step_bounds(sc, setting, flops, scalar_rate, repeats=REPEATS):
    """One step's measured cost (s, the kernel's clock per step, best of ``repeats``) against
    ``flops`` at ``scalar_rate`` (flop/s) and at that rate on every lane of a vector register
    (the same instructions issue at the same rate on full registers on AVX2 and AVX-512
    machines; lanes work, issue 13 item 1, keeps the arithmetic and its order, so no FMA)."""
    step = measured_step(sc, setting, repeats)
    lanes = vector_lanes()
    scalar_bound = flops / scalar_rate
    return dict(step=step, flops=flops, lanes=lanes, scalar_bound=scalar_bound,
                vector_bound=scalar_bound / lanes, scalar_ratio=step / scalar_bound,
                vector_ratio=step * lanes / scalar_bound)


def time_sweepbeam(ref):
    print(f"\n-- sweepbeam: whole simulate() call, warm, best of {ROUNDS} rounds of "
          f"{5 * REPEATS} over the settings")
    rows = []
    sc = scene()
    # Rounds over all the settings, each setting's best of all: a burst of the host's noise
    # (tens of ms) would otherwise land on one setting's whole sample of sub-millisecond calls.
    best = {}
    for _ in range(ROUNDS):
        for k, setting in enumerate(SWEEPBEAM_SETTINGS):
            seconds, _, overhead, ds = whole_calls(sc, setting, 5 * REPEATS)
            old = best.get(k, (np.inf, np.inf, None))
            best[k] = (min(old[0], seconds), min(old[1], overhead), ds)
    for k, setting in enumerate(SWEEPBEAM_SETTINGS):
        seconds, overhead, ds = best[k]
        err = history_error(ds.time.values, ds.u2_probe.values, ref)
        rows.append((setting, seconds, err, overhead))
        print(f"  {str(setting):60s} {seconds * 1e3:8.3f} ms  err {err:8.1e} m  "
              f"outside the kernel {overhead * 1e3:6.3f} ms")
    return rows


def print_split(setting):
    split = overhead_split(scene(), setting, repeats=5 * REPEATS)
    print(f"\n-- simulate {setting}: where the whole call goes (best of {5 * REPEATS} each)")
    for part in ("dataset", "rest", "kernel", "whole"):
        print(f"  {part:8s} {split[part] * 1e3:7.3f} ms")
    print(f"  outside the kernel {split['outside'] * 1e3:.3f} ms (target <= 0.1 ms); "
          f"for a scene not seen before {split['new_scene'] * 1e3:.3f} ms")


def print_bounds(setting):
    sc = scene()
    modes = as_modes(setting.get("modes"), sc.support)
    counted = rk4_step_flops(sb.build_model(sc.support, "proposed", *modes.as_tuple(), True,
                                            axial="condensed", specialize=True))
    if counted is None:
        print("\n-- step bounds: no cached condensed loop or no objdump; skipped")
        return
    flops, counts = counted
    scalar_rate, _ = machine_limits.scalar_rates()
    b = step_bounds(sc, setting, flops, scalar_rate)
    print("\n-- the condensed specialized RK4 step against the arithmetic bounds")
    print(f"  compiled loop, four derivatives: {flops} flops "
          f"({', '.join(f'{k} {v}' for k, v in counts.items())})")
    print(f"  measured step {b['step'] * 1e9:.0f} ns; "
          f"scalar bound {b['scalar_bound'] * 1e9:.0f} ns "
          f"at {scalar_rate / 1e9:.2f} Gflop/s ({b['scalar_ratio']:.2f}x); vector bound "
          f"{b['vector_bound'] * 1e9:.0f} ns on {b['lanes']} lanes ({b['vector_ratio']:.1f}x)")
    return b["step"]


def print_exponential_step(setting, rk4_step):
    """The exponential RK4 step's cost against RK4's (the same four derivatives, and 13 small
    matrix products on the lateral block; LLVM keeps or unrolls its stage loop as it does
    RK4's, so its flops are not counted apart)."""
    step = measured_step(scene(), setting)
    ratio = f" ({step / rk4_step:.2f}x RK4's)" if rk4_step else ""
    print(f"\n-- the condensed specialized exponential RK4 step: {step * 1e9:.0f} ns{ratio}")


def time_scipy(ref):
    print("\n-- SciPy solve_ivp: whole solve_scene() call, analytic Jacobian")
    rows = []
    for method, rtol in SCIPY_SETTINGS:
        seconds, ds = best_of(lambda: solve_scene(scene(), method=method, rtol=rtol), repeats=2)
        err = history_error(ds.time.values, ds.u2_probe.values, ref)
        rows.append(((method, rtol), seconds, err))
        print(f"  {method:8s} rtol {rtol:7.0e}  {seconds:8.3f} s  err {err:8.1e} m")
    return rows


def timed_sweep(side, workers=1, setting=SWEEP_SETTINGS["RK4 in lanes"]):
    """(s, Dataset) of the whole sweep of side x side scenes around example 1 (Omega_s 5.5-6.5,
    T_s 14-16 s; condensed, specialized, ``setting`` (integrator and dt), after a one-scene
    sweep that warms its kernels (sweeps/bench_lanes.py times it too)."""
    config = dict(support="cantilever", formulations=["proposed"], t_end=T_END,
                  axial="condensed", specialize=True, **setting,
                  grid=dict(omega_s=dict(start=5.5, stop=6.5, num=side),
                            T_s=dict(start=14.0, stop=16.0, num=side), L=10.0))
    sb.sweep(config, workers=workers, progress=False, omega_s=6.0, T_s=15.0)  # warm the kernels
    started = time.perf_counter()
    ds = sb.sweep(config, workers=workers, progress=False)
    return time.perf_counter() - started, ds


def time_sweep(workers, name):
    seconds, ds = timed_sweep(SWEEP_SIDE, workers, SWEEP_SETTINGS[name])
    n = SWEEP_SIDE * SWEEP_SIDE
    print(f"  {name}, {n} scenes, {workers} worker(s): {seconds:.2f} s, "
          f"{seconds / n * 1e3:.3f} ms a scene ({int((ds.status == 0).sum())} ok)")
    return seconds / n


def fastest(rows):
    ok = [r for r in rows if r[2] <= TARGET]
    return min(ok, key=lambda r: r[1]) if ok else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--no-jax", action="store_true", help="skip the JAX + diffrax peer")
    args = parser.parse_args()

    print(f"reference: example 1, t_end {T_END} s, RK4 step-converged to 1e-7 m ...", flush=True)
    ref, _ = step_converged(scene())

    ours = time_sweepbeam(ref)
    print_split(SPLIT_SETTING)
    print_exponential_step(SPLIT_SETTING, print_bounds(dict(CONDENSED, dt=0.02)))
    scipy = time_scipy(ref)
    peers = [] if args.no_jax else time_diffrax(ref)

    print(f"\n-- whole sweep of {SWEEP_SIDE}x{SWEEP_SIDE} scenes around example 1 "
          f"(condensed, specialized): {SWEEP_SETTINGS}")
    per_scene = {(name, workers): time_sweep(workers, name)
                 for name in SWEEP_SETTINGS for workers in (1, 2)}

    best_ours, best_scipy = fastest(ours), fastest(scipy)
    print(f"\n== at max error <= {TARGET:g} m, example 1, t_end {T_END} s, one core each")
    if best_ours is None or best_scipy is None:
        print("  a side did not reach the target")
        return
    print(f"  sweepbeam simulate {best_ours[0]}: {best_ours[1] * 1e3:.3f} ms "
          f"(err {best_ours[2]:.1e} m; {best_ours[3] * 1e3:.3f} ms outside the kernel)")
    print(f"  SciPy {best_scipy[0]}: {best_scipy[1]:.3f} s (err {best_scipy[2]:.1e} m)")
    print(f"  whole simulate call vs SciPy's best: {best_scipy[1] / best_ours[1]:.0f}x "
          "(target >= 1000x)")
    for name in SWEEP_SETTINGS:
        one, two = per_scene[name, 1], per_scene[name, 2]
        print(f"  sweep, {name}, 1 worker: {one * 1e3:.3f} ms a scene, "
              f"{best_scipy[1] / one:.0f}x SciPy's best (target >= 1000x, stretch 3000x); "
              f"2 workers: {two * 1e3:.3f} ms a scene ({one / two:.2f}x one worker)")
    per_scene_1 = min(per_scene[name, 1] for name in SWEEP_SETTINGS)
    best_peer = fastest(peers)
    if best_peer is not None:
        print(f"  diffrax {best_peer[0]}: {best_peer[1] * 1e3:.1f} ms a scene "
              f"(err {best_peer[2]:.1e} m): sweepbeam's sweep is "
              f"{best_peer[1] / per_scene_1:.0f}x faster per scene")
    elif peers:
        print("  diffrax: no setting reached the target")


def time_diffrax(ref):
    """Tsit5 and Kvaerno5 on the same modal model, one scene and vmapped batches."""
    libs = peers.load()
    if libs is None:
        return []
    print("\n-- JAX + diffrax: one scene (compiled, warm) and vmapped batches")
    rows = []
    times = ref.time.values
    for name, rtol, batch in DIFFRAX_SETTINGS:
        out = peers.run(libs, scene(), times, name, rtol, batch)
        err = history_error(times, out["u2"], ref)
        err_batched = history_error(times, out["u2_batched"], ref)
        rows.append(((name, rtol), out["batched"], max(err, err_batched)))
        print(f"  {name:9s} rtol {rtol:7.0e}  one scene {out['one']:7.3f} s  vmapped x{batch} "
              f"{out['batched'] * 1e3:8.2f} ms a scene  err {err:8.1e} m", flush=True)
    return rows


if __name__ == "__main__":
    main()
