"""Linearized analysis at constant spin: critical speeds, frequencies at rest and at speed,
the pinned beam's buckling speed against the simulated response."""
import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam import stability as st
from sweepbeam.campbell import campbell, critical_speeds, first_bending_frequency
from sweepbeam.modes import clamped_free_roots
from sweepbeam.scenes import PAPER_MATERIAL


def beam(length):
    return sb.Beam(L=length, **PAPER_MATERIAL)


def test_linear_critical_speed_is_the_first_bending_frequency_for_several_lengths():
    table = critical_speeds("cantilever", lengths=(4.0, 7.0, 10.0, 20.0), formulations=("linear",))
    for length, speed in zip(table.L.values, table.critical_speed.sel(formulation="linear").values):
        omega_1 = 1.8751**2 * np.sqrt(beam(length).c_bending)
        # 0.5 % is the bar; the modal model holds the exact first eigenfunction, so the
        # only differences are the 5-digit beta_1 L above (3e-5) and the bisection (1e-7).
        assert speed == pytest.approx(omega_1, rel=5e-3)
        assert speed == pytest.approx(omega_1, rel=1e-4)
    assert (table.instability == st.DIVERGENCE).all()
    # The other formulations stiffen with speed and stay stable on the cantilever.
    others = critical_speeds("cantilever", lengths=(10.0,), formulations=("hdv", "naive", "proposed"))
    assert np.isnan(others.critical_speed).all()


@pytest.mark.parametrize("formulation", sb.FORMULATIONS)
@pytest.mark.parametrize("support", ["cantilever", "pinned"])
def test_campbell_at_rest_gives_the_frequencies_at_rest(formulation, support):
    length = 10.0
    b = beam(length)
    ds = campbell(formulation, support, omega=[0.0, 1.0], beam=b)
    at_rest = ds.frequency.sel(omega=0.0)
    bending = at_rest.where(ds.bending_share.sel(omega=0.0) > 0.5, drop=True).values
    axial = at_rest.where(ds.bending_share.sel(omega=0.0) < 0.5, drop=True).values
    i = np.arange(1, 4)
    if support == "cantilever":
        bending_exact = clamped_free_roots(3) ** 2 * np.sqrt(b.c_bending)
        axial_exact = (2 * i[:2] - 1) * np.pi / (2 * length) * np.sqrt(b.EA / b.rho)
    else:
        bending_exact = (i * np.pi) ** 2 * np.sqrt(b.c_bending)
        axial_exact = i[:2] * np.pi / length * np.sqrt(b.EA / b.rho)
    # The mode functions are the exact eigenfunctions at rest and nothing couples them without
    # spin: only quadrature and eigensolver round-off remain.
    np.testing.assert_allclose(bending, bending_exact, rtol=1e-9)
    np.testing.assert_allclose(axial, axial_exact, rtol=1e-9)


def bending_frequencies(formulation, omega, modes, count=3):
    state = st.steady_states(beam(10.0), "cantilever", formulation, omega, modes=modes)[0]
    return state.modes.frequency[state.modes.bending_share > 0.5][:count]


@pytest.mark.parametrize("gamma", [5.0, 10.0])
def test_proposed_frequencies_converge_with_modes_and_agree_with_hdv(gamma):
    scale = np.sqrt(beam(10.0).c_bending)
    omega = gamma * scale
    sequence = [(2, 3, 2, 3), (4, 6, 4, 6), (8, 10, 8, 10), (12, 12, 12, 12)]
    proposed = np.array([bending_frequencies("proposed", omega, m) for m in sequence])
    changes = np.abs(np.diff(proposed, axis=0)).max(axis=1) / proposed[-1, 0]
    # Refining from the paper's modes moves the frequencies by ~1e-3 of omega_1; the last
    # refinement by ~1e-5: the series converges (each step at least 5x smaller than the first).
    assert changes[-1] < changes[0] / 5
    hdv = bending_frequencies("hdv", omega, (2, 10, 2, 10))
    # HDV carries the exact centrifugal tension of an inextensible beam; the converged proposed
    # method's tension is that of the stretched beam, larger by O(Omega^2 / omega_axial^2) =
    # 2e-4 at gamma = 10, and the first mode, mostly stiffened by that tension, feels it most
    # (measured 3.5e-4): 1e-3 leaves room for HDV's own truncation at 10 bending modes.
    np.testing.assert_allclose(proposed[-1], hdv, rtol=1e-3)


