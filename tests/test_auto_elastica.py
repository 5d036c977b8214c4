"""auto climbs through the elastica (issue 24, item 5): a cantilever swinging past the von Karman
strain's depth runs the elastica where its own estimate (modes by a shadow, step by
Richardson, the neglected stretch) meets the tolerance, the exact beam only where it does not
or the beam is held at both ends; a sweep decides as simulate does."""
import numpy as np
import pytest

from sweepbeam import Beam, Scene, SpinUp, auto, simulate, sweep
from sweepbeam.scenes import PAPER_MATERIAL

TOLERANCE = 0.01
# Issue 12's bound on how optimistic an estimate may be against the truth.
OPTIMISM = 3.0
# A 14 m cantilever spun to 4 rad/s in 5 s swings 0.58 L (8 m): the modal models diverge or are
# far past their strain's depth; 10 s holds the swing's peak and 5 s of its motion after.
LARGE_SWING = Scene(Beam(L=14.0, **PAPER_MATERIAL), "cantilever", SpinUp(4.0, 5.0), 10.0)


@pytest.mark.slow
def test_a_large_swing_cantilever_ends_at_the_elastica_within_tolerance_of_the_exact_beam():
    auto.clear_decisions()
    ds = simulate(LARGE_SWING, tolerance=TOLERANCE)
    length = LARGE_SWING.beam.L
    assert np.abs(ds.u2_probe.values).max() >= 0.2 * length  # else it proves nothing
    assert ds.attrs["formulation"] == "elastica", ds.attrs["model"]
    model = ds.attrs["model"]
    assert model.startswith(f"elastica modes={ds.attrs['modes']} "
                            f"quadrature={ds.attrs['quadrature']} {ds.attrs['integrator']}")
    assert ds.attrs["error_estimate"] <= TOLERANCE and ds.attrs["within_tolerance"] == 1
    assert "elastica" in ds.attrs["strain_model_check"]
    assert ds.attrs["error_estimate_strain"] > 0.0  # the stretch it neglects is counted
    # The truth: the exact beam at auto's large-swing mesh (32 elements: ~1e-5 off at this
    # swing, docs/exact.md) at its default step.
    exact = simulate(LARGE_SWING, formulation="exact", elements=32,
                     output_interval=ds.attrs["output_interval"])
    actual = auto.history_error(ds, exact, length)
    assert actual <= TOLERANCE, (actual, ds.attrs["error_estimate"])
    assert actual <= OPTIMISM * ds.attrs["error_estimate"], (actual, ds.attrs["error_estimate"])


@pytest.mark.slow
def test_a_held_pinned_beam_past_the_modal_models_still_ends_at_the_exact_beam():
    # 20 m held at both ends spun to 12 rad/s: deep past its buckling speed, where auto's modal
    # estimate fails; the elastica does not take a held beam (its load is membrane tension).
    scene = Scene(Beam(L=20.0, **PAPER_MATERIAL), "pinned", SpinUp(12.0, 5.0), 6.0)
    auto.clear_decisions()
    ds = simulate(scene, tolerance=TOLERANCE)
    assert ds.attrs["formulation"] == "exact", ds.attrs["model"]
    assert ds.attrs["error_estimate"] <= TOLERANCE


def test_a_sweep_decides_the_elastica_as_simulate_does():
    """The 8 m scene is decided by the atlas's flow (its modal run, then the elastica), the 14 m
    one by runs (its modal probe already past the strain's depth): in a sweep's task the
    elastica runs on the batch kernel, which must give simulate's bits and decisions."""
    tolerance = 0.003
    grid = dict(omega_s=[3.0], T_s=[4.0], L=[8.0, 14.0])
    ds = sweep(dict(support="cantilever", formulations=["auto"], t_end=6.0,
                    output_interval=0.01, tolerance=tolerance, grid=grid), progress=False)
    for length in grid["L"]:
        at = dict(formulation="auto", omega_s=3.0, T_s=4.0, L=length)
        auto.clear_decisions()
        alone = simulate(Scene(Beam(L=length, **PAPER_MATERIAL), "cantilever", SpinUp(3.0, 4.0),
                               6.0), tolerance=tolerance)
        assert alone.attrs["formulation"] == "elastica", (length, alone.attrs["model"])
        assert ds.model.sel(**at).item() == alone.attrs["model"]
        assert float(ds.error_estimate.sel(**at)) == alone.attrs["error_estimate"]
        np.testing.assert_array_equal(ds.u2_probe.sel(**at).values, alone.u2_probe.values)


