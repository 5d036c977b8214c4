"""The exact beam in motion: a conserved Jacobi integral, convergence in step and elements, and
agreement with the proposed method where the deflection is small enough for von Karman's strain.
"""
import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam import exact
from sweepbeam.drive import EMPTY_TABLE, spin_up_rows
from sweepbeam.kernels.exact_beam import strain_energy
from sweepbeam.kernels.exact_integrator import advance, alpha_parameters, begin, make_work
from sweepbeam.modes import clamped_free_modes
from sweepbeam.scenes import PAPER_MATERIAL

BEAM = sb.Beam(L=10.0, **PAPER_MATERIAL)


def jacobi_integral_spread(dt, elements=8, omega=6.0, t_s=3.0, t_end=8.0):
    """Spread (max - min) of T2 - T0 + V over the constant-spin part of a spin-up, and the size
    of T2 + V there: the whole state is followed step by step (kernels' advance)."""
    mesh = exact.build_mesh("cantilever", elements)
    mass = exact.dense_mass(mesh)
    ws = make_work(mesh.q_rest.size)
    ws.q[:] = mesh.q_rest
    ws.v[:] = 0.0
    assert begin(mesh, ws, 0.0, 0.0, BEAM.c_axial, BEAM.c_bending)
    alpha = alpha_parameters(exact.RHO_INF)
    drive = spin_up_rows(omega, t_s)
    jacobi, elastic = [], []
    for k in range(int(round(t_end / dt)) + 1):
        t = k * dt
        if t >= t_s:
            v = strain_energy(ws.q, elements, mesh.dn, mesh.d2n, mesh.wa, mesh.wb, BEAM.c_axial,
                              BEAM.c_bending)
            t2 = 0.5 * ws.v @ mass @ ws.v
            jacobi.append(t2 - 0.5 * omega**2 * ws.q @ mass @ ws.q + v)
            elastic.append(t2 + v)
        assert advance(mesh, ws, t, dt, drive, EMPTY_TABLE, BEAM.c_axial, BEAM.c_bending, alpha,
                       exact.NEWTON_TOL, exact.NEWTON_MAX_ITER) > 0
    return np.ptp(jacobi), np.max(elastic)


def test_jacobi_integral_is_conserved_at_constant_spin():
    """At constant spin the rotating-frame energy T2 - T0 + V is a first integral; the
    generalized-alpha step keeps it to O(dt^2) (its damping acts on unresolved modes, which a
    smooth spin-up hardly excites)."""
    coarse, scale = jacobi_integral_spread(4e-3)
    fine, _ = jacobi_integral_spread(2e-3)
    # Measured 1.0e-5 of the elastic energy at dt = 4 ms, 2.5e-6 at 2 ms: second order (ratio
    # 4.0).  3e-5 is the bound a drift of the rigid-body part (-Omega^2 q M q / 2, 400 times the
    # elastic energy) or a wrong Coriolis term would break at once; 3.5 asks for second order.
    assert coarse / scale < 3e-5
    assert coarse / fine > 3.5


def tip_history(elements, dt, t_end=8.0):
    scene = sb.paper_example(1, t_end=t_end)
    return sb.simulate(scene, "exact", elements=elements, dt=dt, output_interval=0.04)


def test_second_order_in_the_step():
    # Differences of successive halvings (Richardson): a second-order rule quarters them.
    runs = [tip_history(8, dt).u2_probe.values for dt in (8e-3, 4e-3, 2e-3)]
    first, second = np.abs(runs[0] - runs[1]).max(), np.abs(runs[1] - runs[2]).max()
    # Measured ratio ~4; 3.2 separates second order from first (2) with room for the higher
    # terms at the coarsest step.
    assert first / second > 3.2, (first, second)


def test_fast_convergence_in_elements():
    reference = tip_history(64, 4e-3).u2_probe.values
    errors = [np.abs(tip_history(n, 4e-3).u2_probe.values - reference).max() for n in (4, 8, 16)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # Hermite cubics: order >= 4 in the displacements once the membrane constraint is resolved
    # (measured 5.1 and 5.0 here, at the paper's slenderness); 3.5 rejects third order or locking.
    assert np.all(orders > 3.5), (errors, orders)


def peak(ds):
    return float(np.nanmax(np.abs(ds.u2_probe.values)))


def test_agrees_with_proposed_on_the_cantilever_example(paper_run):
    """Example 1 swings its tip by 0.57 m on 10 m: the von Karman strain's error is of order
    (u/L)^2 ~ 3e-3; the proposed method with the paper's modes measures 0.6 % off in the peak and
    0.8 % of it over the history.  1 % is that error with a margin; the linear model, which
    misses the centrifugal stiffening, diverges on this scene."""
    ref = paper_run(1, "exact")
    proposed = paper_run(1, "proposed")
    assert proposed.time.size == ref.time.size
    assert abs(peak(proposed) - peak(ref)) < 0.01 * peak(ref)
    assert np.max(np.abs(proposed.u2_probe.values - ref.u2_probe.values)) < 0.01 * peak(ref)


def test_peak_rotation_of_the_tip_is_the_first_modes(paper_run):
    """A spin-up bends the cantilever mostly in its first mode, whose tip turns by
    phi_1'(L) / phi_1(L) = 1.3765 / L per unit of tip deflection; the peak rotation the kernel
    records from the tip's slope r' must match that to the share of the other modes and of the
    quasi-static shape (measured 2.1 % low); 5 % fails for slope weights off by the element
    length or an angle taken from the wrong components."""
    ref = paper_run(1, "exact")
    phi = clamped_free_modes(np.array([1.0]), 1)[0, 0]
    slope = clamped_free_modes(np.array([1.0]), 1, 1)[0, 0]
    expected = slope / phi * peak(ref) / ref.L
    assert ref.peak_rotation == pytest.approx(expected, rel=0.05)


def test_agrees_with_proposed_on_the_pinned_example():
    """Example 2 buckles and settles in a post-buckled state held by membrane tension.  Its
    deflection is 0.7 % of L, so the two models share their physics up to ~1e-4; the proposed
    method converged in modes measures 0.08 % off in the settled mean (1.4 % with the paper's
    three bending modes) and 0.1 % in the peak.  0.3 % and 0.5 % leave margins; the HDV model,
    which cannot carry the tension, misses by far more."""
    scene = sb.paper_example(2)
    ref = sb.simulate(scene, "exact")
    proposed = sb.simulate(scene, "proposed", modes=(6, 8, 7, 8))
    assert abs(peak(proposed) - peak(ref)) < 0.005 * peak(ref)
    settled = lambda ds: float(ds.u2_probe.sel(time=slice(15.0, None)).mean())  # noqa: E731
    assert settled(proposed) == pytest.approx(settled(ref), rel=3e-3)
