"""Automatic model choice at a tolerance (issue 12): the cheapest modal model that meets it.

Per scene the chooser picks the mode counts, the axial model ("condensed" or "dynamic"), the
integrator and its step, and whether to run kernels compiled for the mode counts, and it says
what it chose (:attr:`ModelChoice.name`) and how far it believes the run is from the converged
modal solution (:class:`ErrorEstimate`, relative to the probe's peak).

The error of a run has four sources; each has its own estimate here:

- **step** (RK4, fourth order): step halving.  The same model at dt / 2 is 16 times closer, so
  16/15 (u_dt - u_dt/2) is the run's error (Richardson).  The step is the largest stable one
  (RK4_STABILITY_SHARE of RK4's limit on the model's highest frequency), halved until that fits.
- **mode truncation**: two one-mode-richer shadow runs (one more axial mode, one more bending
  mode) against the candidate at the same step; the sum of what they move estimates what the
  missing modes carry, and the count whose shadow moves more is raised until it fits.
- **axial condensation**: the quasi-static axial modes miss the axial inertia, a relative error
  bounded by :func:`axial_condensation_error`: (omega_b / omega_a)^2 plus the spin-up's share,
  and for a load that starts abruptly (:func:`starts_abruptly`: a spin turning at t = 0, a base
  acceleration) the lateral swing its axial waves drive through the Coriolis force
  (:func:`step_ringing_deflection`) relative to the motion.  A bound, not a measure: on
  example 1 it gives 8.8e-5 against the 2.6e-5 measured (1.5e-5 m of 0.577 m, formulations.py);
  sweeps/bench_auto.py prints it against dynamic runs.  A step load's bound needs the motion,
  hence a run: decide_modal tries the condensed model there and keeps it if its whole estimate
  meets the tolerance (a spin from rest whose only motion is that swing, a few 1e-9 L, is
  3-5e-3 off against the 1e-6 L floor: condensed at 10-40 ms rather than dynamic at ~1 ms).
- **strain model**: :func:`strain_model_error`, from two measures of the chosen modal run: its
  peak squared slope (von Karman drops relative terms of that order) and the axial strain scale
  rho Omega_s^2 L^2 / 2EA over the peak deflection / L, weighted by the share of the load that
  sets axial waves ringing (the exact and the von Karman beams differ by terms of the order of
  the stretch, which matter where the lateral motion is that small: spins from t = 0).  Its
  coefficients are calibrated against the exact beam on the calibration grid of
  sweeps/bench_auto.py and validated on its validation grid, which they were not fitted on:
  the paper's beam, spun up or at constant speed.  Beyond those scenes (:func:`calibration_basis`:
  a hub, a tip body, damping, flapwise bending, a slew, ripple or table, a moving base) the same
  law runs at the peak speed with a base acceleration's load added, widened by
  EXTRAPOLATION_FACTOR, and the attrs say "extrapolated: <what>".
  Where this estimate and the modal ones are over the tolerance (or the modal model diverges),
  no modal refinement can help: auto runs the exact beam (formulation "exact", sweepbeam/exact.py)
  and estimates its error by step halving (generalized-alpha is second order) plus its mesh
  error at the defaults (docs/exact.md).

The relative error of a history u against a reference r is max_t |u - r| / max_t |r| on their
common samples: it bounds the error of the peak too (| max|u| - max|r| | <= max |u - r|).

Cost.  A decision runs modal candidates and their shadows, then the step ladder of the chosen mode
set (generic kernels, which need no compilation); the chosen run is one of those runs.  It is
cached under the scene's dimensionless numbers (:func:`decision_key`: the spin-up's numbers over
the first frequencies with the tip body, the drive's (:func:`drive_numbers`) and the body): a
scene like one decided before runs the choice once and reuses the decision's step and truncation
estimates, after checking that its peak deflection over L is the decision's to the tolerance
(else it is decided afresh).
"""
import math
import time
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from scipy.linalg import eigh

from .body import PAPER_BODY, body_of, first_bending_eigenvalue
from .modes import SUPPORTS, clamped_free_roots
from .scenes import Ripple, Slew, SpinUp, TabulatedSpin, as_modes
from .steps import DEFAULT_OUTPUT_INTERVAL, RK4_STABILITY_LIMIT, scene_step_frequencies
from ._validation import DEFAULT_MAX_STEPS, positive_finite

