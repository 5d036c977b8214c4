"""Scenes in SIMD lanes (kernels/lanes.py) against the one-scene loop of kernels/batch.py.

The lane loop is a second form of the condensed equations (kernels/lanes.py says why); these
tests keep the two forms equal to the last bit: histories, summaries, statuses and steps, for
batch sizes that leave lanes idle, fill them exactly and refill them, scenes with different
steps, lengths and spins, a scene that diverges among healthy ones, two lane widths and the
default dispatch.  No tolerance: each lane runs the one-scene loop's IEEE operations in its order,
so anything but equality is a defect of one form.
"""
import re

import numba
import numpy as np
import pytest
import xarray as xr

import sweepbeam as sb
from sweepbeam.engine._batch import kernel_inputs
from sweepbeam.formulations import build_model
from sweepbeam.kernels import batch, lanes, simd
from sweepbeam.kernels.accelerate import JIT_OPTIONS
from sweepbeam.kernels.batch import N_SUMMARY, RK4, STATUS_DIVERGED, STATUS_OK, integrate_batch

W = 4
MATERIAL = dict(rho=2700.0, E=7.0e10, A=4.0e-4, I=2.0e-7)
# A spin-up, a constant spin, a slew, a ripple, and a spin-up far beyond the first critical
# speed that diverges within a few steps (index 3: lane 3 of the first fill at W = 4, so its
# lane is refilled while the others run on).
SPINS = [sb.SpinUp(6.0, 0.5), sb.ConstantSpin(3.0), sb.Slew(4.0, 0.3, 0.2), sb.SpinUp(60.0, 0.2),
         sb.Ripple(5.0, 0.1, 3.0)]
N_SCENES = 2 * W + 3
N_OUT = 11  # samples every 0.1 s over t_end = 1 s


# A translating base for the constant spins (scenes 1 and 6): the lanes where the base loads are
# nonzero and those where they are zero share a step.
BASE = sb.BaseAcceleration(ax=0.5, ay=-0.3, frequency=4.0)


def _scenes():
    scenes = [sb.Scene(sb.Beam(L=8.0 + 0.5 * i, **MATERIAL), "cantilever", SPINS[i % len(SPINS)],
                       1.0, base=BASE if i % len(SPINS) == 1 else None)
              for i in range(N_SCENES)]
    inputs = kernel_inputs(scenes)
    dt = np.full(N_SCENES, 0.02)
    dt[1::3] = 0.01
    dt[2::4] = 0.025
    inputs["dt"] = dt
    inputs["stride"] = np.round(0.1 / dt).astype(np.int64)
    return inputs


@pytest.fixture(scope="module")
def model():
    return build_model("cantilever", "proposed", 2, 2, 2, 2, True, axial="condensed",
                       specialize=True)


@pytest.fixture(scope="module")
def inputs():
    return _scenes()


def _run(model, inputs, n, lanes_arg, record=True):
    n_hist = N_OUT if record else 0
    out = [np.empty((n, n_hist)), np.empty((n, n_hist)), np.empty((n, N_SUMMARY)),
           np.empty(n, np.int8), np.empty(n, np.int64), np.empty(n)]
    integrate_batch(model, RK4, inputs["c_axial"][:n], inputs["c_bending"][:n],
                    inputs["drive"][:n], inputs["table"], inputs["dt"][:n],
                    inputs["stride"][:n], inputs["L"][:n], np.zeros((n, 8)), N_OUT, *out,
                    lanes=lanes_arg)
    return out


def _assert_same(one, lane, n, names=("u2", "u1", "summary", "status", "steps")):
    """The named outputs equal (the wall times, the last output, are not compared)."""
    for a, b, name in zip(one, lane, names):
        np.testing.assert_array_equal(a[:n], b, err_msg=name, strict=True)


@pytest.fixture(scope="module")
def one_scene(model, inputs):
    """The one-scene loop's results for the whole batch (its scenes are independent, so a
    batch's first n scenes are these results' first n rows)."""
    return _run(model, inputs, N_SCENES, 0)


@pytest.fixture(scope="module")
def uncached_lanes():
    """The lane loop compiled without the disk cache, so that its machine code can be read
    (Numba does not disassemble cached code); the W = 4 tests run through it, so the
    compilation the assembly check needs is also the one they test."""
    options = {**JIT_OPTIONS, "cache": False}
    fresh = numba.njit(**options)(lanes.rk4_condensed_lanes.py_func)
    saved = batch.rk4_condensed_lanes
    batch.rk4_condensed_lanes = fresh
    yield fresh
    batch.rk4_condensed_lanes = saved


def test_the_fixture_scenes_diverge_only_where_meant(one_scene):
    """The batch holds what the comparisons need: one diverged scene per fast spin-up, the rest
    ok, and three different step counts."""
    status, steps = one_scene[3], one_scene[4]
    assert np.abs(one_scene[0][[1, 6]]).max() > 1e-6  # the moving base deflects the beam
    diverged = [i for i in range(N_SCENES) if i % len(SPINS) == 3]
    assert [i for i in range(N_SCENES) if status[i] == STATUS_DIVERGED] == diverged
    assert (status[[i for i in range(N_SCENES) if i not in diverged]] == STATUS_OK).all()
    assert steps[diverged].max() < 10
    assert len(set(steps[status == STATUS_OK])) == 3


