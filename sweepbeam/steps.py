"""Step sizes from the modal model's frequencies (docs/model.md, "Facts that shape the numerics")."""
import math
from functools import lru_cache

import numpy as np

from .body import as_body, body_of, centrifugal_tension_stiffness, rotation_correction
from .formulations import build_model
from .integrals import modal_integrals
from ._validation import WHOLE_INTERVALS_TOLERANCE

# Classical RK4 on an undamped oscillator is stable for dt * omega < 2 sqrt(2) = 2.83 (2.785 on
# the negative real axis); default steps stay at half of the smaller bound.
RK4_STABILITY_LIMIT = 2.785
RK4_SAFETY = 0.5
# Newmark's average acceleration rule lengthens a period by (omega dt)^2 / 12; at omega dt = 0.1
# that is 0.08 % for the stiffest bending mode, and far less for the modes that carry the motion.
NEWMARK_OMEGA_DT = 0.1
# Output samples every 10 ms unless asked otherwise: a tenth of the fastest period that the
# paper's examples show.
DEFAULT_OUTPUT_INTERVAL = 0.01


def highest_frequencies(model, c_axial, c_bending, omega_max, support, modes, constant_strain,
                        body=None):
    """Upper estimates (rad/s) of the highest axial and bending frequency of the linearised model.

    Axial: the tangent c_a (k1 + g^T g) at rest against m11.  Bending: c_b k2 plus the free-end
    centrifugal stiffening omega_max^2 KG (an upper estimate for every formulation; with the
    body's hub and tip mass, and flapwise without the softening) against
    m22 (with the tip body: lower frequencies).  A damped model's bending "frequency" is the
    largest |lambda| of its damped modes (sweepbeam/body.py): an overdamped high mode has a real
    root near -2 zeta_n omega_n, which an explicit step must also hold inside its stability
    region (RK4's reaches a radius of at least 2.62 in every direction of the left half-plane,
    above RK4_SAFETY * RK4_STABILITY_LIMIT = 1.39).

    The scene of one of :func:`frequency_bounds`, so that a sweep's steps are simulate's.
    """
    w_axial, w_bend = frequency_bounds(model, [c_axial], [c_bending], [omega_max], support, modes,
                                       constant_strain, body)
    return float(w_axial[0]), float(w_bend[0])


def frequency_bounds(model, c_axial, c_bending, omega_max, support, modes, constant_strain,
                     body=None):
    """:func:`highest_frequencies` of many scenes of one model (arrays of c_axial, c_bending
    and omega_max): arrays (w_axial, w_bend).

    Both eigenproblems are reduced once per call with the Cholesky factor L of the mass
    (K x = lambda M x  ->  L^-1 K L^-T y = lambda y), which does not depend on the scene: the
    axial stiffness is c_a times a fixed matrix, so its highest eigenvalue is c_a times that
    matrix's; the bending one is c_b L^-1 k2 L^-T + omega_max^2 L^-1 T L^-T, formed entrywise
    and solved as a stack.  Each scene's numbers are its own whatever else is in the call.
    """
    body = as_body(body)
    c_axial, c_bending, omega_max = (np.asarray(v, dtype=np.float64).reshape(-1)
                                     for v in (c_axial, c_bending, omega_max))
    ints = modal_integrals(support, *modes, constant_strain, body.tip_mass_ratio)
    axial = _reduced(model.k1 + model.g.T @ model.g, model.m11)
    w_axial = np.sqrt(np.maximum(c_axial * np.linalg.eigvalsh(axial)[-1], 0.0))
    tension = centrifugal_tension_stiffness(ints, body)
    if body.tip_inertia_ratio or body.bending == "flapwise":
        tension = tension + rotation_correction(ints, body, model.m22)
    bending = (c_bending[:, None, None] * _reduced(model.k2, model.m22)
               + (omega_max**2)[:, None, None] * _reduced(tension, model.m22))
    w_bend = np.sqrt(np.maximum(np.linalg.eigvalsh(bending)[:, -1], 0.0))
    if model.damping.shape[0]:
        rates = [damped_highest_rate(c_b * model.k2 + w**2 * tension,
                                     math.sqrt(c_b) * model.damping, model.m22)
                 for c_b, w in zip(c_bending, omega_max)]
        w_bend = np.maximum(w_bend, rates)
    return w_axial, w_bend


def _reduced(stiffness, mass):
    """L^-1 K L^-T with M = L L^T (symmetric to the bit: eigvalsh reads one triangle)."""
    inverse = np.linalg.inv(np.linalg.cholesky(mass))
    reduced = inverse @ stiffness @ inverse.T
    return 0.5 * (reduced + reduced.T)


def damped_highest_rate(stiffness, damping, mass):
    """The largest |lambda| of M x'' + C x' + K x = 0 (its companion eigenvalues)."""
    n = mass.shape[0]
    minv = np.linalg.inv(mass)
    companion = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ stiffness, -minv @ damping]])
    return float(np.max(np.abs(np.linalg.eigvals(companion))))


def default_step(integrator, w_axial, w_bend):
    """The largest step each integrator should take without being told (s); the exponential
    RK4 takes RK4's (stable for it by a wide margin, and accurate as RK4's; a longer one is
    the caller's to choose, within the error they accept)."""
    if integrator in ("rk4", "etdrk4"):
        return RK4_SAFETY * RK4_STABILITY_LIMIT / max(w_axial, w_bend)
    return NEWMARK_OMEGA_DT / w_bend


def dividing_step(dt_max, output_interval):
    """A step no larger than dt_max that divides the output interval: (dt, stride)."""
    stride = max(1, int(np.ceil(output_interval / dt_max - 1e-9)))
    return output_interval / stride, stride