AUTO = "auto"  # the formulation name that asks for a choice
EXACT = "exact"  # formulations.EXACT (not imported: formulations imports the kernels)
# The integrator is RK4 throughout.  At a tolerance tau over N periods of the response, RK4's
# phase error N (omega dt)^4 / 120 allows omega dt ~ (120 tau / N)^(1/4), Newmark's
# N (omega dt)^2 / 12 only (12 tau / N)^(1/2): 0.3 against 0.035 at 1 % over 100 periods, and
# a Newmark step costs more (Newton iterations).  Newmark would win only where RK4's stability
# limit sits far below that accuracy step, i.e. with dynamic axial modes, whose vibration is
# then the motion to resolve (spins started at t = 0): not tried yet.
DEFAULT_TOLERANCE = 0.01
# Below 1e-6 the modal model's own fidelity (condensation, round-off over 1e5 steps) is the
# floor; above a half, "within tolerance" would not say the run resembles the beam at all.
TOLERANCE_RANGE = (1e-6, 0.5)
# Shares of the tolerance that each refinable source may spend.  Their sum, 0.8, leaves the
# run within tolerance when the estimate is optimistic by up to 1.25x.  (They were 0.25, 0.2,
# 0.05 until a first look at 8 validation scenes showed auto 10x dearer than the oracle with
# actual/estimate at most 1.5, and the axial share went to 0.1 when the condensation bound,
# 1e5-1e6 times the condensation error measured on smooth spin-ups, sent a 16 m beam at
# 12 rad/s to dynamic axial modes: say so when quoting the validation.)
STEP_SHARE = 0.3
MODES_SHARE = 0.4
AXIAL_SHARE = 0.1
# The strain model may spend what the modal estimates leave of the tolerance (0.2 of it when
# each spends its whole share, usually more): where the whole estimate is over the tolerance,
# the exact beam runs instead, since no modal refinement reduces the strain model's error.
# RK4 is fourth order: a run at dt / 2 is 2^4 = 16 times closer, so the error of u_dt is 16/15
# of u_dt - u_dt/2.
RICHARDSON_FACTOR = 2**4 / (2**4 - 1)
# The step ladder: the output interval times 2, 4 ... above it, divided by 1, 2, 3 ... below it
# (so the samples of every run are samples of the runs at half its step, and histories compare
# sample by sample).
MAX_STEP_DOUBLINGS = 2   # simulate may step up to 4 output intervals (0.04 s by default)
MAX_STEP_DIVISIONS = 4096
# RK4 steps beyond this fraction of its stability limit on the highest frequency are not tried.
# Near the limit RK4 damps the highest modes rather than amplifying them (|R(i omega dt)| < 1
# below 2.83), and they carry little of the probe's motion; step halving checks the rest.
RK4_STABILITY_SHARE = 0.9
# Mode counts are refined one direction at a time (axial or bending, whichever shadow moves the
# probe more), from FIRST_MODES up to MAX_COUNT each: on example 1 the axial count decides
# ((4,3,4,3) is 5.8e-4 from a 7,8,7,8 run, (2,5,2,5) 4.4e-3), on example 2 both do.
FIRST_MODES = (1, 2)
MAX_COUNT = 10
# The largest ratio of successive truncation moves trusted as a convergence rate: the tail
# bound move / (1 - r) is then at most 10 moves.
MAX_MODE_RATIO = 0.9
# The rate given to the first move (no previous one to measure it against).
FIRST_MODE_RATIO = 0.9
# A history smaller than this (times L) counts as zero: relative errors of a beam that barely
# moves are measured against this scale instead (1e-6 L is 10 um on a 10 m beam).
ZERO_DEFLECTION = 1e-6
# A cold compilation of the loop specialized for one mode set, by axial model, and what it saves
# per RK4 step.  Measured by `NUMBA_CACHE_DIR=$(mktemp -d) python sweeps/bench_auto.py
# --compile-cost` (modes 3,3,3,3, example 1; the generic loop compiled first, so that only the
# specialization is timed; the saving is the best of 5 kernel times of 15 000 condensed and of
# 840 000 dynamic steps), three times on the 2-core machine loaded by other jobs (load 3-4):
# condensed 116, 102 and 77 s, dynamic 42, 68 and 30 s; saving 3.2-7.1 us a step either way
# (generic 4-9 us, specialized 0.5-1.7 us; the load moves both).  A further mode set, with what
# the specialized loops share compiled already, took 45 s condensed and 33 s dynamic.  The
# constants are the cold means: a specialized loop pays after ~2e7 condensed or ~1e7 dynamic
# steps, hours of one scene, so a call specializes on its workload alone only for very long
# runs, and otherwise where the loop is compiled already.  (On a quiet machine the lead measured
# 41 s for the condensed loop after the cut of kernels/integrators.rk4_step and
# kernels/drive.py; the load stretches the compilation and the kernel alike, so their ratio,
# which is what the rule reads, holds roughly.)
COMPILE_COST = {"condensed": 100.0, "dynamic": 45.0}
SPECIALIZED_SAVING_PER_STEP = 5e-6
# Strain model: relative error of the von Karman model against the exact beam, estimated as
#     C1[support] s^2 + C2 s^4 + C3[support] Omega_s^2 w e / (peak deflection / L) + FLOOR
# with s the peak slope, e the axial strain scale rho Omega_s^2 L^2 / 2EA and w the share of the
# spin's load that sets axial waves ringing (1 for a spin from t = 0).  Fitted (`python
# sweeps/bench_auto.py --calibration`, a linear programme: the least-overestimating upper
# envelope) on the calibration grid only, so that the validation grid tests them on scenes they
# never saw.  The held pinned beam's slope costs ~3x the cantilever's (its stretch carries the
# load: von Karman's axial strain is what is approximated there); s^4 is the next order, seen on
# a 12 m cantilever swinging 0.4 L; the step-load term covers a spin from t = 0, whose axial
# waves drive a lateral motion of the order of the stretch itself: the modal models are 0.1-11 %
# off the exact beam there whatever the deflection, growing as Omega_s^2 at a given ratio
# (C3 per (rad/s)^2: an empirical law of the calibration grid's material, the paper's); the floor
# is the agreement of the two beams on scenes that barely bend (2-3e-4).
STRAIN_SLOPE_COEFFICIENT = {"cantilever": 0.729, "pinned": 2.33}
STRAIN_QUARTIC_COEFFICIENT = 1.16
STRAIN_STEP_LOAD_COEFFICIENT = {"cantilever": 2.73e-3, "pinned": 7.61e-4}  # per (rad/s)^2
STRAIN_FLOOR = 2.7e-4
STRAIN_CALIBRATION = ("fitted against the exact beam on the calibration grid of "
                      "sweeps/bench_auto.py")