@pytest.mark.compile_heavy
@pytest.mark.parametrize("n", [1, W - 1, W, W + 1, N_SCENES])
def test_lanes_equal_the_one_scene_loop_bit_for_bit(model, inputs, one_scene, uncached_lanes, n):
    """Idle lanes (1, W - 1), a full fill (W), a refill (W + 1) and several refills with a
    diverged scene in lane 3 (2W + 3); with and without histories."""
    _assert_same(one_scene, _run(model, inputs, n, W), n)
    summary_only = _run(model, inputs, n, W, record=False)
    _assert_same(one_scene[2:], summary_only[2:], n, ("summary", "status", "steps"))


@pytest.mark.compile_heavy
def test_the_default_dispatch_uses_lanes_and_keeps_the_bits(model, inputs, one_scene,
                                                             uncached_lanes, monkeypatch):
    """integrate_batch's default runs a batch of >= LANES scenes of this model in lanes, and
    its results are the one-scene loop's (a smaller batch keeps the one-scene loop)."""
    monkeypatch.setattr(batch, "LANES", W)
    calls = []
    monkeypatch.setattr(batch, "rk4_condensed_lanes",
                        lambda *args: calls.append(len(args[4])) or uncached_lanes(*args))
    _assert_same(one_scene, _run(model, inputs, N_SCENES, None), N_SCENES)
    assert calls == [W]
    _assert_same(one_scene, _run(model, inputs, W - 1, None), W - 1)
    assert calls == [W]


@pytest.mark.compile_heavy
def test_lane_loop_holds_packed_avx2_arithmetic(model, inputs, uncached_lanes):
    """The compiled 4-lane loop multiplies and adds in packed instructions on ymm registers: a
    change that silently de-vectorizes it (to scalar vmulsd/vaddsd) fails here.  Only on a CPU
    with AVX2, which LLVM targets as the host."""
    if "avx2" not in _cpu_flags().split():
        pytest.skip("no AVX2 on this CPU")
    _run(model, inputs, W, W)
    signature = next(s for s in uncached_lanes.signatures if s[4].count == W)
    asm = uncached_lanes.inspect_asm(signature)
    packed = len(re.findall(r"\bv(?:mul|add)pd\s+[^\n]*%ymm", asm))
    # The library also holds the scalar code of each scene's start (condensed_settle) and of the
    # bookkeeping between steps, so the scalar count is no measure; a de-vectorized step would
    # leave no packed ymm arithmetic at all; the 4-lane loop at these modes holds some 380
    # (the four stages share one derivative in a loop, as in kernels/integrators.rk4_step).
    assert packed > 200, packed


def _cpu_flags():
    try:
        with open("/proc/cpuinfo") as f:
            return next(line for line in f if line.startswith("flags"))
    except (OSError, StopIteration):
        return ""


@pytest.mark.compile_heavy
def test_two_lanes_equal_the_one_scene_loop(model, inputs, one_scene):
    """Another width, W = 2 (the cached loop, not the uncached twin), with refills.  (W = 8,
    two ymm registers a lane vector here, passed the same test; its 40 s of compilation from
    a cold cache are left out of the suite's 10 minutes.)"""
    _assert_same(one_scene, _run(model, inputs, N_SCENES, 2), N_SCENES)
    _assert_same(one_scene, _run(model, inputs, 1, 2), 1)


def test_lanes_are_not_used_where_they_do_not_apply(inputs, monkeypatch):
    """A generic (not specialized) condensed model keeps the one-scene loop even when lanes are
    asked for: the lane form exists only for the specialized condensed RK4 scheme."""
    monkeypatch.setattr(batch, "rk4_condensed_lanes", lambda *args: pytest.fail("lanes used"))
    generic = build_model("cantilever", "proposed", 2, 2, 2, 2, True, axial="condensed")
    out = _run(generic, inputs, 2, W)
    assert (out[3] == STATUS_OK).all()


@pytest.mark.parametrize("bad", [-1, 17, 2.5, "4"])
def test_a_bad_lane_count_is_a_clear_error(model, inputs, bad):
    with pytest.raises(ValueError, match="lanes must be"):
        _run(model, inputs, 1, bad)


@numba.njit
def _lane_ops(a, b, out, width):
    x = simd.load(a, 0, width)
    y = simd.load(b, 0, width)
    simd.store(out, 0, simd.add(x, y))
    simd.store(out, 1, simd.sub(x, y))
    simd.store(out, 2, simd.mul(x, y))
    simd.store(out, 3, simd.div(x, y))
    simd.store(out, 4, simd.neg(x))
    simd.store(out, 5, simd.sqrt(x))
    simd.store(out, 6, simd.where_nonzero(y, x, y))
    simd.store(out, 7, simd.mul(2.5, x))
    simd.store(out, 8, simd.sub(x, 1.5))
    simd.store(out, 9, simd.splat(3.0, width))


