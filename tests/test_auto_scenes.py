"""formulation="auto" on the scene vocabulary beyond the paper's: a hub, a tip body, damping,
flapwise bending, spin histories other than the spin-up and a moving base.

The runs compare auto's default simulate with the proposed method converged far beyond its
choice (7 axial and 8 bending modes, dynamic axial modes, RK4 at that model's stability-limited
step, some 50x finer than auto's), as tests/test_auto.py does for the paper's scenes; t_end is
short (3 s, about 4 periods of the 7 m beam's first mode) so that the five scenes stay cheap.
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from sweepbeam import Beam, ConstantSpin, Scene, SpinUp, auto, simulate
from sweepbeam.auto import _estimates
from sweepbeam.scenes import PAPER_MATERIAL, BaseAcceleration, Ripple, Slew, TabulatedSpin

BEAM = Beam(L=7.0, **PAPER_MATERIAL)
RHO_L = BEAM.rho * BEAM.L
T_END = 3.0
# Issue 12: the estimate may be optimistic by no more than 3x against the converged reference.
OPTIMISM = 3.0
REFERENCE_COUNTS = (7, 8)


def _scene(spin=SpinUp(4.0, 2.0), **body):
    return Scene(BEAM, "cantilever", spin, T_END, **body)


# Gentle drives (peaks of 1-3 % of L): the modal model's ground, where auto stays with the
# proposed method and the reference checks its estimate (a swing of a quarter of L sends the
# scene to the exact beam, whose own check is tests/test_auto.py's).
GENTLE = SpinUp(0.6, 3.0)
SCENES = {
    "tip mass": _scene(GENTLE, tip_mass=0.3 * RHO_L, tip_inertia=0.01 * RHO_L * BEAM.L**2),
    "hub": _scene(GENTLE, hub_radius=1.5),
    "damped flapwise": _scene(GENTLE, damping_ratio=0.05, bending="flapwise",
                              base=BaseAcceleration(0.0, 0.0, -2.0, 0.0)),
    "slew": _scene(Slew(0.6, 1.5, 0.5)),
    "base": _scene(GENTLE, base=BaseAcceleration(0.0, 0.3, 0.0, 6.0)),
}


@pytest.mark.parametrize("name", list(SCENES))
def test_default_simulate_meets_its_estimate_beyond_the_paper(name):
    scene = SCENES[name]
    auto.clear_decisions()
    ds = simulate(scene)  # the default formulation, auto
    assert ds.attrs["formulation_requested"] == "auto" and ds.attrs["status"] == "ok"
    assert ds.attrs["error_estimate_basis"].startswith("calibrated per kind: "), ds.attrs
    if ds.attrs["formulation"] == "proposed":
        chosen = tuple(int(m) for m in ds.attrs["modes"])
        # The reference must be richer than the choice, else it proves nothing.
        assert chosen[0] < REFERENCE_COUNTS[0] and chosen[1] < REFERENCE_COUNTS[1], \
            ds.attrs["model"]
        modes = auto.mode_set(scene.support, *REFERENCE_COUNTS)
        reference = simulate(scene, formulation="proposed", modes=modes, axial="dynamic")
    else:
        # A kind whose calibrated factor puts the strain law past the tolerance (the base's,
        # 11.8) leaves the proposed method: the elastica's estimate is then checked against
        # the exact beam.
        assert ds.attrs["formulation"] == "elastica", ds.attrs["model"]
        reference = simulate(scene, formulation="exact")
    actual = auto.history_error(ds, reference, scene.beam.L)
    assert actual <= OPTIMISM * ds.attrs["error_estimate"], (name, actual, ds.attrs["model"])


def test_the_decision_key_tells_the_new_vocabulary_apart():
    """Scenes that differ only in the body or the drive (kind, its parameters, the base) do not
    share a decision; the paper's scenes keep their key; a scene shares its own."""
    plain = _scene()
    table = np.array([0.0, 1.0, 2.0, 3.0])
    variants = [plain, _scene(hub_radius=1.0), _scene(hub_radius=1.1),
                _scene(tip_mass=0.2 * RHO_L), _scene(tip_mass=0.3 * RHO_L),
                _scene(tip_inertia=0.01 * RHO_L * BEAM.L**2),
                _scene(damping_ratio=0.02), _scene(damping_ratio=0.05),
                _scene(bending="flapwise"),
                _scene(Slew(4.0, 2.0)), _scene(Slew(4.0, 2.0, 1.0)), _scene(Slew(4.0, 2.0, 1.5)),
                _scene(Ripple(4.0, 0.1, 3.0, 2.0)), _scene(Ripple(4.0, 0.2, 3.0, 2.0)),
                _scene(Ripple(4.0, 0.1, 5.0, 2.0)),
                _scene(TabulatedSpin(table, [0.0, 1.0, 3.0, 4.0])),
                _scene(TabulatedSpin(table, [0.0, 2.0, 3.0, 4.0])),
                _scene(base=BaseAcceleration(1.0, 0.0, 0.0, 2.0)),
                _scene(base=BaseAcceleration(0.0, 1.0, 0.0, 2.0)),
                _scene(base=BaseAcceleration(1.0, 0.0, 0.0, 3.0)),
                _scene(base=BaseAcceleration(2.0, 0.0, 0.0, 2.0))]
    keys = [auto.decision_key(s, 0.01, 0.04) for s in variants]
    assert len(set(keys)) == len(keys)
    assert auto.decision_key(_scene(), 0.01, 0.04) == keys[0]
    # Ripple and slew carry (omega_s, T_s) like a spin-up, but are other scenes.
    assert auto.decision_key(_scene(Ripple(4.0, 0.0, 3.0, 2.0)), 0.01, 0.04) != keys[0]
    w_b, w_a = auto.first_frequencies(plain)
    rounded = tuple(float(f"{v:.3g}") for v in (4.0 / w_b, 2.0 * w_b, T_END * w_b, w_a / w_b))
    assert keys[0] == ("cantilever", rounded, 0.01, 0.04)


