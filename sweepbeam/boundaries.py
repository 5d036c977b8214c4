"""Boundaries, not pixels: where a scene's status changes along one grid axis, by bisection.

For every line of a grid (each formulation and each value of the other axes) the scenes along
one axis (``omega_s``, ``T_s`` or ``L``) are first evaluated at the config's values of that axis
(the scan); the first change of status along the scan brackets the boundary, and bisection then
halves every bracket until it is no wider than ``resolution``.  All lines advance together: each
round integrates the midpoints of every unfinished line of a formulation in one call of the
batch kernel (split over the worker threads; the kernel releases the GIL), so a round is one
compiled loop over hundreds of scenes, not one Python call per scene.

Statuses that can be traced (``status=``):

- ``"diverged"``: the sweep's own flag (ok / diverged: a modal amplitude beyond the kernels'
  divergence bound), from the integration.
- ``"buckled"``: from the integration, a scene that ran and whose probe deflection |u2| exceeded
  ``deflection`` (m) at some time: with a small initial ``perturbation`` at constant spin, the
  pinned beam above its buckling speed falls into its post-buckled well, below it stays near
  straight.
- ``"unstable"``: the linearized analysis (:mod:`sweepbeam.stability`): the straight state at
  constant spin ``omega_s`` has a growing mode (divergence or flutter); no integration.

A traced boundary from the integration is sharp only where the scene makes it so: at constant
spin (T_s = 0), a scene starting from a small lateral perturbation grows like cosh(sigma t) once
past the critical speed, and crosses the divergence bound within t_end only if sigma t_end
exceeds acosh(bound / perturbation): the traced boundary sits above the linearized one by the
speed at which sigma reaches that value (tests/test_boundaries.py derives it).
"""
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import xarray as xr

from .engine import resolve_config
from .engine._config import GRID_AXES, GRID_UNITS
from .engine._executor import local_cores
from .formulations import build_model
from .drive import EMPTY_TABLE, spin_up_rows
from .kernels.batch import N_SUMMARY, STATUS_DIVERGED, U2_MAX, U2_MIN, integrate_batch
from .exponential import batch_propagators
from .scenes import Beam
from .modal import INTEGRATORS
from .status import STATUS_NAMES
from .stability import NONE, straight_state
from .steps import step_and_stride, step_frequencies
from ._validation import integer_in_range, one_of, positive_finite
from ._version import __version__

TRACED = ("diverged", "buckled", "unstable")
# Codes of status_below / status_above; ok and diverged keep the sweep's codes.
OK, DIVERGED, STRAIGHT, BUCKLED, STABLE, UNSTABLE = range(6)
BOUNDARY_STATUS_NAMES = STATUS_NAMES[:2] + ("straight", "buckled", "stable", "unstable")
# A deflection threshold this many times the initial perturbation when none is given: far
# enough above it that the perturbation's own oscillation never crosses it.
DEFAULT_DEFLECTION_FACTOR = 100.0
# Bisection rounds are bounded so a resolution at round-off of the axis cannot loop forever.
MAX_ROUNDS = 60
LONG_NAMES = {"omega_s": "final spin speed", "T_s": "spin-up time", "L": "beam length"}


def _workers(workers):
    # The sweep's own rule: all usable cores by default, and the same accepted range.
    return local_cores() if workers is None else integer_in_range("workers", workers, 1, 4096)


