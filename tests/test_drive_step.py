"""The default step resolves the drive's own frequencies (a ripple's, the base's, a table's
pieces) as well as the model's, and the Dataset says which frequency set it (issue 25, item 4)."""
import warnings

import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam.exact import STEP_PHASE
from sweepbeam.steps import DRIVE_PHASE

BEAM = sb.Beam(rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7, L=10.0)


def peak(ds):
    return float(abs(ds.u2_probe).max())


def test_a_fast_base_is_resolved_and_converged():
    """A flapwise base shaking at 2e4 rad/s: the model's frequencies alone set 0.59 ms, 12 rad
    of the drive a step, whose peak is 215 times the converged one (measured); the default step
    now takes DRIVE_PHASE rad of it, and halving it changes the history by less than 1e-6 of
    its peak (RK4's phase error at 0.1 rad a step is (0.1)^4 / 120 = 8e-7 rad, and halving
    cuts the error 16x: 1e-6 leaves a factor of about 10 above what was measured, 1e-7)."""
    scene = sb.Scene(BEAM, "cantilever", sb.SpinUp(2.0, 1.0), 1.0, bending="flapwise",
                     base=sb.BaseAcceleration(az=50.0, frequency=2e4))
    ds = sb.simulate(scene, "proposed")
    assert ds.attrs["dt_set_by"] == "drive frequency"
    assert ds.attrs["dt_set_by_frequency"] == 2e4
    assert ds.attrs["dt"] * 2e4 == pytest.approx(DRIVE_PHASE)
    half = sb.simulate(scene, "proposed", dt=ds.attrs["dt"] / 2, output_interval=0.01)
    assert float(abs(ds.u2_probe - half.u2_probe).max()) < 1e-6 * peak(half)
    # the model's step (what the default was without the drive) is far off: the check bites
    coarse = sb.simulate(scene, "proposed", dt=0.01 / 17, output_interval=0.01)
    assert float(abs(coarse.u2_probe - half.u2_probe).max()) > 10 * peak(half)


@pytest.mark.parametrize("spin,frequency", [
    (sb.Ripple(2.0, 0.05, 2e4, 1.0), 4e4),  # the centrifugal load beats at twice the ripple's
    (sb.TabulatedSpin([0.0, 1e-4, 2e-4, 3e-4, 1.0], [0.0, 0.1, 0.2, 0.3, 2.0]),
     np.pi / 1e-4),  # pi over the shortest piece
])
@pytest.mark.parametrize("formulation", ["proposed", "exact"])
def test_the_default_step_resolves_the_drive_and_says_so(spin, frequency, formulation):
    scene = sb.Scene(BEAM, "cantilever", spin, 0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the spin is not steady by t_end: not the point here
        ds = sb.simulate(scene, formulation)
        given = sb.simulate(scene, formulation, dt=1e-3)
    assert ds.attrs["dt_set_by"] == "drive frequency"
    assert ds.attrs["dt_set_by_frequency"] == pytest.approx(frequency)
    # the modal step takes DRIVE_PHASE rad of the drive, the exact beam its own STEP_PHASE
    phase = DRIVE_PHASE if formulation == "proposed" else STEP_PHASE
    assert ds.attrs["dt"] * frequency <= phase * (1 + 1e-12)
    assert given.attrs["dt_set_by"] == "given" and np.isnan(given.attrs["dt_set_by_frequency"])


def test_a_scene_without_a_drive_frequency_keeps_its_step():
    """Example 1's step stays the model's: the paper's numbers do not move (the dynamic axial
    modes' step, and the condensed default's, set by the bending modes)."""
    ds = sb.simulate(sb.paper_example(1, t_end=0.1), "proposed", axial="dynamic")
    assert ds.attrs["dt_set_by"] == "axial frequency"
    assert ds.attrs["dt"] == pytest.approx(0.01 / 17)
    assert sb.simulate(sb.paper_example(1, t_end=0.1),
                       "proposed").attrs["dt_set_by"] == "bending frequency"


def test_a_sweeps_step_follows_the_drive_frequency_on_its_grid():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = sb.sweep({"support": "cantilever", "formulations": ["proposed"], "t_end": 0.02,
                       "scene": {"spin": "ripple", "ripple_amplitude": 0.05},
                       "grid": {"omega_s": [2.0], "T_s": [0.01], "L": [10.0],
                                "ripple_frequency": [10.0, 2e4]}}, progress=False)
    assert "ripple_frequency" in ds.dt.dims
    assert ds.omega_drive.sel(ripple_frequency=2e4).item() == 4e4
    assert ds.dt.sel(ripple_frequency=2e4).item() * 4e4 <= DRIVE_PHASE * (1 + 1e-12)
    assert ds.dt.sel(ripple_frequency=10.0).item() == pytest.approx(0.01 / 17)
    alone = sb.simulate(sb.Scene(BEAM, "cantilever", sb.Ripple(2.0, 0.05, 2e4, 0.01), 0.02),
                        "proposed")
    assert ds.dt.sel(ripple_frequency=2e4).item() == alone.attrs["dt"]  # a sweep's is simulate's