def test_first_frequencies_with_a_tip_mass_are_the_closed_forms():
    """Bending: 1 + cos b cosh b + mu b (cos b sinh b - sin b cosh b) = 0 (the clamped beam with
    a tip particle); axial: b tan b = 1 / mu.  6 modes (Rayleigh-Ritz, from above) are 2.9e-5 off
    the bending root and 0.31 % off the axial one (measured; the axial modes, fixed-free sines,
    converge slowly against a tip particle), so 1e-4 and 1 % leave 3x while a tip mass ignored
    (44 % and 31 % off) fails both."""
    mu = 0.3
    w_b, w_a = auto.first_frequencies(_scene(tip_mass=mu * RHO_L))
    b1 = brentq(lambda b: 1 + math.cos(b) * math.cosh(b)
                + mu * b * (math.cos(b) * math.sinh(b) - math.sin(b) * math.cosh(b)), 0.5, 1.87)
    a1 = brentq(lambda b: b * math.tan(b) - 1 / mu, 0.1, math.pi / 2 - 1e-9)
    assert w_b == pytest.approx(b1**2 * math.sqrt(BEAM.c_bending), rel=1e-4)
    assert w_a == pytest.approx(a1 * math.sqrt(BEAM.c_axial), rel=1e-2)
    # A hub, damping and flapwise bending leave the frequencies at rest alone.
    bare = auto.first_frequencies(_scene())
    assert auto.first_frequencies(_scene(hub_radius=1.0, damping_ratio=0.1,
                                         bending="flapwise")) == bare


