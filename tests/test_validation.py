"""Bad input is refused where it enters, with the parameter's name and the accepted range."""
import math
import subprocess
import sys

import pytest

import sweepbeam as sb

MATERIAL = dict(rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7)


@pytest.mark.parametrize("name", ["rho", "E", "A", "I", "L"])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf, "ten", True])
def test_beam_rejects_non_positive_or_non_finite_values(name, value):
    kwargs = dict(MATERIAL, L=10.0)
    kwargs[name] = value
    with pytest.raises(ValueError, match=rf"^{name} must be a finite number > 0"):
        sb.Beam(**kwargs)


def test_spin_profiles_are_validated():
    with pytest.raises(ValueError, match="omega_s must be a finite number > 0"):
        sb.SpinUp(omega_s=-6.0, T_s=15.0)
    with pytest.raises(ValueError, match="T_s must be a finite number > 0"):
        sb.SpinUp(omega_s=6.0, T_s=0.0)
    with pytest.raises(ValueError, match="omega must be a finite number >= 0"):
        sb.ConstantSpin(math.nan)
    assert sb.ConstantSpin(0.0).omega == 0.0  # a beam at rest is a valid scene


def test_scene_rejects_unknown_support_and_bad_end_time():
    beam = sb.Beam(L=10.0, **MATERIAL)
    with pytest.raises(ValueError, match=r"support must be one of 'cantilever', 'pinned'; got 'free'"):
        sb.Scene(beam, "free", sb.SpinUp(6.0, 15.0), 20.0)
    with pytest.raises(ValueError, match="t_end must be a finite number > 0"):
        sb.Scene(beam, "cantilever", sb.SpinUp(6.0, 15.0), -1.0)


@pytest.mark.parametrize("modes,pattern", [
    ((0, 3, 2, 3), r"mu1 must be an integer in \[1, 16\]"),
    ((2, 17, 2, 17), r"mu2 must be an integer in \[1, 16\]"),
    ((2, 3, 1, 3), r"nu1 must be an integer in \[2, 16\]"),
    ((2, 3, 2, 2), r"nu2 must be an integer in \[3, 16\]"),
    ((2.5, 3, 2, 3), r"mu1 must be an integer"),
    ((2, 3, 2), r"modes must be four integers"),
])
def test_mode_counts_out_of_range(modes, pattern):
    with pytest.raises(ValueError, match=pattern):
        sb.simulate(sb.paper_example(1), "proposed", modes=modes)


def test_pinned_beam_needs_the_constant_strain_function_counted():
    with pytest.raises(ValueError,
                       match=r"nu1 must be an integer in \[3, 16\] .* pinned beam with the constant strain"):
        sb.simulate(sb.paper_example(2), "proposed", modes=(2, 3, 2, 3))


@pytest.mark.parametrize("kwargs,pattern", [
    (dict(formulation="abaqus"), r"formulation must be one of 'linear', 'hdv', 'naive', "
                                 r"'proposed', 'exact', 'elastica'"),
    (dict(integrator="euler"), r"integrator must be one of 'rk4', 'newmark'"),
    (dict(dt=-1e-3), r"dt must be a finite number > 0 \(s\)"),
    (dict(output_every=0), r"output_every must be an integer in \[1, "),
    (dict(initial_state=[1.0, 2.0]), r"initial_state must be 10 finite numbers"),
])
def test_simulate_rejects_bad_settings(kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        sb.simulate(sb.paper_example(1), **{"formulation": "proposed", **kwargs})


def test_cli_reports_bad_input_without_a_traceback(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "sweepbeam.cli", "simulate", "--example", "1", "--length", "-3",
         "--out", str(tmp_path / "x.nc")], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "L must be a finite number > 0 (m); got -3.0" in proc.stderr
    assert "Traceback" not in proc.stderr