# Beyond the calibrated scenes (a hub, a tip body, damping, flapwise bending, a slew, ripple or
# table, a moving base: calibration_basis) the strain estimate is the same law, widened by this
# factor: no exact-beam comparison set its coefficients there.  2 keeps it above the actual
# error where the law holds to within the 1.5x optimism seen on the validation grid (README),
# and costs only scenes near the tolerance a move to the exact beam, which carries the body and
# the drive.  Damping only lowers the response: the undamped law stands for it.
EXTRAPOLATION_FACTOR = 2.0
# The linear modal model whose first eigenvalues give the frequencies of a beam with a tip body:
# 6 clamped-free modes put the first bending eigenvalue within ~1e-6 of its converged value with
# a tip mass (their convergence is monotone from above, Rayleigh-Ritz), well below the 3 digits
# of a decision key.
FREQUENCY_MODES = 6
# The exact beam: its defaults (16 elements, a step of 0.025 rad of the first bending frequency at
# speed) are within 5.4e-5 of a 4x finer mesh and step where the beam swings less than ~0.6 L,
# and a 14 m cantilever swinging 0.87 L is 4e-4 off at 16 elements (docs/exact.md): beyond
# EXACT_LARGE_SWING of L it runs EXACT_LARGE_SWING_ELEMENTS, whose order ~5 convergence puts the
# mesh error near 1e-5 there.  A spin from t = 0 (step_load_share over a half) runs them too: the
# axial waves of its step load are resolved differently by 16 and 32 elements, up to 6 % of the
# tiny lateral motion they drive apart (a 6 m cantilever at 7 rad/s, measured).
# EXACT_MESH_ERROR bounds the mesh's part of the error otherwise.
EXACT_LARGE_SWING = 0.5
EXACT_LARGE_SWING_ELEMENTS = 32
EXACT_MESH_ERROR = 1e-4
# generalized-alpha is second order: a run at dt / 2 is 4 times closer, so the error of u_dt is
# 4/3 of u_dt - u_dt/2.
EXACT_RICHARDSON_FACTOR = 2**2 / (2**2 - 1)
# Halvings of the exact beam's default step tried before the estimate stands as it is.
EXACT_MAX_HALVINGS = 3


def check_tolerance(tolerance):
    low, high = TOLERANCE_RANGE
    value = positive_finite("tolerance", tolerance)
    if not low <= value <= high:
        raise ValueError(f"tolerance must be a relative error in [{low:g}, {high:g}]; "
                         f"got {tolerance!r}")
    return value


def mode_set(support, mu1, mu2):
    """(mu1, mu2, nu1, nu2) with the strain functions each support needs (nu2 = mu2; nu1 = mu1
    on the cantilever, mu1 + 1 on the pinned beam for its constant strain)."""
    return (mu1, mu2, mu1 + (1 if support == "pinned" else 0), mu2)


@dataclass(frozen=True)
class ModelChoice:
    formulation: str
    modes: tuple
    axial: str
    integrator: str
    dt: float
    specialize: bool = False
    elements: object = None  # the exact beam's mesh (None: its default)

    @property
    def name(self):
        """e.g. 'proposed modes=2,3,2,3 axial=condensed rk4 dt=0.02' or 'exact elements=16
        generalized_alpha dt=0.00333333'; specialization is how it runs (same bits), not which
        model it is, so it is not in the name."""
        if self.formulation == EXACT:
            return f"exact elements={self.elements} {self.integrator} dt={self.dt:.6g}"
        return (f"{self.formulation} modes={','.join(map(str, self.modes))} axial={self.axial} "
                f"{self.integrator} dt={self.dt:.6g}")

    def simulate_options(self):
        if self.formulation == EXACT:
            return dict(formulation=EXACT, elements=self.elements, dt=self.dt)
        return dict(formulation=self.formulation, modes=self.modes, axial=self.axial,
                    integrator=self.integrator, dt=self.dt, specialize=self.specialize)


@dataclass(frozen=True)
class ErrorEstimate:
    """Relative error estimates of one run (to its probe's peak)."""

    step: float
    modes: float
    axial: float
    strain: float
    modes_source: str  # "shadow run" or "decision cache"; for the exact beam, its mesh
    # For the exact beam: the modal model's strain estimate that sent the scene to it.
    modal_strain: float = float("nan")

    @property
    def modal(self):
        """What a richer modal model at a finer step would remove: step + modes + axial."""
        return self.step + self.modes + self.axial

    @property
    def total(self):
        return self.modal + self.strain


# --- the scene's dimensionless numbers --------------------------------------------------------

def _first_bending_root(support):
    return float(clamped_free_roots(1)[0]) if support == "cantilever" else math.pi


def _first_axial_wavenumber(support):
    return math.pi / 2 if support == "cantilever" else math.pi


