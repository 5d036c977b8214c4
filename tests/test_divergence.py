"""A run that blows up stops early, says so, and leaves NaN for the rest of its history."""
import numpy as np

import sweepbeam as sb
from sweepbeam.drive import EMPTY_TABLE, spin_up_rows
from sweepbeam.formulations import build_model
from sweepbeam.kernels.batch import DIVERGENCE_BOUND, N_SUMMARY, RK4, STATUS_DIVERGED, STATUS_OK, integrate_batch


def test_batch_flags_the_unstable_scene_and_finishes_the_others():
    """Three scenes in one batch: stable, linear beyond omega_1 (diverges), stable again."""
    model = build_model("cantilever", "linear", 2, 3, 2, 3)
    beam = sb.Beam(rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7, L=10.0)
    n = 3
    omega_s = np.array([2.0, 6.0, 3.0])  # omega_1 = 3.80 rad/s
    n_out = 201
    hist_u2, hist_u1 = np.empty((n, n_out)), np.empty((n, n_out))
    summary, status = np.empty((n, N_SUMMARY)), np.empty(n, np.int8)
    steps, wall = np.empty(n, np.int64), np.empty(n)
    integrate_batch(model, RK4, np.full(n, beam.c_axial), np.full(n, beam.c_bending),
                    spin_up_rows(omega_s, 15.0), EMPTY_TABLE, np.full(n, 5e-4), np.full(n, 200, np.int64), np.full(n, 10.0),
                    np.zeros((n, 10)), n_out, hist_u2, hist_u1, summary, status, steps, wall)
    assert list(status) == [STATUS_OK, STATUS_DIVERGED, STATUS_OK]
    assert steps[1] < 200 * (n_out - 1) and steps[0] == steps[2] == 200 * (n_out - 1)
    bad = np.isnan(hist_u2[1])
    # NaN from the first sample after divergence to the end, finite before.
    first = np.argmax(bad)
    assert bad[first:].all() and np.isfinite(hist_u2[1, :first]).all()
    assert np.abs(hist_u2[1, :first]).max() <= DIVERGENCE_BOUND * 2 * 10.0
    assert np.isnan(summary[1]).all() and np.isfinite(summary[[0, 2]]).all()
    # The stable scenes are not disturbed by sharing the batch: same values as alone.
    alone = sb.simulate(sb.Scene(beam, "cantilever", sb.SpinUp(2.0, 15.0), 20.0),
                        formulation="linear", dt=5e-4, output_interval=0.1)
    np.testing.assert_array_equal(alone.u2_probe.values, hist_u2[0])
