"""``sweepbeam simulate`` writes a netCDF dataset that reproduces the API's, and a PNG; the
command's edges: version, help, output names, progress without a terminal, reuse, Ctrl-C."""
import os
import subprocess
import sys

import numpy as np
import pytest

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
    assert main(["simulate", "--example", "1", "--t-end", "2", "--formulation", "proposed",
                 "--axial", "condensed", "--specialize", "--dt", "0.02", "--out", str(out)]) == 0
    with sb.open_dataset(out) as ds:
        assert ds.attrs["axial"] == "condensed" and ds.attrs["specialize"] == 1
        api = sb.simulate(sb.paper_example(1, t_end=2.0), "proposed", axial="condensed", dt=0.02)
        np.testing.assert_array_equal(ds.u2_probe.values, api.u2_probe.values)


def test_version_and_help_strings(capsys):
    from sweepbeam.cli import build_parser, main
    with pytest.raises(SystemExit) as exited:
        main(["--version"])
    assert exited.value.code == 0
    assert capsys.readouterr().out.strip() == f"sweepbeam {sb.__version__}"
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, command in sub.choices.items():
        text = command.format_help()
        # A default is said once: by the help itself or by argparse, never "(default: None)".
        assert "(default: None)" not in text and "(default: False)" not in text, name
        formatter = command._get_formatter()
        for action in command._actions:
            assert action.help, f"{name} {action.option_strings} has no help"
            if "default" in action.help:  # said by the help: argparse adds nothing
                assert formatter._get_help_string(action) == action.help, action.option_strings
    assert "Runge-Kutta" in sub.choices["simulate"].format_help()


def test_simulate_output_names_replace_only_the_extension(tmp_path):
    from sweepbeam.cli._simulate import output_paths
    folder = tmp_path / "a.nc.d"
    files, plot = output_paths(str(folder / "x.nc"), ["proposed", "hdv"], None)
    assert files == {"proposed": str(folder / "x-proposed.nc"), "hdv": str(folder / "x-hdv.nc")}
    assert plot == str(folder / "x.png")
    files, plot = output_paths(str(tmp_path / "run"), ["proposed"], None)
    assert files == {"proposed": str(tmp_path / "run")} and plot == str(tmp_path / "run.png")


TINY = ('support = "cantilever"\nformulations = ["proposed"]\nt_end = 0.5\n[grid]\n'
        'omega_s = [2.0, 4.0, 6.0]\nT_s = [0.2]\nL = [10.0]\n')


def test_sweep_reports_progress_without_a_terminal_and_reuse(tmp_path, capsys, monkeypatch):
    """Under capsys stderr is not a terminal: progress comes as lines (here one per batch, the
    interval set to 0), a rerun says it reused the file, and plot draws one T_s and one L as a
    line over omega_s."""
    from sweepbeam.cli import main
    run_module = __import__("sweepbeam.engine._run", fromlist=["PROGRESS_LINE_SECONDS"])
    monkeypatch.setattr(run_module, "PROGRESS_LINE_SECONDS", 0.0)
    config, out = tmp_path / "tiny.toml", tmp_path / "tiny.nc"
    config.write_text(TINY)
    assert main(["sweep", str(config), "--out", str(out), "--batch-size", "1", "--workers", "1"]) == 0
    first = capsys.readouterr()
    assert "sweep: 3 scenes to compute" in first.err
    assert "sweep: 2/3 scenes (67 %)" in first.err and "sweep: 3/3 scenes done" in first.err
    assert "in " in first.out and "reused" not in first.out
    assert main(["sweep", str(config), "--out", str(out)]) == 0
    again = capsys.readouterr()
    assert "already holds this sweep (3 scenes): reused it" in again.err
    assert "reused, nothing computed" in again.out
    assert main(["plot", str(out), "--no-classify", "--out", str(tmp_path / "maps" / "m")]) == 0
    assert (tmp_path / "maps" / "m-omega_s.png").stat().st_size > 10_000
    assert not list(tmp_path.glob("*.lock")) and not list(tmp_path.glob(".*.tmp-*"))