def test_lane_operations_are_the_scalar_ieee_operations():
    """Each lane operation gives, lane by lane, the bits of the scalar operation, signed zeros,
    infinities, NaN and subnormals included (the lane form's equality rests on it)."""
    special = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, -1e308, 1.0 / 3.0])
    rng = np.random.default_rng(0)
    a = np.concatenate([np.repeat(special, special.size), rng.normal(size=64)])
    b = np.concatenate([np.tile(special, special.size), rng.normal(size=64)])
    out = np.empty((10, a.size))
    with np.errstate(all="ignore"):
        for start in range(0, a.size, 4):
            block = np.empty((10, 4))
            _lane_ops(a[None, start:start + 4].copy(), b[None, start:start + 4].copy(), block,
                      (0,) * 4)
            out[:, start:start + 4] = block
        expected = [a + b, a - b, a * b, a / b, -a, np.sqrt(a), np.where(b != 0.0, a, b),
                    2.5 * a, a - 1.5, np.full(a.size, 3.0)]
    for row, want in zip(out, expected):
        np.testing.assert_array_equal(row.view(np.int64)[~np.isnan(want)],
                                      want.view(np.int64)[~np.isnan(want)])
        assert np.isnan(row[np.isnan(want)]).all()


@pytest.mark.compile_heavy
def test_a_sweep_in_lanes_is_the_sweep_in_one_scene_loops(uncached_lanes, monkeypatch):
    """Through the whole engine (plan, batches, dataset): a specialized condensed sweep whose
    batch fills the lanes gives the dataset of the one-scene loops, to the bit."""
    config = dict(support="cantilever", formulations=["proposed"], t_end=1.0, modes=[2, 2, 2, 2],
                  axial="condensed", specialize=True, dt=0.02,
                  grid=dict(omega_s=[2.0, 6.0, 30.0], T_s=[0.0, 0.5], L=[8.0, 10.0]))
    calls = []
    monkeypatch.setattr(batch, "rk4_condensed_lanes",
                        lambda *args: calls.append(1) or uncached_lanes(*args))
    monkeypatch.setattr(batch, "LANES", W)
    in_lanes = sb.sweep(config, workers=1, progress=False)
    assert calls
    monkeypatch.setattr(batch, "LANES", 0)
    one_by_one = sb.sweep(config, workers=1, progress=False)
    xr.testing.assert_identical(_comparable(in_lanes), _comparable(one_by_one))
    assert (in_lanes.status != 0).any() and (in_lanes.status == 0).any()


def _comparable(ds):
    """Everything but what a run measures (kernel_time) and when it ran (created, history)."""
    ds = ds.drop_vars("kernel_time")
    ds.attrs = {k: v for k, v in ds.attrs.items() if k not in ("created", "history")}
    return ds


@pytest.mark.compile_heavy
def test_the_dynamic_scheme_in_lanes_equals_its_one_scene_loop():
    """The model with axial inertia (dynamic RK4 at steps of 0.1-0.2 ms: 0.5 ms diverged on the
    shortest beams, whose axial modes are the stiffest) through the lanes' other derivative: the same scenes, refills and the
    diverging scene, bit for bit; W = 4 and a batch that leaves lanes idle."""
    dynamic = build_model("cantilever", "proposed", 2, 2, 2, 2, True, specialize=True)
    inputs = _scenes()
    inputs["dt"] = np.where(inputs["dt"] == 0.02, 2e-4, np.where(inputs["dt"] == 0.01, 1e-4,
                                                                   1.6e-4))
    inputs["stride"] = np.round(0.1 / inputs["dt"]).astype(np.int64)
    one = _run(dynamic, inputs, N_SCENES, 0)
    # The fast spin-ups diverge, and here so does the 6 rad/s spin-up in 0.5 s (which the
    # condensed model survives; not examined further): refills after both kinds of end.
    assert set(np.flatnonzero(one[3] == STATUS_DIVERGED)) == {0, 3, 5, 8, 10}
    assert (one[3] == STATUS_OK).sum() == N_SCENES - 5
    _assert_same(one, _run(dynamic, inputs, N_SCENES, W), N_SCENES)
    _assert_same(one, _run(dynamic, inputs, W - 1, W), W - 1)


@pytest.mark.parametrize("width", [0, 4])
def test_a_sweep_runs_its_batches_at_the_lane_count_of_the_moment(monkeypatch, width):
    """A sweep reads batch.LANES when a batch runs, so that setting it (sweeps/bench_lanes.py:
    lanes against none) reaches the sweep (a generic model here: nothing to compile)."""
    from sweepbeam import modal

    seen = []
    real = modal.integrate_batch
    monkeypatch.setattr(modal, "integrate_batch",
                        lambda *args, lanes=None, **options: seen.append(lanes)
                        or real(*args, lanes=lanes, **options))
    monkeypatch.setattr(batch, "LANES", width)
    sb.sweep(dict(support="cantilever", formulations=["linear"], t_end=0.2,
                  grid=dict(omega_s=[1.0, 2.0])), workers=1, scheduler="threads", progress=False)
    assert seen and set(seen) == {width}
