"""The repository passes ``ruff check`` with the configuration of pyproject.toml ([tool.ruff]):
pyflakes and pycodestyle's errors and warnings over sweepbeam/, kernels/, sweeps/, tests/ and the
notebooks' code cells."""
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent

pytest.importorskip("ruff", reason="ruff is in the test extra: pip install -e '.[test]'")


def ruff(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "ruff", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


def test_ruff_check_passes():
    result = ruff("check", "--no-cache", "--output-format", "concise", ".")
    assert result.returncode == 0, result.stdout + result.stderr


def test_ruff_reads_the_projects_configuration_and_catches_what_it_is_for(tmp_path):
    # A lint that cannot fail is a defect: an unused import, an undefined name and a line past
    # the limit in a scratch file are each caught with the project's settings.
    bad = tmp_path / "bad.py"
    bad.write_text("import os\n\nprint(undefined_name)\nx = '" + "a" * 130 + "'\n")
    result = ruff("check", "--no-cache", "--output-format", "concise",
                  "--config", str(ROOT / "pyproject.toml"), str(bad))
    assert result.returncode == 1
    for code in ("F401", "F821", "E501"):
        assert code in result.stdout, result.stdout
