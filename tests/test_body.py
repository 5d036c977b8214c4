"""The beam's own additions in the modal models (sweepbeam/body.py): a hub, a tip body, damping
and flapwise bending, each checked against an independent solution (docs/model.md, "Hub, tip
body, damping and flapwise bending")."""
import dataclasses

import numpy as np
import pytest
from scipy.linalg import eigh
from scipy.optimize import brentq

import sweepbeam as sb
from sweepbeam import stability as st
from sweepbeam.body import PAPER_BODY, Body, body_of
from sweepbeam.drive import EMPTY_TABLE, spin_up_rows
from sweepbeam.energy import jacobi_integral
from sweepbeam.formulations import build_model
from sweepbeam.integrals import gauss_points, modal_integrals
from sweepbeam.kernels.batch import NEWMARK, RK4
from sweepbeam.kernels.trajectory import integrate_trajectory
from sweepbeam.scenes import PAPER_MATERIAL

BEAM = sb.Beam(L=10.0, **PAPER_MATERIAL)
SCALE = np.sqrt(BEAM.c_bending)  # rad/s per unit of gamma = Omega sqrt(rho L^4 / EI)


def body(delta=0.0, mu=0.0, j=0.0, zeta=0.0, bending="chordwise"):
    return Body(delta, mu, j, zeta, bending)


# --- frequencies at rest with a tip body -----------------------------------------------------

def tip_body_determinant(b, mu, j):
    """The cantilever with a tip mass mu and rotary inertia j (per rho L, rho L^3): w = A (cosh -
    cos) + B (sinh - sin) in b xi meets w''(1) = j b^4 w'(1) (the body's moment) and
    w'''(1) = -mu b^4 w(1) (its inertia force), from the boundary terms of the variation of
    1/2 int w''^2 - b^4/2 (int w^2 + mu w(1)^2 + j w'(1)^2).  Scaled by cosh^2 to stay finite."""
    ch, c, sh, s = np.cosh(b), np.cos(b), np.sinh(b), np.sin(b)
    w = np.array([ch - c, sh - s])
    w1 = b * np.array([sh + s, ch - c])
    w2 = b**2 * np.array([ch + c, sh + s])
    w3 = b**3 * np.array([sh - s, ch + c])
    return np.linalg.det(np.array([w2 - j * b**4 * w1, w3 + mu * b**4 * w])) / ch**2


def tip_body_roots(mu, j, count=3):
    grid = np.linspace(0.3, 12.0, 2000)
    values = [tip_body_determinant(b, mu, j) for b in grid]
    roots = [brentq(tip_body_determinant, a, b, args=(mu, j), xtol=1e-14)
             for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:]) if fa * fb < 0]
    return np.array(roots[:count])


def test_characteristic_equation_has_the_bare_cantilever_roots():
    # The test's own equation, checked where the answer is known: 1 + cos b cosh b = 0.
    np.testing.assert_allclose(tip_body_roots(0.0, 0.0), [1.8751040687, 4.6940911330, 7.8547574382],
                               rtol=1e-10)


@pytest.mark.parametrize("mu,j", [(0.5, 0.0), (1.0, 0.05), (0.2, 0.01)])
def test_frequencies_at_rest_with_a_tip_body_converge_to_the_characteristic_equation(mu, j):
    exact = tip_body_roots(mu, j) ** 2
    errors = []
    for mu2 in (3, 5, 8, 12):
        model = build_model("cantilever", "proposed", 2, mu2, 2, mu2, body=body(mu=mu, j=j))
        errors.append(np.sqrt(eigh(model.k2, model.m22, eigvals_only=True)[:3]) / exact - 1.0)
    errors = np.array(errors)
    # Rayleigh-Ritz on the clamped-free modes: an upper bound that falls with the modes.  The
    # modes have no moment at the tip, which the tip inertia needs (w''(1) = j b^4 w'(1)), so
    # convergence is algebraic, about 1 / mu2 for the modes the inertia shapes (measured 1.9e-3
    # -> 2.2e-4 for the first, 0.19 -> 0.044 for the second at mu = 1, j = 0.05).
    assert np.all(errors > 0.0)
    assert np.all(np.diff(errors, axis=0) < 0.0)
    assert np.all(errors[-1] < 0.5 * errors[1])
    # The first frequency: 5e-6 measured with the tip mass alone, 2.2e-4 with the inertia.
    assert errors[-1, 0] < (2e-5 if j == 0.0 else 5e-4)