def test_the_stretch_term_is_the_spinning_bars_strain_and_its_drift():
    """stretch_error: e (1 + omega t_end s) with e = rho Omega^2 L^2 / 2EA, omega =
    sqrt(omega_1^2 + Omega^2) the first bending frequency at speed's bound, s the swing; a load
    that starts abruptly adds its axial waves' swing relative to the rest of the motion."""
    beam = Beam(L=14.0, **PAPER_MATERIAL)
    scene = Scene(beam, "cantilever", SpinUp(4.0, 5.0), 10.0)
    e = 4.0**2 * beam.rho * beam.L**2 / (2 * beam.E * beam.A)  # closed form, not c_axial's
    omega_1 = 1.8751**2 * np.sqrt(beam.E * beam.I / (beam.rho * beam.L**4))
    swing = 0.5
    expected = e * (1 + np.sqrt(omega_1**2 + 16.0) * 10.0 * swing)
    # 1.8751 is the first clamped-free root to 5 digits: 1e-4 relative
    assert auto.stretch_error(scene, swing * beam.L) == pytest.approx(expected, rel=1e-4)
    from sweepbeam import ConstantSpin

    at_once = Scene(beam, "cantilever", ConstantSpin(4.0), 10.0)
    ringing = auto.step_ringing_deflection(at_once)
    assert auto.stretch_error(at_once, 10 * ringing) == pytest.approx(
        auto.stretch_error(scene, 10 * ringing) + 1 / 9, rel=1e-9)
    assert auto.stretch_error(at_once, 0.0) == 1.0  # a beam that does not move beside its waves
    # The drift acts on what oscillates where that exceeds the swing (a table's residual swing
    # about a small deflection): the larger of the two.
    assert auto.stretch_error(scene, swing * beam.L, 0.2) == auto.stretch_error(scene, swing * beam.L)
    assert auto.stretch_error(scene, 0.05 * beam.L, 0.5) == pytest.approx(expected, rel=1e-4)


def test_the_oscillating_share_is_what_swings_about_the_running_mean():
    """oscillating_share: a swing of amplitude a about a deflection d (at the first bending
    frequency at speed) is a / (a + d) of the peak; a slow ramp alone is ~0; a history shorter
    than three periods, or one that does not move, is 1 (nothing to tell it by)."""
    beam = Beam(L=10.0, **PAPER_MATERIAL)
    scene = Scene(beam, "cantilever", SpinUp(6.0, 15.0), 30.0)
    omega_1 = 1.8751**2 * np.sqrt(beam.E * beam.I / (beam.rho * beam.L**4))
    w = np.hypot(omega_1, 6.0)
    # 100 samples a period, so that the window is the period to 1 % and the mean of the sine
    # over it is ~1e-3 of its amplitude
    interval = 2 * np.pi / w / 100
    t = np.arange(3000) * interval
    d, a = 0.4, 0.1
    share = auto.oscillating_share(scene, d + a * np.sin(w * t), interval)
    assert share == pytest.approx(a / (a + d), rel=2e-2)
    ramp = auto.oscillating_share(scene, t / t[-1], interval)
    assert ramp < 1e-9  # a centred mean follows a straight line exactly
    assert auto.oscillating_share(scene, np.sin(w * t[:250]), interval) == 1.0
    assert auto.oscillating_share(scene, np.zeros(3000), interval) == 1.0
