"""The exponential RK4 integrator (kernels/exponential.py, sweepbeam/exponential.py): its phi
functions, its linearization, its order, its stability past RK4's limit, and its refusals."""
import math
import warnings

import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam.campbell import campbell
from sweepbeam.drive import drive_rows
from sweepbeam.exponential import (batch_propagators, expm_stack, lateral_linearization,
                                   phi_functions, propagators_of, scene_propagators,
                                   settled_lateral)
from sweepbeam.formulations import build_model
from sweepbeam.kernels.batch import ETDRK4, N_SUMMARY, RK4, integrate_batch
from sweepbeam.scenes import as_modes

EXAMPLE = sb.paper_example(1, t_end=6.0)  # the spin-up's first 6 s: the deflection's growth
CONDENSED = dict(formulation="proposed", axial="condensed")


def condensed_model():
    return build_model("cantilever", "proposed", *as_modes(None, "cantilever").as_tuple(), True,
                       axial="condensed")


def test_phi_functions_satisfy_their_recurrence_and_the_scalar_formulas():
    rng = np.random.default_rng(3)
    z = rng.normal(size=(5, 5)) * 3.0
    exp, *phi = phi_functions(z)
    # phi_{k-1}(Z) = phi_k(Z) Z + I / (k-1)!, with phi_0 = e^Z; expm's relative accuracy is some
    # 1e-15 times the norm of Z (Higham 2008), here ~10
    previous = exp
    for k, current in enumerate(phi, start=1):
        np.testing.assert_allclose(current @ z + np.eye(5) / math.factorial(k - 1), previous,
                                   rtol=1e-12, atol=1e-12)
        previous = current
    # a diagonal Z gives the scalar functions, down to z -> 0 where phi_k -> 1/k!
    values = np.array([-40.0, -1.0, 0.0, 0.5, 30.0])
    exp, phi1, phi2, phi3 = phi_functions(np.diag(values))
    for x, e, p1, p2, p3 in zip(values, np.diag(exp), np.diag(phi1), np.diag(phi2),
                                np.diag(phi3)):
        if x == 0.0:
            expected = (1.0, 1.0, 0.5, 1.0 / 6.0)
        else:
            expected = (math.exp(x), math.expm1(x) / x, (math.expm1(x) - x) / x**2,
                        (math.expm1(x) - x - x * x / 2) / x**3)
        np.testing.assert_allclose((e, p1, p2, p3), expected, rtol=1e-12)


def _block(z, count=3):
    """The block matrix whose exponential's first block row is (e^Z, phi_1 .. phi_count)."""
    m = z.shape[0]
    block = np.zeros(((count + 1) * m, (count + 1) * m))
    block[:m, :m] = z
    for k in range(count):
        block[k * m:(k + 1) * m, (k + 1) * m:(k + 2) * m] = np.eye(m)
    return block


def test_expm_stack_is_the_exponential_to_round_off():
    """Against 40 digits (mpmath): the propagators' block matrices of example 1 at steps of
    10 ms to 0.3 s (dt omega_max up to 21, 1-norms up to 1.8e3) and nonnormal random ones.
    The algorithm's backward error is below the unit roundoff, so the forward error is the
    exponential's condition times 1e-16: measured 2e-17 to 3e-15 relative to the largest entry
    (scipy.linalg.expm's: up to 8e-15 on the same blocks)."""
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 40
    beam = EXAMPLE.beam
    a = lateral_linearization(condensed_model(), beam.c_axial, beam.c_bending, 6.0)
    rng = np.random.default_rng(7)
    triangular = np.triu(rng.normal(size=(8, 8)), 1) * 30.0 + np.diag(rng.normal(size=8))
    matrices = [_block(dt * a) for dt in (0.01, 0.15, 0.3)] + [
        rng.normal(size=(8, 8)) * 4.0, triangular]
    for matrix in matrices:
        exact = np.array(mpmath.expm(mpmath.matrix(matrix.tolist())).tolist(), dtype=float)
        ours = expm_stack(matrix[None])[0]
        assert np.abs(ours - exact).max() <= 1e-14 * np.abs(exact).max()


