"""The exact formulation at the edges: bad input named, and a sweep that runs it as simulate does."""
import numpy as np
import pytest

import sweepbeam as sb

SCENE = sb.paper_example(1, t_end=0.5)


@pytest.mark.parametrize("elements", [0, 1, 513, 2.5, True, "8", 10**6])
def test_bad_element_counts_are_named(elements):
    with pytest.raises(ValueError, match=r"elements must be an integer in \[2, 512\]"):
        sb.simulate(SCENE, "exact", elements=elements)


@pytest.mark.parametrize("dt", [0.0, -1e-3, float("nan"), float("inf"), "1e-3", 1.0])
def test_bad_steps_are_named(dt):
    with pytest.raises(ValueError, match=r"dt must be"):
        sb.simulate(SCENE, "exact", dt=dt)


def test_options_of_one_formulation_are_refused_by_the_other():
    with pytest.raises(ValueError, match="elements applies to formulation 'exact' only"):
        sb.simulate(SCENE, "proposed", elements=8)
    with pytest.raises(ValueError, match="initial_state is not supported"):
        sb.simulate(SCENE, "exact", initial_state=np.zeros(10))


def test_sweep_config_checks_elements():
    with pytest.raises(ValueError, match=r"elements must be an integer"):
        sb.sweep(dict(support="cantilever", formulations=["exact"], elements=1, t_end=0.5),
                 progress=False)
    with pytest.raises(ValueError, match=r"dt must be in"):
        sb.sweep(dict(support="cantilever", formulations=["exact"], dt=2.0, t_end=4.0),
                 progress=False)


def test_sweep_runs_exact_scenes_as_simulate_does():
    config = dict(support="pinned", formulations=["exact"], t_end=1.0, elements=8,
                  output_interval=0.01, grid=dict(omega_s=[4.0, 6.0], T_s=[2.0], L=[20.0]))
    result = sb.sweep(config, progress=False)
    for omega in (4.0, 6.0):
        scene = sb.Scene(sb.Beam(L=20.0, **sb.scenes.PAPER_MATERIAL), "pinned",
                         sb.SpinUp(omega, 2.0), 1.0)
        single = sb.simulate(scene, "exact", elements=8)
        swept = result.u2_probe.sel(formulation="exact", omega_s=omega, T_s=2.0, L=20.0)
        # The same kernel on the same inputs: identical to the last bit.
        np.testing.assert_array_equal(swept.values, single.u2_probe.values)
        assert result.status.sel(formulation="exact", omega_s=omega).item() == 0
        assert result.dt.sel(formulation="exact", omega_s=omega).item() == single.dt


def test_cli_runs_the_exact_beam_and_names_bad_elements(tmp_path, capsys):
    from sweepbeam.cli import main

    out = tmp_path / "x.nc"
    assert main(["simulate", "--example", "1", "--t-end", "0.5", "--formulation", "exact",
                 "--elements", "8", "--out", str(out)]) == 0
    assert "exact" in capsys.readouterr().out and out.exists()
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--example", "1", "--formulation", "exact", "--elements", "1",
              "--out", str(out)])
    assert exc.value.code == 2
    assert "elements must be an integer in [2, 512]; got 1" in capsys.readouterr().err
