"""formulation="auto": the chooser meets its tolerance, its estimate is honest, sweeps group by
model.

The reference of every check is the proposed method converged far beyond the choice: dynamic
(not condensed) axial modes, several more modes of each kind than auto ever picks on these scenes,
and RK4 at its stability-limited default step (some 50-100x finer than auto's).  The exact beam
(issue 12's truth) is not available yet, so the strain-model error is outside these checks; its
estimate is only checked to be reported.  The scenes are not among those the rules were set on
(the paper's two examples).
"""
import numpy as np
import pytest

from sweepbeam import Beam, Scene, SpinUp, auto, simulate, sweep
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
    return simulate(scene, modes=modes, axial="dynamic", integrator="rk4")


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
    first = simulate(scene, formulation="auto")
    again = simulate(scene, formulation="auto", specialize=False)
    assert first.attrs["decision_cached"] == 0 and again.attrs["decision_cached"] == 1
    assert again.attrs["model"] == first.attrs["model"]
    np.testing.assert_array_equal(again.u2_probe.values, first.u2_probe.values)
    # Same dimensionless problem, same peak: the decision's estimates carry over.
    assert again.attrs["error_estimate_step"] == first.attrs["error_estimate_step"]
    assert "cache" in again.attrs["error_estimate_modes_source"]
    # A cached decision whose peak the run does not reproduce is not trusted: decided afresh.
    key, decision = next(iter(auto._DECISIONS.items()))
    auto._DECISIONS[key] = auto.replace(decision, peak=2 * decision.peak)
    doubted = simulate(scene, formulation="auto", specialize=False)
    assert doubted.attrs["decision_cached"] == 0
    assert doubted.attrs["error_estimate_modes_source"] == "this run's own decision"


def test_sweep_groups_by_model_and_gives_each_scenes_own_run():
    grid = dict(omega_s=[2.0, 5.0], T_s=[4.0], L=[8.0, 10.0])
    ds = sweep(dict(support="cantilever", formulations=["auto"], t_end=6.0,
                    history_interval=0.01, grid=grid), progress=False)
    assert ds.model.dims == ds.error_estimate.dims == ("formulation", "omega_s", "T_s", "L")
    assert np.isfinite(ds.error_estimate).all()
    for w in grid["omega_s"]:
        for length in grid["L"]:
            at = dict(formulation="auto", omega_s=w, T_s=4.0, L=length)
            name = ds.model.sel(**at).item()
            fields = dict(part.split("=") for part in name.split()[1:] if "=" in part)
            dt = float(fields["dt"])
            scene = Scene(Beam(L=length, **PAPER_MATERIAL), "cantilever", SpinUp(w, 4.0), 6.0)
            alone = simulate(scene, modes=tuple(int(m) for m in fields["modes"].split(",")),
                             axial=fields["axial"], integrator=name.split()[3], dt=dt,
                             output_every=int(round(0.01 / dt)))
            # Same model, same step, same inputs: the batch loop must give the same bits.
            np.testing.assert_array_equal(ds.u2_probe.sel(**at).values, alone.u2_probe.values)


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
        simulate(scene, tolerance=0.01)
    with pytest.raises(ValueError, match="modes cannot be set"):
        simulate(scene, formulation="auto", modes=(2, 3, 2, 3))
    with pytest.raises(ValueError, match="dt must be 'auto'"):
        sweep(dict(support="cantilever", formulations=["auto"], dt=0.01), progress=False)


def test_strain_model_out_of_its_depth_is_said_not_hidden():
    # 0.3 rad of slope: von Karman's dropped terms are ~9 % by the (pending) rotation measure.
    choice = auto.ModelChoice("proposed", (2, 3, 2, 3), "condensed", "rk4", 0.01)
    strain = auto.strain_model_error(0.3**2)
    assert strain > TOLERANCE
    est = auto.ErrorEstimate(1e-6, 1e-4, 1e-5, strain, "shadow run")
    attrs = auto.auto_attrs(choice, est, TOLERANCE, 0.0, False)
    assert attrs["within_tolerance"] == 0
    assert attrs["error_estimate"] >= strain
    assert "OUT OF ITS DEPTH" in attrs["strain_model_check"]
    assert "pending" in attrs["strain_model_check"]


def test_cli_runs_auto_and_refuses_a_stray_tolerance(tmp_path, capsys):
    from sweepbeam.cli import main

    out = str(tmp_path / "auto.nc")
    assert main(["simulate", "--example", "1", "--t-end", "3", "--formulation", "auto",
                 "--tolerance", "0.02", "--out", out]) == 0
    printed = capsys.readouterr().out
    assert "model proposed modes=" in printed and "error estimate" in printed
    with pytest.raises(SystemExit) as exit_:  # parser.exit(2, message): no traceback
        main(["simulate", "--example", "1", "--t-end", "3", "--tolerance", "0.02", "--out", out])
    assert exit_.value.code == 2
    assert "--tolerance applies to --formulation auto only" in capsys.readouterr().err
