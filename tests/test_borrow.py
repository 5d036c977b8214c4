"""kernels/borrow.py: the same arrays without reference counts, inside compiled code only."""
import numba
import numpy as np

from sweepbeam import build_model
from sweepbeam.kernels.borrow import borrowed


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
