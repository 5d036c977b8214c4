"""The public API is annotated: every parameter and the return of the functions sweepbeam
exports (and of the plot functions and the scenes' methods), and each annotation resolves to a
real type (a name imported only for type checkers, or misspelt, would not)."""
import collections.abc
import inspect
import os
import sys
import typing

import distributed
import numpy as np
import numpy.typing
import pytest
import xarray
from matplotlib.axes import Axes

import sweepbeam as sb
import sweepbeam.maps
import sweepbeam.plots
from sweepbeam.body import Body
from sweepbeam.classify import SweepScenes

CAMPBELL = sys.modules["sweepbeam.campbell"]  # the package's name campbell is the function
FUNCTIONS = [getattr(sb, name) for name in sb.__all__
             if inspect.isfunction(getattr(sb, name))] + [
    sweepbeam.plots.new_figure, sweepbeam.plots.plot_histories, sweepbeam.maps.plot_maps,
    sweepbeam.maps.plot_line, sweepbeam.maps.draw_boundary, sweepbeam.maps.map_view,
    CAMPBELL.plot_campbell, sb.SweepFailed.__init__, sb.TabulatedSpin.from_csv,
    sb.Modes.check_for, sb.Modes.as_tuple]
# The names the modules import under TYPE_CHECKING only.
TYPE_CHECKING_NAMES = dict(
    Sequence=collections.abc.Sequence, Mapping=collections.abc.Mapping,
    Iterable=collections.abc.Iterable, os=os, np=np, xarray=xarray, distributed=distributed,
    ArrayLike=numpy.typing.ArrayLike, Axes=Axes, Body=Body, Modes=sb.Modes,
    SweepScenes=SweepScenes)


def test_the_functions_are_found():
    # A list that lost its entries would pass anything: the exports at the time of writing.
    names = {f.__qualname__ for f in FUNCTIONS}
    assert {"simulate", "sweep", "classify", "campbell", "trace_boundaries", "plot_maps",
            "paper_example"} <= names


@pytest.mark.parametrize("function", FUNCTIONS, ids=lambda f: f.__qualname__)
def test_every_parameter_and_the_return_is_annotated_and_resolves(function):
    signature = inspect.signature(function)
    bare = [name for name, p in signature.parameters.items()
            if p.annotation is inspect.Parameter.empty and name not in ("self", "cls")]
    assert not bare, f"{function.__qualname__}: parameters without annotations: {bare}"
    assert signature.return_annotation is not inspect.Signature.empty, function.__qualname__
    namespace = {**vars(sys.modules[function.__module__]), **TYPE_CHECKING_NAMES}
    hints = typing.get_type_hints(function, globalns=namespace)
    assert "return" in hints