@lru_cache(maxsize=4096)
def first_frequencies(scene):
    """(first bending at rest, first axial) frequencies of the scene (rad/s), with its tip body.

    The bare beam's are closed forms; a tip mass or inertia lowers them, and they are then the
    lowest eigenvalues of the linear modal model with the body (FREQUENCY_MODES of each kind,
    whose first eigenvalue is converged far below the 3 digits a decision key keeps).  A hub,
    damping and the bending plane leave the frequencies at rest as they are (omega_1 is the
    undamped one, as in the damping's definition, sweepbeam/body.py).
    """
    body = body_of(scene)
    if not (body.tip_mass_ratio or body.tip_inertia_ratio):
        beam = scene.beam
        w_b = _first_bending_root(scene.support) ** 2 * math.sqrt(beam.c_bending)
        w_a = _first_axial_wavenumber(scene.support) * math.sqrt(beam.c_axial)
        return w_b, w_a
    lam_b, lam_a = _first_eigenvalues(scene.support, body.tip_mass_ratio, body.tip_inertia_ratio)
    return math.sqrt(lam_b * scene.beam.c_bending), math.sqrt(lam_a * scene.beam.c_axial)


@lru_cache(maxsize=256)
def _first_eigenvalues(support, tip_mass_ratio, tip_inertia_ratio):
    """(lambda_b, lambda_a): omega^2 per c_b and per c_a of the first bending and axial modes."""
    from .formulations import build_model

    body = PAPER_BODY._replace(tip_mass_ratio=tip_mass_ratio, tip_inertia_ratio=tip_inertia_ratio)
    model = build_model(support, "linear", *mode_set(support, FREQUENCY_MODES, FREQUENCY_MODES),
                        True, body=body)
    return (first_bending_eigenvalue(model.k2, model.m22),
            float(eigh(model.k1, model.m11, eigvals_only=True)[0]))


def _rounded(values):
    return tuple(float(f"{v:.3g}") for v in values)


def scene_numbers(scene):
    """(Omega_s/omega_1, T_s omega_1, t_end omega_1, omega_a1/omega_1): with the support, the
    numbers that fix the dimensionless problem of a spin-up of the paper's beam (the deflection
    over L then follows); drive_numbers and the body add the rest."""
    w_b, w_a = first_frequencies(scene)
    return (scene.spin.omega_s / w_b, scene.spin.T_s * w_b, scene.t_end * w_b, w_a / w_b)


def drive_numbers(scene):
    """The dimensionless drive beyond (Omega_s, T_s): the spin's kind and its other parameters
    (speeds over omega_1, times and rates times or over omega_1, the ripple's amplitude), and the
    base acceleration over L omega_1^2 with its frequency over omega_1; () for the paper's."""
    w_b = first_frequencies(scene)[0]
    spin, numbers = scene.spin, ()
    if isinstance(spin, Slew):
        numbers = ("slew", spin.T_coast * w_b)
    elif isinstance(spin, Ripple):
        numbers = ("ripple", spin.amplitude, spin.frequency / w_b)
    elif isinstance(spin, TabulatedSpin):
        numbers = ("tabulated",) + _rounded(spin.times * w_b) + _rounded(spin.omega / w_b)
    base = scene.base
    if base is not None and not base.is_rest:
        scale = scene.beam.L * w_b**2
        numbers += ("base",) + _rounded((base.ax / scale, base.ay / scale, base.az / scale,
                                         base.frequency / w_b))
    return tuple(_rounded([v])[0] if isinstance(v, float) else v for v in numbers)


# The functions of a scene alone below are remembered (scenes are frozen, hashable values): a
# warm call of a scene decided before repeats none of their work (sweeps/bench_whole_calls.py).
@lru_cache(maxsize=4096)
def decision_key(scene, tolerance, max_dt):
    """Scenes whose numbers (spin-up, drive, body) agree to 3 significant digits share a
    decision.  The paper's scenes keep the key they had (support, numbers, tolerance, max_dt)."""
    key = (scene.support, _rounded(scene_numbers(scene)), float(f"{tolerance:.3g}"), max_dt)
    body = body_of(scene)
    extra = drive_numbers(scene)
    if body != PAPER_BODY:
        extra += ("body",) + _rounded(body[:4]) + (body.bending,)
    return key + extra if extra else key


# --- the error sources -------------------------------------------------------------------------

def relative_error(u, reference, length, every=1):
    """max |u - reference| / max |reference| where both are sampled (u at every ``every``-th
    sample of the reference, over the samples both have); inf if u has a NaN (diverged)."""
    u, reference = np.asarray(u), np.asarray(reference)
    r = reference[::every]
    n = min(u.size, r.size)
    scale = max(float(np.nanmax(np.abs(reference))), ZERO_DEFLECTION * length)
    d = np.abs(u[:n] - r[:n])
    return float(np.inf if np.isnan(d).any() else d.max() / scale)


def history_error(run, reference, length):
    """relative_error of two simulate Datasets whose sample intervals are multiples."""
    every = int(round(_sample_interval(run) / _sample_interval(reference)))
    if every < 1:
        raise ValueError("the reference must be sampled at least as often as the run")
    return relative_error(run.u2_probe.values, reference.u2_probe.values, length, every)


