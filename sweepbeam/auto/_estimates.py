"""The error sources of a modal run and their estimates: axial condensation (a bound before any
run, relative to the motion for a load that starts abruptly), the von Karman strain model
(calibrated against the exact beam: strain_calibration.json), and the step and mode truncation
estimates that a decision's runs measure."""
import json
import math
import os
from functools import lru_cache

import numpy as np

from ..accuracy import ZERO_DEFLECTION, history_error, peak_deflection
from ..body import body_of
from ..modes import SUPPORTS, clamped_free_roots
from ..scenes import Ripple, Slew, SpinUp, TabulatedSpin
from ._choice import ELASTICA, EXACT, ErrorEstimate
from ._numbers import first_frequencies

# RK4 is fourth order: a run at dt / 2 is 2^4 = 16 times closer, so the error of u_dt is 16/15
# of u_dt - u_dt/2.
RICHARDSON_FACTOR = 2**4 / (2**4 - 1)

# Strain model: relative error of the von Karman model against the exact beam, estimated as
#     C1[support] s^2 + C2 s^4 + C3[support] Omega_s^2 w e / (peak deflection / L) + FLOOR
# with s the peak slope, e the axial strain scale rho Omega_s^2 L^2 / 2EA and w the share of the
# spin's load that sets axial waves ringing (1 for a spin from t = 0).  The held pinned beam's
# slope costs more than the cantilever's (its stretch carries the load: von Karman's axial
# strain is what is approximated there); s^4 is the next order; the step-load term covers a spin
# from t = 0, whose axial waves drive a lateral motion of the order of the stretch itself (C3
# per (rad/s)^2: an empirical law of the calibration grid's material); the floor is the
# agreement of the two beams on scenes that barely bend.  The coefficients are data, written by
# their calibration (STRAIN_CALIBRATION_FILE, its provenance inside).
STRAIN_CALIBRATION_FILE = os.path.join(os.path.dirname(__file__), "strain_calibration.json")


def _load_calibration(path=STRAIN_CALIBRATION_FILE):
    with open(path) as f:
        return json.load(f)


_CALIBRATION = _load_calibration()
STRAIN_SLOPE_COEFFICIENT = _CALIBRATION["slope"]
STRAIN_QUARTIC_COEFFICIENT = _CALIBRATION["quartic"]
STRAIN_STEP_LOAD_COEFFICIENT = _CALIBRATION["step_load"]  # per (rad/s)^2
STRAIN_FLOOR = _CALIBRATION["floor"]
# What each kind of scene beyond the paper's (scene_kinds) multiplies that law by: fitted with
# it, the most by which the errors of the kind's calibration scenes exceed the law (at least 1).
# A kind the calibration has no factor for is not trusted to the law at all (an infinite
# estimate: auto runs the exact beam there).
STRAIN_KIND_FACTORS = _CALIBRATION.get("kind_factors", {})
STRAIN_CALIBRATION = ("fitted against the exact beam on the calibration grid of "
                      "sweeps/bench_auto.py")


def write_strain_calibration(slope, quartic, step_load, floor, kind_factors, provenance):
    """Replace the strain model's coefficients and kind factors (sweeps/bench_auto.py
    --calibration --write), ``provenance`` updating the file's own: written to a temporary file
    and renamed, so that a reader never sees half a file."""
    data = dict(_CALIBRATION, slope=slope, quartic=quartic, step_load=step_load, floor=floor,
                kind_factors=kind_factors,
                provenance=dict(_CALIBRATION["provenance"], **provenance))
    temporary = STRAIN_CALIBRATION_FILE + ".tmp"
    with open(temporary, "w") as f:
        json.dump(data, f, indent=2)
        f.write("\n")
    os.replace(temporary, STRAIN_CALIBRATION_FILE)