@pytest.mark.parametrize("spin, base, abrupt", [
    (SpinUp(4.0, 2.0), None, False), (Slew(4.0, 2.0), None, False),
    (ConstantSpin(4.0), None, True), (ConstantSpin(0.0), None, False),
    (Ripple(4.0, 0.1, 3.0), None, True), (Ripple(4.0, 0.1, 3.0, 2.0), None, False),
    (TabulatedSpin([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 3.0, 4.0]), None, False),
    (TabulatedSpin([0.0, 1.0, 2.0, 3.0], [1.0, 1.0, 3.0, 4.0]), None, True),
    (SpinUp(4.0, 2.0), BaseAcceleration(0.0, 1.0, 0.0, 3.0), True),
])
def test_step_loads_are_the_abrupt_starts(spin, base, abrupt):
    """An abrupt start is a step load: all of its load rings (share 1), and condensed axial
    modes miss the lateral swing the ringing drives, relative to the motion (the floor before
    a run: 1 for these drives, bar the base's small radial step; a motion 1000x the swing puts
    the bound at 1/1000 of it); a smooth one leaves (2 pi / (omega_a T))^2 below 1."""
    scene = _scene(spin, base=base)
    assert auto.starts_abruptly(scene) == abrupt
    share = auto.step_load_share(scene)
    if abrupt:
        w_b, w_a = auto.first_frequencies(scene)
        driven = (w_b**2 + spin.omega_max**2) / w_a**2 + (base.frequency / w_a)**2 if base \
            else (w_b**2 + spin.omega_max**2) / w_a**2 + auto._oscillating_load_share(scene, w_a)
        swing = auto.step_ringing_deflection(scene)
        assert swing > 0
        floor = auto.ZERO_DEFLECTION * BEAM.L
        assert share == 1.0
        assert auto.axial_condensation_error(scene) == min(1.0, driven + swing / floor)
        assert auto.axial_condensation_error(scene, 1001 * swing) == \
            pytest.approx(driven + 1e-3, rel=1e-9)
    else:
        assert share < 1e-3
        assert auto.axial_condensation_error(scene) < 1e-3


def test_a_table_ramps_as_fast_as_its_steepest_rate():
    """A linear table to 4 rad/s over 2 s has the rate 2 rad/s^2 = 2 Omega_s / T: T = 4 s."""
    scene = _scene(TabulatedSpin([0.0, 0.5, 1.0, 1.5, 2.0], [0.0, 1.0, 2.0, 3.0, 4.0]))
    assert auto.load_ramp_time(scene) == pytest.approx(4.0, rel=1e-9)


def test_calibration_basis_names_each_kind_and_its_factor(monkeypatch):
    assert auto.calibration_basis(_scene()) == "calibrated"
    assert auto.calibration_basis(_scene(ConstantSpin(3.0))) == "calibrated"
    scene = _scene(Slew(4.0, 2.0), tip_mass=1.0, base=BaseAcceleration(1.0, 0.0, 0.0, 0.0))
    assert auto.scene_kinds(scene) == ("tip mass", "slew spin", "base acceleration")
    monkeypatch.setattr(_estimates, "STRAIN_KIND_FACTORS", {"tip mass": 1.5, "slew spin": 3.0})
    assert auto.calibration_basis(scene) == ("calibrated per kind: tip mass x1.5, slew spin x3, "
                                             "base acceleration not calibrated")
    # The largest factor of a scene's kinds multiplies the law; a kind without one is not
    # trusted to it at all.
    plain, hub = _scene(), _scene(hub_radius=1.0)
    monkeypatch.setattr(_estimates, "STRAIN_KIND_FACTORS", {"hub radius": 2.5})
    assert auto.scene_strain_error(hub, 0.1) == 2.5 * auto.scene_strain_error(plain, 0.1)
    assert auto.scene_strain_error(scene, 0.1) == math.inf


def test_every_kind_of_the_calibration_grid_has_its_factor():
    """The shipped calibration covers every kind a scene may add (sweeps/_auto_grids.py): none
    falls to the exact beam for want of a factor, and none narrows the law."""
    import _auto_grids

    kinds = {kind for _, scene in _auto_grids.kind_scenes("calibration")
             for kind in auto.scene_kinds(scene)}
    assert kinds and kinds <= set(auto.STRAIN_KIND_FACTORS)
    assert all(factor >= 1.0 for factor in auto.STRAIN_KIND_FACTORS.values())


@pytest.mark.parametrize("options, name", [(dict(tolerance=0.9), "tolerance"),
                                           (dict(modes=(2, 3, 2, 3)), "modes"),
                                           (dict(dt=0.001), "dt")])
def test_bad_input_with_the_new_vocabulary_is_refused_by_name(options, name):
    with pytest.raises(ValueError, match=name):
        simulate(SCENES["tip mass"], **options)


