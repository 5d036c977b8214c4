"""Natural frequencies at rest (docs/model.md, facts that shape the numerics): the model's
linearisation, and a free vibration integrated by both integrators."""
import numpy as np
import pytest
from scipy.linalg import eigh

import sweepbeam as sb
from sweepbeam.formulations import build_model
from sweepbeam.kernels.elastic import strain_and_forces, tangent_stiffness
from sweepbeam.modes import clamped_free_roots

BEAM = dict(rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7)


def frequencies_at_rest(support, formulation, modes, beam):
    model = build_model(support, formulation, *modes)
    n1, n2 = modes[0], modes[1]
    nu = model.g.shape[0]
    e, hq = np.empty(nu), np.empty((nu, n2))
    strain_and_forces(model, np.zeros(n1), np.zeros(n2), 0.0, beam.c_axial, beam.c_bending,
                      e, hq, np.empty(n1), np.empty(n2))
    kt = np.empty((n1 + n2, n1 + n2))
    tangent_stiffness(model, 0.0, beam.c_axial, beam.c_bending, e, hq, kt)
    # At rest there is no axial-bending coupling: each block has its own spectrum.
    np.testing.assert_allclose(kt[:n1, n1:], 0.0, atol=1e-12 * np.abs(kt).max())
    w_axial = np.sqrt(eigh(kt[:n1, :n1], model.m11, eigvals_only=True))
    w_bend = np.sqrt(eigh(kt[n1:, n1:], model.m22, eigvals_only=True))
    return w_axial, w_bend


@pytest.mark.parametrize("formulation", sb.FORMULATIONS)
@pytest.mark.parametrize("support", ["cantilever", "pinned"])
@pytest.mark.parametrize("length", [5.0, 10.0, 20.0])
def test_frequencies_at_rest_match_the_continuous_beam(support, formulation, length):
    beam = sb.Beam(L=length, **BEAM)
    modes = (6, 8, 7, 8)
    w_axial, w_bend = frequencies_at_rest(support, formulation, modes, beam)
    i1, i2 = np.arange(1, 7), np.arange(1, 9)
    if support == "cantilever":
        exact_axial = (2 * i1 - 1) * np.pi / (2 * length) * np.sqrt(beam.EA / beam.rho)
        exact_bend = clamped_free_roots(8) ** 2 * np.sqrt(beam.c_bending)
    else:
        exact_axial = i1 * np.pi / length * np.sqrt(beam.EA / beam.rho)
        exact_bend = (i2 * np.pi) ** 2 * np.sqrt(beam.c_bending)
    # The modes are the exact eigenfunctions, so only quadrature round-off separates the model's
    # frequencies from the continuous beam's: 1e-10 relative is far above it.
    np.testing.assert_allclose(w_axial, exact_axial, rtol=1e-10)
    np.testing.assert_allclose(w_bend, exact_bend, rtol=1e-10)


def test_paper_values_of_the_cantilever_at_rest():
    beam = sb.Beam(L=10.0, **BEAM)
    w_axial, w_bend = frequencies_at_rest("cantilever", "proposed", (3, 3, 3, 3), beam)
    np.testing.assert_allclose(w_bend, [3.80, 23.8, 66.6], rtol=3e-3)   # docs/model.md, 3 digits
    np.testing.assert_allclose(w_axial, [759, 2277, 3796], rtol=1e-3)


@pytest.mark.parametrize("integrator", ["rk4", "newmark"])
def test_free_vibration_period_of_the_first_bending_mode(integrator):
    """A beam at rest released from its first bending mode swings at omega_1 (integrated)."""
    beam = sb.Beam(L=10.0, **BEAM)
    omega1 = clamped_free_roots(1)[0] ** 2 * np.sqrt(beam.c_bending)
    y0 = np.zeros(10)
    y0[2] = 1e-3  # q2_1 = 1 mm: small enough that the membrane stiffening is ~1e-9 relative
    dt = 2e-4
    # About five periods, as a whole number of steps (simulate refuses to round t_end).
    t_end = round(5 * 2 * np.pi / omega1 / dt) * dt
    scene = sb.Scene(beam, "cantilever", sb.ConstantSpin(0.0), t_end=t_end)
    ds = sb.simulate(scene, "proposed", integrator=integrator, dt=dt, output_interval=dt,
                     initial_state=y0)
    u = ds.u2_probe.values
    t = ds.time.values
    crossings = np.nonzero((u[:-1] > 0) & (u[1:] <= 0))[0]
    # Linear interpolation of the downward zero crossings; their spacing is the period.
    tc = t[crossings] + u[crossings] / (u[crossings] - u[crossings + 1]) * (t[1] - t[0])
    period = np.mean(np.diff(tc))
    # Interpolation error ~ (omega dt)^2 / 8 per crossing, and Newmark lengthens the period by
    # (omega dt)^2 / 12: both ~1e-7 here; 1e-5 leaves room.
    assert period == pytest.approx(2 * np.pi / omega1, rel=1e-5)


@pytest.mark.parametrize("body", [dict(), dict(hub_radius=0.5), dict(tip_mass=3.0, tip_inertia=0.1),
                                  dict(bending="flapwise"), dict(damping_ratio=0.02)])
def test_the_step_frequencies_of_a_stack_are_each_scenes_own(body):
    """steps.frequency_bounds reduces the eigenproblems by the mass's Cholesky factor, once for a
    whole stack of scenes: each scene's bounds are the ones highest_frequencies gives it alone
    (to the bit), and SciPy's generalized eigh on K x = lambda M x (independent code) gives the
    same to round-off: at most 4 ulp of the frequency (measured 2)."""
    from sweepbeam import steps
    from sweepbeam.body import body_of, centrifugal_tension_stiffness, rotation_correction
    from sweepbeam.integrals import modal_integrals

    scenes = [sb.Scene(sb.Beam(L=length, **BEAM), "cantilever", sb.SpinUp(omega, 15.0), 20.0,
                       **body) for omega in (1.0, 3.0, 9.0) for length in (5.0, 10.75)]
    modes, key = (2, 3, 2, 3), body_of(scenes[0])
    model = build_model("cantilever", "proposed", *modes, body=key)
    w_axial, w_bend = steps.frequency_bounds(
        model, [s.beam.c_axial for s in scenes], [s.beam.c_bending for s in scenes],
        [s.spin.omega_max for s in scenes], "cantilever", modes, True, key)
    ints = modal_integrals("cantilever", *modes, True, key.tip_mass_ratio)
    tension = centrifugal_tension_stiffness(ints, key)
    if key.tip_inertia_ratio or key.bending == "flapwise":
        tension = tension + rotation_correction(ints, key, model.m22)
    for scene, a, b in zip(scenes, w_axial, w_bend):
        c_a, c_b, omega = scene.beam.c_axial, scene.beam.c_bending, scene.spin.omega_max
        assert steps.highest_frequencies(model, c_a, c_b, omega, "cantilever", modes, True,
                                         key) == (a, b)
        axial = np.sqrt(eigh(c_a * (model.k1 + model.g.T @ model.g), model.m11,
                             eigvals_only=True)[-1])
        bending = np.sqrt(eigh(c_b * model.k2 + omega**2 * tension, model.m22,
                               eigvals_only=True)[-1])
        np.testing.assert_allclose(a, axial, rtol=8.9e-16)
        if not key.damping_ratio:  # damped: the companion's largest |lambda| is above it
            np.testing.assert_allclose(b, bending, rtol=8.9e-16)
        else:
            assert b >= bending * (1 - 8.9e-16)