# --- frequencies at speed with a hub ----------------------------------------------------------

def ritz_frequencies(gamma, delta, flapwise, count=3, terms=10, mu=0.0, j=0.0):
    """gamma_n of the spinning cantilever by Rayleigh-Ritz on w = sum a_k xi^(k+1): bending
    stiffness plus the centrifugal tension N / (rho Omega^2 L^2) = delta (1 - xi) + (1 - xi^2)/2
    + mu (1 + delta) (a tip mass's pull), chordwise the -Omega^2 softening of the in-plane motion
    (of the beam and the tip mass: a particle at the tip moves with it); a tip body of mass mu and
    inertia j adds mu w(1)^2 + j w'(1)^2 to the kinetic energy, and flapwise its pitch the
    stiffening j w'(1)^2 (a slender body, J_t about both lateral axes: sweepbeam/body.py)."""
    x, w = gauss_points(60)
    k = np.arange(2, terms + 2)
    phi, d1 = x[:, None] ** k, k * x[:, None] ** (k - 1)
    d2 = k * (k - 1) * x[:, None] ** (k - 2)
    tension = delta * (1.0 - x) + 0.5 * (1.0 - x**2) + mu * (1.0 + delta)
    stiffness = (d2 * w[:, None]).T @ d2 + gamma**2 * (d1 * (w * tension)[:, None]).T @ d1
    beam_mass = (phi * w[:, None]).T @ phi
    tip, tip_slope = np.ones(terms), k.astype(float)  # w(1) = sum a_k, w'(1) = sum k a_k
    particles = beam_mass + mu * np.outer(tip, tip)
    mass = particles + j * np.outer(tip_slope, tip_slope)
    if flapwise:
        stiffness = stiffness + gamma**2 * j * np.outer(tip_slope, tip_slope)
    else:
        stiffness = stiffness - gamma**2 * particles
    return np.sqrt(eigh(stiffness, mass, eigvals_only=True)[:count])


def test_ritz_reproduces_the_published_flapwise_values():
    # Yoo & Shin (1998): 11.2024, 33.6406, 74.6499 at gamma = 10 without a hub (docs/model.md);
    # the classic gamma = 12 values (Hodges & Rutkowski 1981, Wright et al. 1982): 13.1702,
    # 37.6031, 79.6145.  Published to 6 digits: 1e-5.
    np.testing.assert_allclose(ritz_frequencies(10.0, 0.0, True), [11.2024, 33.6406, 74.6499],
                               rtol=1e-5)
    np.testing.assert_allclose(ritz_frequencies(12.0, 0.0, True), [13.1702, 37.6031, 79.6145],
                               rtol=1e-5)


def modal_bending_frequencies(formulation, gamma, b, modes):
    state = st.straight_state(BEAM, "cantilever", formulation, gamma * SCALE, modes=modes, body=b)
    return state.modes.frequency[state.modes.bending_share > 0.5][:3] / SCALE