def test_each_exponential_of_a_stack_is_its_own():
    """Every matrix is scaled by its own power of two (norms from 1e-3 to 1e3 here, and the
    zero matrix, which needs none): its exponential in any stack is the one it has alone, to
    the bit, which is what lets a sweep's batch give each scene simulate's propagators."""
    rng = np.random.default_rng(11)
    r = rng.normal(size=(6, 12, 12))
    # skew-symmetric (oscillators, as the propagators' A) plus a decaying part: no overflow
    stack = (r - np.swapaxes(r, 1, 2) - 2.0 * np.eye(12)) * np.array(
        [1e-3, 0.1, 1.0, 10.0, 1e2, 1e3])[:, None, None]
    stack[2] = 0.0
    together = expm_stack(stack)
    # e^0 = I to the Pade solve's round-off (it divides by its constant term: 1 - 1e-16)
    np.testing.assert_allclose(together[2], np.eye(12), rtol=0, atol=2.3e-16)
    for i in range(len(stack)):
        np.testing.assert_array_equal(expm_stack(stack[i:i + 1])[0], together[i])
        np.testing.assert_array_equal(expm_stack(stack[::-1])[len(stack) - 1 - i], together[i])


def test_the_propagators_are_the_phi_functions_to_round_off():
    """propagators_of takes the whole step's e^Z, phi_k(Z) from the half step's by the doubling
    rule; against the 40-digit exponential of Z's own block matrix (mpmath) its matrices are
    right to 1e-14 of their largest entry (measured 2e-16 to 4e-15; the direct combination of
    the whole step's functions in double precision was 1.4e-14 off for F_END at 10 ms)."""
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 40
    beam = EXAMPLE.beam
    a = lateral_linearization(condensed_model(), beam.c_axial, beam.c_bending, 6.0)
    for dt in (0.01, 0.15, 1.0):
        top = mpmath.expm(mpmath.matrix(_block(dt * a).tolist()))[:6, :]
        whole, phi1, phi2, phi3 = (top[:, 6 * k:6 * (k + 1)] for k in range(4))
        h = mpmath.mpf(dt)
        expected = {"whole": whole, "start": h * (phi1 - 3 * phi2 + 4 * phi3),
                    "middle": 2 * h * (phi2 - 2 * phi3), "end": h * (4 * phi3 - phi2)}
        for got, name in zip(propagators_of(a, dt)[3:], expected):
            exact = np.array(expected[name].tolist(), dtype=float)
            assert np.abs(got - exact).max() <= 1e-14 * np.abs(exact).max(), (dt, name)


def test_a_batchs_propagators_are_each_scenes_own():
    """Scenes repeated, reordered and mixed with others (spins, lengths, steps) get the
    propagators each has alone, to the bit, and the batch's array is writeable (the kernel's
    one compiled signature)."""
    modes = as_modes(None, "cantilever").as_tuple()
    beams = [sb.Beam(L=length, **sb.scenes.PAPER_MATERIAL) for length in (9.0, 10.0, 10.75)]
    rows = [(b.c_axial, b.c_bending, omega, dt) for b in beams for omega in (3.0, 9.0)
            for dt in (0.05, 0.15)]
    rows = np.array(rows + rows[::-3])
    batch = batch_propagators("etdrk4", "cantilever", "proposed", modes, True, None, *rows.T)
    assert batch.flags.writeable and batch.shape == (len(rows), 7, 6, 6)
    for row, got in zip(rows, batch):
        alone = scene_propagators("cantilever", "proposed", modes, True, None, *row)
        np.testing.assert_array_equal(got, alone)
    assert batch_propagators("rk4", "cantilever", "proposed", modes, True, None,
                             *rows.T) is None