def axial_condensation_error(scene, u2_peak=0.0):
    """Relative error bound of condensed axial modes (quasi-static: no axial inertia) on a run
    whose probe peaked at ``u2_peak`` (m; 0 before any run: the bound is then relative to the
    ZERO_DEFLECTION floor, the largest it can be).

    The axial modes leave the quasi-static state in three ways: the bending motion drives them at
    its own frequency, (omega_b / omega_a)^2 of their static response (omega_b the first bending
    frequency at speed, at most sqrt(omega_1^2 + Omega_max^2)), and an oscillating load (a
    ripple's centrifugal part at twice its frequency, a base acceleration at its own) likewise;
    the spin-up loads them at its own rate, a smooth ramp of duration T (load_ramp_time) that
    leaves (2 pi / (omega_a T))^2 of it as vibration; and a load that starts abruptly
    (starts_abruptly: a spin already turning at t = 0, a base acceleration) is a step load,
    whose axial waves drive, through the Coriolis force, a lateral swing that condensed modes
    miss altogether: step_ringing_deflection, relative to the motion (the run's peak less that
    swing, not below the floor); the whole bound is then at most 1 (all of the motion).
    """
    w_b, w_a = first_frequencies(scene)
    driven = (w_b**2 + scene.spin.omega_max**2) / w_a**2 + _oscillating_load_share(scene, w_a)
    if not _loaded(scene):
        return driven
    if starts_abruptly(scene):
        swing = step_ringing_deflection(scene)
        motion = max(abs(u2_peak) - swing, ZERO_DEFLECTION * scene.beam.L)
        return min(1.0, driven + swing / motion)
    return driven + (2 * math.pi / (w_a * load_ramp_time(scene))) ** 2


# Bending modes summed in step_ringing_deflection (the k-th carries ~1/k^4 of the first's share
# through its frequency: the first two make 1.34 + 0.06 of the cantilever's 1.40).
RINGING_MODES = 4
_RINGING_XI = np.linspace(0.0, 1.0, 2001)


def step_ringing_deflection(scene):
    """The probe's lateral swing (m) that the axial waves of a step load drive.

    A step load (a spin speed Omega_0 at t = 0, a base acceleration's radial part a) stretches
    the beam to its static axial displacement u1(x) within a period of the axial waves, far
    shorter than a bending period.  Meanwhile the Coriolis force -2 Omega u1' gives every
    point the lateral velocity 2 Omega u1(x), an impulse that leaves bending mode k swinging at
    2 Omega c_k phi_k(probe) / omega_k, with c_k the projection of u1 on phi_k (the tip mass
    weighted in); condensed axial modes start stretched and miss it (their run from rest does
    not move at all).  This sums those swings over RINGING_MODES modes: Omega is the peak speed
    (the ringing lasts), omega_k the bending frequencies at rest (the spin only stiffens), the
    modes the bare beam's.  On constant spins of the paper's beam (Omega 0.5-12 rad/s, L 4-16
    m; the dynamic proposed model at its default modes and step, nothing fitted) the dynamic
    model's peak is 0.98-1.02x this wherever it is below 1e-6 L, and 0.98-1.2x up to 5e-6 L;
    bigger swings leave this linear estimate (0.36-0.97x on cantilevers, 22-107x on pinned
    beams past 1e-5 L), where the bound is 1 all the same: condensation is admitted
    only where the swing is a share of the tolerance of the 1e-6 L floor or of the motion, deep
    in the linear range.
    """
    spin_speed = scene.spin.omega_max
    if spin_speed == 0.0:
        return 0.0  # no Coriolis force: the axial waves stay axial
    from ..drive import drive_history

    speed0 = float(drive_history(scene, np.zeros(1))[0, 0])
    radial = math.hypot(scene.base.ax, scene.base.ay) if _moving_base(scene) else 0.0
    beam, body, xi = scene.beam, body_of(scene), _RINGING_XI
    delta = body.hub_ratio
    mu = body.tip_mass_ratio if scene.support == "cantilever" else 0.0
    # u1 / L per load: f'' = -(load per rho L^2 / EA); free end (cantilever, with the tip mass's
    # pull) or held end (pinned).
    if scene.support == "cantilever":
        f_spin = delta * (xi - xi**2 / 2) + (xi - xi**3 / 3) / 2 + mu * (1 + delta) * xi
        f_base = xi - xi**2 / 2 + mu * xi
    else:
        f_spin = (delta / 2 + 1 / 6) * xi - delta * xi**2 / 2 - xi**3 / 6
        f_base = (xi - xi**2) / 2
    u1 = beam.L * (speed0**2 * f_spin + radial / beam.L * f_base) / beam.c_axial
    phi, tip, probe, roots = _ringing_basis(scene.support)
    weights = np.trapezoid(phi * u1[:, None], xi, axis=0) + mu * tip * u1[-1]
    norms = np.trapezoid(phi**2, xi, axis=0) + mu * tip**2
    frequencies = first_frequencies(scene)[0] * (roots / roots[0]) ** 2
    return float(2 * spin_speed * np.sum(np.abs(weights / norms) * probe / frequencies))


