"""kernels/borrow.py: the same arrays without reference counts, inside compiled code only."""
import re

import numba
import numpy as np
import pytest

from sweepbeam import build_model, paper_example, simulate
from sweepbeam.kernels import batch
from sweepbeam.kernels.accelerate import JIT_OPTIONS
from sweepbeam.kernels.borrow import borrowed
from sweepbeam.kernels.exponential import PROPAGATORS
from sweepbeam.kernels.integrators import RK4_CONDENSED
from sweepbeam.kernels.workspace import make_workspace, workspace_buffer


@numba.njit
def _scale_through_borrowed(pair, factor):
    a, b = borrowed(pair)
    for i in range(a.shape[0]):
        a[i] *= factor
    total = 0.0
    for i in range(b.shape[0]):
        for j in range(b.shape[1]):
            total += b[i, j]
    return total


@numba.njit
def _model_sum(model):
    m = borrowed(model)
    return m.m11.sum() + m.h.sum() + m.m11.shape[0]


def test_borrowed_arrays_are_views_of_the_owners_data():
    a = np.arange(4.0)
    b = np.ones((2, 3))
    assert _scale_through_borrowed((a, b), 2.0) == 6.0
    np.testing.assert_array_equal(a, [0.0, 2.0, 4.0, 6.0])  # written through the borrowed view


def test_a_borrowed_model_reads_the_same_numbers():
    model = build_model("cantilever", "proposed", 2, 3, 2, 3)
    assert _model_sum(model) == model.m11.sum() + model.h.sum() + 2


def _array_count(value):
    if isinstance(value, np.ndarray):
        return 1
    if isinstance(value, tuple):
        return sum(_array_count(v) for v in value)
    return 0


@pytest.mark.compile_heavy
def test_the_batch_loop_hands_its_step_no_reference_counts(monkeypatch):
    """The compiled loop itself: every array that the generic condensed RK4 loop passes to its
    state derivative (a called function, kernels/integrators.py, at a scene's start and in the
    step): the model, the workspace's views of the borrowed buffer and the state, has a null
    meminfo and parent, so the derivative's reference counting on them is a test and a return,
    not an atomic.

    Read from the LLVM IR of a fresh, uncached compilation of the driver (Numba does not keep
    the IR of code loaded from its disk cache).  Checked to fail: with ``borrowed`` made a
    ref-counted identity, the loop passes the owners' meminfo pointers and none is null.  The
    loops of specialized models inline the derivative in the step, and there Numba's pruner already keeps the
    reference counts out of the loop (seen in their IR on a (1, 2, 1, 2) model, with and
    without borrowing), so this is the loop where borrowing is what keeps them out.
    """
    fresh = numba.njit(**{**JIT_OPTIONS, "cache": False})(batch._rk4_condensed_scenes.py_func)
    monkeypatch.setitem(batch._DRIVERS, (RK4_CONDENSED, False), fresh)
    ds = simulate(paper_example(1, t_end=0.1), "proposed", axial="condensed", dt=0.02)
    assert ds.attrs["status"] == "ok" and len(fresh.signatures) == 1
    ir = fresh.inspect_llvm(fresh.signatures[0])
    model = build_model("cantilever", "proposed", 2, 3, 2, 3, axial="condensed")
    owned = (model, make_workspace(model), np.empty(10))
    # The loop's own function (not its CPython wrapper): its calls of the derivative, one at a
    # scene's start (condensed_settle) and one in the step's loop over its stages.
    loop = re.search(r"^define [^\n]*@_ZN9sweepbeam7kernels5batch21_rk4_condensed_scenes.*?^\}",
                     ir, flags=re.S | re.M).group(0)
    calls = re.findall(r"@_ZN9sweepbeam7kernels6motion26condensed_state_derivative[\w.$]*"
                       r"\(([^\n]*)\)", loop)
    assert len(calls) == 2
    # An array travels as (meminfo, parent, nitems, itemsize, data, shape, strides): two null
    # pointers per array when borrowed: the owned ones and the derivative's output, a field of
    # the workspace.  The call's other pointers (return slot, exception info, data) are never
    # null.
    for call in calls:
        assert call.count("ptr null") == 2 * (_array_count(owned) + 1)


def test_the_workspace_fields_tile_one_buffer():
    """The batch loop borrows one buffer and views it as the Workspace: every field has the
    length its kernel writes (listed here from the kernels), no two overlap, and together they
    cover the buffer that workspace_buffer allocates, no more and no less."""
    model = build_model("pinned", "proposed", 2, 3, 3, 3, axial="condensed")
    n1, n2, nu = model.m11.shape[0], model.m22.shape[0], model.g.shape[0]
    n = n1 + n2
    ws = make_workspace(model)
    # spin: the spin-up memo (3), the rates (6) and base loads (6) of a step (kernels/drive.py)
    # propagator: the exponential integrator's matrices on the lateral block (kernels/exponential.py)
    lengths = dict(e=nu, hq=nu * n2, f2=n2, r2=n2, first_pass_acc=n2, spin=15, jac=n * n,
                   acc=n, qn=n, vn=n, an=n, res=n, propagator=PROPAGATORS * (2 * n2) ** 2,
                   propagated=2 * n2)
    lengths.update({name: n1 for name in ("f1", "r1", "compliance", "axial_p", "axial_rate",
                                          "axial_correction", "foreshortening_inertia",
                                          "inertia_p", "inertia_q1")})
    lengths.update({name: 2 * n for name in ("stage1", "stage2", "stage3", "stage4",
                                             "stage_state", "rates")})
    assert sorted(lengths) == sorted(ws._fields)
    assert {name: getattr(ws, name).size for name in ws._fields} == lengths
    spans = sorted((a.__array_interface__["data"][0], a.nbytes) for a in ws)
    for (start, size), (following, _) in zip(spans, spans[1:]):
        assert start + size == following
    assert spans[-1][0] + spans[-1][1] - spans[0][0] == workspace_buffer(model).nbytes
    assert np.isnan(ws.spin[0])  # the spin memo starts unset (kernels/spin.py)
