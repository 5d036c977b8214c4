"""The beam driven by the new drives, against physics it was not built from (issue 15):

- a tabulated spin sampled from the paper's spin-up reproduces the spin-up's run, converging at
  the spline's order as the table is refined;
- the residual vibration after a slew equals the one-mode Duhamel integral of its Euler load
  -Omega' S2, to a discrepancy that falls as Omega^2 (the terms the Duhamel solution leaves out);
- a constant base acceleration a without spin deflects the cantilever about the static deflection
  under q = rho a, tip q L^4 / (8 EI), to the modal truncation's own error; the exact beam agrees;
- the Jacobi integral changes by the work of a translating base's load, to RK4's order.
"""
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.linalg import eigh

import sweepbeam as sb
from sweepbeam import exact
from sweepbeam.drive import drive_history, drive_row
from sweepbeam.energy import jacobi_integral
from sweepbeam.formulations import build_model
from sweepbeam.kernels import drive as k
from sweepbeam.kernels.batch import RK4
from sweepbeam.kernels.trajectory import integrate_trajectory
from sweepbeam.modes import clamped_free_modes, clamped_free_roots
from sweepbeam.scenes import PAPER_MATERIAL, BaseAcceleration

BEAM = sb.Beam(L=10.0, **PAPER_MATERIAL)
# The clamped-free bending frequencies beta_n^2 sqrt(EI / rho L^4), rad/s.
OMEGA_N = clamped_free_roots(8) ** 2 * math.sqrt(BEAM.c_bending)


def tip_and_moments(count):
    """phi_n(1), int phi_n and int xi phi_n of the normalised clamped-free modes, by adaptive
    quadrature (not the package's Gauss rule)."""
    phi = lambda x, n: clamped_free_modes([x], count)[0, n]  # noqa: E731
    tip = clamped_free_modes([1.0], count)[0]
    first = np.array([quad(lambda x: phi(x, n), 0, 1, limit=200)[0] for n in range(count)])
    second = np.array([quad(lambda x: x * phi(x, n), 0, 1, limit=200)[0] for n in range(count)])
    return tip, first, second


def modal_fit(times, u, frequencies):
    """Least-squares fit of u(t) = c + sum_n (a_n cos w_n t + b_n sin w_n t): (c, a, b)."""
    columns = [np.ones_like(times)]
    for w in frequencies:
        columns += [np.cos(w * times), np.sin(w * times)]
    coef, *_ = np.linalg.lstsq(np.array(columns).T, u, rcond=None)
    return coef[0], coef[1::2], coef[2::2]


def test_tabulated_spin_up_converges_to_the_spin_up_at_the_splines_order():
    scene = sb.paper_example(1)
    spin = scene.spin
    reference = sb.simulate(scene, formulation="proposed", axial="condensed")
    dt = reference.attrs["dt"]  # one step for all: only the drive differs
    fine = np.linspace(0.0, spin.T_s, 3001)
    exact_rates = np.array([_spin_up(fine, spin), spin.omega_s / spin.T_s
                            * (1 - np.cos(2 * np.pi * fine / spin.T_s))]).T
    drive_errors, errors = [], []
    for n in (15, 30, 60):
        times = np.linspace(0.0, spin.T_s, n + 1)
        tabulated = sb.Scene(scene.beam, scene.support,
                             sb.TabulatedSpin(times, _spin_up(times, spin)), scene.t_end)
        drive_errors.append(np.abs(drive_history(tabulated, fine)[:, :2] - exact_rates).max(0))
        run = sb.simulate(tabulated, formulation="proposed", axial="condensed", dt=dt)
        errors.append(float(np.max(np.abs(run.u2_probe.values - reference.u2_probe.values))))
    # The not-a-knot spline interpolates Omega at O(h^4) and Omega' (the Euler load) at O(h^3)
    # at least; on this profile faster at these tables, 5.0 and 4.0 (SciPy's spline alone gives
    # the same, and 4.2 for Omega at 120 pieces: still short of the asymptotic range).
    drive_rates = np.log2(np.array(drive_errors[:-1]) / np.array(drive_errors[1:]))
    assert np.all(drive_rates > [3.8, 2.8]), drive_rates
    # The response converges at least at the load's order: faster here (measured 4.9 and 6.2),
    # as the load's error oscillates at the knot spacing, far above omega_1, where the beam
    # responds by (omega_1 h / 2 pi)^2 less.
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > 2.8), (errors, rates)
    assert errors[-1] < 1e-5 * float(np.max(np.abs(reference.u2_probe.values))), errors


def _spin_up(t, spin):
    return spin.omega_s / spin.T_s * (t - spin.T_s / (2 * np.pi) * np.sin(2 * np.pi * t / spin.T_s))


