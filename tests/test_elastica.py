"""The elastica (sweepbeam/elastica.py, kernels/elastica.py) against solutions that need none of
its code: the inextensible elastica by shooting, Euler-Bernoulli's frequencies, the rotating
beam's frequencies of the literature and of the proposed method's Campbell analysis, the
stretch of a spinning bar in closed form, and the Jacobi integral at constant spin."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve

import sweepbeam as sb
from sweepbeam import elastica
from sweepbeam.body import Body
from sweepbeam.modes import clamped_free_roots

PAPER = Body(0.0, 0.0, 0.0, 0.0, "chordwise")


def inextensible_elastica(tip_load, distributed):
    """Tip (x, y) and rotation of the inextensible cantilever (L = EI = 1) under a dead lateral
    tip load P and a uniform lateral load p per length: theta'' = -(P + p (1 - s)) cos theta,
    theta(0) = 0, theta'(1) = 0, by shooting on theta'(0) (test_exact_statics.py's elastica in
    its inextensible limit, with the distributed load)."""
    def rhs(s, y):
        theta, m = y[0], y[1]
        return [m, -(tip_load + distributed * (1.0 - s)) * np.cos(theta), np.cos(theta),
                np.sin(theta)]

    def shoot(moment0, full=False):
        sol = solve_ivp(rhs, (0.0, 1.0), [0.0, moment0, 0.0, 0.0], rtol=1e-13, atol=1e-14)
        return sol.y[:, -1] if full else sol.y[1, -1]

    moment0 = brentq(shoot, 1e-9, tip_load + distributed, xtol=1e-15)
    theta, _, x, y = shoot(moment0, full=True)
    return x, y, theta


def static_tip(modes, tip_mass, lateral):
    """The elastica's static tip (x, y, rotation) at rest under a base acceleration (0, lateral)
    per L with c_b = 1: the body force -rho a is a uniform dead load -lateral per length and
    -tip_mass lateral at the tip.  b(q) = 0 by Newton (fsolve), the load in ten increments."""
    model = elastica.build_model(modes, None, PAPER._replace(tip_mass_ratio=tip_mass))
    n = modes

    def residual(q, scale):
        y = np.concatenate([q, np.zeros(n)])
        return elastica.mass_and_rhs(model, y, 0.0, 0.0, (0.0, scale * lateral), 1.0)[1]

    q = np.zeros(n)
    for scale in np.linspace(0.1, 1.0, 10):
        q = fsolve(residual, q, args=(scale,), xtol=1e-13)
    theta = model.phi @ q
    weights = model.outer[:-1]
    return weights @ np.cos(theta), weights @ np.sin(theta), model.phi_tip @ q


# (tip mass, lateral base acceleration): a tip load P = 3 with p = 1 along the beam (60 degrees
# at the tip), and a distributed load p = 8 alone (54 degrees).
LOADS = {"tip and distributed": (3.0, -1.0), "distributed": (0.0, -8.0)}


@pytest.mark.parametrize("case", LOADS)
def test_large_rotation_statics(case):
    mu, lateral = LOADS[case]
    x_ref, y_ref, theta_ref = inextensible_elastica(-mu * lateral, -lateral)
    assert np.degrees(theta_ref) > 50.0
    x, y, theta = static_tip(8, mu, lateral)
    # Measured at 8 modes: 3.5e-7 L (tip and distributed: the basis' shear shape carries the
    # tip load) and 1.9e-6 L (distributed) off the shooting solution, the rotation 3.3e-5 and
    # 5.4e-5 rad.  The clamped-free slopes all have phi'''(0) = 0, which a distributed load
    # violates (theta'''(0) = p), so the modal series converges algebraically (next test); twice
    # the measured error is the tolerance, while a wrong load or a small-rotation model is off
    # by 1e-2 L.
    tolerance = {"tip and distributed": (7e-7, 7e-5), "distributed": (4e-6, 1.1e-4)}[case]
    assert np.hypot(x - x_ref, y - y_ref) < tolerance[0]
    assert abs(theta - theta_ref) < tolerance[1]


@pytest.mark.parametrize("case", LOADS)
def test_statics_converge_in_modes(case):
    mu, lateral = LOADS[case]
    x_ref, y_ref, _ = inextensible_elastica(-mu * lateral, -lateral)
    counts = np.array([6, 8, 12])
    errors = [np.hypot(*(np.array(static_tip(n, mu, lateral)[:2]) - (x_ref, y_ref)))
              for n in counts]
    orders = -np.diff(np.log(errors)) / np.diff(np.log(counts))
    # Measured orders 5.5-5.7 (tip and distributed) and 5.3-5.4 (distributed: the basis'
    # phi'''(0) = 0); 4.8 separates them from no convergence (a stuck error from a wrong term)
    # and from the order 3 of the bare modes under a tip load (whose phi''(1) = 0 cannot carry
    # its shear) with a margin of half an order.
    assert np.all(orders > 4.8), orders


@pytest.mark.parametrize("modes", [2, 6, 12])
def test_frequencies_at_rest_are_euler_bernoullis(modes):
    # 2 n + 6 points: the default n + 4 resolves the motion (tests/test_elastica_dynamics.py)
    # but not the highest modes' own frequencies to round-off.
    model = elastica.build_model(modes, 2 * modes + 6)
    c_b = 1.3
    roots = elastica.frequencies(model, c_b, 0.0)
    omega = np.sort(np.abs(roots.imag))[::2]
    expected = clamped_free_roots(modes) ** 2 * np.sqrt(c_b)
    # The basis is the clamped-free modes themselves, so only the quadrature (2 n + 6 points:
    # 1e-10 relative at rest) and the central differences of the linearization (1e-9) stand
    # between these and Euler-Bernoulli's; a wrong inertia or stiffness term is off by O(1).
    np.testing.assert_allclose(omega, expected, rtol=1e-8)
    np.testing.assert_allclose(roots.real, 0.0, atol=1e-8 * expected.max())


def test_flapwise_frequencies_at_speed_against_the_literature():
    """The rotating cantilever's flapwise frequencies at gamma = Omega sqrt(rho L^4 / EI) = 10
    (Yoo & Shin 1998, JSV 212, Table: 11.2024, 33.6406, 74.6499)."""
    model = elastica.build_model(14, None, PAPER._replace(bending="flapwise"))
    omega = np.sort(np.abs(elastica.frequencies(model, 1.0, 10.0).imag))[::2][:3]
    # 14 modes: the first three within 1e-5 of 16 modes' (the centrifugal tension's shape
    # converges algebraically in the clamped-free modes); the table has 6 digits.  A missing
    # stiffening term is off by a factor of 3.
    np.testing.assert_allclose(omega, [11.2024, 33.6406, 74.6499], rtol=2e-5)


def test_chordwise_frequencies_at_speed_against_the_proposed_campbell():
    """In the linear range the proposed method and the elastica describe the same rotating beam;
    a beam stiff in stretch (A L^2 / I = 2e8: the axial strain scale Omega^2 / c_a ~ 5e-7 at
    3 omega_1) leaves them only their truncations."""
    beam = sb.Beam(rho=1.2, E=7e10, A=0.4, I=2e-7, L=10.0)
    omega_1 = clamped_free_roots(1)[0] ** 2 * np.sqrt(beam.c_bending)
    speeds = np.array([0.0, omega_1, 3.0 * omega_1])
    model = elastica.build_model(12)
    ours = np.array([np.sort(np.abs(elastica.frequencies(model, beam.c_bending, w).imag))[::2][:3]
                     for w in speeds])
    gaps = []
    for modes in ((6, 12, 6, 12), (8, 16, 8, 16)):
        ds = sb.campbell("proposed", "cantilever", omega=speeds, beam=beam, modes=modes)
        bending = ds.frequency.where(ds.bending_share > 0.5)
        theirs = np.sort(bending.values, axis=1)[:, :3]
        gaps.append(np.abs(ours / theirs - 1.0))
    # At rest both are Euler-Bernoulli's (1e-12 apart).  At speed the proposed method carries
    # the centrifugal tension on its axial strain functions, which converge slowly: its gap to
    # the elastica halves from 6 to 8 axial modes (measured 3.0e-4 -> 1.5e-4 for the first mode
    # at 3 omega_1), while 12 -> 16 elastica modes moves it by 2e-5.  The gap must shrink with
    # the proposed method's modes and stay below 2.5e-4 with 8; a missing Coriolis, softening
    # or stiffening term is off by 1e-2 or more.
    assert gaps[1][0].max() < 1e-10
    assert np.all(gaps[1][1:] <= gaps[0][1:] + 1e-9)
    assert gaps[1].max() < 2.5e-4, gaps[1]


def jacobi_integral(model, y, omega, c_b):
    """T2 - T0 + V of the state y at constant spin omega, from the model's tables only (its
    discretization), none of the kernel's terms: positions and rates at the points as running
    sums of (cos, sin) theta and theta' (-sin, cos) theta."""
    n = model.phi.shape[1]
    q, qd = y[:n], y[n:]
    theta, rate = model.phi @ q, model.phi @ qd
    c, s = np.cos(theta), np.sin(theta)
    delta, j, chordwise = model.body[0], model.body[1], model.body[3]
    x = delta + model.cumulative @ c
    z = model.cumulative @ s
    xd = model.cumulative @ (-rate * s)
    zd = model.cumulative @ (rate * c)
    weights = model.outer  # the Gauss weights and the tip mass, at the points and the tip
    t2 = 0.5 * weights @ (xd**2 + zd**2) + 0.5 * j * (model.phi_tip @ qd) ** 2
    tip = model.phi_tip @ q
    if chordwise:
        t0 = 0.5 * omega**2 * (weights @ (x**2 + z**2))
    else:
        t0 = 0.5 * omega**2 * (weights @ x**2) + 0.5 * j * omega**2 * np.cos(tip) ** 2
    return t2 - t0 + 0.5 * c_b * q @ model.stiffness @ q