def _sample_interval(ds):
    return ds.attrs["dt"] * ds.attrs["output_every"]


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
    from .drive import drive_history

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
    shape = SUPPORTS[scene.support]
    phi = shape.bending(xi, RINGING_MODES)
    tip = shape.bending(np.ones(1), RINGING_MODES)[0]
    probe = np.abs(shape.bending(np.array([shape.probe_xi]), RINGING_MODES)[0])
    weights = np.trapezoid(phi * u1[:, None], xi, axis=0) + mu * tip * u1[-1]
    norms = np.trapezoid(phi**2, xi, axis=0) + mu * tip**2
    roots = (clamped_free_roots(RINGING_MODES) if scene.support == "cantilever"
             else math.pi * np.arange(1, RINGING_MODES + 1))
    frequencies = first_frequencies(scene)[0] * (roots / roots[0]) ** 2
    return float(2 * spin_speed * np.sum(np.abs(weights / norms) * probe / frequencies))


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
    from .drive import drive_history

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
def calibration_basis(scene):
    """"calibrated" for the scenes the strain model's coefficients were fitted and validated on
    (the paper's beam, spun up or at constant speed, at rest otherwise), else "extrapolated: "
    and what lies beyond them (the estimate is then widened by EXTRAPOLATION_FACTOR)."""
    beyond = [name for name, value in (("hub radius", scene.hub_radius),
                                       ("tip mass", scene.tip_mass),
                                       ("tip inertia", scene.tip_inertia),
                                       ("damping", scene.damping_ratio)) if value]
    if scene.bending != "chordwise":
        beyond.append(f"{scene.bending} bending")
    if scene.spin.kind not in ("spin_up", "constant"):
        beyond.append(f"{scene.spin.kind} spin")
    if _moving_base(scene):
        beyond.append("base acceleration")
    return "extrapolated: " + ", ".join(beyond) if beyond else "calibrated"


def scene_strain_error(scene, u2_peak):
    """strain_model_error of a modal run of ``scene`` whose probe peaked at u2_peak, widened by
    EXTRAPOLATION_FACTOR beyond the calibrated scenes (calibration_basis)."""
    error = strain_model_error(scene.support, *strain_measures(scene, u2_peak))
    return error if calibration_basis(scene) == "calibrated" else EXTRAPOLATION_FACTOR * error


def strain_model_error(support, peak_squared_slope, step_load_ratio=0.0):
    """Relative error of the von Karman strain model against the exact beam, from a run's
    strain_measures, with the coefficients calibrated against the exact beam
    (STRAIN_CALIBRATION).  No modal refinement reduces it: where it and the modal estimates
    exceed the tolerance, the exact beam runs instead."""
    s2 = float(peak_squared_slope)
    return (STRAIN_SLOPE_COEFFICIENT[support] * s2 + STRAIN_QUARTIC_COEFFICIENT * s2**2
            + STRAIN_STEP_LOAD_COEFFICIENT[support] * float(step_load_ratio) + STRAIN_FLOOR)


# --- the step and the specialisation -----------------------------------------------------------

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


_COMPILED = {}


def specialized_loop_ready(choice, support, lanes=False):
    """True if the loop compiled for the choice's mode counts is loaded in this process or in
    the disk cache (then it costs a load, not a compilation): the one-scene loop of a simulate
    call, or with ``lanes`` the loop a sweep's batches run (kernels/lanes.py for the RK4
    schemes, sweepbeam/engine/_batch.py)."""
    key = (support, choice.formulation, choice.modes, choice.axial, choice.integrator, lanes)
    if key not in _COMPILED:
        _COMPILED[key] = _in_cache(support, choice, lanes)
    return _COMPILED[key]


def _in_cache(support, choice, lanes):
    import numba

    from .formulations import build_model
    from .kernels import batch
    from .simulate import INTEGRATORS

    model = build_model(support, choice.formulation, *choice.modes, True, axial=choice.axial,
                        specialize=True)
    width = batch.LANES if lanes else 0
    drive, _ = batch.compiled_loop(model, INTEGRATORS[choice.integrator], max(width, 1), width)
    # A loop compiled for these counts has the model's type (its constant loop lengths) first
    # in its first argument, the tuple the driver borrows; matching on that alone keeps this
    # check independent of the driver's other arguments.
    try:
        model_type = numba.typeof(model)
        signatures = list(drive.overloads) + [key[0] for key in
                                              drive._cache._cache_file._load_index()]
        return any(sig[0].types[0] == model_type for sig in signatures)
    except Exception:  # a Numba internal moved: fall back to the workload rule
        return False


def should_specialize(choice, support, n_steps, lanes=False):
    """Compile for the mode counts when the steps to run save more than a compilation costs, or
    when the compiled loop is there already (the exact beam has one loop: never); ``lanes``:
    the loop of a sweep's batches (specialized_loop_ready)."""
    if choice.formulation == EXACT:
        return False
    if n_steps * SPECIALIZED_SAVING_PER_STEP > COMPILE_COST[choice.axial]:
        return True
    return specialized_loop_ready(choice, support, lanes)


# --- the decision --------------------------------------------------------------------------------

@dataclass(frozen=True)
class Decision:
    choice: ModelChoice
    modes_error: float  # the shadow runs' truncation estimate of the choice
    step_error: float  # the step-halving estimate of the choice
    peak: float  # max |u2| / L of the chosen run: what a scene reusing the decision must match
    cost: float  # s of runs the decision took (the chosen run excluded)
    # The strain-model estimate of the best modal run: over its share, the choice is the exact
    # beam (whose estimates are then step_error and modes_error, the mesh's).
    modal_strain: float = 0.0


_DECISIONS = {}


def _run(scene, choice, output_every):
    from .simulate import simulate, simulate_checked  # simulate imports this module

    if choice.formulation == EXACT:
        return simulate(scene, output_every=output_every, **choice.simulate_options())
    # A choice is made of checked values: its run skips simulate's checks (a share of a warm
    # call).
    return simulate_checked(scene, choice.formulation, as_modes(choice.modes, scene.support),
                            choice.integrator, float(choice.dt), int(output_every), True,
                            choice.axial, bool(choice.specialize), DEFAULT_MAX_STEPS)