def slew_residual(omega_s, t_s=2.0, t_coast=1.0, window=12.0):
    """(simulated, Duhamel) amplitude (m) of the first mode's tip vibration after a slew."""
    slew = sb.Slew(omega_s, t_s, t_coast)
    scene = sb.Scene(BEAM, "cantilever", slew, slew.T_stop + window)
    run = sb.simulate(scene, formulation="linear")
    after = run.time.values >= slew.T_stop
    t = run.time.values[after]
    _, a, b = modal_fit(t, run.u2_probe.values[after], OMEGA_N[:3])
    simulated = math.hypot(a[0], b[0])
    # q'' + w1^2 q = -Omega'(t) S2_1 per L (m22 = I for normalised modes): after the stop
    # q = -(S2_1 / w1) Im[e^{i w1 t} int_0^T_stop Omega'(tau) e^{-i w1 tau} dtau].
    tip, _, moment = tip_and_moments(1)
    w1 = OMEGA_N[0]
    def rate(s):  # the slew's Omega', written out
        ramp = omega_s / t_s * (1 - np.cos(2 * np.pi * s / t_s))
        if s < t_s:
            return ramp
        if s < t_s + t_coast:
            return 0.0
        return -omega_s / t_s * (1 - np.cos(2 * np.pi * (s - t_s - t_coast) / t_s))
    points = [t_s, t_s + t_coast]
    re = quad(lambda s: rate(s) * np.cos(w1 * s), 0, slew.T_stop, points=points, limit=200)[0]
    im = quad(lambda s: rate(s) * np.sin(w1 * s), 0, slew.T_stop, points=points, limit=200)[0]
    duhamel = abs(tip[0]) * BEAM.L * moment[0] / w1 * math.hypot(re, im)
    return simulated, duhamel


def test_slew_residual_vibration_is_the_duhamel_integral_of_its_euler_load():
    discrepancy = []
    for omega_s in (0.4, 0.2):
        simulated, duhamel = slew_residual(omega_s)
        discrepancy.append(simulated / duhamel - 1.0)
    # What the one-mode solution leaves out, the centrifugal softening -Omega^2 m22 and the
    # Coriolis and Euler coupling to the axial modes, is of relative size (Omega / w1)^2: the
    # discrepancy must fall by 4 as Omega halves (measured 4.0; it is 4.3 (Omega / w1)^2 here,
    # the slew's spectrum being steep at w1), and its extrapolation to Omega = 0 must vanish:
    # (4 d(0.2) - d(0.4)) / 3 is what is left at O(Omega^4) and of the fit and the
    # quadrature, measured below 1e-4.
    assert 3.5 < discrepancy[0] / discrepancy[1] < 4.5, discrepancy
    assert abs(4 * discrepancy[1] - discrepancy[0]) / 3 < 5e-4, discrepancy


def static_tip_series(count):
    """The tip deflection per q L^4 / EI of the modal static solution with ``count`` modes:
    sum_n phi_n(1) int phi_n / beta_n^4 (the uniform load's modal force over the stiffness)."""
    tip, first, _ = tip_and_moments(count)
    return float(np.sum(tip * first / clamped_free_roots(count) ** 4))


def test_constant_base_acceleration_deflects_the_cantilever_as_a_uniform_load():
    a = 0.1  # m/s^2: tip deflection 1e-3 L, the linear limit
    static = BEAM.rho * a * BEAM.L**4 / (8 * BEAM.EI)
    # The series converges to 1/8 (it is the uniform load's exact static deflection); three
    # modes fall short by their truncation error.
    assert static_tip_series(8) == pytest.approx(1 / 8, rel=2e-4)
    truncation = static_tip_series(3) * 8 - 1.0
    scene = sb.Scene(BEAM, "cantilever", sb.ConstantSpin(0.0), 30.0,
                     base=BaseAcceleration(ay=a))
    for formulation in ("linear", "proposed"):
        run = sb.simulate(scene, formulation=formulation)
        # The undamped beam rings about its static deflection: the fit's constant is it
        # (the base pushes +y, the inertial load and the deflection are -y).
        mean, _, _ = modal_fit(run.time.values, run.u2_probe.values, OMEGA_N[:3])
        # RK4 at its default step and the fit: 1e-6 of the deflection; the proposed model's
        # membrane stiffening at a slope of 1e-3: 1e-6.
        assert -mean / static - 1.0 == pytest.approx(truncation, abs=1e-5), formulation
    # The exact beam: its mesh's own frequencies for the fit; generalized-alpha's damping of the
    # resolved modes and the mesh's error leave 1e-4 of the deflection (measured 2e-5).
    run = sb.simulate(scene, formulation="exact")
    mesh = exact.build_mesh("cantilever", run.attrs["elements"])
    m, _, kt, _ = exact.linearization(mesh, BEAM.c_axial, BEAM.c_bending, 0.0, mesh.q_rest)
    frequencies = np.sqrt(eigh(kt, m, eigvals_only=True)[:3])
    mean, _, _ = modal_fit(run.time.values, run.u2_probe.values, frequencies)
    assert -mean / static == pytest.approx(1.0, abs=1e-4)