@pytest.mark.parametrize("bending", ["flapwise", "chordwise"])
@pytest.mark.parametrize("gamma,delta", [(5.0, 1.0), (8.0, 2.0)])
def test_frequencies_at_speed_with_a_hub_match_rayleigh_ritz(bending, gamma, delta):
    exact = ritz_frequencies(gamma, delta, bending == "flapwise")
    b = body(delta=delta, bending=bending)
    hdv = modal_bending_frequencies("hdv", gamma, b, (2, 10, 2, 10))
    proposed = modal_bending_frequencies("proposed", gamma, b, (8, 10, 8, 10))
    # HDV carries the free end's centrifugal tension with the hub exactly; 10 clamped-free
    # modes against the polynomial basis: 1e-5 measured at (5, 1), 1.6e-4 at (8, 2) (the hub's
    # tension, larger near the root, converges slowest).  The Coriolis coupling to the axial
    # modes adds (2 Omega / omega_axial)^2 ~ 3e-4 chordwise.
    np.testing.assert_allclose(hdv, exact, rtol=1e-3)
    # The proposed method's tension is the axial strain's, projected on 8 strain functions: the
    # hub's share R (L - x) converges as they do; 2e-3 is what 8 of them reach.
    np.testing.assert_allclose(proposed, exact, rtol=2e-3)
    # And the hub matters: the same speed without it is well apart.
    assert np.all(np.abs(ritz_frequencies(gamma, 0.0, bending == "flapwise") / exact - 1) > 1e-2)


@pytest.mark.parametrize("bending", ["flapwise", "chordwise"])
def test_frequencies_at_speed_with_a_hub_and_a_tip_body_match_rayleigh_ritz(bending):
    gamma, delta, mu, j = 6.0, 0.5, 0.3, 0.01
    exact = ritz_frequencies(gamma, delta, bending == "flapwise", count=2, mu=mu, j=j)
    b = body(delta=delta, mu=mu, j=j, bending=bending)
    got = modal_bending_frequencies("hdv", gamma, b, (2, 12, 2, 12))[:2]
    # The clamped-free modes converge slowly on a tip inertia (about 1 / mu2, as at rest):
    # measured at 12 modes 8e-5 (flapwise) and 1.7e-4 (chordwise) for the first mode, 3.5e-2 and
    # 3.8e-2 for the second, from above (Ritz upper bounds).  Without the tip body's terms at
    # speed (its tension, the pitch stiffening, the softening of the particle but not of the
    # rotation) the first is off by more than 5e-4.
    np.testing.assert_allclose(got[0], exact[0], rtol=5e-4)
    assert 0.0 < got[1] / exact[1] - 1.0 < 5e-2
    assert abs(ritz_frequencies(gamma, delta, bending == "flapwise", count=1)[0] / exact[0] - 1) > 1e-2


# --- damping ---------------------------------------------------------------------------------

def first_mode_state(model, amplitude):
    n1, n2 = model.m11.shape[0], model.m22.shape[0]
    _, vectors = eigh(model.k2, model.m22)
    y0 = np.zeros(2 * (n1 + n2))
    y0[n1:n1 + n2] = amplitude * vectors[:, 0] / np.max(np.abs(vectors[:, 0]))
    return y0


@pytest.mark.parametrize("integrator", ["rk4", "newmark"])
def test_free_decay_at_zeta_omega_1_with_a_tip_mass(integrator):
    zeta, tip = 0.02, 3.0
    scene = sb.Scene(BEAM, "cantilever", sb.ConstantSpin(0.0), 16.0, tip_mass=tip,
                     damping_ratio=zeta)
    mu = scene.tip_mass_ratio
    omega_1 = tip_body_roots(mu, 0.0)[0] ** 2 * SCALE
    model = build_model("cantilever", "linear", 2, 5, 2, 5, body=body_of(scene))
    # The default step: the fifth mode is overdamped (zeta_5 = 1.3), and its fast real root
    # bounds RK4's step (sweepbeam/steps.py).
    ds = sb.simulate(scene, formulation="linear", modes=(2, 5, 2, 5), integrator=integrator,
                     initial_state=first_mode_state(model, 1e-3) * BEAM.L)
    u = ds.u2_probe.values
    t = ds.time.values
    peaks = np.flatnonzero((u[1:-1] > u[:-2]) & (u[1:-1] >= u[2:])) + 1
    rate = -np.polyfit(t[peaks], np.log(u[peaks]), 1)[0]
    period = np.mean(np.diff(t[peaks]))
    # The first mode of k2 is a mode of the damping too (D is proportional to k2), so it decays
    # alone at exactly zeta omega_1; omega_1 has the tip mass (Ritz error 7e-5 at 5 modes).  The
    # peaks are read off a 10 ms grid: a peak's time is off by up to 5 ms, its value by
    # (omega_1 * 5 ms)^2 / 2 = 2e-4; over 10 periods the fitted rate is within 1 %.
    assert rate == pytest.approx(zeta * omega_1, rel=1e-2)
    assert period == pytest.approx(2 * np.pi / (omega_1 * np.sqrt(1 - zeta**2)), rel=2e-3)
    assert ds.attrs["damping_ratio"] == zeta and ds.attrs["tip_mass"] == tip


