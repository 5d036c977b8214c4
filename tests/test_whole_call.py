"""simulate's work outside the kernel (issue 13): the Dataset built through xarray's direct
constructors is the one xarray's own constructor builds, the remembered step frequencies are the
fresh ones, and the benchmark scripts' helpers run in a tiny configuration (not timed).  The
scripts of sweeps/ import as modules (pytest's pythonpath setting in pyproject.toml)."""
import sys

import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam import steps
from sweepbeam.body import Body
from sweepbeam._compat import TIME_INDEXES as _TIME_INDEXES
from sweepbeam._variables import _direct_history_dataset, history_dataset, make_dataset
from sweepbeam.formulations import build_model

SIMULATE = sys.modules["sweepbeam.modal"]  # the plan of a modal run
# A short run of the generic RK4 loop that most test files compile anyway.
SHORT = dict(t_end=0.3)
# Attributes that differ between two runs of the same scene: clocks and the time of the run.
CLOCKS = ("wall_time", "kernel_time", "created", "history")


def _slow_history_dataset(histories, times, attrs):
    """The Dataset as simulate built it before: through make_dataset and xr.Dataset."""
    return make_dataset(histories, {"time": times}, attrs)


def _slow_step_frequencies(support, formulation, modes, constant_strain, axial, c_axial,
                           c_bending, omega_max, body=None):
    model = build_model(support, formulation, *modes, constant_strain, body=body)
    return steps.step_frequencies(model, c_axial, c_bending, omega_max, support, modes,
                                  constant_strain, axial, body)


def assert_same_dataset(fast, slow, skip_attrs=()):
    """Values (bit for bit, NaN where NaN), dims, coords, indexes, dtypes, attrs and encodings."""
    kept = [{k: v for k, v in ds.attrs.items() if k not in skip_attrs} for ds in (fast, slow)]
    assert list(kept[0]) == list(kept[1])
    for key, value in kept[1].items():
        np.testing.assert_equal(kept[0][key], value, err_msg=key)
        assert type(kept[0][key]) is type(value), key
    bare = [ds.copy() for ds in (fast, slow)]
    for ds in bare:
        ds.attrs = {}
    assert bare[0].identical(bare[1])
    assert list(fast.variables) == list(slow.variables)
    assert fast.sizes == slow.sizes and set(fast.coords) == set(slow.coords)
    assert fast.encoding == slow.encoding == {}
    for name in slow.variables:
        a, b = fast.variables[name], slow.variables[name]
        assert (type(a), a.dims, a.dtype, a.encoding) == (type(b), b.dims, b.dtype, b.encoding)
        assert a.values.tobytes() == b.values.tobytes(), name
        assert a.attrs == b.attrs, name
    assert set(fast.xindexes) == set(slow.xindexes) == {"time"}
    assert type(fast.xindexes["time"]) is type(slow.xindexes["time"])
    assert fast.xindexes["time"].equals(slow.xindexes["time"])
    assert fast.indexes["time"].equals(slow.indexes["time"])
    assert fast.indexes["time"].name == slow.indexes["time"].name == "time"


@pytest.fixture
def slow_paths(monkeypatch):
    """simulate as it was before the direct Dataset and the remembered frequencies."""
    def use():
        monkeypatch.setattr(SIMULATE, "history_dataset", _slow_history_dataset)
        monkeypatch.setattr(SIMULATE, "scene_step_frequencies", _slow_step_frequencies)
        monkeypatch.setattr(SIMULATE, "_plan", SIMULATE._make_plan)  # nothing remembered
    return use


@pytest.mark.parametrize("example, options", [
    (1, dict(formulation="proposed")),
    (2, dict(formulation="proposed", integrator="newmark", dt=0.005)),
    (1, dict(formulation="linear", output_every=3)),
])
def test_simulate_gives_the_dataset_of_the_slow_way(slow_paths, example, options):
    scene = sb.paper_example(example, **SHORT)
    fast = sb.simulate(scene, **options)
    fast_again = sb.simulate(scene, **options)  # the remembered time index and frequencies
    slow_paths()
    slow = sb.simulate(scene, **options)
    for ds in (fast, fast_again):
        assert_same_dataset(ds, slow, skip_attrs=CLOCKS)
        assert ds.attrs["omega_bending_max"] == slow.attrs["omega_bending_max"]


def test_a_diverged_run_keeps_its_nans_the_slow_way(slow_paths):
    # linear above its critical speed (3.8 rad/s at L = 10 m) diverges within the run
    scene = sb.Scene(sb.Beam(L=10.0, **sb.scenes.PAPER_MATERIAL), "cantilever",
                     sb.ConstantSpin(12.0), 1.0)
    fast = sb.simulate(scene, formulation="linear")
    assert fast.attrs["status"] == "diverged" and np.isnan(fast.u2_probe.values[-1])
    slow_paths()
    assert_same_dataset(fast, sb.simulate(scene, formulation="linear"), skip_attrs=CLOCKS)


