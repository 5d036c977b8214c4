"""The JAX + diffrax peer of the benchmarks (sweeps/peers.py), when the optional ``.[peers]``
extra is installed; skipped without it (tests/test_whole_call.py checks that the chart then
skips the peer with a message).  sweeps/peers.py imports as a module (pytest's pythonpath
setting in pyproject.toml)."""
import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam.baseline import ModalEquations, solve_scene
from sweepbeam.scenes import as_modes

import peers  # sets the one-thread XLA flags before jax is imported

LIBS = peers.load()
if LIBS is None:
    pytest.skip("the optional .[peers] extra (jax, diffrax) is not installed",
                allow_module_level=True)


@pytest.mark.parametrize("example", [1, 2])
def test_the_jax_right_hand_side_is_the_baselines(example):
    # The jax.numpy copy of the equations against sweepbeam.baseline's NumPy one (itself tested
    # against the kernels), at states of the paper's sizes (q1/L ~ 1e-5, q2/L ~ 1e-2, rates
    # ~ 1e-1 1/s) during the spin-up and after it.  The two differ only in the order of the
    # sums, whose terms are at most ~1e3 times the result: 1e-12 relative is round-off.
    scene = sb.paper_example(example)
    model = sb.build_model(scene.support, "proposed", *as_modes(None, scene.support).as_tuple(),
                           True)
    eqs = ModalEquations(model, scene.beam.c_axial, scene.beam.c_bending, scene.spin.omega_s,
                         scene.spin.T_s)
    rhs, _, n1, n = peers.right_hand_side(LIBS, scene)
    scale = np.concatenate([np.full(n1, 1e-5), np.full(n - n1, 1e-2), np.full(n, 1e-1)])
    rng = np.random.default_rng(example)
    for t in (0.3, 7.5, 14.9, 15.0, 18.0):
        y = rng.normal(size=2 * n) * scale
        expected = eqs(t, y)
        got = np.asarray(rhs(t, LIBS[1].asarray(y), scene.spin.omega_s))
        assert np.max(np.abs(got - expected)) <= 1e-12 * np.max(np.abs(expected)), t


def test_the_peer_solves_the_scene_and_gives_nan_when_it_runs_out_of_steps(monkeypatch):
    jax = LIBS[0]
    scene = sb.paper_example(1, t_end=2.0)
    ref = solve_scene(scene, "proposed", method="DOP853", rtol=1e-10)
    times = ref.time.values
    u2, steps = jax.jit(peers.solver(LIBS, scene, times, "Tsit5", 1e-8))(scene.spin.omega_s)
    # DOP853 at rtol 1e-10 is within 1e-14 m of the step-converged reference (docs/speed.md).
    # Tsit5 measured 1.9e-11 m at rtol 1e-6 and 4e-14 m at 1e-8 (diffrax 0.7.2) on this 0.1 m
    # history: 1e-12 m bounds its error at 1e-8 with room, and any wrong term is far above it.
    assert np.max(np.abs(np.asarray(u2) - ref.u2_probe.values)) < 1e-12
    assert int(steps) > 100
    # 11 steps for 1 s of a run whose stability needs thousands: out of steps, NaN, also in a
    # vmapped batch (every lane), instead of an exception out of the compiled solve.
    monkeypatch.setattr(peers, "MAX_STEPS_PER_SECOND", 10)
    short = sb.paper_example(1, t_end=1.0)
    solve = peers.solver(LIBS, short, times[times <= 1.0], "Tsit5", 1e-4)
    u2, steps = jax.jit(solve)(short.spin.omega_s)
    assert np.isnan(np.asarray(u2)).all() and int(steps) == 11
    u2s, _ = jax.jit(jax.vmap(solve))(LIBS[1].asarray([5.5, 6.0]))
    assert np.isnan(np.asarray(u2s)).all()
