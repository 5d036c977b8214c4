"""``pip install .`` ships the kernels folder as ``sweepbeam.kernels`` and no top-level ``kernels``
(a PyPI package of that name exists; docs/design.md)."""
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_wheel_maps_kernels_into_the_package(tmp_path):
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "-q", "-w", str(tmp_path), str(ROOT)], check=True, capture_output=True)
    (wheel,) = tmp_path.glob("sweepbeam-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "sweepbeam/kernels/batch.py" in names and "sweepbeam/kernels/accelerate.py" in names
    assert not any(name.startswith("kernels/") for name in names)
    assert any(name.endswith("entry_points.txt") for name in names)