def _histories(n, interval):
    rng = np.random.default_rng(n)
    times = np.arange(n) * interval
    return {"u2_probe": rng.normal(size=n), "u1_probe": rng.normal(size=n),
            "omega": rng.normal(size=n)}, times


@pytest.mark.parametrize("n, interval", [(1, 0.01), (2, 0.5), (1501, 0.02)])
def test_history_dataset_is_make_datasets(n, interval):
    histories, times = _histories(n, interval)
    attrs = {"title": "t", "modes": np.array([2, 3, 2, 3], np.int32)}
    slow = make_dataset(histories, {"time": times}, attrs)
    # The direct route itself, not its fallback to make_dataset.
    for fast in (_direct_history_dataset(histories, times, attrs),
                 history_dataset(histories, times, attrs)):
        assert_same_dataset(fast, slow)
        assert not fast.time.values.flags.writeable and not slow.time.values.flags.writeable
        np.testing.assert_array_equal(fast.sel(time=times[-1], method="nearest").u2_probe,
                                      histories["u2_probe"][-1])


def test_datasets_sharing_a_time_index_share_nothing_mutable():
    histories, times = _histories(31, 0.01)
    first = history_dataset(histories, times, {"a": 1})
    first.time.attrs["units"] = "h"
    first.u2_probe.attrs["long_name"] = "changed"
    first.attrs["a"] = 2
    times[0] = -1.0  # the caller's array is not the index's
    second = history_dataset(histories, np.arange(31) * 0.01, {"a": 1})
    assert second.time.attrs["units"] == "s" and second.attrs["a"] == 1
    assert second.u2_probe.attrs["long_name"] == "lateral deflection of the probe"
    assert first.time.values[0] == second.time.values[0] == 0.0


def test_a_remembered_time_index_serves_only_equal_times():
    histories, times = _histories(11, 0.1)
    history_dataset(histories, times, {})
    other = times.copy()
    other[5] += 1e-12  # same length and last time, so the same key: must not be served
    ds = history_dataset(histories, other, {})
    assert ds.time.values.tobytes() == other.tobytes()
    assert make_dataset(histories, {"time": other}).identical(ds)


def test_the_time_index_cache_stays_small():
    for n in range(2, 40):
        history_dataset({"omega": np.zeros(n)}, np.arange(n) * 0.01, {})
    assert len(_TIME_INDEXES) <= 8
    # a history longer than the cache keeps is made but not kept
    n = 100_001
    history_dataset({"omega": np.zeros(n)}, np.arange(n) * 1e-3, {})
    assert all(key[0] <= 100_000 for key in _TIME_INDEXES)


def test_history_dataset_refuses_a_variable_that_is_not_a_history():
    with pytest.raises(ValueError, match="status is over"):
        history_dataset({"status": np.zeros(3, np.int8)}, np.arange(3) * 0.1, {})


@pytest.mark.parametrize("support, formulation, modes, constant_strain", [
    ("cantilever", "proposed", (2, 3, 2, 3), True),
    ("pinned", "proposed", (2, 3, 3, 3), True),
    ("pinned", "hdv", (2, 3, 3, 3), False),
    ("cantilever", "naive", (1, 2, 1, 2), True),
    ("cantilever", "linear", (2, 2, 2, 2), True),
])
@pytest.mark.parametrize("axial", ["dynamic", "condensed"])
def test_remembered_step_frequencies_are_the_fresh_ones(support, formulation, modes,
                                                        constant_strain, axial):
    for length, omega in ((10.0, 6.0), (7.5, 0.0), (20.0, 11.0)):
        beam = sb.Beam(L=length, **sb.scenes.PAPER_MATERIAL)
        args = (support, formulation, modes, constant_strain, axial, beam.c_axial,
                beam.c_bending, omega)
        fresh = _slow_step_frequencies(*args)
        steps._frequencies.cache_clear()
        first = steps.scene_step_frequencies(*args)
        hits = steps._frequencies.cache_info().hits
        again = steps.scene_step_frequencies(*args)
        assert steps._frequencies.cache_info().hits == hits + 1
        assert first == again == fresh  # bit for bit: the same eigenproblems, once
        assert (first[0] == 0.0) == (axial == "condensed")