@pytest.mark.parametrize("body", [PAPER, Body(0.3, 0.5, 0.03, 0.0, "chordwise"),
                                  Body(0.2, 0.4, 0.03, 0.0, "flapwise")],
                         ids=["paper", "hub and tip body", "flapwise"])
def test_jacobi_integral_is_conserved_at_the_integrators_order(body):
    beam = sb.Beam(L=10.0, **sb.scenes.PAPER_MATERIAL)
    omega = 5.0
    scene = sb.Scene(beam, "cantilever", sb.ConstantSpin(omega), 1.0)
    model = elastica.build_model(6, None, body)
    # A large swing (tip rotation ~1 rad) released with rates of the first modes' size.
    y0 = np.array([0.5, -0.1, 0.03, 0.0, 0.0, 0.0, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0])
    start = jacobi_integral(model, y0, omega, beam.c_bending)
    drifts = []
    for dt in (0.001, 0.0005):
        y = elastica.advance_state(model, y0, 0.0, dt, scene, steps=int(round(2.0 / dt)))
        drifts.append(abs(jacobi_integral(model, y, omega, beam.c_bending) - start))
    scale = abs(start) + 0.5 * beam.c_bending * y0[:6] @ model.stiffness @ y0[:6]
    # RK4's energy error on an oscillation is of order 5 over a fixed time (|R(i w h)|^2 =
    # 1 - (w h)^6 / 72 a step): halving the step divides the drift by ~32 (measured 31-35).
    # The bounds 2^4.5 and 2^5.5 exclude the next orders either way; a non-conservative term (a
    # wrong sign of the Coriolis or Euler load) would leave a drift that no step removes.  At
    # 1 ms the drift is 1.3e-3 of the energy scale for this violent start (the sixth mode at
    # w h = 0.32; measured), 5e-3 leaves a margin.
    ratio = drifts[0] / drifts[1]
    assert 2**4.5 < ratio < 2**5.5, drifts
    assert drifts[0] < 5e-3 * scale, (drifts, scale)