def trajectory(model, method, omega, dt, n_steps, stride, y0):
    return integrate_trajectory(model, method, BEAM.c_axial, BEAM.c_bending,
                                spin_up_rows(omega, 0.0), EMPTY_TABLE, dt, n_steps, stride, y0)


def dissipation_power(model, states):
    n1, n2 = model.m11.shape[0], model.m22.shape[0]
    v2 = states[:, 2 * n1 + n2:]
    return np.sqrt(BEAM.c_bending) * np.einsum("ti,ij,tj->t", v2, model.damping, v2)


def energy_balance_errors(model, method, omega, steps, y0, t_end=2.0):
    """max |h(t) - h(0) + int_0^t P| over the run, per the energy dissipated, for each step."""
    errors = []
    for dt in steps:
        states = trajectory(model, method, omega, dt, int(round(t_end / dt)), 1, y0)
        h = jacobi_integral(model, states, omega, BEAM.c_axial, BEAM.c_bending)
        power = dissipation_power(model, states)
        work = np.concatenate([[0.0], np.cumsum(dt / 2 * (power[1:] + power[:-1]))])
        errors.append(np.max(np.abs(h - h[0] + work)) / work[-1])
    return np.array(errors)


@pytest.mark.parametrize("bending", ["chordwise", "flapwise"])
def test_energy_balance_with_damping_at_the_integrators_order(bending):
    """At constant spin the drive does no work on the rotating-frame energy h (the Jacobi
    integral): h(t) - h(0) = -int_0^t P, P = beta EI int kappa'^2 = sqrt(c_b) q2'^T D q2'.  With
    a hub, a tip body and flapwise bending, h holds only if every term of body.py derives from
    one kinetic and potential energy."""
    b = body(delta=0.5, mu=0.3, j=0.02, zeta=0.05, bending=bending)
    model = build_model("cantilever", "proposed", 2, 3, 2, 3, body=b)
    errors = energy_balance_errors(model, RK4, 2.0, (1e-4, 5e-5, 2.5e-5),
                                   first_mode_state(model, 0.01))
    rates = np.log2(errors[:-1] / errors[1:])
    # RK4's energy error on oscillations is O(dt^5) per unit time (tests/test_energy.py), set by
    # the membrane-stiffened axial modes the swing excites (omega dt ~ 0.2 at 1e-4 s); measured
    # rates 4.9-5.0, and 9e-5 of the dissipated energy at 2.5e-5 s.  The trapezoid of P adds
    # (2 omega_1 dt)^2 / 12 ~ 1e-9.  Without the damping in h's balance the error would be 1.
    assert np.all((rates > 4.0) & (rates < 5.5)), (errors, rates)
    assert errors[-1] < 3e-4


@pytest.mark.compile_heavy  # Newmark's trajectory scheme with a damped model
def test_newmark_energy_balance_with_damping_is_second_order():
    model = build_model("cantilever", "linear", 2, 3, 2, 3, body=body(mu=0.3, zeta=0.05))
    errors = energy_balance_errors(model, NEWMARK, 0.0, (4e-3, 2e-3),
                                   first_mode_state(model, 0.03))
    # The trapezoidal rule's velocity is exactly the mean of the two ends: on a linear system
    # the energy balance with the trapezoid of P then holds to second order in dt (measured
    # 2.3e-5 and 5.9e-6 of the dissipated energy, a ratio of 4.000).
    assert errors[1] < 1e-4
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.15)


# --- critical speeds ---------------------------------------------------------------------------

