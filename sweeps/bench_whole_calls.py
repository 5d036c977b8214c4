"""Throughput as a user meets it: whole calls and whole sweeps, one core against one core.

Example 1 of the paper (proposed formulation, paper modes) with t_end = 30 s, every method at a max
error of the probe history <= 1e-4 m against the step-converged RK4 reference of the same model
(sweepbeam.reference.step_converged: the step halved until the history moves < 1e-7 m):

- sweepbeam: the whole ``simulate`` call (model, plan, kernel and Dataset), warm, best of several;
  the fastest of a few settings that meets the target; and the overhead outside the kernel
  (the call's time minus the kernel's own clock);
- SciPy: the whole ``solve_scene`` call (``solve_ivp`` with the analytic Jacobian), the fastest
  solver and rtol that meets the target;
- JAX + diffrax (when installed: ``pip install -e '.[peers]'``): Tsit5 (explicit) and Kvaerno5
  (implicit) over rtol, one scene (compiled, warm) and vmapped batches (256 scenes for Tsit5,
  16 for Kvaerno5), time per scene; what a Python user who wants batched ODE sweeps would reach for;
- a whole ``sweep`` of 4096 scenes around example 1 (Omega_s x T_s, 64 x 64) with one worker, time
  per scene including the cluster's start; then with two workers, reported separately (the two
  vCPUs of this machine share one physical core).

JAX is held to one thread (XLA flags set before it is imported) so that every peer uses one core.

    python sweeps/bench_whole_calls.py            # about 10 min (diffrax's stiff runs dominate)
    python sweeps/bench_whole_calls.py --no-jax   # sweepbeam and SciPy only
"""
import argparse
import os
import time

os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false "
                                   "intra_op_parallelism_threads=1")

import numpy as np  # noqa: E402

import sweepbeam as sb  # noqa: E402
from sweepbeam.baseline import solve_scene  # noqa: E402
from sweepbeam.reference import max_change, step_converged  # noqa: E402

T_END = 30.0
TARGET = 1e-4  # m
REPEATS = 7
# Candidate sweepbeam settings, cheapest first: condensed axial modes (the step is then held by the
# bending modes), kernels compiled for the mode counts.
SWEEPBEAM_SETTINGS = [
    dict(formulation="proposed", axial="condensed", specialize=True, dt=0.04),
    dict(formulation="proposed", axial="condensed", specialize=True, dt=0.02),
    dict(formulation="proposed", axial="condensed", specialize=True, dt=0.01),
    dict(formulation="proposed", specialize=True),
]
SCIPY_SETTINGS = [("Radau", 1e-3), ("Radau", 1e-4), ("Radau", 1e-5), ("BDF", 1e-4),
                  ("LSODA", 1e-5)]
# (solver, rtol, scenes per vmapped batch): the implicit solver's batches are kept small, since a
# batch of 256 did not finish in 4 minutes here.
DIFFRAX_SETTINGS = [("Tsit5", 1e-4, 256), ("Tsit5", 1e-6, 256), ("Kvaerno5", 1e-4, 16)]
SWEEP_SIDE = 64


def scene():
    return sb.paper_example(1, t_end=T_END)


def history_error(times, u2, ref):
    """max |u2 - u2_ref| over the run's own samples (a step longer than the reference's 10 ms
    output interval samples every step); inf if it diverged."""
    ref_u2 = ref.u2_probe.sel(time=np.asarray(times), method="nearest", tolerance=1e-9)
    return max_change(u2, ref_u2.values)


def best_of(call, repeats=REPEATS):
    """(best wall time of the whole call, its last result)."""
    best, out = np.inf, None
    for _ in range(repeats):
        started = time.perf_counter()
        out = call()
        best = min(best, time.perf_counter() - started)
    return best, out


def time_sweepbeam(ref):
    print("\n-- sweepbeam: whole simulate() call, warm, best of", REPEATS)
    rows = []
    for setting in SWEEPBEAM_SETTINGS:
        sb.simulate(scene(), **setting)  # compile or load from the disk cache
        seconds, ds = best_of(lambda: sb.simulate(scene(), **setting))
        err = history_error(ds.time.values, ds.u2_probe.values, ref)
        overhead = seconds - ds.attrs["kernel_time"]
        rows.append((setting, seconds, err, overhead))
        print(f"  {str(setting):60s} {seconds * 1e3:8.3f} ms  err {err:8.1e} m  "
              f"outside the kernel {overhead * 1e3:6.3f} ms")
    return rows


def time_scipy(ref):
    print("\n-- SciPy solve_ivp: whole solve_scene() call, analytic Jacobian")
    rows = []
    for method, rtol in SCIPY_SETTINGS:
        seconds, ds = best_of(lambda: solve_scene(scene(), method=method, rtol=rtol), repeats=2)
        err = history_error(ds.time.values, ds.u2_probe.values, ref)
        rows.append(((method, rtol), seconds, err))
        print(f"  {method:8s} rtol {rtol:7.0e}  {seconds:8.3f} s  err {err:8.1e} m")
    return rows