def test_spinning_bar_stretch_is_the_axial_probe():
    """A straight bar at constant spin stays straight in the elastica; its axial probe carries
    the stretch of the spinning bar, to first order in k^2 = rho Omega^2 L^2 / EA:
    u1(L) / L = int eps = (Omega^2 / c_a) (1/3 + delta/2 + mu (1 + delta)), the closed form
    sin(k) / (k cos k) - 1 = k^2/3 + 2 k^4 / 15 + ... of the bar without hub and tip mass."""
    beam = sb.Beam(L=10.0, **sb.scenes.PAPER_MATERIAL)
    omega = 8.0
    for hub, tip in ((0.0, 0.0), (2.0, 3.0)):
        scene = sb.Scene(beam, "cantilever", sb.ConstantSpin(omega), 0.2, hub_radius=hub,
                         tip_mass=tip)
        ds = sb.simulate(scene, formulation="elastica", modes=4)
        delta, mu = scene.hub_ratio, scene.tip_mass_ratio
        expected = omega**2 / beam.c_axial * (1 / 3 + delta / 2 + mu * (1 + delta)) * beam.L
        assert np.max(np.abs(ds.u2_probe.values)) == 0.0
        # The first-order stretch leaves out k^4 terms: 2 k^4 / 15 / (k^2 / 3) = 0.4 k^2 ~ 1e-4
        # here relative to the stretch; the quadrature is exact for the straight bar's
        # polynomial tension.  2e-4 relative is the tolerance, a missing hub or tip term is
        # off by 10 % or more.
        np.testing.assert_allclose(ds.u1_probe.values, expected, rtol=2e-4)