def test_linear_critical_speed_moves_with_the_tip_mass_not_with_the_hub():
    """The linear model has no stiffening: it loses stability where c_b K22 - Omega^2 (m22 -
    rotary) turns indefinite, i.e. at the first frequency at rest of the beam with the tip
    *mass* (the tip inertia has no centrifugal term, so it does not lower the critical speed),
    whatever the hub (which only adds loads)."""
    mu = 0.5
    expected = tip_body_roots(mu, 0.0)[0] ** 2 * SCALE
    speeds = [st.critical_speed(BEAM, "cantilever", "linear", 2.0 * SCALE * 3.52,
                                modes=(2, 8, 2, 8), body=body(delta=d, mu=mu, j=j))[0]
              for d, j in ((0.0, 0.0), (1.0, 0.0), (0.0, 0.02))]
    # Ritz error of the tip-mass frequency at 8 modes: 2e-5 (above); bisection 1e-7.
    np.testing.assert_allclose(speeds, expected, rtol=1e-4)
    bare = st.critical_speed(BEAM, "cantilever", "linear", 2.0 * SCALE * 3.52, modes=(2, 8, 2, 8))
    assert bare[0] > 1.3 * speeds[0]
    # Flapwise, nothing softens: stable at any speed.
    flap = st.critical_speed(BEAM, "cantilever", "linear", 5.0 * SCALE * 3.52,
                             body=body(mu=mu, bending="flapwise"))
    assert np.isnan(flap[0])


@pytest.mark.parametrize("side,diverges", [(0.95, False), (1.05, True)])
def test_linear_model_diverges_beyond_its_critical_speed_with_a_tip_mass(side, diverges):
    scene = sb.Scene(BEAM, "cantilever", sb.ConstantSpin(1.0), 30.0, hub_radius=5.0,
                     tip_mass=0.5 * BEAM.rho * BEAM.L)
    speed = st.critical_speed(BEAM, "cantilever", "linear", 8.0, body=body_of(scene))[0]
    scene = dataclasses.replace(scene, spin=sb.ConstantSpin(side * speed))
    y0 = np.zeros(10)
    y0[2] = 1e-3  # a millimetre's push of the first bending mode
    ds = sb.simulate(scene, formulation="linear", initial_state=y0)
    # Above the critical speed the first mode grows as exp(sqrt(Omega^2 - omega^2) t), e-folds
    # every ~1.6 s at 5 % over it: 30 s take a millimetre past 10 L.  Below, it oscillates.
    assert (ds.attrs["status"] == "diverged") == diverges


# --- defaults and input ----------------------------------------------------------------------

@pytest.mark.parametrize("formulation", sb.FORMULATIONS)
@pytest.mark.parametrize("axial", ["dynamic", "condensed"])
def test_the_paper_body_leaves_every_array_of_the_model_as_it_was(formulation, axial):
    """The paper's body takes the paper's integrals unchanged (bit for bit) and no damping; a
    model built with the body of a paper scene is the very model built without one."""
    for number, modes in ((1, (2, 3, 2, 3)), (2, (2, 3, 3, 3))):
        scene = sb.paper_example(number)
        assert body_of(scene) == PAPER_BODY
        plain = build_model(scene.support, formulation, *modes, axial=axial)
        assert build_model(scene.support, formulation, *modes, axial=axial,
                           body=body_of(scene)) is plain
        ints = modal_integrals(scene.support, *modes)
        for name, value in (("m11", ints.m11), ("m22", ints.m22), ("m12", ints.m12),
                            ("s1", ints.S1), ("s2", ints.S2)):
            assert np.array_equal(getattr(plain, name), value), name
        assert plain.damping.shape == (0, 0)
        expected_kg = ints.KG if formulation == "hdv" else np.zeros_like(ints.KG)
        assert np.array_equal(plain.kg, expected_kg)


def test_a_body_changes_only_what_it_should():
    ints = modal_integrals("cantilever", 2, 3, 2, 3)
    hub = build_model("cantilever", "linear", 2, 3, 2, 3, body=body(delta=1.0))
    np.testing.assert_array_equal(hub.s1, ints.S1 + ints.R1)
    np.testing.assert_array_equal(hub.m22, ints.m22)
    flap = build_model("cantilever", "linear", 2, 3, 2, 3, body=body(bending="flapwise"))
    assert not flap.m12.any() and not flap.s2.any()
    np.testing.assert_array_equal(flap.kg, ints.m22)  # cancels the in-plane softening