def _stride(dt, output_interval):
    """Output stride in steps: one sample per output interval (one per step above it)."""
    return max(1, int(round(output_interval / dt)))


def decide(scene, tolerance=DEFAULT_TOLERANCE, max_dt=0.04, output_interval=0.01,
           allow_exact=True):
    """The cheapest model meeting ``tolerance`` on ``scene`` and the runs that show it: the
    cheapest modal one (:func:`decide_modal`), or the exact beam where the modal model's whole
    estimate (step, modes, axial and strain model) is over the tolerance or it diverges
    (``allow_exact=False``: the modal one regardless, as the calibration needs).

    Returns (Decision, main, fine): ``main`` the chosen run (a Dataset), ``fine`` the same model
    at dt / 2 (its step estimate).
    """
    tolerance = check_tolerance(tolerance)
    started = time.perf_counter()
    decision, main, fine = decide_modal(scene, tolerance, max_dt, output_interval)
    meets, strain = _whole_estimate_meets(scene, main, decision, tolerance)
    if not allow_exact or meets:
        return replace(decision, modal_strain=strain), main, fine
    exact_decision, main, fine = decide_exact(scene, tolerance, output_interval,
                                              decision.peak)
    cost = time.perf_counter() - started - main.attrs["wall_time"]
    return replace(exact_decision, cost=cost, modal_strain=strain), main, fine


def decide_exact(scene, tolerance, output_interval, modal_peak):
    """The exact beam at its default step, halved until step halving (generalized-alpha is
    second order) puts its step error within STEP_SHARE of the tolerance (at most
    EXACT_MAX_HALVINGS times); EXACT_LARGE_SWING_ELEMENTS elements where the modal run swung
    beyond EXACT_LARGE_SWING of L (or diverged) or the load starts abruptly (step_load_share over
    a half).  The default step is the exact beam's own for the scene (exact.string_speed: the
    peak speed, raised by a hub's and a tip mass's tension).  Returns (Decision, main, fine) as
    decide."""
    from . import exact

    started = time.perf_counter()
    length = scene.beam.L
    elements = (EXACT_LARGE_SWING_ELEMENTS
                if not modal_peak <= EXACT_LARGE_SWING or step_load_share(scene) > 0.5
                else exact.DEFAULT_ELEMENTS)
    dt, _ = exact.step_and_stride(None, scene.beam, scene.support, exact.string_speed(scene),
                                  output_interval)
    runs = {}

    def run(h):
        if h not in runs:
            choice = ModelChoice(EXACT, (), "exact", "generalized_alpha", h, elements=elements)
            runs[h] = choice, _run(scene, choice, _stride(h, output_interval))
        return runs[h]

    for halving in range(EXACT_MAX_HALVINGS + 1):
        choice, main = run(dt)
        fine = run(dt / 2)[1]
        error = history_error(main, fine, length) * EXACT_RICHARDSON_FACTOR
        if error <= STEP_SHARE * tolerance or halving == EXACT_MAX_HALVINGS:
            break
        dt /= 2
    cost = time.perf_counter() - started - main.attrs["wall_time"]
    return Decision(choice, EXACT_MESH_ERROR, error, _peak(main) / length, cost), main, fine


def _whole_estimate_meets(scene, main, decision, tolerance):
    """(whether the modal run ``main`` of ``decision`` ran and its whole estimate, modal and
    strain model, meets ``tolerance``; its strain-model estimate)."""
    est = estimate(scene, main, decision, "")  # its strain term is scene_strain_error's
    return main.attrs["status"] == "ok" and est.modal + est.strain <= tolerance, est.strain


def decide_modal(scene, tolerance=DEFAULT_TOLERANCE, max_dt=0.04, output_interval=0.01):
    """The cheapest modal model meeting ``tolerance`` on ``scene`` and the runs that show it.

    Condensed axial modes where their bound is within AXIAL_SHARE of the tolerance before any
    run.  A step load's bound is relative to the motion (axial_condensation_error), which only
    a run tells: there the condensed decision is made and kept if its whole estimate (modal and
    strain model, at its own peak) meets the tolerance, which the shares would otherwise keep
    from a beam that barely moves (its step and mode estimates are then nil and the
    condensation may spend what they leave); else the dynamic one.

    Returns (Decision, main, fine): ``main`` the chosen run (a Dataset), ``fine`` the same model
    at dt / 2 (its step estimate), sampled every max(dt, output_interval) and max(dt / 2,
    output_interval).  Generic kernels throughout: the specialized ones give the same bits, so
    the caller may rerun the choice specialized and get the same history.
    """
    tolerance = check_tolerance(tolerance)
    if axial_condensation_error(scene) <= AXIAL_SHARE * tolerance:
        return _decide_modal(scene, tolerance, max_dt, output_interval, "condensed")
    if starts_abruptly(scene):
        condensed = _decide_modal(scene, tolerance, max_dt, output_interval, "condensed")
        decision, main, _ = condensed
        if _whole_estimate_meets(scene, main, decision, tolerance)[0]:
            return condensed
        dynamic = _decide_modal(scene, tolerance, max_dt, output_interval, "dynamic")
        # the condensed attempt is part of what the decision cost
        return (replace(dynamic[0], cost=dynamic[0].cost + decision.cost
                        + main.attrs["wall_time"]),) + dynamic[1:]
    return _decide_modal(scene, tolerance, max_dt, output_interval, "dynamic")