def test_the_paper_scenes_keep_their_numbers_to_the_bit():
    """Auto's inputs for a paper scene are today's formulas, bit for bit (so its decisions are):
    the stable step from the bare model at Omega_s, the condensation bound and the strain
    measures of the spin-up."""
    from sweepbeam.formulations import build_model
    from sweepbeam.steps import RK4_STABILITY_LIMIT, highest_frequencies

    pinned = Scene(BEAM, "pinned", SpinUp(3.0, 4.0), 2.0)
    for scene in (_scene(), _scene(ConstantSpin(3.0)), pinned):
        modes = auto.mode_set(scene.support, 2, 3)
        for axial in ("condensed", "dynamic"):
            model = build_model(scene.support, "proposed", *modes, True, axial=axial)
            w_axial, w_bend = highest_frequencies(model, BEAM.c_axial, BEAM.c_bending,
                                                  scene.spin.omega_s, scene.support, modes, True)
            w_max = w_bend if axial == "condensed" else max(w_bend, w_axial)
            old = auto.on_ladder(auto.RK4_STABILITY_SHARE * RK4_STABILITY_LIMIT / w_max, 0.04, 0.01)
            assert auto.stable_step(scene, modes, axial, 0.04, 0.01) == old
        w_b, w_a = auto.first_frequencies(scene)
        spin = scene.spin
        driven = (w_b**2 + spin.omega_s**2) / w_a**2
        old = 1.0 if spin.T_s <= 0 else driven + (2 * math.pi / (w_a * spin.T_s)) ** 2
        assert auto.axial_condensation_error(scene) == old
        share = 1.0 if spin.T_s <= 0 else min(1.0, (2 * math.pi / (w_a * spin.T_s)) ** 2)
        stretch = spin.omega_s**2 / (2 * BEAM.c_axial)
        assert auto.strain_measures(scene, 0.1)[1] == \
            spin.omega_s**2 * share * stretch / (0.1 / BEAM.L)
        assert auto.scene_strain_error(scene, 0.1) == auto.strain_model_error(
            scene.support, *auto.strain_measures(scene, 0.1))


@pytest.mark.parametrize("t_end, top", [(12.0, 0.04), (0.3, 0.02), (0.31, 0.01), (0.28, 0.04)])
def test_the_step_ladder_ends_at_t_end(t_end, top):
    """Auto's steps above the output interval (0.04, 0.02 s) must fit t_end whole: a scene of
    0.3 s, which a fixed model runs, is not refused because auto's top step was 0.04 s."""
    assert auto.largest_dividing_step(t_end, 0.01) == top


@pytest.mark.parametrize("t_end", [0.3, 0.31])  # 30 intervals (0.02 s fits), 31 (0.01 s only)
def test_auto_runs_a_scene_whose_end_the_top_step_does_not_divide(t_end):
    from sweepbeam import paper_example

    ds = simulate(paper_example(1, t_end=t_end))
    assert ds.attrs["status"] == "ok" and ds.time.values[-1] == pytest.approx(t_end)
    assert round(t_end / ds.attrs["dt"]) * ds.attrs["dt"] == pytest.approx(t_end)


@pytest.mark.parametrize("support, length", [("cantilever", 4.0), ("pinned", 9.0)])
def test_a_step_loads_axial_ringing_drives_the_swing_it_is_said_to(support, length):
    """A spin from t = 0 of a beam at rest: the dynamic model's only lateral motion is the
    swing its axial waves drive through the Coriolis force, which condensed modes (starting
    stretched) miss.  step_ringing_deflection, a linear impulse estimate from the static
    stretch and the bending modes, is that swing: 2 % covers the modes it leaves out (measured
    0.98-1.02 below 1e-6 L on 9 constant spins), while the first bending mode alone (1.34 of the
    cantilever's 1.40) would miss by 4 %, and the tip's stretch taken for the whole beam's (the
    estimate before the projection: 2 Omega u1(L) / omega_1) by 29 % and 400 %."""
    scene = Scene(Beam(L=length, **PAPER_MATERIAL), support, ConstantSpin(0.5), 2.0)
    dynamic = simulate(scene, formulation="proposed", axial="dynamic")
    condensed = simulate(scene, formulation="proposed", axial="condensed", dt=0.005)
    assert np.abs(condensed.u2_probe.values).max() == 0.0
    assert auto.step_ringing_deflection(scene) == pytest.approx(
        np.abs(dynamic.u2_probe.values).max(), rel=0.02)