def test_in_plane_frequencies_match_the_flapwise_literature_shifted_by_the_spin():
    """Yoo & Shin (1998): flapwise 11.2024, 33.6406, 74.6499 at gamma = 10 (no hub).  The planar
    model has the in-plane (chordwise) motion, whose stiffness lacks the flapwise one by exactly
    Omega^2 m22: omega_chord^2 = omega_flap^2 - Omega^2, so only omega^2 + gamma^2 compares."""
    gamma = 10.0
    scale = np.sqrt(beam(10.0).c_bending)
    chordwise = bending_frequencies("proposed", gamma * scale, (12, 12, 12, 12)) / scale
    assert chordwise[0] < 11.2024 / 2  # in-plane is far lower than flapwise: do not compare raw
    # The literature rounds to 6 digits (5e-6); the in-plane motion also couples to the axial
    # modes through Coriolis forces, which the flapwise problem has not: ~gamma^2 c_b/omega_a^2.
    np.testing.assert_allclose(np.sqrt(chordwise**2 + gamma**2), [11.2024, 33.6406, 74.6499],
                               rtol=2e-4)


def test_pinned_buckling_speed_side_by_side():
    table = critical_speeds("pinned", lengths=(20.0,))
    omega_1 = first_bending_frequency(beam(20.0), "pinned")
    speeds = table.critical_speed.sel(L=20.0)
    # Linear: loses its only stiffness at the first bending frequency; HDV's free-end tension
    # never lets the held beam buckle; naive and proposed buckle under the centrifugal
    # compression, below omega_1 (a one-mode Galerkin estimate gives sqrt(0.8) omega_1 = 0.894).
    assert float(speeds.sel(formulation="linear")) == pytest.approx(omega_1, rel=1e-5)
    assert np.isnan(float(speeds.sel(formulation="hdv")))
    for name in ("naive", "proposed"):
        assert 0.75 * omega_1 < float(speeds.sel(formulation=name)) < 0.9 * omega_1


def midpoint_response(omega, straight, t_end=30.0, kick=1e-3):
    """Constant spin from the straight steady state plus a lateral kick of ``kick`` m."""
    b = beam(20.0)
    q = straight.q * b.L
    q[2] += kick  # first bending coordinate (after mu1 = 2 axial ones)
    scene = sb.Scene(b, "pinned", sb.ConstantSpin(omega), t_end)
    # Newmark at 5 ms resolves the bending modes (dt * omega <= 0.2 for the third) and stays
    # stable on the unresolved axial ones, which starting from the stretched state barely move.
    run = sb.simulate(scene, "proposed", initial_state=np.concatenate([q, np.zeros_like(q)]),
                      integrator="newmark", dt=5e-3)
    return run.u2_probe.values


def test_pinned_buckling_speed_is_where_the_simulated_midpoint_buckles():
    b = beam(20.0)
    omega_cr, kind = st.critical_speed(b, "pinned", "proposed", 10.0)
    assert kind == st.DIVERGENCE
    for factor in (0.9, 1.1, 1.5):
        omega = factor * omega_cr
        states = st.steady_states(b, "pinned", "proposed", omega)
        u2 = midpoint_response(omega, states[0])
        peak = np.max(np.abs(u2))
        if factor < 1:
            # Stable: the 1 mm kick oscillates at its own size (the first bending mode's share
            # of the midpoint deflection is ~1, so the bound is the kick with margin for the others).
            assert len(states) == 1 and peak < 2e-3
        else:
            buckled = max(abs(s.u2_probe) for s in states if s.branch == st.BUCKLED)
            # Unstable: the kick grows into the post-buckled well and swings about the buckled
            # state (undamped: between near-straight and ~sqrt(2) times the static deflection).
            assert 0.9 * buckled < peak < 2.0 * buckled
            assert buckled > 10e-3  # 10x the kick: the switch is not the kick itself


def test_campbell_dataset_is_self_describing_and_draws_its_diagram(tmp_path):
    path = tmp_path / "campbell.png"
    ds = campbell("linear", "cantilever", omega=np.linspace(0.0, 8.0, 17), path=path)
    for name in list(ds.data_vars) + list(ds.coords):
        assert {"units", "long_name"} <= set(ds[name].attrs), name
    assert ds.attrs["critical_speed"] == pytest.approx(ds.attrs["omega_1"], rel=1e-4)
    assert ds.attrs["critical_instability"] == "divergence"
    # Above the critical speed the first mode no longer oscillates: it grows.
    above = ds.sel(omega=slice(4.0, None))
    assert (above.instability == st.DIVERGENCE).all()
    assert (above.growth_rate.sel(mode=1) > 0).all() and (above.frequency.sel(mode=1) == 0).all()
    assert path.stat().st_size > 10_000  # a drawn two-panel figure, not an empty one
