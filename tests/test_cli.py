"""``sweepbeam simulate`` writes a netCDF dataset that reproduces the API's, and a PNG."""
import subprocess
import sys

import numpy as np

import sweepbeam as sb


def test_simulate_command_writes_dataset_and_plot(tmp_path):
    out = tmp_path / "run.nc"
    proc = subprocess.run(
        [sys.executable, "-m", "sweepbeam.cli", "simulate", "--example", "2", "--t-end", "4",
         "--formulation", "proposed", "--formulation", "hdv", "--out", str(out)],
        capture_output=True, text=True, check=True)
    assert "proposed" in proc.stdout and "hdv" in proc.stdout
    assert (tmp_path / "run.png").stat().st_size > 10_000
    with sb.open_dataset(tmp_path / "run-proposed.nc") as ds:
        assert ds.u2_probe.attrs["units"] == "m" and ds.omega.attrs["units"] == "rad/s"
        assert ds.attrs["formulation"] == "proposed" and ds.attrs["status"] == "ok"
        api = sb.simulate(sb.paper_example(2, t_end=4.0), formulation="proposed")
        np.testing.assert_array_equal(ds.u2_probe.values, api.u2_probe.values)
        for key in ("support", "integrator", "dt", "L", "omega_s", "T_s", "software"):
            assert ds.attrs[key] == api.attrs[key]


def test_help_states_units():
    text = subprocess.run([sys.executable, "-m", "sweepbeam.cli", "simulate", "--help"],
                          capture_output=True, text=True, check=True).stdout
    for unit in ("rad/s", "kg/m", "Pa", "m^4", "(s)"):
        assert unit in text


def test_simulate_command_passes_the_model_options(tmp_path):
    """--axial and --specialize reach simulate (the specialized condensed cantilever is the
    speed chart's fastest option, compiled once for the suite)."""
    from sweepbeam.cli import main
    out = tmp_path / "fast.nc"
    assert main(["simulate", "--example", "1", "--t-end", "2", "--axial", "condensed",
                 "--specialize", "--dt", "0.02", "--out", str(out)]) == 0
    with sb.open_dataset(out) as ds:
        assert ds.attrs["axial"] == "condensed" and ds.attrs["specialize"] == 1
        api = sb.simulate(sb.paper_example(1, t_end=2.0), axial="condensed", dt=0.02)
        np.testing.assert_array_equal(ds.u2_probe.values, api.u2_probe.values)