def _decide_modal(scene, tolerance, max_dt, output_interval, axial):
    """decide_modal with the axial model given."""
    started = time.perf_counter()
    formulation = "proposed"
    length = scene.beam.L
    runs = {}

    def run(counts, dt):
        """The candidate's run at one step (each run at most once per decision)."""
        choice = ModelChoice(formulation, mode_set(scene.support, *counts), axial, "rk4", dt)
        if (counts, dt) not in runs:
            runs[counts, dt] = _run(scene, choice, _stride(dt, output_interval))
        return choice, runs[counts, dt]

    def stable(counts):
        return stable_step(scene, mode_set(scene.support, *counts), axial, max_dt,
                           output_interval, formulation)

    counts = FIRST_MODES
    # Modes first: a shadow with one more axial mode and one with one more bending mode, each
    # against the candidate at the same step (the largest stable for both); what they move,
    # summed, is the next refinement's share of the truncation error, and the count whose
    # shadow moves more is raised.  The whole tail of refinements is bounded as a geometric
    # series from the ratio of successive moves: move / (1 - r), r clamped to MAX_MODE_RATIO
    # (a move that does not shrink is not trusted to be the whole error).
    modes_error, previous = np.inf, None
    while True:
        # Shadows may reach MAX_COUNT + 1: a direction left unchecked would be a blind spot.
        richer = [(counts[0] + 1, counts[1]), (counts[0], counts[1] + 1)]
        moves = []
        for c in richer:
            h = min(stable(counts), stable(c))
            candidate = run(counts, h)[1]
            if candidate.attrs["status"] != "ok":
                break  # diverged at a stable step: the scene itself runs away
            moves.append(history_error(candidate, run(c, h)[1], length))
        if len(moves) < len(richer):
            modes_error = np.inf
            break
        move = sum(moves)
        # the first move has no rate yet: it is given FIRST_MODE_RATIO
        ratio = FIRST_MODE_RATIO if not previous else min(move / previous, MAX_MODE_RATIO)
        modes_error = move / (1 - ratio)
        if modes_error <= MODES_SHARE * tolerance:
            break
        if move == 0.0:  # nothing moves (a beam at rest): no refinement can matter
            modes_error = 0.0
            break
        previous = move
        best = richer[int(np.argmax(moves))]
        if max(best) > MAX_COUNT:
            break  # the counts are exhausted: the estimate stands, above its share
        counts = best
    # Then the step: the largest stable one, halved until a run at half of it says the error is
    # within the step's share (each halving costs one run: the fine run becomes the candidate).
    # Two halvings that do not cut the estimate 4x (RK4 should cut it 256x) say the step is
    # not what limits the history (the motion is too sensitive to be followed): the halvings
    # stop there and the estimate stands, above its share.  (One halving is too few to judge:
    # before the asymptotic range an estimate may even grow.)
    dt, errors = stable(counts), []
    while True:
        choice, main = run(counts, dt)
        fine = run(counts, dt / 2)[1]
        errors.append(step_error(main, fine, length))
        if (errors[-1] <= STEP_SHARE * tolerance
                or (len(errors) >= 3 and errors[-1] > errors[-3] / 4)
                or dt <= output_interval / MAX_STEP_DIVISIONS):
            break
        dt /= 2
    cost = time.perf_counter() - started - main.attrs["wall_time"]
    decision = Decision(choice, modes_error, step_error(main, fine, length),
                        _peak(main) / length, cost)
    return decision, main, fine


def _peak(ds):
    size = np.abs(ds.variables["u2_probe"].values)  # not ds.u2_probe: no DataArray to build
    peak = size.max()
    if np.isnan(peak):  # a diverged run's NaN tail: the peak of what it ran, if anything
        return float(np.nanmax(size)) if np.isfinite(size).any() else np.inf
    return float(peak)


def step_error(main, fine, length):
    """Richardson: RK4 at dt / 2 is 16 times closer, so main's error is 16/15 of the change."""
    return history_error(main, fine, length) * RICHARDSON_FACTOR


def estimate(scene, main, decision, source, peak=None):
    """The ErrorEstimate of a run ``main`` of ``decision``'s choice: the decision's step and
    truncation (for the exact beam: mesh) estimates, the condensation bound and the strain
    measure of this run (none for the exact beam, which has no strain model to be off).
    ``peak``: main's peak deflection, if the caller has it (a share of a warm call)."""
    if decision.choice.formulation == EXACT:
        return ErrorEstimate(decision.step_error, decision.modes_error, 0.0, 0.0,
                             f"the exact beam's mesh at {decision.choice.elements} elements "
                             f"(docs/exact.md), {source}", decision.modal_strain)
    peak = _peak(main) if peak is None else peak
    return _modal_estimate(scene, decision, main.attrs["axial"] == "condensed", source,
                           float(peak))


# A warm call of a scene decided before has the decision's run again, to the same bits, and so
# the same peak: what follows from (scene, decision, peak) alone is remembered.
@lru_cache(maxsize=4096)
def _modal_estimate(scene, decision, condensed, source, peak):
    axial = axial_condensation_error(scene, peak) if condensed else 0.0
    strain = scene_strain_error(scene, peak)
    return ErrorEstimate(decision.step_error, decision.modes_error, axial, strain, source)


def auto_attrs(choice, est, tolerance, decision_cost, cached, basis="calibrated"):
    """The attrs that say what auto chose and how far off it believes the run is; ``basis`` is
    the scene's calibration_basis (whether the strain estimate is on calibrated ground)."""
    attrs = dict(_estimate_attrs(choice, est, tolerance, cached, basis))
    attrs["decision_cost"] = decision_cost
    return attrs


