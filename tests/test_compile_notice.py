"""The line a simulate call prints before it compiles a step loop (sweepbeam/_compile_notice.py):
printed when the loop is compiled neither in the process nor on disk, once, and not at all when
it is.  Nothing is compiled here: the cache lookup is replaced."""
import numba
import pytest

from sweepbeam import _compile_notice as notice
from sweepbeam.formulations import build_model
from sweepbeam.kernels.batch import RK4


@pytest.fixture
def model():
    return build_model("cantilever", "proposed", 2, 2, 2, 2, axial="condensed")


def test_a_loop_not_compiled_is_announced_once(monkeypatch, capsys, model):
    monkeypatch.setattr(notice, "_KNOWN", set())
    monkeypatch.setattr(notice, "cached_signatures", lambda loop: [])
    notice.announce_compilation(model, RK4)
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "compiling the RK4 loop (condensed axial modes, generic mode counts)" in err
    assert "about 15 s" in err
    notice.announce_compilation(model, RK4)
    assert capsys.readouterr().err == ""


def test_a_compiled_loop_is_not_announced(monkeypatch, capsys, model):
    # The signature as the loop's index holds it: the borrowed tuple, the model's type first.
    owned = numba.types.Tuple([numba.typeof(model)])
    monkeypatch.setattr(notice, "_KNOWN", set())
    monkeypatch.setattr(notice, "cached_signatures", lambda loop: [(owned,)])
    notice.announce_compilation(model, RK4)
    assert capsys.readouterr().err == ""