@pytest.mark.parametrize("executor", ["threads", "processes"])
def test_ctrl_c_prints_only_the_resume_message(tmp_path, executor):
    """SIGINT to the process group (a terminal's Ctrl-C) once batches are being checkpointed:
    exit 130 and the resume message, without the dask workers' CancelledError warnings for the
    tasks cancelled in flight, or worker processes' KeyboardInterrupt tracebacks."""
    import glob
    import signal
    import time
    config, out = tmp_path / "long.toml", tmp_path / "long.nc"
    config.write_text('support = "cantilever"\nformulations = ["proposed"]\nt_end = 40.0\n'
                      '[grid]\n'
                      'omega_s = { start = 1, stop = 12, num = 40 }\nT_s = [5.0, 10.0]\n'
                      'L = [4.0, 5.0, 6.0]\n')
    # SIGINT's default disposition in the child, as a terminal's process has it: a suite started
    # in the background by a non-interactive shell inherits SIGINT ignored, and so would the
    # sweep, which would then run to its end.
    proc = subprocess.Popen([sys.executable, "-m", "sweepbeam.cli", "sweep", str(config), "--out",
                             str(out), "--batch-size", "2", "--executor", executor, "--workers",
                             "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 300
    while (not glob.glob(f"{out}.partial/batch-*.npz") and proc.poll() is None
           and time.monotonic() < deadline):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted; finished batches are kept in" in err
    assert "CancelledError" not in err and "Traceback" not in err, err
    assert "WARNING" not in err, err
    assert not os.path.exists(f"{out}.lock")


def test_the_sweep_command_hides_distributeds_failing_cancel_callback(caplog):
    """A Ctrl-C inside distributed's sync() can make its cancel callback fail with a NameError,
    which tornado logs with a traceback (seen once in the test above, processes): the sweep
    command drops that record and only that one."""
    import logging
    from sweepbeam.engine import quiet_cancellation_for_good

    quiet_cancellation_for_good()
    log = logging.getLogger("tornado.application")
    with caplog.at_level(logging.ERROR, logger="tornado.application"):
        log.error("Exception in callback %s",
                  "functools.partial(<function sync.<locals>.cancel at 0x7f66546685e0>)")
        log.error("Exception in callback %s", "functools.partial(<function other at 0x1>)")
    assert [r.getMessage() for r in caplog.records] == [
        "Exception in callback functools.partial(<function other at 0x1>)"]


def test_scene_flags_make_the_scene_they_name(tmp_path):
    """Each scene flag of issue 15 reaches its Scene field; no flag gives the paper's scene."""
    from sweepbeam.cli import build_parser
    from sweepbeam.cli._simulate import scene_from_args

    def scene(*flags):
        return scene_from_args(build_parser().parse_args(["simulate", "--example", "1", *flags]))

    paper = sb.paper_example(1)
    assert scene() == paper
    assert scene("--spin", "slew", "--t-coast", "2", "--tip-mass", "0.5", "--tip-inertia", "0.1",
                 "--hub-radius", "1", "--damping-ratio", "0.02", "--bending", "flapwise",
                 "--base-az", "-9.81", "--base-frequency", "3") == sb.Scene(
        paper.beam, "cantilever", sb.Slew(6.0, 15.0, 2.0), 20.0, hub_radius=1.0, tip_mass=0.5,
        tip_inertia=0.1, damping_ratio=0.02, bending="flapwise",
        base=sb.BaseAcceleration(az=-9.81, frequency=3.0))
    assert scene("--spin", "ripple", "--ripple-amplitude", "0.1", "--ripple-frequency", "7",
                 "--t-s", "0", "--base-ax", "1", "--base-ay", "2").spin == sb.Ripple(6.0, 0.1, 7.0)
    assert scene("--spin", "constant", "--omega-s", "2").spin == sb.ConstantSpin(2.0)
    assert scene("--t-s", "0").spin == sb.ConstantSpin(6.0)  # the spin-up's rule, as ever
    table = tmp_path / "omega.csv"
    table.write_text("0,0\n1,1\n2,2\n3,2\n")
    assert scene("--spin", "tabulated", "--spin-table", str(table)).spin == \
        sb.TabulatedSpin([0, 1, 2, 3], [0, 1, 2, 2])


def test_help_gives_each_scene_flag_its_unit():
    from sweepbeam.cli import build_parser
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    actions = {a.option_strings[0]: a for a in sub.choices["simulate"]._actions if a.option_strings}
    for flag, unit in (("--hub-radius", "(m)"), ("--tip-mass", "(kg)"), ("--tip-inertia",
                       "(kg m^2)"), ("--damping-ratio", "(1)"), ("--t-coast", "(s)"),
                       ("--ripple-amplitude", "(1)"), ("--ripple-frequency", "(rad/s)"),
                       ("--base-ax", "(m/s^2)"), ("--base-ay", "(m/s^2)"), ("--base-az", "(m/s^2)"),
                       ("--base-frequency", "(rad/s)")):
        assert unit in actions[flag].help and actions[flag].help.count("default") == 1, flag
    assert set(actions["--spin"].choices) == {"spin_up", "constant", "slew", "ripple", "tabulated"}