def time_sweep(workers):
    config = dict(support="cantilever", formulations=["proposed"], t_end=T_END,
                  axial="condensed", specialize=True, dt=0.02,
                  grid=dict(omega_s=dict(start=5.5, stop=6.5, num=SWEEP_SIDE),
                            T_s=dict(start=14.0, stop=16.0, num=SWEEP_SIDE), L=10.0))
    sb.sweep(config, workers=workers, progress=False, omega_s=6.0, T_s=15.0)  # warm the kernels
    started = time.perf_counter()
    ds = sb.sweep(config, workers=workers, progress=False)
    seconds = time.perf_counter() - started
    n = SWEEP_SIDE * SWEEP_SIDE
    print(f"  {n} scenes, {workers} worker(s): {seconds:.2f} s, {seconds / n * 1e3:.3f} ms a scene "
          f"({int((ds.status == 0).sum())} ok)")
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
    scipy = time_scipy(ref)
    peers = [] if args.no_jax else time_diffrax(ref)

    print(f"\n-- whole sweep of {SWEEP_SIDE}x{SWEEP_SIDE} scenes around example 1 "
          "(condensed, specialized, dt 20 ms)")
    per_scene_1 = time_sweep(1)
    per_scene_2 = time_sweep(2)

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
    print(f"  sweep, 1 worker: {per_scene_1 * 1e3:.3f} ms a scene, "
          f"{best_scipy[1] / per_scene_1:.0f}x SciPy's best (target >= 1000x, stretch 3000x)")
    print(f"  sweep, 2 workers: {per_scene_2 * 1e3:.3f} ms a scene "
          f"({per_scene_1 / per_scene_2:.2f}x one worker)")
    best_peer = fastest(peers)
    if best_peer is not None:
        print(f"  diffrax {best_peer[0]}: {best_peer[1] * 1e3:.1f} ms a scene "
              f"(err {best_peer[2]:.1e} m): sweepbeam's sweep is "
              f"{best_peer[1] / per_scene_1:.0f}x faster per scene")
    elif peers:
        print("  diffrax: no setting reached the target")


def time_diffrax(ref):
    """Tsit5 and Kvaerno5 on the same modal model, one scene and vmapped batches."""
    try:
        import jax
        import jax.numpy as jnp
        import diffrax
    except ImportError:
        print("\n-- JAX + diffrax not installed (pip install -e '.[peers]'): peer skipped")
        return []
    jax.config.update("jax_enable_x64", True)
    sc = scene()
    model = sb.build_model("cantilever", "proposed", 2, 3, 2, 3, True)
    m = {k: jnp.asarray(getattr(model, k)) for k in
         ("m11", "m12", "minv11", "minv22", "s1", "s2", "k1", "k2", "kg", "g", "h", "m22",
          "probe_u2")}
    n1, n2 = model.m11.shape[0], model.m22.shape[0]
    n = n1 + n2
    c_a, c_b = sc.beam.c_axial, sc.beam.c_bending
    t_s = sc.spin.T_s

    def rhs(t, y, omega_s):
        # The same equations as sweepbeam.baseline.ModalEquations, in jax.numpy.
        q1, q2, v1, v2 = y[:n1], y[n1:n], y[n:n + n1], y[n + n1:]
        phase = 2.0 * jnp.pi * t / t_s
        rate = omega_s / t_s
        spinning_up = t < t_s
        w = jnp.where(spinning_up, rate * (t - t_s / (2.0 * jnp.pi) * jnp.sin(phase)), omega_s)
        wd = jnp.where(spinning_up, rate * (1.0 - jnp.cos(phase)), 0.0)
        hq = jnp.einsum("kjm,m->kj", m["h"], q2)
        e = m["g"] @ q1 + 0.5 * (hq @ q2)
        f1 = c_a * (m["k1"] @ q1 + m["g"].T @ e)
        f2 = c_b * (m["k2"] @ q2) + w**2 * (m["kg"] @ q2) + c_a * (hq.T @ e)
        r1 = w * w * (m["s1"] + m["m11"] @ q1) + m["m12"] @ (2.0 * w * v2 + wd * q2) - f1
        r2 = -wd * m["s2"] + w * w * (m["m22"] @ q2) - m["m12"].T @ (2.0 * w * v1 + wd * q1) - f2
        return jnp.concatenate([y[n:], m["minv11"] @ r1, m["minv22"] @ r2])

    times = ref.time.values
    ts = jnp.asarray(times)

    def solver_for(name, rtol):
        solver = getattr(diffrax, name)()
        controller = diffrax.PIDController(rtol=rtol, atol=1e-5 * rtol)

        def solve(omega_s):
            sol = diffrax.diffeqsolve(diffrax.ODETerm(rhs), solver, 0.0, float(times[-1]), 1e-4,
                                      jnp.zeros(2 * n), args=omega_s,
                                      saveat=diffrax.SaveAt(ts=ts),
                                      stepsize_controller=controller, max_steps=2_000_000)
            return sol.ys[:, n1:n] @ m["probe_u2"] * sc.beam.L
        return solve

    print("\n-- JAX + diffrax: one scene (compiled, warm) and vmapped batches")
    rows = []
    for name, rtol, batch in DIFFRAX_SETTINGS:
        solve = jax.jit(solver_for(name, rtol))
        u2 = np.asarray(solve(sc.spin.omega_s))  # compile
        seconds, _ = best_of(lambda: solve(sc.spin.omega_s).block_until_ready(), repeats=2)
        err = history_error(times, u2, ref)
        batched = jax.jit(jax.vmap(solver_for(name, rtol)))
        omegas = jnp.linspace(5.5, 6.5, batch).at[0].set(sc.spin.omega_s)
        batched(omegas).block_until_ready()  # compile
        per_scene, out = best_of(lambda: batched(omegas).block_until_ready(), repeats=1)
        per_scene /= batch
        err_batched = history_error(times, np.asarray(out[0]), ref)
        rows.append(((name, rtol), per_scene, max(err, err_batched)))
        print(f"  {name:9s} rtol {rtol:7.0e}  one scene {seconds:7.3f} s  vmapped x{batch} "
              f"{per_scene * 1e3:8.2f} ms a scene  err {err:8.1e} m", flush=True)
    return rows


if __name__ == "__main__":
    main()