class _Lines:
    """The scenes of one formulation's lines, given as (omega_s, T_s, L) arrays, integrated."""

    def __init__(self, cfg, formulation, perturbation, workers):
        self.cfg, self.workers, self.formulation = cfg, workers, formulation
        self.model = build_model(cfg.support, formulation, *cfg.modes, cfg.constant_strain,
                                 axial=cfg.axial, specialize=cfg.specialize)
        self.n1, self.n2 = self.model.m11.shape[0], self.model.m22.shape[0]
        self.perturbation = perturbation
        # The initial lateral state along the first bending mode, scaled so that the probe is
        # deflected by ``perturbation`` (m); the kernels take coordinates per L.
        self.probe_first = float(self.model.probe_u2[0])
        self.n_out = int(round(cfg.t_end / cfg.output_interval)) + 1
        self.calls = 0
        self._steps = {}

    def _step(self, omega, length):
        key = (omega, length)
        if key not in self._steps:
            beam = Beam(L=length, **self.cfg.material)
            w_a, w_b = step_frequencies(self.model, beam.c_axial, beam.c_bending, omega,
                                        self.cfg.support, self.cfg.modes,
                                        self.cfg.constant_strain, self.cfg.axial)
            dt, stride = step_and_stride(self.cfg.integrator,
                                         None if self.cfg.dt == "auto" else self.cfg.dt,
                                         w_a, w_b, self.cfg.output_interval)
            self._steps[key] = (beam.c_axial, beam.c_bending, dt, stride)
        return self._steps[key]

    def _integrate(self, omega, t_s, length, out_peak, out_status, n_out=None):
        n = omega.size
        table = np.array([self._step(float(w), float(x)) for w, x in zip(omega, length)])
        y0 = np.zeros((n, 2 * (self.n1 + self.n2)))
        y0[:, self.n1] = self.perturbation / (self.probe_first * length)
        summary = np.empty((n, N_SUMMARY))
        status = np.empty(n, np.int8)
        empty = np.empty((n, 0))
        integrate_batch(self.model, INTEGRATORS[self.cfg.integrator],
                        np.ascontiguousarray(table[:, 0]), np.ascontiguousarray(table[:, 1]),
                        spin_up_rows(omega, t_s), EMPTY_TABLE,
                        np.ascontiguousarray(table[:, 2]), table[:, 3].astype(np.int64),
                        np.ascontiguousarray(length, dtype=float), y0, n_out or self.n_out, empty,
                        empty.copy(), summary, status, np.empty(n, np.int64), np.empty(n),
                        propagators=batch_propagators(
                            self.cfg.integrator, self.cfg.support, self.formulation,
                            self.cfg.modes, self.cfg.constant_strain, None, table[:, 0],
                            table[:, 1], omega, table[:, 2]))
        out_peak[:] = np.maximum(abs(summary[:, U2_MIN]), abs(summary[:, U2_MAX]))
        out_status[:] = status

    def _run_piece(self, piece, omega, t_s, length, peak, status):
        part_peak, part_status = np.empty(piece.size), np.empty(piece.size, np.int8)
        self._integrate(omega[piece], t_s[piece], length[piece], part_peak, part_status)
        peak[piece], status[piece] = part_peak, part_status

    def run(self, omega, t_s, length):
        """Kernel status and peak |u2| (m) of each scene: one batch, split over the workers."""
        n = omega.size
        peak, status = np.empty(n), np.empty(n, np.int8)
        if self.calls == 0:
            # Compile (or load from the disk cache) in this thread before others call the kernel:
            # the first scene for one output interval.
            self._integrate(omega[:1], t_s[:1], length[:1], peak[:1], status[:1], n_out=2)
        self.calls += 1
        pieces = np.array_split(np.arange(n), min(self.workers, n))
        with ThreadPoolExecutor(len(pieces)) as pool:
            list(pool.map(lambda p: self._run_piece(p, omega, t_s, length, peak, status), pieces))
        return status, peak


def _classifier(cfg, formulation, status, perturbation, deflection, workers):
    """A function (omega_s, T_s, L arrays) -> status codes for the traced status."""
    if status == "unstable":
        def linearized(omega, _t_s, length):
            return np.array([UNSTABLE if straight_state(Beam(L=float(x), **cfg.material),
                                                        cfg.support, formulation, float(w),
                                                        cfg.modes, cfg.constant_strain
                                                        ).modes.instability != NONE else STABLE
                             for w, x in zip(omega, length)], np.int8)
        return linearized, None
    lines = _Lines(cfg, formulation, perturbation, workers)

    def integrated(omega, t_s, length):
        ran, peak = lines.run(omega, t_s, length)
        if status == "diverged":
            return np.where(ran == STATUS_DIVERGED, DIVERGED, OK).astype(np.int8)
        # A diverged scene is far beyond any deflection: it counts as having left straight.
        return np.where((ran == STATUS_DIVERGED) | (peak > deflection), BUCKLED,
                        STRAIGHT).astype(np.int8)
    return integrated, lines


