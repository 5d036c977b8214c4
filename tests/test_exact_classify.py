"""classify judges against the exact beam: the proposed method's own model error shows."""
import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam.classify import DEFAULT_PEAK_TOLERANCE, DIVERGED, INACCURATE, OK


@pytest.fixture(scope="module")
def classified():
    # Fast spin-ups of long cantilevers (issue 11): at L = 10 m, 2 rad/s the tip swings 0.4 m and
    # von Karman's strain holds; at 14 m it swings 4.8 m and the proposed method's peak is 9 %
    # high (measured); at 14 m, 4 rad/s the proposed model diverges while the exact beam swings
    # 8 m and survives.
    config = dict(support="cantilever", formulations=["proposed"], t_end=10.0,
                  output_interval=0.05, grid=dict(omega_s=[2.0, 4.0], T_s=[5.0], L=[10.0, 14.0]))
    result = sb.sweep(config, scheduler="threads", workers=2, progress=False)
    return sb.classify(result, scheduler="threads", workers=2)


def status(ds, omega, length):
    return int(ds.status.sel(formulation="proposed", omega_s=omega, T_s=5.0, L=length))


def test_the_default_reference_is_the_exact_beam(classified):
    assert classified.attrs["reference"] == "exact"
    assert classified.attrs["peak_tolerance"] == DEFAULT_PEAK_TOLERANCE == 0.05


def test_proposed_model_error_is_called_where_the_beam_swings_far(classified):
    assert status(classified, 2.0, 10.0) == OK
    # 9 % off the truth: inaccurate at 5 %; against the proposed method with more modes (the
    # earlier reference, which shares the von Karman strain) this scene was ok.
    assert status(classified, 2.0, 14.0) == INACCURATE
    error = float(classified.error.sel(formulation="proposed", omega_s=2.0, L=14.0).item())
    assert 0.05 < error < 0.5
    # The proposed model diverges; the reference (exact) ran, so it is a divergence of the model.
    assert status(classified, 4.0, 14.0) == DIVERGED


def test_a_sweep_with_the_exact_formulation_classifies_it_ok_against_itself(classified):
    config = dict(support="cantilever", formulations=["proposed", "exact"], t_end=2.0,
                  grid=dict(omega_s=[2.0], T_s=[1.0], L=[10.0]))
    result = sb.sweep(config, scheduler="threads", workers=1, progress=False)
    out = sb.classify(result, reference="exact")
    assert int(out.status.sel(formulation="exact").item()) == OK
    assert float(out.error.sel(formulation="exact").item()) == 0.0
    assert np.isnan(float(out.omega_max.sel(formulation="exact").item()))


def test_validity_limit_reads_the_first_failure():
    from sweepbeam.classify import validity_limit

    measure = np.array([0.3, 0.1, 0.2, 0.4])
    error = np.array([0.02, 0.001, 0.004, np.nan])  # the largest swing diverged
    assert validity_limit(error, measure, 0.01) == 0.2
    assert validity_limit(error, measure, 0.05) == 0.3
    assert np.isnan(validity_limit(error, measure, 1e-4))
    assert validity_limit(error[:3], measure[:3], 0.05) == 0.3