def test_the_frequency_key_tells_models_and_scenes_apart():
    beam = sb.Beam(L=10.0, **sb.scenes.PAPER_MATERIAL)
    base = ("cantilever", "proposed", (2, 3, 2, 3), True, "dynamic", beam.c_axial,
            beam.c_bending, 6.0, None)
    steps._frequencies.cache_clear()
    remembered = steps.scene_step_frequencies(*base)
    # Each field of the key changed alone (the support with its own modes) gives that scene's
    # own fresh answer, which differs from the remembered one: a key that missed the field
    # would hand back the remembered answer and fail here.  (The damping is heavy enough to
    # overdamp the highest mode: a lightly damped mode keeps |lambda| = omega.)
    for changes in ({1: "hdv"}, {2: (2, 2, 2, 2)}, {3: False, 0: "pinned", 2: (2, 3, 3, 3)},
                    {0: "pinned", 2: (2, 3, 3, 3)}, {5: beam.c_axial * 1.5},
                    {6: beam.c_bending * 2.0}, {7: 6.5},
                    {8: Body(0.0, 0.5, 0.0, 0.0, "chordwise")},
                    {8: Body(1.0, 0.0, 0.0, 0.0, "flapwise")},
                    {8: Body(0.0, 0.0, 0.0, 0.5, "chordwise")}):
        args = [changes.get(i, value) for i, value in enumerate(base)]
        fresh = _slow_step_frequencies(*args)
        assert fresh != remembered, changes
        assert steps.scene_step_frequencies(*args) == fresh, changes


def test_the_whole_call_benchmark_helpers_run_tiny():
    import _harness as harness
    import bench_whole_calls as bench

    scene = sb.paper_example(1, t_end=0.2)
    split = bench.overhead_split(scene, {}, repeats=2)
    assert set(split) == set(bench.SPLIT_PARTS) | {"whole", "outside", "rest"}
    assert all(np.isfinite(v) for v in split.values())
    assert split["whole"] >= split["outside"] > 0 and split["whole"] > split["kernel"] > 0
    bounds = bench.step_bounds(scene, {}, flops=1000, scalar_rate=1e9, repeats=1)
    assert bounds["vector_bound"] == pytest.approx(bounds["scalar_bound"] / bounds["lanes"])
    assert bounds["lanes"] in (2, 4, 8)
    # A generic model has no entry in the specialized loop's cache: nothing to count, no error.
    assert harness.step_flops(build_model("cantilever", "proposed", 2, 3, 2, 3)) is None


def test_flops_are_counted_by_lanes_and_fused_pairs():
    import _harness as harness

    listing = """
0000000000000000 <_ZN4loop>:
   0:\tvmulsd %xmm1,%xmm2,%xmm3
   4:\tvaddsd (%rax),%xmm3,%xmm3
   8:\tvfmadd231sd %xmm1,%xmm2,%xmm3
   c:\tvmulpd %ymm1,%ymm2,%ymm3
  10:\tvfnmadd213pd %xmm1,%xmm2,%xmm3
  14:\tvmovsd %xmm3,(%rax)
  18:\tvsqrtsd %xmm1,%xmm1,%xmm1

0000000000000100 <_ZN5other>:
 100:\tvmulsd %xmm1,%xmm2,%xmm3
"""
    flops, counts = harness.count_flops(listing, "loop")
    # 1 + 1 + 2 (FMA) + 4 (ymm) + 2 * 2 (fused, xmm) + 1; moves and the other function do not count
    assert flops == 13
    assert counts == {"vmulsd": 1, "vaddsd": 1, "vfmadd231sd": 1, "vmulpd": 1,
                      "vfnmadd213pd": 1, "vsqrtsd": 1}
    assert harness.count_flops(listing, "absent") is None


def test_the_chart_runs_without_jax_and_names_the_peer(monkeypatch, capsys):
    import speed_accuracy as chart

    monkeypatch.setitem(sys.modules, "jax", None)  # import jax now raises ImportError
    assert chart.diffrax_runs(1, None, [1e-3], batch=2) == []
    assert "diffrax" in capsys.readouterr().out


# --- the remembered plan of a call (sweepbeam/simulate.py: _plan) ----------------------------

def _fresh(scene, **options):
    """simulate with no plan remembered."""
    SIMULATE._plan.cache_clear()
    return sb.simulate(scene, **options)


def test_a_remembered_plan_runs_what_a_fresh_one_runs():
    scene = sb.paper_example(1, **SHORT)
    options = dict(formulation="proposed", axial="condensed", dt=0.02)
    first = _fresh(scene, **options)
    again = sb.simulate(scene, **options)
    assert SIMULATE._plan.cache_info().hits >= 1
    assert_same_dataset(again, first, skip_attrs=CLOCKS)