@lru_cache(maxsize=None)
def _ringing_basis(support):
    """The bare beam's bending modes on _RINGING_XI, at the tip and at the probe, and their
    eigenvalue roots (RINGING_MODES of them): the support's alone, so made once (four fifths of
    a step_ringing_deflection, which every default run of a scene that starts abruptly asks
    for).  Read only."""
    shape = SUPPORTS[support]
    phi = shape.bending(_RINGING_XI, RINGING_MODES)
    tip = shape.bending(np.ones(1), RINGING_MODES)[0]
    probe = np.abs(shape.bending(np.array([shape.probe_xi]), RINGING_MODES)[0])
    roots = (clamped_free_roots(RINGING_MODES) if support == "cantilever"
             else math.pi * np.arange(1, RINGING_MODES + 1))
    for array in (phi, tip, probe, roots):
        array.flags.writeable = False
    return phi, tip, probe, roots


def _loaded(scene):
    return scene.spin.omega_max > 0 or _moving_base(scene)


def _moving_base(scene):
    return scene.base is not None and not scene.base.is_rest


def _oscillating_load_share(scene, w_a):
    """(f / omega_a)^2 of the oscillating loads (at most 1): the ripple's centrifugal load at twice
    its frequency, the base acceleration at its own (0 for the paper's scenes)."""
    share = 0.0
    if isinstance(scene.spin, Ripple) and scene.spin.amplitude > 0:
        share += (2 * scene.spin.frequency / w_a) ** 2
    if _moving_base(scene):
        share += (scene.base.frequency / w_a) ** 2
    return min(1.0, share)


def starts_abruptly(scene):
    """True if the drive is a step load at t = 0: the spin turns already (a ConstantSpin, a
    Ripple with T_s = 0, a TabulatedSpin with omega(0) > 0) or the base accelerates (a(0) is the
    whole amplitude, cos 0 = 1, whatever the frequency: a slow a cos(f t) is a step all the
    same, and f only sets how the load goes on, (f / omega_a)^2 in the condensation bound; what
    the step costs the condensed model is the swing step_ringing_deflection gives its radial
    part, small beside the bending the base drives directly).  The spin-up, the slew and a
    ripple with T_s > 0 start from rest with no jerk; a table from omega(0) = 0 starts as
    smoothly as its spline does (load_ramp_time).
    """
    spin = scene.spin
    if _moving_base(scene):
        return True
    if isinstance(spin, (SpinUp, Slew)):
        return False
    if isinstance(spin, TabulatedSpin):
        return spin.omega[0] > 0
    return spin.T_s <= 0 and spin.omega_s > 0  # ConstantSpin, Ripple


# Samples per spline piece where a table's fastest rate of spin is looked for.
TABLE_RATE_SAMPLES = 64


def load_ramp_time(scene):
    """The duration T of the smooth ramp that loads the beam as fast as the spin does: T_s of a
    spin-up, a slew (each ramp) and a ripple's spin-up factor; for a table, 2 omega_max / max
    |omega'| (the spin-up of eq. 42 reaches its Omega_s at a peak rate 2 Omega_s / T_s), its rate
    sampled TABLE_RATE_SAMPLES times a piece."""
    spin = scene.spin
    if not isinstance(spin, TabulatedSpin):
        return float(spin.T_s)
    from ..drive import drive_history

    times = np.linspace(0.0, spin.times[-1], TABLE_RATE_SAMPLES * (spin.times.size - 1) + 1)
    rate = float(np.abs(drive_history(scene, times)[:, 1]).max())
    return 2 * float(spin.omega.max()) / rate if rate > 0 else np.inf


def peak_slope(support, u2_peak, length):
    """The largest slope of the beam when its first bending mode puts u2_peak at the probe."""
    return _slope_per_probe_deflection(support) * abs(u2_peak) / length


@lru_cache(maxsize=None)
def _slope_per_probe_deflection(support):
    """max |phi_1,xi| / |phi_1(probe)| of the first bending mode (1.38 cantilever, pi pinned)."""
    xi = np.linspace(0.0, 1.0, 401)
    shape = SUPPORTS[support]
    slope = np.abs(shape.bending(xi, 1, derivative=1)[:, 0]).max()
    return slope / abs(float(shape.bending(np.array([shape.probe_xi]), 1)[0, 0]))


def axial_strain_scale(scene):
    """rho Omega^2 L^2 / 2EA = Omega^2 / (2 c_a) at the peak speed: the centrifugal stretch of the
    spinning beam, the order of the terms in which the exact and the von Karman beams differ."""
    return scene.spin.omega_max**2 / (2 * scene.beam.c_axial)


def step_load_share(scene):
    """The share of the load that leaves axial waves ringing: 1 for a load that starts abruptly
    (starts_abruptly), (2 pi / (omega_a T))^2 (at most 1) for a smooth ramp of duration T
    (load_ramp_time), 0 for a beam left at rest."""
    if not _loaded(scene):
        return 0.0
    if starts_abruptly(scene):
        return 1.0
    return min(1.0, (2 * math.pi / (first_frequencies(scene)[1] * load_ramp_time(scene))) ** 2)


