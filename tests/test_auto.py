"""formulation="auto": the chooser meets its tolerance, its estimate is honest, sweeps group by
model.

The reference of the modal checks is the proposed method converged far beyond the choice:
dynamic (not condensed) axial modes, several more modes of each kind than auto ever picks on these
scenes, and RK4 at its stability-limited default step (some 50-100x finer than auto's); the
strain-model part is checked against the exact beam where it sends a scene there (the whole
calibration against the exact beam is sweeps/bench_auto.py's, too long for a test).  The scenes are
not among those the rules were set on (the paper's two examples, the calibration grid).
"""
import numpy as np
import pytest

from sweepbeam import Beam, ConstantSpin, Scene, SpinUp, auto, simulate, sweep
from sweepbeam.scenes import PAPER_MATERIAL

TOLERANCE = 0.01
# Issue 12: the estimate may be optimistic by no more than 3x against the converged reference.
OPTIMISM = 3.0

UNTUNED = [
    Scene(Beam(L=7.0, **PAPER_MATERIAL), "cantilever", SpinUp(4.0, 8.0), 12.0),
    Scene(Beam(L=12.0, **PAPER_MATERIAL), "pinned", SpinUp(3.0, 10.0), 12.0),
]
REFERENCE_COUNTS = (7, 8)


def _reference(scene):
    modes = auto.mode_set(scene.support, *REFERENCE_COUNTS)
    return simulate(scene, formulation="proposed", modes=modes, axial="dynamic", integrator="rk4")


@pytest.mark.parametrize("scene", UNTUNED, ids=["cantilever", "pinned"])
def test_auto_meets_tolerance_with_an_honest_estimate(scene):
    auto.clear_decisions()
    ds = simulate(scene, formulation="auto", tolerance=TOLERANCE)
    chosen = tuple(int(m) for m in ds.attrs["modes"])
    # The reference must be richer than the choice, else it proves nothing.
    assert chosen[0] < REFERENCE_COUNTS[0] and chosen[1] < REFERENCE_COUNTS[1], ds.attrs["model"]
    actual = auto.history_error(ds, _reference(scene), scene.beam.L)
    assert actual <= TOLERANCE, (ds.attrs["model"], actual)
    # The modal estimate (step + modes + axial) is what the reference can check.
    assert actual <= OPTIMISM * ds.attrs["error_estimate_modal"], (actual, ds.attrs)
    assert ds.attrs["error_estimate"] >= ds.attrs["error_estimate_modal"]
    for name in ("model", "error_estimate", "error_estimate_strain", "strain_model_check",
                 "decision_cost"):
        assert name in ds.attrs
    assert ds.attrs["model"].startswith("proposed modes=") and "dt=" in ds.attrs["model"]


def test_a_cached_decision_gives_the_same_run():
    scene = UNTUNED[0]
    auto.clear_decisions()
    first = simulate(scene)  # "auto" is the default
    assert first.attrs["formulation_requested"] == "auto"
    again = simulate(scene, formulation="auto", specialize=False)
    assert first.attrs["decision_cached"] == 0 and again.attrs["decision_cached"] == 1
    assert again.attrs["model"] == first.attrs["model"]
    np.testing.assert_array_equal(again.u2_probe.values, first.u2_probe.values)
    # Same dimensionless problem, same peak: the decision's estimates carry over.
    assert again.attrs["error_estimate_step"] == first.attrs["error_estimate_step"]
    assert "cache" in again.attrs["error_estimate_modes_source"]
    # A cached decision whose peak the run does not reproduce is not trusted: decided afresh.
    key, decision = next(iter(auto.PROCESS_DECISIONS.items()))
    auto.PROCESS_DECISIONS[key] = auto.replace(decision, peak=2 * decision.peak)
    doubted = simulate(scene, formulation="auto", specialize=False)
    assert doubted.attrs["decision_cached"] == 0
    assert "cache" not in doubted.attrs["error_estimate_modes_source"]  # decided afresh


