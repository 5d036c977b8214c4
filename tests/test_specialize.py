"""Kernels compiled for a model's mode counts (build_model(..., specialize=True)).

The counts enter the model's Numba type (kernels/model.py), so every loop has a constant trip
count and the compiler unrolls it; the arithmetic and its order are unchanged, so the results
must be the same to the last bit.  Each (mode set, scheme) compiles once: the cases here are
the two that the speed chart runs, on both supports' default modes.
"""
import numpy as np
import numba
import pytest

from sweepbeam import build_model, paper_example, simulate
from sweepbeam.kernels.model import mode_counts

CASES = [
    (1, dict(axial="condensed", dt=0.02)),           # the fastest option of the speed chart
    # Compiled for this test alone (the first case's loop is shared with test_cli, test_sweep).
    pytest.param(2, dict(integrator="newmark", dt=0.01), marks=pytest.mark.compile_heavy),
]


@pytest.mark.parametrize("example, options", CASES)
def test_specialized_kernels_give_the_same_bits(example, options):
    scene = paper_example(example, t_end=6.0)
    generic = simulate(scene, "proposed", **options)
    special = simulate(scene, "proposed", specialize=True, **options)
    assert special.attrs["specialize"] == 1 and generic.attrs["specialize"] == 0
    assert special.attrs["status"] == generic.attrs["status"] == "ok"
    np.testing.assert_array_equal(special.u2_probe, generic.u2_probe)
    np.testing.assert_array_equal(special.u1_probe, generic.u1_probe)


def test_mode_counts_are_in_the_type_only_when_specialized():
    generic = build_model("pinned", "proposed", 2, 3, 3, 3)
    special = build_model("pinned", "proposed", 2, 3, 3, 3, specialize=True)
    linear = build_model("cantilever", "linear", 2, 3, 2, 3, specialize=True)
    assert generic.counts == () and numba.typeof(generic) != numba.typeof(special)
    counts = numba.njit(lambda model: mode_counts(model))
    assert counts(generic) == counts(special) == mode_counts(generic) == (2, 3, 3)
    assert counts(linear) == (2, 3, 0)  # no strain basis: an empty count
    for name in special._fields[:-1]:
        assert getattr(special, name) is getattr(generic, name)  # the same arrays, shared


def test_specialize_must_be_a_bool():
    with pytest.raises(ValueError, match="specialize"):
        simulate(paper_example(1, t_end=1.0), "proposed", specialize="yes")