def test_linearization_has_the_campbell_diagrams_bending_frequencies():
    """Independent code: the Campbell diagram linearizes the dynamic model (axial inertia in
    full) about its settled state.  The condensed model keeps the axial inertia to first order
    in (omega_bending / omega_axial)^2, so the two agree to the next term, 4 Omega^2 /
    omega_axial^2 (omega_bending / omega_axial)^2 ~ 2e-6 for the third bending mode at 6 rad/s
    (measured: 5e-9 to 3e-8)."""
    beam = EXAMPLE.beam
    a = lateral_linearization(condensed_model(), beam.c_axial, beam.c_bending, 6.0)
    roots = np.linalg.eigvals(a)
    # undamped: the roots are +-i omega, without growth or decay
    assert np.abs(roots.real).max() < 1e-9 * np.abs(roots).max()
    ours = np.sort(np.abs(roots.imag))[::2]
    diagram = campbell(omega=[6.0], beam=beam)
    bending = diagram.bending_share.values[0] > 0.5
    np.testing.assert_allclose(ours, np.sort(diagram.frequency.values[0][bending]), rtol=2e-6)


def test_fourth_order_against_a_converged_run():
    """Halving the step cuts the error by 2^4 = 16 in the asymptotic range; measured 25 and 30
    from 50 ms down (the 2.5 ms RK4 run is converged to ~1e-10 m).  Larger steps are not yet
    asymptotic (the ratios there are 7-9)."""
    ref = sb.simulate(EXAMPLE, **CONDENSED, dt=0.0025, output_interval=0.0025)
    errors = []
    for dt in (0.05, 0.025, 0.0125):
        run = sb.simulate(EXAMPLE, **CONDENSED, integrator="etdrk4", dt=dt)
        errors.append(float(np.abs(run.u2_probe.values - ref.u2_probe.sel(
            time=run.time.values, method="nearest", tolerance=1e-9).values).max()))
    assert errors[0] < 1e-4  # m: the project's accuracy target, already at 50 ms
    assert errors[0] / errors[1] > 10 and errors[1] / errors[2] > 10