def _check(cfg, along, status, resolution, perturbation, deflection):
    if "auto" in cfg.formulations:  # the default formulation of a config
        raise ValueError("formulations must name fixed models to trace boundaries (e.g. "
                         "formulations = ['proposed']): 'auto', the default, chooses a model "
                         "per scene")
    one_of("along", along, GRID_AXES)
    one_of("status", status, TRACED)
    scan = np.asarray(getattr(cfg, along))
    if scan.size < 2:
        raise ValueError(f"grid.{along} must give at least two values to bracket the boundary "
                         f"(a list or a {{start, stop, num}} range, {GRID_UNITS[along]}); got {scan.size}")
    resolution = positive_finite("resolution", resolution, GRID_UNITS[along])
    span = float(scan.max() - scan.min())
    if resolution >= span:
        raise ValueError(f"resolution must be below the scanned span of grid.{along} "
                         f"({span:g} {GRID_UNITS[along]}); got {resolution!r}")
    if isinstance(perturbation, bool) or not isinstance(perturbation, (int, float)) \
            or not math.isfinite(perturbation) or perturbation < 0:
        raise ValueError(f"perturbation must be a finite number >= 0 (m); got {perturbation!r}")
    if status == "buckled":
        if deflection is None:
            if perturbation == 0:
                raise ValueError("status 'buckled' needs deflection (m, > 0) or a perturbation "
                                 "> 0 (the default deflection is 100 x perturbation)")
            deflection = DEFAULT_DEFLECTION_FACTOR * perturbation
        deflection = positive_finite("deflection", deflection, "m")
        if deflection <= perturbation:
            raise ValueError(f"deflection must exceed the perturbation ({perturbation:g} m); "
                             f"got {deflection!r}")
    if status != "buckled" and deflection is not None:
        raise ValueError(f"deflection sets what counts as buckled (status 'buckled'); with status "
                         f"{status!r} nothing would use it: drop it or trace 'buckled'")
    if status == "unstable" and perturbation != 0:
        raise ValueError("perturbation starts the integrated scenes; status 'unstable' is the "
                         "linearized analysis, which integrates none: drop it or trace "
                         "'diverged' or 'buckled'")
    if status == "unstable" and along == "T_s":
        raise ValueError("along must be 'omega_s' or 'L' for status 'unstable' (the linearized "
                         "analysis is at constant spin: it does not depend on T_s)")
    return np.sort(scan.astype(float)), resolution, float(perturbation), deflection


