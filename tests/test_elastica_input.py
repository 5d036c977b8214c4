"""The elastica's face: its options refused by name, the pinned beam refused with its reason,
the Dataset contract of the other formulations, and a sweep that runs it as simulate does."""
import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam import elastica

EXAMPLE = sb.paper_example(1, t_end=2.0)


@pytest.mark.parametrize("modes", [0, 17, -1])
def test_mode_counts_out_of_range_are_named(modes):
    with pytest.raises(ValueError, match=r"modes must be an integer in \[1, 16\]"):
        sb.simulate(EXAMPLE, formulation="elastica", modes=modes)


@pytest.mark.parametrize("modes", [2.5, "6", True, (2, 3, 2, 3), [6]])
def test_mode_counts_of_a_wrong_type_are_named(modes):
    with pytest.raises(TypeError, match="modes must be"):
        sb.simulate(EXAMPLE, formulation="elastica", modes=modes)
    # and a ValueError too, as every other option simulate refuses
    with pytest.raises(ValueError, match="modes must be"):
        sb.simulate(EXAMPLE, formulation="elastica", modes=modes)


@pytest.mark.parametrize("quadrature,kind", [(7, ValueError), (97, ValueError),
                                             (12.0, TypeError), ("12", TypeError)])
def test_quadrature_is_checked_against_the_modes(quadrature, kind):
    # six modes need at least eight points: the run says so with the count; the table's check
    # (a type, past 96) before the modes are known, with the bound in words
    with pytest.raises(kind, match=r"^quadrature must be an integer in \[(8|modes \+ 2), 96\]"):
        sb.simulate(EXAMPLE, formulation="elastica", modes=6, quadrature=quadrature)


def test_sweep_config_refuses_the_elastica_keys_without_it():
    config = dict(support="cantilever", formulations=["proposed"], t_end=1.0, quadrature=12)
    with pytest.raises(ValueError, match="^quadrature applies to formulation 'elastica' only"):
        sb.sweep(config, progress=False)


def test_options_of_other_formulations_are_refused():
    with pytest.raises(ValueError, match="quadrature applies to formulation 'elastica' only"):
        sb.simulate(EXAMPLE, formulation="proposed", quadrature=12)
    with pytest.raises(ValueError, match="elements applies to formulation 'exact' only"):
        sb.simulate(EXAMPLE, formulation="elastica", elements=8)
    with pytest.raises(ValueError, match="integrator must be one of 'etdab3', 'rk4'"):
        sb.simulate(EXAMPLE, formulation="elastica", integrator="newmark")
    with pytest.raises(ValueError, match="initial_state is not supported"):
        sb.simulate(EXAMPLE, formulation="elastica", initial_state=np.zeros(12))


def test_the_pinned_beam_is_refused_with_its_reason():
    with pytest.raises(ValueError, match="does not take support 'pinned': the held beam"):
        sb.simulate(sb.paper_example(2), formulation="elastica")
    with pytest.raises(ValueError, match="formulations: 'elastica' does not take support"):
        sb.sweep(dict(support="pinned", formulations=["elastica"], t_end=1.0), progress=False)


@pytest.mark.parametrize("key,value,message", [
    ("elastica_modes", 0, r"^elastica_modes must be an integer in \[1, 16\]"),
    ("elastica_modes", [6], r"^elastica_modes must be one integer in \[1, 16\]"),
    ("quadrature", 3, r"^quadrature must be an integer in \[8, 96\]"),
    ("quadrature", 97, r"^quadrature must be an integer in \[modes \+ 2, 96\]"),
])
def test_sweep_config_checks_the_elastica_keys(key, value, message):
    config = dict(support="cantilever", formulations=["elastica"], t_end=1.0, **{key: value})
    with pytest.raises(ValueError, match=message):
        sb.sweep(config, progress=False)


def test_dataset_contract_is_the_exact_beams():
    ours = sb.simulate(EXAMPLE, formulation="elastica")
    theirs = sb.simulate(EXAMPLE, formulation="exact", elements=4, dt=0.005)
    assert set(ours.data_vars) == set(theirs.data_vars) == {"u2_probe", "u1_probe", "omega"}
    assert ours.u2_probe.dims == ("time",) and ours.time.size == theirs.time.size
    for name in theirs.u2_probe.attrs:
        assert ours.u2_probe.attrs[name] == theirs.u2_probe.attrs[name]
    shared = {"status", "steps", "t_diverged", "kernel_time", "wall_time", "formulation",
              "support", "integrator", "dt", "output_every", "t_end", "peak_rotation", "spin",
              "omega_s", "T_s", "t_steady", "rho", "E", "A", "I", "L", "probe_xi",
              "hub_radius", "tip_mass", "tip_inertia", "damping_ratio", "bending"}
    assert shared <= set(ours.attrs) and shared <= set(theirs.attrs)
    assert ours.attrs["formulation"] == "elastica" and ours.attrs["status"] == "ok"
    assert ours.attrs["modes"] == elastica.DEFAULT_MODES
    assert ours.attrs["quadrature"] == elastica.default_quadrature(elastica.DEFAULT_MODES)
    np.testing.assert_array_equal(ours.omega.values, theirs.omega.values)


def test_a_warm_call_repeats_itself_to_the_bit():
    first = sb.simulate(EXAMPLE, formulation="elastica")
    second = sb.simulate(EXAMPLE, formulation="elastica")
    np.testing.assert_array_equal(first.u2_probe.values, second.u2_probe.values)
    first.u2_probe.values[:] = 0.0  # the caller's own arrays, not the plan's
    assert np.any(sb.simulate(EXAMPLE, formulation="elastica").u2_probe.values != 0.0)


def test_sweep_runs_elastica_scenes_as_simulate_does():
    grid = dict(omega_s=[2.0, 6.0], T_s=[0.0, 1.5], L=[8.0, 10.0])
    config = dict(support="cantilever", formulations=["elastica"], t_end=2.0,
                  output_interval=0.01, grid=grid)
    # batch sizes 1 and 8 (the whole grid): a scene's result does not depend on its batch
    results = [sb.sweep(config, workers=1, batch_size=size, progress=False) for size in (1, 8)]
    for result in results:
        assert (result.status == 0).all()
    np.testing.assert_array_equal(results[0].u2_probe.values, results[1].u2_probe.values)
    one = results[0].sel(formulation="elastica", omega_s=6.0, T_s=1.5, L=10.0)
    alone = sb.simulate(sb.Scene(sb.Beam(L=10.0, **sb.scenes.PAPER_MATERIAL), "cantilever",
                                 sb.SpinUp(6.0, 1.5), 2.0), formulation="elastica")
    np.testing.assert_array_equal(one.u2_probe.values, alone.u2_probe.values)
    assert float(one.dt) == alone.attrs["dt"]