def strain_measures(scene, u2_peak):
    """(peak squared slope, Omega^2 x step-load share x axial strain scale / (peak deflection
    / L), in (rad/s)^2) of a modal run: what strain_model_error reads.  Omega is the peak speed;
    a base acceleration a adds its own load as the spin speed whose centrifugal load at the tip,
    Omega^2 L, is |a| (its step starts axial waves as a spin from t = 0 does)."""
    length = scene.beam.L
    relative_peak = max(abs(u2_peak) / length, ZERO_DEFLECTION)
    speed2 = scene.spin.omega_max**2
    if _moving_base(scene):
        base = scene.base
        speed2 += math.sqrt(base.ax**2 + base.ay**2 + base.az**2) / length
    return (peak_slope(scene.support, u2_peak, length) ** 2,
            speed2 * step_load_share(scene) * (speed2 / (2 * scene.beam.c_axial))
            / relative_peak)


@lru_cache(maxsize=4096)
def scene_kinds(scene):
    """What ``scene`` adds to the paper's beam spun up or at constant speed, at rest otherwise
    (the scenes the strain law is fitted on): each a kind with its own calibrated factor."""
    kinds = [name for name, value in (("hub radius", scene.hub_radius),
                                      ("tip mass", scene.tip_mass),
                                      ("tip inertia", scene.tip_inertia),
                                      ("damping", scene.damping_ratio)) if value]
    if scene.bending != "chordwise":
        kinds.append(f"{scene.bending} bending")
    if scene.spin.kind not in ("spin_up", "constant"):
        kinds.append(f"{scene.spin.kind} spin")
    if _moving_base(scene):
        kinds.append("base acceleration")
    return tuple(kinds)


def kind_factor(scene):
    """The factor of the strain law for ``scene``: the largest of its kinds' (1 for none; inf
    for a kind the calibration did not reach)."""
    return max((STRAIN_KIND_FACTORS.get(kind, math.inf) for kind in scene_kinds(scene)),
               default=1.0)


def calibration_basis(scene):
    """"calibrated" on the scenes the strain law is fitted on, else "calibrated per kind: " and
    each kind's factor (or "not calibrated" for a kind without one)."""
    kinds = scene_kinds(scene)
    if not kinds:
        return "calibrated"
    return "calibrated per kind: " + ", ".join(
        f"{kind} x{STRAIN_KIND_FACTORS[kind]:.3g}" if kind in STRAIN_KIND_FACTORS
        else f"{kind} not calibrated" for kind in kinds)


def scene_strain_error(scene, u2_peak):
    """strain_model_error of a modal run of ``scene`` whose probe peaked at u2_peak, times the
    factor of its kinds (kind_factor)."""
    error = strain_model_error(scene.support, *strain_measures(scene, u2_peak))
    return error * kind_factor(scene)


def strain_model_error(support, peak_squared_slope, step_load_ratio=0.0):
    """Relative error of the von Karman strain model against the exact beam, from a run's
    strain_measures, with the coefficients calibrated against the exact beam
    (STRAIN_CALIBRATION).  No modal refinement reduces it: where it and the modal estimates
    exceed the tolerance, the exact beam runs instead."""
    s2 = float(peak_squared_slope)
    return (STRAIN_SLOPE_COEFFICIENT[support] * s2 + STRAIN_QUARTIC_COEFFICIENT * s2**2
            + STRAIN_STEP_LOAD_COEFFICIENT[support] * float(step_load_ratio) + STRAIN_FLOOR)



# The elastica's shadow has this many modes fewer (sweepbeam/auto/_flow.elastica_flow).
ELASTICA_SHADOW_MODES = 2


