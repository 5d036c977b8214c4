"""Every script of sweeps/ imports and answers --help (no kernel runs, nothing compiled), and the
benchmark harness writes one section of docs/benchmarks.md without touching the others.

The scripts import as modules: sweeps/ is on pytest's pythonpath (pyproject.toml), as it is on
sys.path when a script runs as ``python sweeps/NAME.py``."""
import importlib
import pathlib

import pytest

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