def step_frequencies(model, c_axial, c_bending, omega_max, support, modes, constant_strain, axial,
                     body=None):
    """The (axial, bending) frequencies that bound the step; condensed axial modes bound none."""
    w_axial, w_bend = highest_frequencies(model, c_axial, c_bending, omega_max, support, modes,
                                          constant_strain, body)
    return (0.0 if axial == "condensed" else w_axial), w_bend


def step_frequency_bounds(model, c_axial, c_bending, omega_max, support, modes, constant_strain,
                          axial, body=None):
    """:func:`step_frequencies` of many scenes of one model (arrays of c_axial, c_bending and
    omega_max): arrays (w_axial, w_bend), each scene's the numbers step_frequencies gives it."""
    w_axial, w_bend = frequency_bounds(model, c_axial, c_bending, omega_max, support, modes,
                                       constant_strain, body)
    return (np.zeros_like(w_axial) if axial == "condensed" else w_axial), w_bend


def scene_step_frequencies(support, formulation, modes, constant_strain, axial, c_axial,
                           c_bending, omega_max, body=None):
    """:func:`step_frequencies` of the model ``build_model(support, formulation, *modes,
    constant_strain, body=body)``, remembered: a warm ``simulate`` of a scene seen before skips its two
    small eigenproblems (a tenth of a millisecond, docs/speed.md "The whole call").

    The key is everything the eigenproblems read and nothing else: the model's identity
    (support, formulation, the four mode counts, constant_strain, the scene's body (a hashable
    sweepbeam.body.Body: hub, tip body, damping, bending); neither the axial model nor
    specialize changes k1, g, m11, k2, m22 or KG) and the three floats c_axial, c_bending and
    omega_max exactly as given.  Not their ratios: the frequencies scale with sqrt(c_axial)
    and depend on omega_max^2 / c_bending only in exact arithmetic, and a key on ratios would
    hand a scene the rounding of another, which breaks "the same scene gives the same bits".
    The axial model only decides afterwards whether the axial frequency bounds the step.
    Whatever else comes to change the model or :func:`highest_frequencies` must join the key,
    or a remembered answer would belong to another scene (tests/test_whole_call.py changes
    each field alone).
    """
    w_axial, w_bend = _frequencies(support, formulation, tuple(modes), bool(constant_strain),
                                   float(c_axial), float(c_bending), float(omega_max),
                                   as_body(body))
    return (0.0 if axial == "condensed" else w_axial), w_bend


@lru_cache(maxsize=4096)  # a few hundred bytes an entry
def _frequencies(support, formulation, modes, constant_strain, c_axial, c_bending, omega_max,
                 body):
    model = build_model(support, formulation, *modes, constant_strain, body=body)
    return highest_frequencies(model, c_axial, c_bending, omega_max, support, modes,
                               constant_strain, body)


def step_and_stride(integrator, dt, w_axial, w_bend, output_interval):
    """(dt, stride) of a scene: the default step fitted to the output interval when dt is None,
    else the given step with the nearest whole stride."""
    if dt is None:
        return dividing_step(default_step(integrator, w_axial, w_bend), output_interval)
    return dt, max(1, round(output_interval / dt))


# The step ladder of a chosen model: the output interval times 2, 4 ... above it, divided by
# 1, 2, 3 ... below it (so the samples of every run are samples of the runs at half its step,
# and histories compare sample by sample).
MAX_STEP_DOUBLINGS = 2   # simulate may step up to 4 output intervals (0.04 s by default)
MAX_STEP_DIVISIONS = 4096
# RK4 steps beyond this fraction of its stability limit on the highest frequency are not tried.
# Near the limit RK4 damps the highest modes rather than amplifying them (|R(i omega dt)| < 1
# below 2.83), and they carry little of the probe's motion; step halving checks the rest.
RK4_STABILITY_SHARE = 0.9


def on_ladder(limit, max_dt, output_interval):
    """The largest step <= limit that keeps samples on the output interval's grid: max_dt / 2^j
    above the interval, the interval / k (k = 1, 2, 3 ...) below it; never below the smallest,
    output_interval / MAX_STEP_DIVISIONS."""
    if limit >= output_interval:
        dt = max_dt
        while dt > limit and dt > output_interval:
            dt /= 2
        return max(dt, output_interval)
    k = min(math.ceil(output_interval / limit * (1 - 1e-12)), MAX_STEP_DIVISIONS)
    return output_interval / k


def stable_step(scene, modes, axial, max_dt, output_interval, formulation="proposed"):
    """The largest ladder step inside RK4_STABILITY_SHARE of RK4's stability limit."""
    beam = scene.beam
    w_axial, w_bend = scene_step_frequencies(scene.support, formulation, modes, True, axial,
                                             beam.c_axial, beam.c_bending, scene.spin.omega_max,
                                             body_of(scene))
    w_max = max(w_bend, w_axial)  # w_axial is 0 for condensed axial modes
    return on_ladder(RK4_STABILITY_SHARE * RK4_STABILITY_LIMIT / w_max, max_dt, output_interval)


@lru_cache(maxsize=256)
def largest_dividing_step(t_end, output_interval):
    """The top of the step ladder: output_interval x 2^MAX_STEP_DOUBLINGS, halved (not below the
    interval) until a whole number of its steps ends at t_end, as a run must (t_end of 0.3 s
    takes 0.02 s steps at most, not 0.04 s)."""
    max_dt = (2**MAX_STEP_DOUBLINGS) * output_interval
    while max_dt > output_interval:
        count = t_end / max_dt
        if abs(count - round(count)) <= WHOLE_INTERVALS_TOLERANCE:
            break
        max_dt /= 2
    return max_dt