@pytest.mark.parametrize("support, length", [("cantilever", 4.0), ("pinned", 9.0)])
def test_a_spin_from_rest_that_barely_moves_runs_condensed_within_its_estimate(support, length):
    """Issue 12's cost misses (validation scenes, Omega 0.5 rad/s from t = 0): the whole motion
    is the step load's ringing, a few 1e-9 L, so condensed modes are 3-5e-3 off (relative to
    the 1e-6 L floor) and auto takes them at 10-40 ms where it ran dynamic modes at ~1 ms steps.
    The reference is the dynamic model richer in modes at its stability-limited step."""
    scene = Scene(Beam(L=length, **PAPER_MATERIAL), support, ConstantSpin(0.5), 10.0)
    auto.clear_decisions()
    ds = simulate(scene, tolerance=0.01)
    assert ds.attrs["axial"] == "condensed", ds.attrs["model"]
    modes = auto.mode_set(support, *REFERENCE_COUNTS)
    reference = simulate(scene, formulation="proposed", modes=modes, axial="dynamic")
    actual = auto.history_error(ds, reference, length)
    assert actual <= 0.01
    assert actual <= OPTIMISM * ds.attrs["error_estimate"], (actual, ds.attrs)
    # the estimate is the condensation's, not a blanket 1: within 3x of the actual
    assert ds.attrs["error_estimate_axial"] <= OPTIMISM * actual


@pytest.mark.parametrize("drive", ["tip mass", "slew"])
def test_the_exact_fallback_beyond_the_paper_meets_a_finer_exact_run(drive):
    """Where the von Karman strain cannot hold (a 14 m cantilever swinging 0.3 L in 3 s, as
    in tests/test_auto.py) and the tolerance is below what the elastica's neglected stretch
    allows (its estimate 7e-4 with the tip mass, 9e-4 on the slew), auto's exact beam carries a
    tip body and a slew too; its estimate (step halving + the mesh's bound) is not optimistic by
    more than the issue's 3x against the exact beam at 4x the elements and a quarter of the
    chosen step."""
    beam = Beam(L=14.0, **PAPER_MATERIAL)
    scene = (Scene(beam, "cantilever", SpinUp(4.0, 5.0), 3.0, tip_mass=0.1 * beam.rho * beam.L)
             if drive == "tip mass" else Scene(beam, "cantilever", Slew(4.0, 2.0, 0.5), 3.0))
    auto.clear_decisions()
    ds = simulate(scene, tolerance=5e-4)
    assert ds.attrs["formulation"] == "exact", ds.attrs["model"]
    assert ds.attrs["error_estimate_basis"].startswith("calibrated per kind: ")
    dt = ds.attrs["dt"]
    fine = simulate(scene, formulation="exact", elements=4 * ds.attrs["elements"], dt=dt / 4,
                    output_interval=ds.attrs["output_interval"])
    actual = auto.history_error(ds, fine, scene.beam.L)
    assert actual <= OPTIMISM * ds.attrs["error_estimate"], (actual, ds.attrs["error_estimate"])


def test_a_base_acceleration_is_a_step_load_that_condensed_modes_carry():
    """a cos(f t) starts at its whole amplitude for every f, so the base's step sets axial waves
    ringing (share 1), but the swing they drive (1e-8 L for the gentle base scene) is 1e-6 of
    the bending the base drives directly (1 % of L): the condensed modes' axial bound is ~1e-4,
    within its share, where the blanket bound 1 of a step load would send auto to dynamic ones.
    (auto runs the elastica on this scene now: the base's calibrated factor, 33, puts the
    modal strain estimate past the tolerance; the estimate against the converged reference:
    test_default_simulate_meets_its_estimate_beyond_the_paper.)"""
    scene = SCENES["base"]
    assert auto.starts_abruptly(scene) and auto.step_load_share(scene) == 1.0
    auto.clear_decisions()
    ds = simulate(scene)
    condensed = simulate(scene, formulation="proposed", axial="condensed")
    bound = auto.axial_condensation_error(scene, np.abs(condensed.u2_probe.values).max())
    assert bound < auto.AXIAL_SHARE * ds.attrs["tolerance"]
    swing = auto.step_ringing_deflection(scene)
    assert 0 < swing < 1e-4 * np.abs(ds.u2_probe.values).max()