def test_bad_body_input_is_a_value_error_naming_the_parameter():
    with pytest.raises(ValueError, match="hub_radius"):
        sb.Scene(BEAM, "cantilever", sb.ConstantSpin(1.0), 1.0, hub_radius=-1.0)
    with pytest.raises(ValueError, match="tip_mass"):
        sb.Scene(BEAM, "pinned", sb.ConstantSpin(1.0), 1.0, tip_mass=1.0)
    with pytest.raises(ValueError, match="damping_ratio"):
        sb.Scene(BEAM, "cantilever", sb.ConstantSpin(1.0), 1.0, damping_ratio=1.5)
    with pytest.raises(ValueError, match="bending"):
        sb.Scene(BEAM, "cantilever", sb.ConstantSpin(1.0), 1.0, bending="edgewise")
    with pytest.raises(ValueError, match="body"):
        build_model("cantilever", "linear", 2, 3, 2, 3, body=(0.0, 0.0, 0.0, 0.0, "chordwise"))


@pytest.mark.parametrize("factor", [0.9, 1.1])
def test_held_beam_buckles_where_its_linearization_says_with_a_hub(factor):
    """The pinned beam held at both ends buckles under the centrifugal compression of its outer
    part; a hub (R = L) adds to the load and lowers the buckling speed from 0.83 omega_1 to 0.66
    omega_1 (sweeps/campbell_hub.py).  Simulated from the straight state plus a 1 mm kick, the
    midpoint stays put below it and swings into the post-buckled well above it, at a speed where
    the beam without a hub is still stable."""
    pinned = sb.Beam(L=20.0, **PAPER_MATERIAL)
    b = body(delta=1.0)
    omega_cr, kind = st.critical_speed(pinned, "pinned", "proposed", 5.0, body=b)
    bare, _ = st.critical_speed(pinned, "pinned", "proposed", 5.0)
    assert kind == st.DIVERGENCE and omega_cr < 0.85 * bare
    omega = factor * omega_cr
    states = st.steady_states(pinned, "pinned", "proposed", omega, body=b)
    q = states[0].q * pinned.L
    q[2] += 1e-3
    scene = sb.Scene(pinned, "pinned", sb.ConstantSpin(omega), 30.0, hub_radius=pinned.L)
    # Newmark at 5 ms, as tests/test_stability.py's bare-beam twin of this check.
    run = sb.simulate(scene, "proposed", initial_state=np.concatenate([q, np.zeros_like(q)]),
                      integrator="newmark", dt=5e-3)
    peak = np.max(np.abs(run.u2_probe.values))
    if factor < 1:
        assert len(states) == 1 and peak < 2e-3
    else:
        buckled = max(abs(s.u2_probe) for s in states if s.branch == st.BUCKLED)
        assert 0.9 * buckled < peak < 2.0 * buckled and buckled > 10e-3


def test_cli_carries_the_body(tmp_path):
    from sweepbeam.cli import main

    out = tmp_path / "body.nc"
    assert main(["simulate", "--example", "1", "--t-end", "1", "--formulation", "proposed",
                 "--hub-radius", "2", "--tip-mass", "3", "--damping-ratio", "0.02",
                 "--out", str(out)]) == 0
    with sb.open_dataset(out) as ds:
        assert (ds.attrs["hub_radius"], ds.attrs["tip_mass"], ds.attrs["damping_ratio"],
                ds.attrs["bending"]) == (2.0, 3.0, 0.02, "chordwise")
        api = sb.simulate(dataclasses.replace(sb.paper_example(1, t_end=1.0), hub_radius=2.0,
                                              tip_mass=3.0, damping_ratio=0.02),
                          formulation="proposed")
        np.testing.assert_array_equal(ds.u2_probe.values, api.u2_probe.values)
