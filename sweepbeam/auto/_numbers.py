"""A scene's dimensionless numbers: the first frequencies with its tip body, the spin-up's and the
drive's numbers over them, and the decision key that scenes alike share."""
import math
from functools import lru_cache

from scipy.linalg import eigh

from ..body import PAPER_BODY, body_of, first_bending_eigenvalue
from ..modes import clamped_free_roots
from ..scenes import Ripple, Slew, TabulatedSpin
from ._choice import mode_set

# The linear modal model whose first eigenvalues give the frequencies of a beam with a tip body:
# 6 clamped-free modes put the first bending eigenvalue within ~1e-6 of its converged value with
# a tip mass (their convergence is monotone from above, Rayleigh-Ritz), well below the 3 digits
# of a decision key.
FREQUENCY_MODES = 6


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
    from ..formulations import build_model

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