@pytest.mark.parametrize("change", [
    dict(scene=dict(L=9.0)), dict(scene=dict(omega_s=5.0)), dict(scene=dict(t_end=0.2)),
    dict(options=dict(dt=0.01)), dict(options=dict(output_every=3)),
    dict(options=dict(modes=(2, 2, 2, 2))), dict(options=dict(axial="dynamic", dt=None)),
    dict(options=dict(integrator="newmark", dt=0.005)), dict(options=dict(formulation="hdv")),
])
def test_a_plan_serves_only_its_own_scene_and_options(change):
    """Each part of the key changed alone: the warm call (after the base one) is the fresh run
    of the changed call, not the base plan's."""
    base_options = dict(formulation="proposed", axial="condensed", dt=0.02)
    scene_args = dict(L=10.0, omega_s=6.0, t_end=SHORT["t_end"])
    scene_args.update(change.get("scene", {}))
    scene = sb.Scene(sb.Beam(L=scene_args["L"], **sb.scenes.PAPER_MATERIAL), "cantilever",
                     sb.SpinUp(scene_args["omega_s"], 15.0), scene_args["t_end"])
    options = dict(base_options, **change.get("options", {}))
    _fresh(sb.paper_example(1, **SHORT), **base_options)
    warm = sb.simulate(scene, **options)
    assert_same_dataset(warm, _fresh(scene, **options), skip_attrs=CLOCKS)


def test_a_warm_call_hands_out_arrays_of_its_own():
    scene = sb.Scene(sb.Beam(L=10.0, **sb.scenes.PAPER_MATERIAL), "cantilever",
                     sb.SpinUp(6.0, 15.0), SHORT["t_end"], base=sb.BaseAcceleration(ax=1.0))
    first = sb.simulate(scene, formulation="linear")
    first.omega.values[:] = -1.0
    first.attrs["modes"][0] = 99
    first.attrs["base_acceleration"][0] = 99.0
    second = sb.simulate(scene, formulation="linear")
    assert second.omega.values[-1] > 0 and second.attrs["modes"][0] == 2
    assert second.attrs["base_acceleration"][0] == 1.0
    assert second.omega.values.flags.writeable and second.u2_probe.values.flags.writeable


def test_a_too_long_step_is_warned_about_on_every_call():
    scene = sb.paper_example(1, **SHORT)
    for _ in range(2):  # the second from the remembered plan
        with pytest.warns(RuntimeWarning, match="past RK4's stability limit") as record:
            sb.simulate(scene, formulation="proposed", dt=0.01)
        assert record[0].filename == __file__  # the caller's line, not sweepbeam's


@pytest.mark.parametrize("accepted, refused, message", [
    (dict(modes=(2, 3, 2, 3)), dict(modes=(2.0, 3, 2, 3)), "mu1 must be an integer"),
    (dict(modes=(1, 3, 1, 3)), dict(modes=(True, 3, 1, 3)), "mu1 must be an integer"),
    (dict(output_every=1), dict(output_every=True), "output_every"),
    (dict(max_steps=None), dict(max_steps=5), "max_steps"),
])
def test_a_refused_option_is_refused_after_an_equal_accepted_one(accepted, refused, message):
    """3.0 == 3 and True == 1 as keys: the checks run before the plan is looked up, so a value
    equal to an accepted one is still refused."""
    scene = sb.paper_example(1, **SHORT)
    sb.simulate(scene, formulation="linear", **accepted)
    with pytest.raises(ValueError, match=message):
        sb.simulate(scene, formulation="linear", **refused)


def test_a_long_run_plan_keeps_no_samples_and_gives_the_same_run(monkeypatch):
    scene = sb.paper_example(1, **SHORT)
    kept = _fresh(scene, formulation="linear")
    monkeypatch.setattr(SIMULATE, "_PLAN_SAMPLES", 1)  # every run counts as long
    SIMULATE._plan.cache_clear()
    long_runs = [sb.simulate(scene, formulation="linear") for _ in range(2)]
    plan = SIMULATE._plan(scene, "linear", sb.scenes.as_modes(None, "cantilever"), "rk4", None,
                          None, True, "dynamic", False, sb._validation.DEFAULT_MAX_STEPS)
    assert SIMULATE._plan.cache_info().currsize == 1  # the runs' own plan, looked up
    assert plan.kept_samples is None and plan.n_out > 1
    for ds in long_runs:
        assert_same_dataset(ds, kept, skip_attrs=CLOCKS)


def test_a_plans_kernel_inputs_are_typed_as_a_sweeps_are():
    """Numba types a read-only array apart: read-only inputs would compile every loop again
    beside the writable signature a sweep runs (and auto's check for a compiled loop finds)."""
    import numba

    scene = sb.paper_example(1, **SHORT)
    _fresh(scene, formulation="linear")
    plan = SIMULATE._plan(scene, "linear", sb.scenes.as_modes(None, "cantilever"), "rk4", None,
                          None, True, "dynamic", False, sb._validation.DEFAULT_MAX_STEPS)
    types = numba.typeof(plan.scene_inputs)
    assert all(t.mutable for t in types), types
    times, omega = plan.samples()
    assert not times.flags.writeable and omega.flags.writeable  # shared; the caller's own
