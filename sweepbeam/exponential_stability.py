"""Whether the exponential RK4's step is stable on a scene: the check that RK4 has in
dt * omega_max < 2.785 (sweepbeam/steps.py), derived for the scheme as it runs here
(kernels/exponential.py).

The scheme integrates z' = A z + N(t, z) with A the lateral linearization at the scene's highest
spin rate (exact: e^{hA} and the phi functions) and the remainder N = f - A z explicitly.  Near a
state of rest, N(t, z) = B(t) z with B = J(omega(t)) - A, J the linearization at the spin of the
moment.  One step of the scheme on z' = (A + B) z, B frozen over the step, is z+ = R z with

    a = (E2 + P2 B) z,   b = E2 z + P2 B a,   c = E2 a + P2 B (2 b - z)
    R = E + F1 B + F2 B (a + b) / z + F3 B c / z        (the kernel's matrices, by name)

(each "/ z" read as the matrix that maps z to the stage).  At B = 0 (the steady spin the matrices
were made at) R = e^{hA}, the exact flow: no step is unstable there.  Elsewhere (a spin-up's ramp,
a ripple's whole run) R differs from the exact flow e^{h J}, whose spectral radius is
e^{h alpha(J)} (alpha the largest real part of J's eigenvalues: 0 for the undamped straight beam,
positive past a buckling speed).  The scheme's own growth a step is therefore
max(0, ln rho(R) - h alpha(J)), and summed over the run's steps it is the number of e-folds by
which the integrator, not the physics, amplifies a perturbation: :func:`numerical_growth`.

The explicit part grows where the step meets a resonance of A's frequencies with the spin's
departure from its top rate (h times a bending frequency near a multiple of 2 pi, where the phi
functions give the remainder its largest weight): measured on a 16 x 16 grid around example 1
at dt = 0.1 s (sweeps/etdrk4_stability.py), the scenes that diverged gained 6.6 to 7.0 e-folds,
the ridge around them 1.6 to 6.5, and every other scene at most 0.8.  A step is taken as stable
while the growth stays within GROWTH_LIMIT e-folds (a perturbation the scheme amplifies at most
e times beyond the physics over the whole run).

The linearization is about the straight state, except at the scene's top rate, where B = 0
exactly (A was made there, about the state the beam settles in).  The spin rates are those at
the steps' midpoints, grouped into SPIN_BINS bins of omega_max / SPIN_BINS (each bin's steps at
its mean rate): the growth of a scene costs SPIN_BINS linearizations at most.
"""
import math

import numpy as np

from .body import body_of
from .drive import drive_history
from .exponential import lateral_linearization, scene_propagators
from .formulations import build_model
from .kernels.exponential import F_END, F_MIDDLE, F_START, HALF, HALF_PHI, LINEAR, WHOLE

GROWTH_LIMIT = 1.0
SPIN_BINS = 128
# The midpoints sampled of a run of more steps than this (each then weighs steps / SAMPLES).
SAMPLES = 8192


def amplification(propagators, remainder):
    """R of one step (the module's formula) for each matrix B of a stack ``remainder``
    (n, m, m), with one scene's ``propagators`` (PROPAGATORS, m, m)."""
    e2, p2, e, f1, f2, f3 = (propagators[k] for k in (HALF, HALF_PHI, WHOLE, F_START, F_MIDDLE,
                                                      F_END))
    eye = np.eye(remainder.shape[-1])
    b = remainder
    stage_a = e2 + p2 @ b
    stage_b = e2 + p2 @ b @ stage_a
    stage_c = e2 @ stage_a + p2 @ b @ (2.0 * stage_b - eye)
    return e + f1 @ b + f2 @ b @ (stage_a + stage_b) + f3 @ b @ stage_c


def spin_groups(scene, dt):
    """(rates, weights): the spin rates of the steps' midpoints of ``scene`` at step ``dt``,
    grouped (module doc), and how many steps each stands for."""
    n_steps = max(1, int(round(scene.t_end / dt)))
    count = min(n_steps, SAMPLES)
    times = (np.arange(count) + 0.5) * (scene.t_end / count)
    omega = drive_history(scene, times)[:, 0]
    top = float(scene.spin.omega_max)
    weight = n_steps / count
    at_top = omega == top
    rates, weights = ([top], [weight * int(at_top.sum())]) if at_top.any() else ([], [])
    rest = omega[~at_top]
    if rest.size:
        scale = top if top > 0 else 1.0
        bins = np.round(rest / scale * SPIN_BINS).astype(np.int64)
        keys, inverse, counts = np.unique(bins, return_inverse=True, return_counts=True)
        means = np.bincount(inverse, weights=rest) / counts
        rates += means.tolist()
        weights += (weight * counts).tolist()
    return np.array(rates), np.array(weights)


def numerical_growth(model, c_axial, c_bending, propagators, dt, rates, weights, top):
    """The e-folds by which the exponential RK4 at step ``dt`` (its ``propagators``, made at
    spin ``top``) amplifies a perturbation beyond the physics over steps at spin ``rates``
    (each standing for ``weights`` steps) of a condensed ``model``."""
    a = propagators[LINEAR]
    moving = rates != top  # at the top rate B = 0: the scheme is the exact flow
    if not moving.any():
        return 0.0
    jacobians = np.stack([lateral_linearization(model, c_axial, c_bending, w)
                          for w in rates[moving]])
    growth_rate = np.linalg.eigvals(jacobians).real.max(axis=-1)
    radius = np.abs(np.linalg.eigvals(amplification(propagators, jacobians - a))).max(axis=-1)
    with np.errstate(divide="ignore"):
        gained = np.maximum(np.log(radius) - dt * growth_rate, 0.0)
    return float(np.sum(weights[moving] * gained))


def scene_growth(scene, model, propagators, dt):
    """:func:`numerical_growth` of ``scene`` run by the condensed ``model`` at ``dt``."""
    rates, weights = spin_groups(scene, dt)
    beam = scene.beam
    return numerical_growth(model, beam.c_axial, beam.c_bending, propagators, dt, rates,
                            weights, float(scene.spin.omega_max))


def growth_words(growth, dt):
    """The sentence a warning says of a growth past the limit."""
    return (f"dt = {dt:.3g} s is past the exponential RK4's stability limit on this scene: its "
            f"explicit remainder amplifies a perturbation by e^{growth:.3g} over the run beyond "
            f"the physics (at most e^{GROWTH_LIMIT:g} is taken as stable; "
            f"sweepbeam/exponential_stability.py); the run may blow up numerically (status "
            f"'unstable_step'). Use a smaller dt or integrator='rk4'")


def is_stable(growth):
    return math.isfinite(growth) and growth <= GROWTH_LIMIT


def step_growth(scene, formulation, modes, constant_strain, dt):
    """:func:`numerical_growth` of ``scene`` run by the exponential RK4 at ``dt`` with the
    condensed model of ``formulation`` and ``modes`` (the matrices the run itself uses, and
    remembers: sweepbeam/exponential.py)."""
    body = body_of(scene)
    modes = tuple(modes)
    model = build_model(scene.support, formulation, *modes, constant_strain, axial="condensed",
                        body=body)
    beam = scene.beam
    propagators = scene_propagators(scene.support, formulation, modes, constant_strain, body,
                                    beam.c_axial, beam.c_bending, scene.spin.omega_max, dt)
    return scene_growth(scene, model, propagators, dt)
