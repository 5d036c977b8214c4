"""How close the kernels run to this machine's limits (printed by speed_accuracy.py too).

- The arithmetic lower bound of an RK4 step: the floating-point operations of the step,
  counted in the compiled loop's machine code (sweeps/_harness.rk4_step_flops), at the scalar
  rate this machine measures (sweeps/_harness.scalar_rates: independent multiply-adds, no SIMD:
  the kernels are compiled without fastmath, so nothing is vectorised across a reduction).
- Time to the first scene in a new process with a warm cache of compiled kernels.
- Peak memory of a 10 000-scene run without histories.

    python sweeps/machine_limits.py                # ~3 min (one cold compilation in it)
    python sweeps/machine_limits.py --write-docs   # and its section of docs/benchmarks.md
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
from dataclasses import replace

from sweepbeam import build_model, paper_example, simulate
from sweepbeam.scenes import as_modes

import _harness as harness


def rk4_step_cost(example=1, repeats=5, **options):
    """Measured seconds per RK4 step of the dynamic proposed model (best of repeats); options
    go to simulate (specialize=True: kernels compiled for the mode counts)."""
    scene = paper_example(example)
    return harness.timed(lambda: simulate(scene, "proposed", integrator="rk4", **options),
                         repeats, clock=harness.step_time).best


def counted_rk4_step(scene, modes=None, axial="dynamic", formulation="proposed"):
    """harness.rk4_step_flops of the specialized model of ``scene`` (``modes``, ``axial``),
    after two short runs that put what it reads in Numba's cache: the specialized RK4 loop,
    and one derivative compiled for the same model (condensed: RK4's own settle; dynamic: the
    specialized Newmark start).  None without objdump."""
    modes = as_modes(modes, scene.support)
    short = replace(scene, t_end=min(scene.t_end, 0.1))
    options = dict(formulation=formulation, modes=modes.as_tuple(), axial=axial, specialize=True)
    simulate(short, **options)
    if axial == "dynamic":
        simulate(short, integrator="newmark", **options)
    return harness.rk4_step_flops(build_model(scene.support, formulation, *modes.as_tuple(),
                                              True, axial=axial, specialize=True))


_FIRST_SCENE = """
import time
started = time.perf_counter()
import sweepbeam
ds = sweepbeam.simulate(sweepbeam.paper_example(1), "proposed", **{options!r})
print(time.perf_counter() - started, float(ds.u2_probe.min()))
"""


def first_scene_time(cold=False, **options):
    """(seconds from interpreter start to the first scene done, seconds inside Python) in a new
    process: after one run that makes sure the cache is warm, or ``cold`` with an empty Numba
    cache (every kernel compiled in that process)."""
    script = _FIRST_SCENE.format(options=options)
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as empty:
        if cold:
            env["NUMBA_CACHE_DIR"] = empty
        else:
            subprocess.run([sys.executable, "-c", script], check=True, capture_output=True)
        run = harness.timed(lambda: subprocess.run([sys.executable, "-c", script], check=True,
                                                   capture_output=True, text=True, env=env))
    return run.best, float(run.result.stdout.split()[0])


_BATCH_MEMORY = """
import json, resource, time
import numpy as np
from sweepbeam import build_model, paper_example
from sweepbeam.drive import EMPTY_TABLE, spin_up_rows
from sweepbeam.kernels.batch import N_SUMMARY, RK4, integrate_batch


def peak_rss_kib():
    # The high-water mark of this process's own memory: ru_maxrss would fold in the parent's
    # (Linux carries the pre-exec image's peak into it, and a spawning benchmark holds GiBs).
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


n_scenes, batch, dt, t_end = {n_scenes}, {batch}, {dt}, {t_end}
scene = paper_example(1)
model = build_model("cantilever", "proposed", 2, 3, 2, 3, axial="condensed")
# A grid over spin speed, spin-up time and length (25 x 20 x 20), material of the paper.  The
# fastest spin-ups of the longest beams (e.g. 10 rad/s in 5 s, 12 m) throw the tip beyond 10 L
# and are flagged diverged: the dynamic model and any smaller step do the same (physics, not
# the step).
omega_s, t_s, length = (a.ravel() for a in np.meshgrid(
    np.linspace(2.0, 10.0, 25), np.linspace(5.0, 15.0, 20), np.linspace(8.0, 12.0, 20)))
beam = scene.beam
c_axial = beam.EA / (beam.rho * length**2)
c_bending = beam.EI / (beam.rho * length**4)
n_out = int(round(t_end / dt)) + 1
started = time.perf_counter()
worst = 0
for lo in range(0, n_scenes, batch):
    hi = min(lo + batch, n_scenes)
    m = hi - lo
    summary = np.empty((m, N_SUMMARY)); status = np.empty(m, np.int8)
    steps = np.empty(m, np.int64); wall = np.empty(m)
    integrate_batch(model, RK4, c_axial[lo:hi], c_bending[lo:hi],
                    spin_up_rows(omega_s[lo:hi], t_s[lo:hi]), EMPTY_TABLE,
                    np.full(m, dt), np.ones(m, np.int64), length[lo:hi], np.zeros((m, 10)), n_out,
                    np.empty((m, 0)), np.empty((m, 0)), summary, status, steps, wall)
    worst += int(status.sum())