def test_stable_and_accurate_past_rk4s_stability_limit():
    """At 50 ms, past RK4's limit 2.785 / omega_max = 39 ms, RK4 blows up and says why, while the
    exponential scheme stays within 1e-4 m of the converged run (measured 1.2e-5 m): the
    stiffest bending mode's linear part is integrated exactly."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        rk4 = sb.simulate(EXAMPLE, **CONDENSED, dt=0.05)
    assert rk4.attrs["status"] == "unstable_step"
    run = sb.simulate(EXAMPLE, **CONDENSED, integrator="etdrk4", dt=0.05)
    ref = sb.simulate(EXAMPLE, **CONDENSED, dt=0.01)
    assert run.attrs["status"] == "ok" and run.attrs["integrator"] == "etdrk4"
    error = np.abs(run.u2_probe.values - ref.u2_probe.sel(time=run.time.values, method="nearest",
                                                          tolerance=1e-9).values).max()
    assert error < 1e-4
    # a step of 0.3 s (dt omega_max = 21) still runs, if less accurately
    assert sb.simulate(EXAMPLE, **CONDENSED, integrator="etdrk4", dt=0.3).attrs["status"] == "ok"


def test_past_the_pinned_beams_buckling_speed_it_linearizes_about_the_buckled_state():
    """Example 2 spins a pinned beam to 6 rad/s, past its buckling speed (2.2 rad/s): about the
    straight state A has a growing root (+10/s), about the settled buckled state only
    oscillations, and with that A a 20 ms step stays within 1e-5 m of a converged run
    (measured 3e-6 m; linearized about the straight state, the same run was 1e-3 m off at 50 ms
    and diverged at 100 ms)."""
    scene = sb.paper_example(2, t_end=20.0)
    beam, modes = scene.beam, as_modes(None, "pinned").as_tuple()
    model = build_model("pinned", "proposed", *modes, True, axial="condensed")
    straight = np.linalg.eigvals(lateral_linearization(model, beam.c_axial, beam.c_bending, 6.0))
    assert straight.real.max() > 9.0
    settled = settled_lateral("pinned", "proposed", modes, True, None, beam.c_axial,
                              beam.c_bending, 6.0)
    assert abs(model.probe_u2 @ settled) * beam.L > 0.05  # m: buckled (0.10 m at the midpoint)
    buckled = np.linalg.eigvals(lateral_linearization(model, beam.c_axial, beam.c_bending, 6.0,
                                                      settled))
    # oscillations only: about a deflected state the condensed model is conservative to the
    # order of the axial inertia it keeps (measured real parts: 1e-6 of the frequencies), and
    # they are the Campbell diagram's on its buckled branch (independent code, as above)
    assert np.abs(buckled.real).max() < 1e-5 * np.abs(buckled).max()
    diagram = campbell(support="pinned", omega=[6.0], beam=beam)
    assert int(diagram.branch.values[0]) != 0  # the diagram follows the buckled state too
    bending = diagram.bending_share.values[0] > 0.5
    np.testing.assert_allclose(np.sort(np.abs(buckled.imag))[::2],
                               np.sort(diagram.frequency.values[0][bending]), rtol=2e-6)
    run = sb.simulate(scene, **CONDENSED, integrator="etdrk4", dt=0.02)
    ref = sb.simulate(scene, **CONDENSED, dt=0.005, output_interval=0.005)
    error = np.abs(run.u2_probe.values - ref.u2_probe.sel(time=run.time.values, method="nearest",
                                                          tolerance=1e-9).values).max()
    assert error < 1e-5


def test_with_a_zero_linearization_it_is_classical_rk4():
    """phi_k(0) = 1/k! turns the scheme's combinations into RK4's: the same run to round-off
    (the matrix products add exact zeros, but expm's I/k! need not be exact to the bit)."""
    model = condensed_model()
    beam = EXAMPLE.beam
    dt, n_out = 0.02, 301
    drives, table = drive_rows([EXAMPLE])
    runs = []
    for method, extra in ((RK4, {}), (ETDRK4, dict(propagators=propagators_of(
            np.zeros((6, 6)), dt)[None]))):
        hist = np.empty((1, n_out))
        integrate_batch(model, method, np.array([beam.c_axial]), np.array([beam.c_bending]),
                        drives, table, np.array([dt]), np.array([1]), np.array([beam.L]),
                        np.zeros((1, 10)), n_out, hist, np.empty((1, n_out)),
                        np.empty((1, N_SUMMARY)), np.empty(1, np.int8), np.empty(1, np.int64),
                        np.empty(1), **extra)
        runs.append(hist[0])
    np.testing.assert_allclose(runs[1], runs[0], rtol=0, atol=1e-12 * np.abs(runs[0]).max())


def test_a_sweep_gives_simulates_bits():
    """The sweep's batches carry each scene's propagators (its own c_axial, c_bending, spin and
    step): every scene of a small grid over spin and length is simulate's run to the bit."""
    config = dict(support="cantilever", formulations=["proposed"], axial="condensed",
                  integrator="etdrk4", dt=0.05, t_end=3.0,
                  grid=dict(omega_s=[4.0, 6.0], T_s=2.0, L=[8.0, 10.0]))
    ds = sb.sweep(config, output_interval=0.05, progress=False, batch_size=3)
    assert ds.attrs["integrator"] == "etdrk4"
    for omega_s in (4.0, 6.0):
        for length in (8.0, 10.0):
            scene = sb.Scene(sb.Beam(L=length, **sb.scenes.PAPER_MATERIAL), "cantilever",
                             sb.SpinUp(omega_s, 2.0), 3.0)
            alone = sb.simulate(scene, **CONDENSED, integrator="etdrk4", dt=0.05)
            swept = ds.sel(formulation="proposed", omega_s=omega_s, T_s=2.0, L=length)
            np.testing.assert_array_equal(swept.u2_probe.values, alone.u2_probe.values)
            # the step frequencies too: the plan's stack of them gives simulate's own
            assert float(swept.omega_bending_max) == alone.attrs["omega_bending_max"]


def test_refused_without_condensed_axial_modes():
    with pytest.raises(ValueError, match="integrator 'etdrk4' needs axial = 'condensed'"):
        sb.simulate(EXAMPLE, formulation="proposed", integrator="etdrk4")
    with pytest.raises(ValueError, match="integrator 'etdrk4' needs axial = 'condensed'"):
        sb.sweep(dict(support="cantilever", formulations=["proposed"], integrator="etdrk4",
                      grid=dict(omega_s=6.0, T_s=15.0, L=10.0)), progress=False)
    # the kernel's own check: propagators go with the exponential integrator and only with it
    with pytest.raises(ValueError, match="propagators"):
        integrate_batch(condensed_model(), ETDRK4, *([None] * 17))