def balance_residual(dt, t_end=0.5):
    """max |h(t) - h(0) - W(t)| / max |W| over a run at constant spin with a rotating, harmonic
    base acceleration: h the Jacobi integral, W the work of the base's load."""
    model = build_model("cantilever", "proposed", 2, 3, 2, 3)
    spin = sb.ConstantSpin(3.0)
    scene = sb.Scene(BEAM, "cantilever", spin, t_end,
                     base=BaseAcceleration(ax=8.0, ay=-5.0, frequency=7.0))
    row, table = drive_row(scene)
    n_steps = int(round(t_end / dt))
    states = integrate_trajectory(model, RK4, BEAM.c_axial, BEAM.c_bending, row, table, dt,
                                  n_steps, 1, np.zeros(10))
    times = np.arange(n_steps + 1) * dt
    load = k.drive_history(row, table, times)[:, 3:]
    # Q . q' with Q = -(a1 T1, a2 T2) per L (kernels/motion.py)
    power = -(load[:, 0] * (states[:, 5:7] @ model.translation1)
              + load[:, 1] * (states[:, 7:10] @ model.translation2))
    # Simpson's rule over each pair of steps, accumulated: the work at every other step.
    pairs = dt / 3.0 * (power[:-2:2] + 4.0 * power[1:-1:2] + power[2::2])
    work = np.concatenate([[0.0], np.cumsum(pairs)])
    h = jacobi_integral(model, states[::2], spin.omega, BEAM.c_axial, BEAM.c_bending)
    return np.max(np.abs(h - h[0] - work)) / np.max(np.abs(work))


@pytest.mark.compile_heavy  # shares test_energy's RK4 trajectory loop
def test_energy_changes_by_the_work_of_the_translating_base():
    residuals = [balance_residual(dt) for dt in (1e-4, 5e-5, 2.5e-5)]
    rates = np.log2(np.array(residuals[:-1]) / np.array(residuals[1:]))
    # RK4 and Simpson's rule are both fourth order (measured rates in the message).
    assert np.all(rates > 3.5), (residuals, rates)
    assert residuals[-1] < 1e-6, residuals


def test_a_speed_ripple_pumps_the_linear_model_at_mathieus_rate():
    """Omega = s(t) (1 + eps sin w_p t) at w_p = 2 w0: the linear model's first mode,
    q'' + (w1^2 - Omega^2) q = ..., is a Mathieu oscillator in its principal tongue, growing at
    sigma = eps Omega_0^2 / (2 w0) (first order in eps), w0^2 = w1^2 - Omega_0^2
    (sweeps/parametric_resonance.py draws the tongues)."""
    omega_0, eps = 2.0, 0.1
    w0 = math.sqrt(OMEGA_N[0] ** 2 - omega_0**2)
    sigma = eps * omega_0**2 / (2 * w0)
    scene = sb.Scene(BEAM, "cantilever", sb.Ripple(omega_0, eps, 2 * w0, 15.0), 135.0)
    run = sb.simulate(scene, formulation="linear", axial="condensed")

    def subharmonic(run, start):
        """The amplitude (m) of the tip's w0 = w_p / 2 component over [start, start + 10 s],
        separated from the Euler load's forced response at w_p (0.5 m here) by a fit."""
        t, u = run.time.values, run.u2_probe.values
        window = (t >= start) & (t < start + 10.0)
        _, a, b = modal_fit(t[window] - start, u[window], [w0, 2 * w0, 3 * w0])
        return math.hypot(a[0], b[0])

    rate = math.log(subharmonic(run, 125.0) / subharmonic(run, 45.0)) / 80.0
    # The first-order rate is off by O(eps Omega_0^2 / w0^2)^2 ~ 1e-3 relative, the fit of a
    # growing wave with a constant one by the same factor in both windows; measured 0.05 % here
    # (0.6 % between 20 s windows).
    assert rate == pytest.approx(sigma, rel=0.02), (rate, sigma)
    # The proposed model's stiffening moves its tongue away (+1.19 Omega^2 against -Omega^2):
    # the same ripple leaves its w0 component at the spin-up's residual (measured 5e-5 m, where
    # the linear model's has grown to 5 m).
    assert subharmonic(sb.simulate(scene, formulation="proposed", axial="condensed"),
                       125.0) < 1e-3


@pytest.mark.parametrize("spin, base", [
    (sb.Slew(0.4, 3.0, 1.0), None),
    (sb.Ripple(0.5, 0.1, 5.0, 5.0), None),
    (sb.TabulatedSpin([0.0, 1.0, 2.0, 3.0, 4.0], [0.0, 0.2, 0.5, 0.6, 0.6]), None),
    (sb.ConstantSpin(1.0), BaseAcceleration(ax=0.5, ay=0.5, frequency=2.0)),
], ids=["slew", "ripple", "tabulated", "base"])
def test_the_exact_beam_and_the_proposed_method_agree_under_every_drive(spin, base):
    """The two kernels read the drive each in its own way (the modal loads R1, R2 and the
    exact beam's nodal body force); at tip swings of 2-4 % of L the von Karman strain is
    within 1 % of the exact beam (docs/model.md), so their histories must agree to 1 % of the
    peak (measured 0.2-0.6 %)."""
    scene = sb.Scene(BEAM, "cantilever", spin, 12.0, base=base)
    truth = sb.simulate(scene, formulation="exact").u2_probe.values
    modal = sb.simulate(scene, formulation="proposed").u2_probe.values
    assert np.abs(truth - modal).max() < 0.01 * np.abs(truth).max()