@pytest.mark.parametrize("body", [PAPER, Body(0.4, 0.3, 0.02, 0.05, "chordwise"),
                                  Body(0.4, 0.3, 0.02, 0.05, "flapwise")],
                         ids=["paper", "chordwise body", "flapwise body"])
def test_closed_form_linearization_is_the_kernels(body):
    """The exponential scheme's linear part comes from the closed form of the straight beam's
    linearization (elastica.straight_linearization); the kernel's own central differences must
    give the same matrices."""
    model = elastica.build_model(6, None, body)
    for omega in (0.0, 4.0):
        closed = elastica.straight_linearization(model, 1.3, omega)
        differenced = elastica.linearization(model, 1.3, omega)
        for a, b in zip(closed, differenced):
            # Central differences with a 1e-6 step are exact to ~1e-9 of the largest entry
            # (the highest mode's stiffness); a missing term is O(omega^2) of its entries.
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-8 * np.abs(b).max() + 1e-12)


def test_phi_matrices_by_eigenvectors_are_the_block_exponentials():
    from sweepbeam.exponential import phi_functions

    model = elastica.build_model(6, None, Body(0.0, 0.0, 0.0, 0.05, "chordwise"))
    linear = elastica.linear_part(model, 1.2, 5.0)
    for dt in (1e-4, 0.01, 0.1):  # |h lambda| from 0.03 to 30, either side of the series' 1
        ours = elastica.phi_matrices(dt * linear)
        theirs = phi_functions(dt * linear, 3)
        for a, b in zip(ours, theirs):
            # Both are exact to round-off of matrices of norm up to ~1e2 (the eigenvectors'
            # condition number is the frequencies' range, ~1e2): measured 3e-14 relative.
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-11 * np.abs(b).max())