def trace_boundaries(config, along="omega_s", status="diverged", resolution=1e-3, perturbation=0.0,
               deflection=None, workers=None):
    """Trace where ``status`` sets in along the axis ``along``, for every formulation and every
    value of the other two grid axes.

    config : a sweep config (TOML path or mapping, as for :func:`sweepbeam.sweep`); its values of
        ``along`` are the scan that brackets the boundary (at least two), the other axes give
        the lines.  ``output_interval`` only sets the steps, as in a sweep.
    status : "diverged" | "buckled" | "unstable" (the module docstring says what each means).
    resolution : the widest bracket accepted, in the units of ``along`` (rad/s, s or m).
    perturbation : initial lateral deflection of the probe (m) along the first bending mode,
        the beam otherwise at rest; 0 starts it undeformed, as a sweep does.
    deflection : for "buckled", the probe deflection (m) beyond which a scene has left the
        straight state; default 100 x perturbation.
    workers : threads that share each round's batch; default all usable cores.

    Returns a Dataset over (formulation, the other two axes) with ``boundary`` (the midpoint of
    the final bracket), ``bracket_width``, ``scenes`` (scenes evaluated on the line),
    ``status_below`` and ``status_above`` (at the bracket's ends; flags of
    :data:`BOUNDARY_STATUS_NAMES`).  Lines whose status does not change over the scan have a
    NaN boundary and the same status below and above.  Only the first change along the scan is
    traced.
    """
    cfg = resolve_config(config)
    if not cfg.is_classic:
        raise ValueError(f"trace_boundaries takes grids over omega_s, T_s and L of the paper's "
                         f"spin-up only; this config's dims are ({', '.join(cfg.dims)})"
                         f"{' and it sets [scene]' if 'scene' in cfg.canonical() else ''}")
    scan, resolution, perturbation, deflection = _check(cfg, along, status, resolution,
                                                        perturbation, deflection)
    workers = _workers(workers)
    others = [axis for axis in GRID_AXES if axis != along]
    values = {axis: np.asarray(getattr(cfg, axis), dtype=float) for axis in others}
    line_shape = tuple(values[a].size for a in others)
    n_lines, n_scan = math.prod(line_shape), scan.size
    fixed = {a: np.broadcast_to(v.reshape([-1 if i == j else 1 for j in range(2)]), line_shape).ravel()
             for i, (a, v) in enumerate(values.items())}

    def scenes(at, lines):
        """(omega_s, T_s, L) of the scenes of ``lines`` at ``at`` (the along axis)."""
        axes = {along: at, **{a: fixed[a][lines] for a in others}}
        return axes["omega_s"], axes["T_s"], axes["L"]

    n_f = len(cfg.formulations)
    shape = (n_f,) + line_shape
    boundary = np.full((n_f, n_lines), np.nan)
    width = np.full((n_f, n_lines), np.nan)
    count = np.zeros((n_f, n_lines), np.int32)
    below = np.zeros((n_f, n_lines), np.int8)
    above = np.zeros((n_f, n_lines), np.int8)
    rounds = 0
    batches = 0
    for f, formulation in enumerate(cfg.formulations):
        classify_scenes, lines = _classifier(cfg, formulation, status, perturbation, deflection,
                                             workers)
        every = np.repeat(np.arange(n_lines), n_scan)
        codes = classify_scenes(*scenes(np.tile(scan, n_lines), every)).reshape(n_lines, n_scan)
        count[f] = n_scan
        changed = codes != codes[:, :1]
        has = changed.any(axis=1)
        first = np.argmax(changed, axis=1)
        below[f], above[f] = codes[:, 0], codes[np.arange(n_lines), np.where(has, first, 0)]
        low, high = np.full(n_lines, np.nan), np.full(n_lines, np.nan)
        low[has], high[has] = scan[first[has] - 1], scan[first[has]]
        active = np.flatnonzero(has & (high - low > resolution))
        f_rounds = 1
        while active.size and f_rounds <= MAX_ROUNDS:
            mid = 0.5 * (low[active] + high[active])
            code = classify_scenes(*scenes(mid, active))
            count[f, active] += 1
            same = code == below[f, active]
            low[active[same]] = mid[same]
            high[active[~same]] = mid[~same]
            above[f, active[~same]] = code[~same]
            active = active[high[active] - low[active] > resolution]
            f_rounds += 1
        boundary[f], width[f] = 0.5 * (low + high), high - low
        rounds = max(rounds, f_rounds)
        batches += lines.calls if lines is not None else 0

    unit = GRID_UNITS[along]
    dims = ("formulation",) + tuple(others)
    flags = dict(flag_values=np.arange(len(BOUNDARY_STATUS_NAMES), dtype=np.int8),
                 flag_meanings=" ".join(BOUNDARY_STATUS_NAMES), units="1")
    name = LONG_NAMES[along]
    ds = xr.Dataset(
        {
            "boundary": (dims, boundary.reshape(shape),
                         {"units": unit, "long_name": f"{name} at which the status turns {status}"
                          if status != "unstable" else f"{name} at which the straight state turns unstable"}),
            "bracket_width": (dims, width.reshape(shape),
                              {"units": unit, "long_name": f"width of the final bracket in {along}"}),
            "scenes": (dims, count.reshape(shape),
                       {"units": "1", "long_name": "scenes evaluated on the line"}),
            "status_below": (dims, below.reshape(shape),
                             {**flags, "long_name": f"status at the low end of the bracket in {along}"}),
            "status_above": (dims, above.reshape(shape),
                             {**flags, "long_name": f"status at the high end of the bracket in {along}"}),
        },
        coords={"formulation": ("formulation", list(cfg.formulations), {"long_name": "formulation"}),
                **{a: (a, values[a], {"units": GRID_UNITS[a], "long_name": LONG_NAMES[a]})
                   for a in others}},
    )
    ds.attrs.update(
        along=along, traced_status=status, resolution=resolution, perturbation=perturbation,
        deflection=np.nan if deflection is None else deflection,
        scan_low=float(scan[0]), scan_high=float(scan[-1]), scan_points=n_scan,
        rounds=rounds, kernel_calls=batches, support=cfg.support, integrator=cfg.integrator,
        axial=cfg.axial, t_end=cfg.t_end, modes=np.array(cfg.modes, np.int32),
        constant_strain=int(cfg.constant_strain), software="sweepbeam " + __version__,
        **cfg.material)
    return ds