@lru_cache(maxsize=4096)
def _estimate_attrs(choice, est, tolerance, cached, basis):
    modal_ok = est.modal <= tolerance
    strain_ok = est.strain <= tolerance
    if choice.formulation == EXACT:
        strain_note = (f"exact beam: the von Karman strain was out of its depth here (its "
                       f"estimate {est.modal_strain:.3g} over what the modal estimates left of "
                       f"the tolerance {tolerance:g}, or the modal model diverged; "
                       f"calibration {STRAIN_CALIBRATION})")
    elif strain_ok:
        strain_note = (f"von Karman strain within tolerance by the rotation and stretch "
                       f"measures (calibration {STRAIN_CALIBRATION})")
    else:
        strain_note = (f"von Karman strain OUT OF ITS DEPTH: its estimate is "
                       f"{est.strain:.3g} > tolerance {tolerance:g}; only the exact "
                       f"formulation can meet it (calibration {STRAIN_CALIBRATION})")
    return dict(
        model=choice.name, tolerance=tolerance, error_estimate=est.total,
        error_estimate_modal=est.modal, error_estimate_step=est.step,
        error_estimate_modes=est.modes, error_estimate_axial=est.axial,
        error_estimate_strain=est.strain, error_estimate_modes_source=est.modes_source,
        within_tolerance=int(modal_ok and strain_ok), strain_model_check=strain_note,
        decision_cached=int(cached), error_estimate_basis=basis,
    )


def choose(scene, tolerance=DEFAULT_TOLERANCE, max_dt=0.04, output_interval=0.01,
           specialize=None, decisions=None):
    """(choice, main run, ErrorEstimate, decision cost in s, cached?) of one scene.

    A scene whose numbers were decided before runs that choice once (specialized when it pays,
    ``specialize=None``) and reuses the decision's step and truncation estimates, provided its
    peak deflection over L matches the decision's to the tolerance (the check that the two
    scenes are the same dimensionless problem); otherwise it is decided afresh.  ``decisions``
    is the cache to use (default the process's; a sweep passes its own, so that its results
    depend on its config only, not on what the process decided before).
    """
    tolerance = check_tolerance(tolerance)
    key = decision_key(scene, tolerance, max_dt)
    started = time.perf_counter()
    decisions = _DECISIONS if decisions is None else decisions
    decision = decisions.get(key)
    if decision is not None:
        choice = decision.choice
        n_steps = scene.t_end / choice.dt
        spec = (should_specialize(choice, scene.support, n_steps) if specialize is None
                else specialize and choice.formulation != EXACT)
        choice = _specialized(choice, bool(spec))
        main = _run(scene, choice, _stride(choice.dt, output_interval))
        peak = _peak(main)
        if abs(peak / scene.beam.L - decision.peak) <= tolerance * decision.peak:
            est = estimate(scene, main, decision, "decision cache (a scene with the same "
                                                  "numbers and peak)", peak)
            return choice, main, est, time.perf_counter() - started - main.attrs["wall_time"], True
    fresh, main, _ = decide(scene, tolerance, max_dt, output_interval)
    if decision is None:
        decisions[key] = fresh
    choice = fresh.choice
    if specialize and choice.formulation != EXACT:
        # asked for: the chosen run again, specialized (the same bits; compiled once per mode
        # set, then on disk), so that the next scene like it finds the loop ready
        choice = _specialized(choice, True)
        main = _run(scene, choice, _stride(choice.dt, output_interval))
    return choice, main, estimate(scene, main, fresh, "this run's own decision"), \
        time.perf_counter() - started - main.attrs["wall_time"], False


@lru_cache(maxsize=256)
def _specialized(choice, specialize):
    """The choice with ``specialize`` set (one object per choice: a warm call builds none)."""
    return replace(choice, specialize=specialize)


@lru_cache(maxsize=256)
def largest_dividing_step(t_end, output_interval):
    """The top of the step ladder: output_interval x 2^MAX_STEP_DOUBLINGS, halved (not below the
    interval) until a whole number of its steps ends at t_end, as a run must (t_end of 0.3 s
    takes 0.02 s steps at most, not 0.04 s)."""
    from ._validation import WHOLE_INTERVALS_TOLERANCE

    max_dt = (2**MAX_STEP_DOUBLINGS) * output_interval
    while max_dt > output_interval:
        count = t_end / max_dt
        if abs(count - round(count)) <= WHOLE_INTERVALS_TOLERANCE:
            break
        max_dt /= 2
    return max_dt


def simulate_auto(scene, tolerance=DEFAULT_TOLERANCE, output_every=None, specialize=None):
    """``simulate(scene, formulation="auto", ...)``: decide, run, estimate (see the module)."""
    tolerance = check_tolerance(tolerance)
    if output_every is not None:
        raise ValueError("output_every cannot be set with formulation='auto': the samples follow "
                         "the chosen step (one per max(dt, 10 ms))")
    max_dt = largest_dividing_step(scene.t_end, DEFAULT_OUTPUT_INTERVAL)
    choice, ds, est, cost, cached = choose(scene, tolerance, max_dt, DEFAULT_OUTPUT_INTERVAL,
                                           specialize)
    ds.attrs.update(auto_attrs(choice, est, tolerance, cost, cached, calibration_basis(scene)))
    ds.attrs["formulation_requested"] = "auto"
    return ds


def clear_decisions():
    """Forget every cached decision (tests and benchmarks that time a cold decision)."""
    _DECISIONS.clear()