def test_sweep_groups_by_model_and_gives_each_scenes_own_run():
    grid = dict(omega_s=[2.0, 5.0], T_s=[4.0], L=[8.0, 10.0])
    ds = sweep(dict(support="cantilever", formulations=["auto"], t_end=6.0,
                    output_interval=0.01, grid=grid), progress=False)
    assert ds.model.dims == ds.error_estimate.dims == ("formulation", "omega_s", "T_s", "L")
    assert np.isfinite(ds.error_estimate).all()
    for w in grid["omega_s"]:
        for length in grid["L"]:
            at = dict(formulation="auto", omega_s=w, T_s=4.0, L=length)
            name = ds.model.sel(**at).item()
            fields = dict(part.split("=") for part in name.split()[1:] if "=" in part)
            dt = float(ds.dt.sel(**at))  # the name rounds it to 6 digits
            scene = Scene(Beam(L=length, **PAPER_MATERIAL), "cantilever", SpinUp(w, 4.0), 6.0)
            if name.startswith("exact"):
                alone = simulate(scene, formulation="exact", elements=int(fields["elements"]),
                                 dt=dt, output_every=int(round(0.01 / dt)))
            elif name.startswith("elastica"):  # the swing of 10 m at 5 rad/s: past von Karman
                alone = simulate(scene, formulation="elastica", modes=int(fields["modes"]),
                                 quadrature=int(fields["quadrature"]),
                                 integrator=name.split()[3], dt=dt, specialize=False,
                                 output_interval=0.01)
            else:
                alone = simulate(scene, formulation="proposed",
                                 modes=tuple(int(m) for m in fields["modes"].split(",")),
                                 axial=fields["axial"], integrator=name.split()[3], dt=dt,
                                 output_every=int(round(0.01 / dt)))
            # Same model, same step, same inputs: the batch loop must give the same bits.
            np.testing.assert_array_equal(ds.u2_probe.sel(**at).values, alone.u2_probe.values)


def test_an_auto_sweeps_decisions_do_not_depend_on_its_batches_or_workers():
    """The decisions run in the sweep's tasks (sweepbeam/auto/_batch.py): one scene a batch on
    one worker and every scene in one batch on two give the same models, steps, estimates and
    histories.  rho and E doubled together keep every dimensionless number, so some scenes
    share a decision key (in simulate, a cache hit) and must still decide alike."""
    config = dict(support="cantilever", formulations=["auto"], t_end=2.0, history_interval=0.01,
                  grid=dict(omega_s=[1.0, 2.0], T_s=[2.0], L=[6.0], rho=[1.2, 2.4],
                            E=[7e10, 1.4e11]))
    one = sweep(config, batch_size=1, workers=1, progress=False)
    all_ = sweep(config, batch_size=64, workers=2, progress=False)
    for name in ("model", "dt", "error_estimate", "error_estimate_strain", "within_tolerance",
                 "u2_probe", "u2_min", "status"):
        np.testing.assert_array_equal(one[name].values, all_[name].values, name)


def test_a_finished_auto_sweep_is_reused_without_deciding_again(tmp_path, monkeypatch):
    config = dict(support="cantilever", formulations=["auto"], t_end=1.0,
                  grid=dict(omega_s=[1.0, 2.0], L=[6.0]))
    out = tmp_path / "auto.nc"
    first = sweep(config, out=out, progress=False)
    monkeypatch.setattr(auto, "choose", lambda *args, **kw: pytest.fail("decided again"))
    again = sweep(config, out=out, progress=False)
    assert again.attrs["created"] == first.attrs["created"]
    assert (again.model.values == first.model.values).all()


@pytest.mark.parametrize("bad", [0.0, -0.01, 0.9, float("nan"), "1%", True])
def test_bad_tolerance_is_refused_by_name(bad):
    scene = UNTUNED[0]
    with pytest.raises(ValueError, match="tolerance"):
        simulate(scene, formulation="auto", tolerance=bad)
    with pytest.raises(ValueError, match="tolerance"):
        sweep(dict(support="cantilever", formulations=["auto"], tolerance=bad), progress=False)


def test_tolerance_without_auto_and_fixed_settings_with_auto_are_refused():
    scene = UNTUNED[0]
    with pytest.raises(ValueError, match="tolerance applies to formulation='auto'"):
        simulate(scene, formulation="proposed", tolerance=0.01)
    for fixed in (dict(axial="condensed"), dict(integrator="newmark"), dict(dt=0.01)):
        with pytest.raises(ValueError, match="cannot be set with formulation='auto'.*proposed"):
            simulate(scene, **fixed)  # the default formulation is auto
    with pytest.raises(ValueError, match="modes cannot be set"):
        simulate(scene, formulation="auto", modes=(2, 3, 2, 3))
    with pytest.raises(ValueError, match="dt must be 'auto'"):
        sweep(dict(support="cantilever", formulations=["auto"], dt=0.01), progress=False)


def test_strain_model_out_of_its_depth_is_said_not_hidden():
    # 0.3 rad of slope: von Karman's dropped terms are ~9 % by the rotation measure.
    choice = auto.ModelChoice("proposed", (2, 3, 2, 3), "condensed", "rk4", 0.01)
    strain = auto.strain_model_error("cantilever", 0.3**2)
    assert strain > TOLERANCE
    est = auto.ErrorEstimate(1e-6, 1e-4, 1e-5, strain, "shadow run")
    attrs = auto.auto_attrs(choice, est, TOLERANCE, 0.0, False)
    assert attrs["within_tolerance"] == 0
    assert attrs["error_estimate"] >= strain
    assert "OUT OF ITS DEPTH" in attrs["strain_model_check"]
    assert "calibration" in attrs["strain_model_check"]


