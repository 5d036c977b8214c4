"""The seed paper's two examples (docs/model.md, "The paper's two examples"; issue #2, items 5-7)."""
import numpy as np
import pytest


def peak(ds):
    """The probe's most negative lateral deflection (m)."""
    return float(ds.u2_probe.min())


# Example 1: cantilever, L = 10 m, modes (2, 3, 2, 3).

def test_example1_proposed_and_hdv_agree(paper_run):
    proposed, hdv = paper_run(1, "proposed"), paper_run(1, "hdv")
    assert proposed.attrs["status"] == hdv.attrs["status"] == "ok"
    # Both carry the free-end centrifugal stiffening; they differ only by the HDV's
    # linearisation of the stretch, O((u2/L)^2) ~ 0.3 % here: 1 % is the bound.
    assert peak(hdv) == pytest.approx(peak(proposed), rel=0.01)


def test_example1_naive_locks_and_more_modes_do_not_cure_it(paper_run):
    proposed = peak(paper_run(1, "proposed"))
    assert peak(paper_run(1, "naive")) > 0.6 * proposed  # less deflection: too stiff
    # Membrane locking is a convergence failure: every axial slope vanishes at the free end
    # while (u2,x)^2 / 2 does not, so the spurious membrane strain decays only like
    # mu1^-1/2.  At (8, 5, 8, 5) the naive peak is still 45 % short (measured).
    many = peak(paper_run(1, "naive", modes=(8, 5, 8, 5), integrator="newmark"))
    converged = peak(paper_run(1, "proposed", modes=(8, 5, 8, 5), integrator="newmark"))
    assert abs(many) < 0.75 * abs(converged)


def test_example1_linear_model_diverges(paper_run):
    ds = paper_run(1, "linear")
    assert ds.attrs["status"] == "diverged"
    # Above omega_1 = 3.80 rad/s, K22 - omega^2 m22 is indefinite: it leaves the bound of 10 L
    # before the end, and the rest of its history is NaN.
    assert ds.attrs["t_diverged"] < ds.attrs["t_end"]
    assert np.isnan(ds.u2_probe.values[-1])
    assert ds.omega.sel(time=ds.attrs["t_diverged"], method="nearest") > 3.80


# Example 2: pinned-pinned (held axially), L = 20 m, modes (2, 3, 3, 3).

def test_example2_proposed_and_naive_agree(paper_run):
    proposed, naive = paper_run(2, "proposed"), paper_run(2, "naive")
    assert proposed.attrs["status"] == naive.attrs["status"] == "ok"
    # With held ends the slopes' span plus the constant represents the membrane strain well:
    # the naive method only adds the small residual of (u2,x)^2 / 2 outside it (1.8 % measured).
    assert peak(naive) == pytest.approx(peak(proposed), rel=0.03)


def test_example2_hdv_misses_the_membrane_tension(paper_run):
    # HDV assumes the free-end tension rho omega^2 (L^2 - x^2) / 2; the held beam is compressed
    # in its outer part, buckles, and is held by a membrane tension HDV cannot carry.
    assert abs(peak(paper_run(2, "hdv")) - peak(paper_run(2, "proposed"))) > 0.5 * abs(peak(paper_run(2, "proposed")))


def test_example2_linear_model_diverges(paper_run):
    assert paper_run(2, "linear").attrs["status"] == "diverged"


def test_example2_without_constant_strain_loses_the_membrane_tension(paper_run):
    """Ablation: psi1 without the constant cannot represent a uniform tension (zero-mean slopes)."""
    ablated = paper_run(2, "proposed", constant_strain=False)
    reference = peak(paper_run(2, "proposed"))
    assert (ablated.attrs["status"] == "diverged"
            or abs(peak(ablated) - reference) > 0.5 * abs(reference))


# Convergence of the proposed method with modes (README table: sweeps/paper_figures.py).

@pytest.mark.parametrize("example,sequence", [
    (1, [(2, 3, 2, 3), (3, 4, 3, 4), (4, 5, 4, 5), (6, 7, 6, 7)]),
    (2, [(2, 3, 3, 3), (3, 4, 4, 4), (4, 5, 5, 5), (6, 7, 7, 7)]),
])
def test_proposed_peak_converges_with_modes(paper_run, example, sequence):
    peaks = np.array([peak(paper_run(example, "proposed", modes=m, integrator="newmark"))
                      for m in sequence])
    changes = np.abs(np.diff(peaks)) / abs(peaks[-1])
    # Measured: the paper's counts are within 0.25 % (example 1) and 0.2 % (example 2) of the
    # richest model, and every refinement changes the peak by less than 0.2 %.
    assert abs(peaks[0] - peaks[-1]) < 0.005 * abs(peaks[-1])
    assert np.all(changes < 0.002), changes