def stretch_error(scene, u2_peak, oscillation=0.0):
    """Relative error of the elastica's probe u2 (a fraction of its peak ``u2_peak``, m) from
    the stretch it neglects (docs/elastica.md, "The stretch"):

        e (1 + omega t_end max(s, a)) + (for a load that starts abruptly) the axial waves' swing

    with e = rho Omega^2 L^2 / 2EA the spinning bar's axial strain at its root at the peak speed
    (axial_strain_scale), s = u2_peak / L the swing, a the run's ``oscillation`` (its
    oscillating share, :func:`oscillating_share`) and omega the first bending frequency at speed
    (at most sqrt(omega_1^2 + Omega_max^2)).  The stretched beam is longer by at most a share
    e, so its positions move by up to e of the swing (the first term), and the stretch shifts
    the bending frequency by a share of e, so the oscillation drifts in phase over the run (the
    second): by a share that grows with the swing at a large one, on all that oscillates at a
    small one (a table's deceleration leaves the beam swinging about a small deflection).  An
    envelope measured, not derived: on the spin-ups of sweeps/elastica_convergence.py (fitted
    on its three, held by its held-out blade at 1.1-1.5x) and on a table's validation scene
    (1.0x), the elastica's error against the exact beam less its error against the same beam
    made 4x stiffer axially.  A load that starts abruptly (a spin turning at t = 0, a base
    acceleration) rings the axial waves an inextensible beam cannot have, whose Coriolis force
    drives the lateral swing step_ringing_deflection gives: relative to the rest of the
    motion, as the condensation bound takes it (at most 1: all of it)."""
    w_b, _ = first_frequencies(scene)
    length, speed = scene.beam.L, scene.spin.omega_max
    swing = abs(u2_peak) / length
    drift = axial_strain_scale(scene) * (1.0 + math.sqrt(w_b**2 + speed**2) * scene.t_end
                                         * max(swing, oscillation))
    if not (_loaded(scene) and starts_abruptly(scene)):
        return drift
    ringing = step_ringing_deflection(scene)
    motion = max(abs(u2_peak) - ringing, ZERO_DEFLECTION * length)
    return min(1.0, drift + ringing / motion)


def oscillating_share(scene, u2, interval):
    """The largest distance of the probe's history ``u2`` (sampled every ``interval`` s) from its
    centred running mean over one period of the first bending frequency at speed, over its
    peak: the share of the motion that oscillates about the slowly moving deflection (1 where
    the run is too short to tell, or did not move)."""
    u2 = np.asarray(u2, dtype=float)
    w_b, _ = first_frequencies(scene)
    # odd, so that the mean of a window is centred on a sample
    window = 2 * int(round(math.pi / math.hypot(w_b, scene.spin.omega_max) / interval)) + 1
    peak = float(np.max(np.abs(u2))) if u2.size else 0.0
    if u2.size < 3 * window or not peak > 0.0:
        return 1.0
    sums = np.concatenate(([0.0], np.cumsum(u2)))
    mean = (sums[window:] - sums[:-window]) / window  # mean[i] of u2[i : i + window]
    half = window // 2
    inner = u2[half:half + mean.size]
    return float(np.max(np.abs(inner - mean)) / peak)


def step_error(main, fine, length):
    """Richardson: RK4 at dt / 2 is 16 times closer, so main's error is 16/15 of the change."""
    return history_error(main, fine, length) * RICHARDSON_FACTOR


def estimate(scene, main, decision, source, peak=None, oscillation=None):
    """The ErrorEstimate of a run ``main`` of ``decision``'s choice: the decision's step and
    truncation (for the exact beam: mesh) estimates, the condensation bound and the strain
    measure of this run (none for the exact beam, which has no strain model to be off).
    ``peak``: main's peak deflection, ``oscillation`` an elastica run's oscillating_share, if
    the caller has them (a share of a warm call)."""
    if decision.choice.formulation == EXACT:
        return ErrorEstimate(decision.step_error, decision.modes_error, 0.0, 0.0,
                             f"the exact beam's mesh at {decision.choice.elements} elements "
                             f"(docs/exact.md), {source}", decision.modal_strain)
    if decision.choice.formulation == ELASTICA:
        peak = peak_deflection(main) if peak is None else peak
        if oscillation is None:
            oscillation = oscillating_share(scene, main.u2_probe.values,
                                            main.attrs["dt"] * main.attrs["output_every"])
        n = decision.choice.modes[0]
        return ErrorEstimate(decision.step_error, decision.modes_error, 0.0,
                             stretch_error(scene, float(peak), oscillation),
                             f"shadow run ({n - ELASTICA_SHADOW_MODES} modes), {source}",
                             decision.modal_strain)
    peak = peak_deflection(main) if peak is None else peak
    return _modal_estimate(scene, decision, decision.choice.axial == "condensed", source,
                           float(peak))


# A warm call of a scene decided before has the decision's run again, to the same bits, and so
# the same peak: what follows from (scene, decision, peak) alone is remembered.
@lru_cache(maxsize=4096)
def _modal_estimate(scene, decision, condensed, source, peak):
    axial = axial_condensation_error(scene, peak) if condensed else 0.0
    strain = scene_strain_error(scene, peak)
    return ErrorEstimate(decision.step_error, decision.modes_error, axial, strain, source)