def test_strain_measures_are_the_first_modes_slope_and_the_centrifugal_stretch():
    beam = Beam(L=8.0, **PAPER_MATERIAL)
    omega = 5.0
    # Closed forms: rho Omega^2 L^2 / 2EA; the pinned first mode sin(pi x) has its largest
    # slope pi times its midpoint deflection; a spin from t = 0 is all step load.
    stretch = beam.rho * omega**2 * beam.L**2 / (2 * beam.E * beam.A)
    at_once = Scene(beam, "pinned", ConstantSpin(omega), 6.0)
    assert auto.axial_strain_scale(at_once) == pytest.approx(stretch, rel=1e-12)
    slope2, ratio = auto.strain_measures(at_once, 0.02 * beam.L)
    assert slope2 == pytest.approx((np.pi * 0.02) ** 2, rel=1e-4)  # the 401-point grid's max
    assert ratio == pytest.approx(omega**2 * stretch / 0.02, rel=1e-12)
    assert auto.strain_model_error("pinned", slope2, ratio) == pytest.approx(
        auto.STRAIN_SLOPE_COEFFICIENT["pinned"] * slope2 + auto.STRAIN_QUARTIC_COEFFICIENT
        * slope2**2 + auto.STRAIN_STEP_LOAD_COEFFICIENT["pinned"] * ratio + auto.STRAIN_FLOOR)
    # A smooth spin-up over 5 s leaves (2 pi / (omega_a T_s))^2 of its load ringing: omega_a =
    # pi sqrt(EA / rho) / L for the held pinned beam.
    smooth = Scene(beam, "pinned", SpinUp(omega, 5.0), 6.0)
    omega_a = np.pi * np.sqrt(beam.E * beam.A / beam.rho) / beam.L
    assert auto.step_load_share(smooth) == pytest.approx((2 * np.pi / (omega_a * 5.0)) ** 2)
    assert auto.strain_measures(smooth, 0.02 * beam.L)[1] == pytest.approx(
        omega**2 * auto.step_load_share(smooth) * stretch / 0.02)


def test_auto_runs_the_exact_beam_where_neither_strain_model_can_and_says_so():
    # A 14 m cantilever spun to 4 rad/s in 5 s swings 8 m (docs/exact.md): far past the von
    # Karman strain's 1 % (it holds to a swing of ~6 % of L); 3 s of it reach 0.3 L already.
    # At 5e-4 the elastica's neglected stretch (its estimate 5.9e-4 here, docs/elastica.md)
    # cannot meet the tolerance either: the exact beam runs (at 1 % the elastica does,
    # tests/test_auto_elastica.py).
    scene = Scene(Beam(L=14.0, **PAPER_MATERIAL), "cantilever", SpinUp(4.0, 5.0), 3.0)
    tolerance = 5e-4
    auto.clear_decisions()
    ds = simulate(scene, tolerance=tolerance)
    assert ds.attrs["formulation"] == "exact" and ds.attrs["model"].startswith("exact elements=")
    assert "exact beam" in ds.attrs["strain_model_check"]
    assert ds.attrs["error_estimate_strain"] == 0.0
    assert ds.attrs["error_estimate"] <= tolerance
    # Against the exact beam at 4x the elements and a quarter of the chosen step: the estimate
    # (step halving + the mesh's bound) is not optimistic by more than the 3x.
    dt = ds.attrs["dt"]
    fine = simulate(scene, formulation="exact", elements=4 * ds.attrs["elements"], dt=dt / 4,
                    output_interval=ds.attrs["output_interval"])
    actual = auto.history_error(ds, fine, scene.beam.L)
    assert actual <= OPTIMISM * ds.attrs["error_estimate"], (actual, ds.attrs["error_estimate"])


def test_cli_runs_auto_and_refuses_a_stray_tolerance(tmp_path, capsys):
    from sweepbeam.cli import main

    out = str(tmp_path / "auto.nc")
    assert main(["simulate", "--example", "1", "--t-end", "3", "--tolerance", "0.02",
                 "--out", out]) == 0  # auto is the default
    printed = capsys.readouterr().out
    assert "model proposed modes=" in printed and "error estimate" in printed
    with pytest.raises(SystemExit) as exit_:  # parser.exit(2, message): no traceback
        main(["simulate", "--example", "1", "--t-end", "3", "--formulation", "proposed",
              "--tolerance", "0.02", "--out", out])
    assert exit_.value.code == 2
    assert "--tolerance applies to --formulation auto only" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_:
        main(["simulate", "--example", "1", "--t-end", "3", "--axial", "condensed", "--out", out])
    assert exit_.value.code == 2
    assert "--axial fix a model" in capsys.readouterr().err
