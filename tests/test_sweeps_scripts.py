"""Every script of sweeps/ imports and answers --help (no kernel runs, nothing compiled), and the
benchmark harness writes one section of docs/benchmarks.md without touching the others.

The scripts import as modules: sweeps/ is on pytest's pythonpath (pyproject.toml), as it is on
sys.path when a script runs as ``python sweeps/NAME.py``."""
import importlib
import pathlib

import numpy as np
import pytest
import xarray as xr

import _harness as harness

SWEEPS = pathlib.Path(__file__).resolve().parent.parent / "sweeps"
SCRIPTS = sorted(p.stem for p in SWEEPS.glob("*.py") if not p.stem.startswith("_"))


def test_the_scripts_are_found():
    # The folder's scripts at the time of writing: a glob that found none would pass anything.
    assert {"bench_whole_calls", "speed_accuracy", "machine_limits", "peers"} <= set(SCRIPTS)


@pytest.mark.parametrize("name", SCRIPTS)
def test_a_script_imports_and_answers_help(name, capsys):
    module = importlib.import_module(name)
    if not hasattr(module, "main"):
        assert name == "peers"  # the diffrax peer: a module two benchmarks share, not a script
        return
    with pytest.raises(SystemExit) as stop:
        module.main(["--help"])
    assert stop.value.code == 0
    assert "usage:" in capsys.readouterr().out


@pytest.mark.parametrize("name", ["bench_whole_calls", "speed_accuracy", "bench_lanes",
                                  "bench_scaling", "bench_exact", "bench_auto", "machine_limits"])
def test_a_main_benchmark_offers_to_write_its_section(name, capsys):
    with pytest.raises(SystemExit):
        importlib.import_module(name).main(["--help"])
    assert "--write-docs" in capsys.readouterr().out


def test_a_section_is_replaced_and_the_others_kept(tmp_path):
    path = tmp_path / "benchmarks.md"
    path.write_text("# Benchmarks\n\nBy hand.\n")
    harness.write_section("one", "first | body", path)
    harness.write_section("two", "second body", path)
    harness.write_section("one", "first body, again", path)
    text = path.read_text()
    assert text.startswith("# Benchmarks\n\nBy hand.\n")
    assert harness.read_section("one", path) == "first body, again"
    assert harness.read_section("two", path) == "second body"
    assert text.count("<!-- benchmark one -->") == 1 and text.index("one -->") < text.index(
        "two -->")  # replaced in place, not appended again


def test_a_report_heads_its_section_with_commit_machine_and_command(tmp_path, capsys):
    report = harness.Report("tiny", "A tiny benchmark", script=str(SWEEPS / "bench_exact.py"),
                            argv=["--repeat", "1", "--write-docs"])
    report.line("a line")
    table = report.table(["setting", "time (s)"])
    table.row("max |u2|", "0.5")
    assert report.write(False, tmp_path / "b.md") is None and not (tmp_path / "b.md").exists()
    report.write(True, tmp_path / "b.md")
    body = harness.read_section("tiny", tmp_path / "b.md")
    facts = harness.provenance()
    assert "## A tiny benchmark" in body
    assert f"`{facts['commit']}`" in body and facts["cpu"] in body and "load average" in body
    assert "    python sweeps/bench_exact.py --repeat 1 --write-docs" in body
    assert "| setting | time (s) |" in body and "| max \\|u2\\| | 0.5 |" in body
    assert "max |u2|" in capsys.readouterr().out  # printed as measured, unescaped


def test_timed_keeps_every_call_and_stops_where_told():
    calls = iter(range(10))
    run = harness.timed(lambda: next(calls), 5, warm=True, clock=float)
    assert run.results == (1, 2, 3, 4, 5) and run.best == 1.0 and run.median == 3.0
    run = harness.timed(lambda: next(calls), 5, clock=float, until=lambda r: r == 7)
    assert run.results == (6, 7) and run.best_result == 6
    run = harness.timed(lambda: next(calls), 5, clock=float, budget=8.5)
    assert run.results == (8, 9)  # 8 + 9 > 8.5 after the second call


def test_the_warm_sweep_takes_the_first_scenes_of_the_grid():
    import bench_whole_calls

    # 64 x 64 scenes: the first 8 speeds at the first T_s (enough for a batch in SIMD lanes).
    grid = harness.warm_grid(bench_whole_calls.sweep_config(64), workers=1, executor="threads")
    assert grid == {"omega_s": list(np.linspace(5.5, 6.5, 64)[:8]), "T_s": [14.0], "L": [10.0]}
    # A setting given to the sweep is the grid's: the warm sweep follows it.
    grid = harness.warm_grid(bench_whole_calls.sweep_config(64), omega_s=[6.0, 6.1])
    assert grid == {"omega_s": [6.0, 6.1], "T_s": list(np.linspace(14.0, 16.0, 64)[:4]),
                    "L": [10.0]}


def test_the_history_error_reads_the_reference_at_the_runs_times():
    times = np.arange(11) * 0.01
    reference = xr.Dataset({"u2_probe": ("time", np.sin(times))}, coords={"time": times})
    run_times = times[::3]
    u2 = np.sin(run_times) + np.array([0.0, 2e-3, -5e-3, 1e-3])
    assert harness.history_error(run_times, u2, reference) == pytest.approx(5e-3, rel=1e-12)
    # Samples past the reference's end are not compared; a NaN (diverged) is inf.
    assert harness.history_error(np.append(run_times, 0.5), np.append(u2, 9.0),
                                 reference) == pytest.approx(5e-3, rel=1e-12)
    assert harness.history_error(run_times, np.where(run_times > 0.05, np.nan, u2),
                                 reference) == np.inf
    assert harness.peak_error(u2, reference) == pytest.approx(abs(u2[-1] - np.sin(0.1)))
