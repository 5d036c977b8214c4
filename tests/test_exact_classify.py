"""classify judges against the exact beam: the proposed method's own model error shows."""
import numpy as np
import pytest
import xarray as xr

import sweepbeam as sb
from sweepbeam.classify import DEFAULT_PEAK_TOLERANCE, DIVERGED, INACCURATE, OK


@pytest.fixture(scope="module")
def classified():
    # Fast spin-ups of long cantilevers (issue 11): at L = 10 m, 2 rad/s the tip swings 0.4 m and
    # von Karman's strain holds; at 14 m it swings 4.8 m and the proposed method's peak is 9 %
    # high (measured); at 14 m, 4 rad/s the proposed model diverges while the exact beam swings
    # 8 m and survives.
    # the dynamic axial modes, whose divergence at a far swing is read below
    config = dict(support="cantilever", formulations=["proposed"], t_end=10.0, axial="dynamic",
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


GRID = dict(omega_s=[1.0, 2.0], T_s=15.0, L=[6.0, 8.0])


def _sweep(formulations, status, u2_min, **settings):
    """A sweep Dataset made by hand over GRID (no kernel runs): the summaries classify reads, and
    the config attr its scenes are rebuilt from."""
    from sweepbeam.engine import resolve_config

    config = resolve_config(dict(support="cantilever", formulations=formulations, t_end=20.0,
                                 grid=GRID, **settings))
    coords = dict(formulation=formulations, omega_s=GRID["omega_s"], T_s=[GRID["T_s"]],
                  L=GRID["L"])
    shape = (len(formulations), 2, 1, 2)

    def over(values):
        return (tuple(coords), np.broadcast_to(np.asarray(values, float).reshape(
            (-1,) + shape[1:]), shape).copy())

    u2_min = np.asarray(u2_min, float)
    ds = xr.Dataset(
        {"status": over(status), "u2_min": over(u2_min), "u2_max": over(0.1 * abs(u2_min)),
         "steady_mean": over(0.5 * u2_min), "steady_std": over(0.1 * abs(u2_min)),
         "error": over(np.zeros(4))}, coords=coords,
        attrs=dict(config=config.to_json(), **({"modes": list(config.modes)}
                                               if "proposed" in formulations else {})))
    return ds.assign(status=ds.status.astype(np.int8))


def test_an_elastica_reference_sweeps_the_results_scenes_with_its_own_settings():
    from sweepbeam.classify import reference_config
    from sweepbeam.engine import resolve_config

    result = _sweep(["proposed"], np.zeros(4), np.ones(4))
    config = reference_config(result, "elastica")
    assert config["formulations"] == ["elastica"] and "modes" not in config
    assert resolve_config(config).elastica_modes == 6  # its default
    assert resolve_config(reference_config(result, "elastica", modes=8)).elastica_modes == 8
    # How an elastica row ran is no part of its scenes: an exact reference of a sweep with one
    # carries none of its settings (it was refused: elastica_modes applies to the elastica only).
    with_elastica = _sweep(["proposed", "elastica"], np.zeros(4), np.ones(4), elastica_modes=8)
    exact = resolve_config(reference_config(with_elastica))
    assert exact.formulations == ("exact",) and exact.axes == resolve_config(config).axes
    with pytest.raises(ValueError, match="the exact beam has none"):
        reference_config(result, "exact", modes=8)


def test_reference_agreement_compares_the_peaks_and_the_two_judgements():
    from sweepbeam.classify import reference_agreement

    truth_peaks = np.array([1.0, 2.0, 4.0, 8.0])
    truth = _sweep(["exact"], [0, 0, 0, 1], -truth_peaks)  # the last scene diverged
    reference = _sweep(["elastica"], np.zeros(4), -truth_peaks * np.array([1.0, 1.01, 0.98, 1.0]))
    by_reference = _sweep(["linear", "proposed"], [[1, 1, 0, 2], [0, 0, 2, 0]], np.ones(4))
    by_truth = by_reference.copy(deep=True)
    by_truth.status[1, 0, 0, 0] = INACCURATE  # proposed at omega_s 1, L 6: ok against elastica
    by_truth.error[1, 0, 0, 0] = 0.06
    agreement = reference_agreement(reference, truth, by_reference, by_truth)
    assert agreement.attrs == {"reference": "elastica, modes 6", "truth": "exact"}
    np.testing.assert_allclose(agreement.peak_difference.values.ravel(), [0.0, 0.01, 0.02, np.nan])
    # the largest of the extremes' and the steady statistics' departures, over the truth's peak
    np.testing.assert_allclose(agreement.reference_error.values.ravel()[:3], [0.0, 0.01, 0.02])
    assert int((~agreement.same_status).sum()) == 1
    wrong = agreement.sel(formulation="proposed", omega_s=1.0, L=6.0).squeeze()
    assert not wrong.same_status and int(wrong.status) == OK and int(wrong.status_truth) == INACCURATE
    assert float(wrong.error_truth) == 0.06
    with pytest.raises(ValueError, match="the same scenes in all four"):
        reference_agreement(reference, truth, by_reference.isel(L=[0]), by_truth)
