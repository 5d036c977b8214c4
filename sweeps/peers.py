"""The JAX + diffrax peer: the modal model of one scene through diffrax's adaptive solvers, one
scene at a time and in vmapped batches, as a Python user who wants batched ODE sweeps would
write it.  Used by sweeps/bench_whole_calls.py and sweeps/speed_accuracy.py.

An optional benchmark extra (``pip install -e '.[peers]'``), never a dependency: without jax or
diffrax, :func:`load` says so and returns None, and the scripts skip the peer.  JAX is held to
one thread (XLA flags set before it is imported) so that it uses one core like every other run.
"""
import os

import numpy as np

import sweepbeam as sb
from sweepbeam.baseline import ATOL_PER_RTOL
from sweepbeam.scenes import as_modes

import _harness as harness

os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false "
                                   "intra_op_parallelism_threads=1")

# The model arrays the right-hand side reads (sweepbeam.baseline.ModalEquations, in jax.numpy).
_ARRAYS = ("m11", "m12", "minv11", "minv22", "s1", "s2", "k1", "k2", "kg", "g", "h", "m22",
           "probe_u2")
SOLVERS = ("Tsit5", "Kvaerno5")  # explicit (5th order Runge-Kutta) and implicit (ESDIRK)
# Steps allowed per second of run before it counts as diverged.  A sound Tsit5 run of example 1
# takes 3300-4200 a second at rtol 1e-4 ... 1e-7 (its step is held by the axial modes'
# stability), Kvaerno5 1100 at rtol 1e-3 and 12 600 at 1e-7 (diffrax 0.7.2); a run that drifts
# unstable (Tsit5 at rtol 1e-3) then rejects nearly every step and would run on for minutes.
MAX_STEPS_PER_SECOND = 25_000
SLOW_RUN = 20.0  # s: a run this long is timed once, not at the mercy of a noisy moment


def load():
    """(jax, jax.numpy, diffrax) with 64-bit floats on, or None after saying they are missing."""
    try:
        import jax
        import jax.numpy as jnp
        import diffrax
    except ImportError:
        print("\n-- JAX + diffrax not installed (pip install -e '.[peers]'): peer skipped")
        return None
    jax.config.update("jax_enable_x64", True)
    return jax, jnp, diffrax


def right_hand_side(libs, scene):
    """(rhs(t, y, omega_s) of the state y = (q1, q2, q1', q2') / L in jax.numpy, the model,
    n1, n) of ``scene`` (proposed formulation, paper modes)."""
    _, jnp, _ = libs
    modes = as_modes(None, scene.support)
    model = sb.build_model(scene.support, "proposed", *modes.as_tuple(), True)
    m = {k: jnp.asarray(getattr(model, k)) for k in _ARRAYS}
    n1, n2 = model.m11.shape[0], model.m22.shape[0]
    n = n1 + n2
    c_a, c_b = scene.beam.c_axial, scene.beam.c_bending
    t_s = scene.spin.T_s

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
    return rhs, m, n1, n


def solver(libs, scene, times, name, rtol):
    """A function omega_s -> (u2 of the probe in m at ``times``, steps taken) that integrates
    ``scene`` (proposed formulation, paper modes, from rest) with diffrax's ``name`` at ``rtol``
    (atol the same per rtol as sweepbeam.baseline's); jit it, or vmap and jit it."""
    _, jnp, diffrax = libs
    rhs, m, n1, n = right_hand_side(libs, scene)
    ts = jnp.asarray(times)
    method = getattr(diffrax, name)()
    controller = diffrax.PIDController(rtol=rtol, atol=ATOL_PER_RTOL * rtol)
    max_steps = int(MAX_STEPS_PER_SECOND * times[-1]) + 1

    def solve(omega_s):
        sol = diffrax.diffeqsolve(diffrax.ODETerm(rhs), method, 0.0, float(times[-1]), 1e-4,
                                  jnp.zeros(2 * n), args=omega_s, saveat=diffrax.SaveAt(ts=ts),
                                  stepsize_controller=controller, max_steps=max_steps,
                                  throw=False)
        # A run out of steps gives NaN, which the scripts count as diverged, rather than an
        # exception that would end the whole benchmark (and, vmapped, the whole batch).
        u2 = sol.ys[:, n1:n] @ m["probe_u2"] * scene.beam.L
        ok = sol.result == diffrax.RESULTS.successful
        return jnp.where(ok, u2, jnp.nan), sol.stats["num_steps"]
    return solve


def run(libs, scene, times, name, rtol, batch, repeats=2):
    """One setting, warm (compiled first): dict of the time of one scene ("one", s), the time
    per scene of a vmapped batch of ``batch`` scenes over omega_s in [5.5, 6.5] with the
    scene's own first ("batched", s; None when batch < 2), the probe history of the scene
    ("u2", m) and of the batch's first ("u2_batched"), and the steps taken ("steps").  A
    setting whose first timed call takes over SLOW_RUN s is timed once."""
    jax, jnp, _ = libs
    omega_s = scene.spin.omega_s
    # Compiled ahead of time, so that no untimed run is spent on compiling.
    one = jax.jit(solver(libs, scene, times, name, rtol)).lower(omega_s).compile()
    first = harness.timed(lambda: jax.block_until_ready(one(omega_s)))
    seconds, (u2, n_steps) = first.best, first.result
    if seconds < SLOW_RUN and repeats > 1:
        seconds = min(seconds, harness.timed(lambda: jax.block_until_ready(one(omega_s)),
                                             repeats - 1).best)
    out = dict(one=seconds, u2=np.asarray(u2), steps=int(n_steps), batched=None,
               u2_batched=None)
    if batch >= 2:
        omegas = jnp.linspace(5.5, 6.5, batch).at[0].set(omega_s)
        batched = jax.jit(jax.vmap(solver(libs, scene, times, name, rtol))).lower(omegas).compile()
        run = harness.timed(lambda: jax.block_until_ready(batched(omegas)))
        out.update(batched=run.best / batch, u2_batched=np.asarray(run.result[0][0]))
    return out