print(json.dumps(dict(seconds=time.perf_counter() - started, diverged=worst,
                      peak_rss_kib=peak_rss_kib())))
"""


def batch_peak_memory(n_scenes=10_000, batch=500, dt=0.01, t_end=20.0):
    """Peak resident memory (bytes) of a process that runs n_scenes through integrate_batch
    without histories (condensed proposed model, RK4), and its run time."""
    code = _BATCH_MEMORY.format(n_scenes=n_scenes, batch=batch, dt=dt, t_end=t_end)
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    return result["peak_rss_kib"] * 1024, result["seconds"], result["diverged"]


_ALLOCATIONS = """
from numba.core.runtime import rtsys
import sweepbeam as sb
sb.simulate(sb.paper_example(1, t_end=1.0), "proposed")  # loads the kernels and starts the runtime
for t_end in (1.0, 1.0, 4.0):  # one more warm-up, then a short and a long run
    before = rtsys.get_allocation_stats().alloc
    ds = sb.simulate(sb.paper_example(1, t_end=t_end), "proposed", integrator="{integrator}")
    print(rtsys.get_allocation_stats().alloc - before, ds.attrs["steps"])
"""


def step_loop_allocations(integrator="rk4"):
    """Extra NRT allocations of a run four times longer than another (0: none in the loop)."""
    env = dict(os.environ, NUMBA_NRT_STATS="1")
    out = subprocess.run([sys.executable, "-c", _ALLOCATIONS.format(integrator=integrator)],
                         check=True, capture_output=True, text=True, env=env)
    (_, _), (short, short_steps), (long, long_steps) = (
        map(int, line.split()) for line in out.stdout.split("\n") if line.strip())
    return long - short, long_steps - short_steps


def report():
    """The printed lines and a dict of the figures."""
    throughput, latency = harness.scalar_rates()
    step = rk4_step_cost()
    special_step = rk4_step_cost(specialize=True)
    counted = counted_rk4_step(paper_example(1))
    flops = counted[0] if counted else float("nan")
    bound = flops / throughput
    total, inside = first_scene_time()
    fastest = dict(axial="condensed", dt=0.04, specialize=True)
    special_total, _ = first_scene_time(**fastest)
    cold_total, _ = first_scene_time(cold=True, **fastest)
    memory, seconds, diverged = batch_peak_memory()
    allocations = {name: step_loop_allocations(name) for name in ("rk4", "newmark")}
    figures = dict(scalar_rate_flops=throughput, latency_bound_rate_flops=latency,
                   rk4_step_flops=flops, rk4_step_seconds=step, rk4_step_lower_bound=bound,
                   rk4_step_seconds_specialized=special_step,
                   first_scene_seconds=total, first_scene_seconds_in_python=inside,
                   first_scene_seconds_specialized=special_total,
                   first_scene_seconds_specialized_cold=cold_total,
                   batch_peak_memory_bytes=memory, batch_seconds=seconds,
                   batch_diverged=diverged)
    lines = [
        f"scalar rate: {throughput / 1e9:.2f} Gflop/s independent multiply-adds, "
        f"{latency / 1e9:.2f} Gflop/s in one dependent chain",
        f"RK4 step (example 1, proposed, dynamic): {step * 1e9:.0f} ns measured; "
        f"{flops} flops (counted in the compiled loop) -> lower bound {bound * 1e9:.0f} ns; "
        f"ratio {step / bound:.1f} (target <= 3); compiled for the mode counts "
        f"(specialize=True): {special_step * 1e9:.0f} ns, ratio {special_step / bound:.1f}",
        f"first scene in a new process, warm cache: {total:.2f} s from interpreter start "
        f"({inside:.2f} s after it; target < 2 s); the fastest option (condensed, specialized, "
        f"dt = 40 ms): {special_total:.2f} s warm, {cold_total:.1f} s with an empty cache "
        f"(every kernel it needs compiled once)",
        "allocations in the step loop: " + ", ".join(
            f"{name} {extra} more over {steps} more steps" for name, (extra, steps)
            in allocations.items()),
        f"10 000 scenes without histories (condensed RK4, 20 s each): peak memory "
        f"{memory / 2**20:.0f} MiB (target < 1024 MiB), {seconds:.1f} s, {diverged} diverged",
    ]
    return lines, figures


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    harness.add_docs_flag(parser)
    args = parser.parse_args(argv)
    out = harness.Report("machine_limits", "Machine limits: the RK4 step's arithmetic bound, "
                         "the first scene, memory", script=__file__, argv=argv)
    for line in report()[0]:
        out.line(f"- {line}")
    out.write(args.write_docs)


if __name__ == "__main__":
    main()
