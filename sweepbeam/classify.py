"""Classification of sweep scenes: ok, diverged, inaccurate, unstable_step, unverified.

A sweep (:func:`sweepbeam.sweep`) marks a scene ok or diverged.  :func:`classify` refines that
after the fact, scene by scene, for any sweep the engine writes: fixed formulations, "auto" rows
(whose scenes ran different models: the variables ``model`` and ``dt``) and mixed ones, over any
grid of scene scalars (fixed values in ``[scene]`` included):

- ``unstable_step`` (3): the scene diverged because the integrator, not the physics, blew up:
  RK4 with dt * omega_max beyond its stability limit.  omega_max is the highest frequency of the
  modal model the scene ran (linearized about its steady state, :mod:`sweepbeam.stability`), not
  an estimate; only scenes that ran RK4 are judged by it (Newmark is unconditionally stable, the
  exponential RK4 integrates the linear part exactly, the exact beam is implicit).
- ``diverged`` (1): the remaining divergences, those of the model itself: the linear model above
  its first bending frequency, and transients beyond any model's range (a fast spin-up of a long
  beam deflects it by several lengths: every integrator and step then diverges alike, although
  the steady state at Omega_s is stable; ``stable_physics`` tells these apart).
- ``inaccurate`` (2): the scene ran but its probe history departs from a reference by more than
  ``peak_tolerance`` of the reference's peak deflection: this is what shows the naive method's
  membrane locking, HDV's missing tension, and the proposed method's own model error where the
  von Karman strain no longer holds.  The default reference is the exact beam
  (``formulation="exact"``, sweepbeam/exact.py: nothing truncated, converged discretization),
  swept over the result's own scenes (:func:`reference_config`).
- ``unverified`` (4): the scene ran but the reference diverged there, so nothing can be said of
  its accuracy (it is not counted ok).

Two tolerances meet here and are named apart: auto's ``tolerance`` (the relative error of the
probe history that auto aims at in each scene, by its own a posteriori estimate: the variables
``error_estimate`` and ``within_tolerance``) and classify's ``peak_tolerance`` (the departure from
a reference, measured, that a scene may show and still be ok).
"""
import json
import math
import numbers
import os
import warnings

import numpy as np
import xarray as xr

from ._variables import make_dataset, now, variable
from .auto import AUTO, ModelChoice
from .body import body_of
from .elastica import AXIAL as ELASTICA_AXIAL
from .engine._config import PER_SCENE, diff_configs, parse_config
from .engine._grid import CLASSIC_AXES, MATERIAL, SCALARS, SceneGrid, defaults
from .engine._plan import STEP_SCALARS
from .exact import INTEGRATOR as EXACT_INTEGRATOR
from .formulations import ELASTICA, EXACT, PROPOSED
from .netcdf import open_dataset
from .scenes import Beam, ConstantSpin, Scene, TabulatedSpin
from .simulate import simulate
from .stability import settled_state, straight_state
from .status import STATUS_NAMES, Status

OK, DIVERGED, INACCURATE, UNSTABLE_STEP, UNVERIFIED = Status

# Classical RK4 on an undamped oscillator (eigenvalues on the imaginary axis) is stable for
# dt * omega <= 2 sqrt(2) = 2.828 (|R(iy)|^2 = 1 - y^6/72 + y^8/576); 2.785 is its limit on the
# negative real axis, which only damping would reach.  step_limit() measures 2.8286 on the
# modal model (tests/test_stability_steps.py), so the imaginary-axis value is the one that applies.
RK4_STEP_LIMIT = 2.0 * math.sqrt(2.0)
# Mode counts of a proposed-method reference (reference_sweep(..., formulation="proposed")), and
# of the stand-in for the exact beam's steady-state analysis (linearized_dynamics): twice the
# paper's axial and bending modes.  Refining further to (6, 8, 6, 8) / (6, 8, 7, 8) moves the
# paper examples' probe histories by 0.04 % (cantilever) and 1.3 % (pinned) of their peak.
REFERENCE_MODES = {"cantilever": (4, 6, 4, 6), "pinned": (4, 6, 5, 6)}
# The formulations a reference sweep may run, nearest the truth first (the row a reference of
# several is judged by): the exact beam; the elastica, within 1 % of it up to a swing of 0.82 L
# on the cantilever (docs/elastica.md); the proposed method, which shares the von Karman strain
# of the modal formulations and so judges their integration and modes, not their strain.
REFERENCE_FORMULATIONS = (EXACT, ELASTICA, "proposed")
# A scene is inaccurate when it departs from the reference by more than this fraction of the
# reference's peak deflection (:func:`probe_error`).  The reference is the truth (the exact beam,
# converged to ~1e-4 of its peak), so the tolerance only says how wrong is wrong: 5 % is what a
# plot of the history shows at a glance, and what the von Karman strain costs the proposed
# method where a 12 m beam swings 3 m (issue 11); the paper's own claims of agreement hold well
# inside it (its two examples: proposed 0.6 % and 0.2 % off the exact beam's peak), and its
# failures are far outside (naive locking, HDV on the held beam: tens of per cent).
DEFAULT_PEAK_TOLERANCE = 0.05
# Reference peaks below this fraction of L count as "no deflection" (a beam at rest): the error
# is then measured against this floor instead of dividing by ~0.
DEFLECTION_FLOOR = 1e-6
SWEEP_KINDS = ("an xarray.Dataset made by sweepbeam.sweep or the path (str or os.PathLike) of "
               "its netCDF file")
# The settings of a sweep's config that say how its formulations run, not what its scenes are.
RUN_SETTINGS = ("formulations", "integrator", "dt", "modes", "constant_strain", "axial",
                "elements", "elastica_modes", "quadrature", "tolerance", "output_interval",
                "dims")


# --- reading a sweep ------------------------------------------------------------------------

def open_sweep(name, path):
    """The sweep in the netCDF file ``path``, loaded; a ValueError naming ``name`` if the file is
    missing, a folder, not netCDF, or holds something else than a sweep."""
    path = os.fspath(path)
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    if os.path.isdir(path):
        raise ValueError(f"{name} {path} is a folder; give the path of a sweep's netCDF file")
    if not os.path.exists(path):
        raise ValueError(f"{name} {path} does not exist")
    try:
        with open_dataset(path) as ds:
            ds = ds.load()
    except (OSError, ValueError) as err:
        raise ValueError(f"{name} {path} cannot be read as netCDF: {err}") from None
    return check_sweep(name, ds, where=f" ({path})")


def as_sweep(name, value):
    """``value`` as a sweep Dataset: a Dataset (checked) or the path of a sweep file (opened);
    a TypeError naming ``name`` for anything else."""
    if isinstance(value, (str, os.PathLike)):
        return open_sweep(name, value)
    if not isinstance(value, xr.Dataset):
        raise TypeError(f"{name} must be {SWEEP_KINDS}; got {type(value).__name__}")
    return check_sweep(name, value)


def check_sweep(name, ds, where=""):
    """Refuse, by name and saying what it is instead, a Dataset that is no sweep: a simulate
    Dataset (one scene over time), one without status over formulation, one without the config
    its scenes are rebuilt from."""
    status = ds.get("status")
    if status is None or "formulation" not in status.dims:
        if "time" in ds.dims and "u2_probe" in ds and ds.u2_probe.dims == ("time",):
            raise ValueError(
                f"{name}{where} is a simulate Dataset (one scene's history over time, formulation "
                f"{ds.attrs.get('formulation', '?')!r}), not a sweep: classify judges the scenes "
                f"of a sweep (sweepbeam.sweep) against a sweep over the same grid")
        raise ValueError(f"{name}{where} is not a sweep Dataset (it has no status over "
                         f"formulation); give {SWEEP_KINDS}")
    if "config" not in ds.attrs:
        raise ValueError(f"{name}{where} has no 'config' attr, from which its scenes are rebuilt: "
                         f"give the Dataset sweepbeam.sweep returned or wrote (selections with "
                         f".sel/.isel keep it; operations that drop attrs do not)")
    return ds


class SweepScenes:
    """The scenes of a sweep Dataset: its config (attr ``config``) for what they share, its
    coordinates for its grid, so that a selection (``ds.sel(tip_mass=1.0)``) is the sweep of what
    it selected: an axis that is no longer a dim is fixed at its scalar coordinate."""

    def __init__(self, ds, name="result"):
        try:
            self.config = cfg = parse_config(json.loads(ds.attrs["config"]))
        except (ValueError, TypeError) as err:
            raise ValueError(f"{name}'s config attr cannot be read by this sweepbeam: "
                             f"{err}") from None
        dims = tuple(d for d in ds.status.dims if d != "formulation")
        unknown = [d for d in dims if d not in SCALARS]
        if unknown:
            raise ValueError(f"{name} has the dim {unknown[0]!r}, no scalar of a scene "
                             f"({', '.join(SCALARS)}): select one of its values first")
        fixed = dict(cfg.fixed)
        self.selected = {}
        for axis in cfg.axes:
            if axis in dims:
                continue
            if axis in ds.coords and ds[axis].ndim == 0:
                fixed[axis] = self.selected[axis] = float(ds[axis])
            else:
                raise ValueError(f"{name} was swept over {axis} but has neither that dim nor "
                                 f"a single {axis} value (a scalar coordinate): select a value "
                                 f"(ds.sel({axis}=...)) rather than reduce over it")
        self.fixed = fixed
        self.axes = {d: tuple(float(v) for v in ds[d].values) for d in dims}
        self.grid = SceneGrid(cfg.support, cfg.t_end, cfg.spin, cfg.spin_table, cfg.bending,
                              fixed, self.axes)

    @property
    def support(self):
        return self.config.support

    def scene(self, at):
        """The Scene at ``at`` (axis -> index); the axes not given at their first value."""
        return self.grid.scene(tuple(at.get(axis, 0) for axis in self.axes))

    def description(self):
        """What the scenes are, as config keys (the config less how its formulations run): two
        sweeps over the same scenes have the same description."""
        canonical = self.config.canonical()
        scene = dict(canonical.get("scene", {}))
        material = dict(canonical["material"])
        paper = defaults(self.support)
        for axis, value in self.selected.items():
            if axis in MATERIAL:
                material[axis] = value
            elif axis in CLASSIC_AXES or value != paper[axis]:  # the canonical form's rule
                scene[axis] = value
        described = {key: value for key, value in canonical.items()
                     if key not in RUN_SETTINGS + ("grid", "material", "scene")}
        described.update(grid={axis: list(values) for axis, values in self.axes.items()},
                         material=material)
        if scene:
            described["scene"] = scene
        return described


# --- the models the scenes ran --------------------------------------------------------------

def parse_model(name):
    """The :class:`sweepbeam.auto.ModelChoice` (its dt NaN) of a ``model`` string of a sweep
    (``ModelChoice.name``: 'proposed modes=2,3,2,3 axial=condensed rk4 dt=0.02', 'exact
    elements=16 generalized_alpha dt=0.00333')."""
    words = str(name).split()
    try:
        fields = dict(word.split("=", 1) for word in words[1:] if "=" in word)
        bare = [word for word in words[1:] if "=" not in word]
        if words[0] == EXACT:
            return ModelChoice(EXACT, (), "dynamic", bare[0], math.nan,
                               elements=int(fields["elements"]))
        if words[0] == ELASTICA:
            return ModelChoice(ELASTICA, (int(fields["modes"]), int(fields["quadrature"])),
                               ELASTICA_AXIAL, bare[0], math.nan, True)
        return ModelChoice(words[0], tuple(int(m) for m in fields["modes"].split(",")),
                           fields["axial"], bare[0], math.nan)
    except (IndexError, KeyError, ValueError):
        raise ValueError(f"model {name!r} is not a model name of a sweep (e.g. 'proposed "
                         f"modes=2,3,2,3 axial=condensed rk4 dt=0.02')") from None


def _dynamics_dims(result):
    """The dims the linearized dynamics vary over: those of the step (``dt``): formulation and
    the step's scalars of a grid of fixed formulations; every dim where the models were chosen
    per scene (auto, or a fixed formulation's per-scene axial model: the ``model`` variable)."""
    dims = result.status.dims
    if AUTO in result.formulation.values or "model" in result:
        return dims
    return tuple(d for d in dims if d == "formulation" or d in STEP_SCALARS)


def scene_models(result, dims=None):
    """The ModelChoice of every scene over ``dims`` (default :func:`_dynamics_dims`): the
    ``model`` variable parsed where the sweep wrote one (auto's choices, a per-scene axial
    model), else the config's settings for a fixed formulation (from the attrs).  An object
    array over dims."""
    dims = _dynamics_dims(result) if dims is None else dims
    shape = tuple(result[d].size for d in dims)
    table = np.empty(shape, object)
    attrs = result.attrs
    axis = dims.index("formulation")
    for i, formulation in enumerate(result.formulation.values):
        row = (slice(None),) * axis + (i,)
        if formulation == AUTO or (formulation == PROPOSED and attrs.get("axial") == PER_SCENE):
            if "model" not in result:
                raise ValueError("an auto row needs the variable 'model' (the model each scene "
                                 "ran): give the Dataset the sweep wrote")
            names = result.model.sel(formulation=formulation)
            names = names.isel({d: 0 for d in names.dims if d not in dims})
            names = names.transpose(*(d for d in dims if d != "formulation")).values
            parsed = {name: parse_model(name) for name in np.unique(names.astype(str))}
            table[row] = np.vectorize(parsed.__getitem__, otypes=[object])(names.astype(str))
        elif formulation == EXACT:
            table[row] = ModelChoice(EXACT, (), "dynamic", EXACT_INTEGRATOR, math.nan,
                                     elements=attrs.get("elements"))
        else:
            # per scene, the other formulations run the dynamic modes (sweepbeam.condensation)
            axial = attrs.get("axial", "dynamic")
            table[row] = ModelChoice(str(formulation), tuple(int(m) for m in attrs["modes"]),
                                     "dynamic" if axial == PER_SCENE else axial,
                                     attrs["integrator"], math.nan)
    return table


# --- the linearized dynamics ----------------------------------------------------------------

def _highest(state, condensed):
    """Highest frequency of a linearized state; with condensed axial modes the bending ones'
    (the axial frequencies are not in the model that ran)."""
    f = state.modes.frequency
    return f[state.modes.bending_share > 0.5].max() if condensed else f.max()


def _peak_spin(spin):
    """The highest speed a spin history reaches (a table's own values: its omega_max is the
    step rules' bound on the spline's overshoot)."""
    return float(spin.omega.max()) if isinstance(spin, TabulatedSpin) else float(spin.omega_max)


def _linearized(scene, support, model, constant_strain, cache):
    """(omega_max, stable) of one scene's model: at rest and at its peak spin.  The exact beam
    and the elastica have no modal model: no RK4 step limit applies to their integrators
    (generalized-alpha, the exponential Adams-Bashforth scheme: omega_max NaN), and the
    proposed method with converged modes stands in for their steady states (the linearizations
    agree to the order of the axial strain: tests/test_exact_linear.py; the elastica's straight
    state is the Euler-Bernoulli beam's, tests/test_elastica.py)."""
    exact = model.formulation in (EXACT, ELASTICA)
    form, modes, condensed = (("proposed", REFERENCE_MODES[support], False) if exact else
                              (model.formulation, model.modes, model.axial == "condensed"))
    body, beam, omega = body_of(scene), scene.beam, _peak_spin(scene.spin)
    rest_key = (form, modes, condensed, beam, body, constant_strain)
    if rest_key not in cache:
        cache[rest_key] = _highest(straight_state(beam, support, form, 0.0, modes,
                                                  constant_strain, body), condensed)
    key = rest_key + (omega,)
    if key not in cache:
        settled = settled_state(beam, support, form, omega, modes, constant_strain, body)
        cache[key] = (max(cache[rest_key], _highest(settled, condensed)), settled.stable)
    omega_max, stable = cache[key]
    return (math.nan if exact else omega_max), stable


def linearized_dynamics(result):
    """Per scene of the model it ran (over the dims of the step, ``dt``: (formulation, omega_s,
    L) on a classic grid of fixed formulations, every dim with an auto row): the highest
    frequency omega_max (rad/s) of the linearized modal model over the spin range (at rest and
    at the scene's peak spin; the axial frequencies that bound the step barely change with spin)
    and whether the state settled in at the peak spin is stable.  A model whose axial modes are
    condensed quasi-statically has no axial frequencies: omega_max is then its highest bending
    frequency.  The linearization carries the scene's body (hub, tip body, damping, bending
    plane); its drive (the spin's history after its peak, a base acceleration) loads the beam
    without changing its frequencies, and is not in it.  ``result``: a sweep Dataset or the path
    of its file."""
    result = as_sweep("result", result)
    scenes = SweepScenes(result)
    dims = _dynamics_dims(result)
    models = scene_models(result, dims)
    constant_strain = bool(result.attrs.get("constant_strain", 1))
    omega_max = np.empty(models.shape)
    stable = np.empty(models.shape, np.int8)
    cache = {}
    for index in np.ndindex(models.shape):
        at = {d: i for d, i in zip(dims, index) if d != "formulation"}
        omega_max[index], stable[index] = _linearized(scenes.scene(at), scenes.support,
                                                      models[index], constant_strain, cache)
    return make_dataset({"omega_max": variable("omega_max", omega_max, over=dims),
                         "stable_physics": variable("stable_physics", stable, over=dims)},
                        coords={name: result[name] for name in dims})


def _ran_rk4(result, dims):
    """Whether each scene (over ``dims``) ran classical RK4: the only integrator with a step
    limit of its own here."""
    models = scene_models(result, dims)
    ran = np.vectorize(lambda m: m.integrator == "rk4", otypes=[bool])(models)
    return xr.DataArray(ran, dims=dims, coords={d: result[d] for d in dims})


# --- the reference --------------------------------------------------------------------------

def reference_config(result, formulation=EXACT, modes=None):
    """The config of ``result``'s reference sweep: the result's own scenes (its config less how
    its formulations run, over the grid of its coordinates, with what a selection fixed) run by
    ``formulation``: the exact beam at its converged defaults; the elastica (cantilever only)
    at its defaults, or with ``modes`` (its one mode count); or the proposed method with
    converged modes (``modes``, default REFERENCE_MODES) and RK4 at its default step.  Its
    histories are kept at the result's interval (the spin-up's error compares them)."""
    result = as_sweep("result", result)
    if formulation not in REFERENCE_FORMULATIONS:
        raise ValueError(f"reference formulation must be one of "
                         f"{', '.join(map(repr, REFERENCE_FORMULATIONS))}; got {formulation!r}")
    if modes is not None and formulation == EXACT:
        raise ValueError("modes set the mode counts of a proposed or elastica reference; the "
                         "exact beam has none")
    scenes = SweepScenes(result)
    cfg = scenes.config
    config = dict(scenes.description(), formulations=[formulation],
                  dims=["formulation", *scenes.axes])
    if cfg.history_interval is not None:  # the config's output_interval: histories kept
        config["output_interval"] = cfg.history_interval
    if formulation == "proposed":
        config.update(integrator="rk4", dt="auto", constant_strain=cfg.constant_strain,
                      modes=list(modes or REFERENCE_MODES[cfg.support]))
    elif formulation == ELASTICA and modes is not None:
        config["elastica_modes"] = modes
    return config


def reference_sweep(result, modes=None, formulation=EXACT, **sweep_options):
    """Sweep ``result``'s reference (:func:`reference_config`); ``sweep_options`` go to
    :func:`sweepbeam.sweep` (``out``, ``workers``, ``scheduler``, ``progress``, or config
    settings such as ``axial``)."""
    from .engine import sweep

    config = reference_config(result, formulation, modes)
    sweep_options.setdefault("progress", False)
    try:
        return sweep(config, **sweep_options)
    except ValueError as err:
        raise ValueError(f"the reference ({formulation}) cannot sweep the result's scenes: "
                         f"{err}") from None


def cached_reference(result, path, recompute=False, formulation=EXACT, **sweep_options):
    """``result``'s reference sweep kept in the file ``path``: the file's own if it holds the
    reference of these very scenes (the same config hash), else swept now and written there
    (``recompute``: always).  Returns (reference, a sentence saying which file and whether it
    was reused)."""
    from .engine import resolve_config

    result = as_sweep("result", result)
    config = reference_config(result, formulation)
    expected = resolve_config(config)
    why = "recomputed (asked)" if recompute else "computed"
    if os.path.exists(path) and not os.path.isdir(path) and not recompute:
        try:
            with open_dataset(path) as kept:
                hash_, old, created = (kept.attrs.get("config_hash"), kept.attrs.get("config"),
                                       kept.attrs.get("created", "?"))
        except (OSError, ValueError):
            hash_, old, created = None, None, None
        if hash_ == expected.hash:
            return (open_sweep("reference", path),
                    f"reused {path} (the same scenes, config_hash {hash_[:12]}, made {created})")
        changes = ("changed: " + "; ".join(diff_configs(json.loads(old), expected.canonical()))
                   if old else "not a sweep of sweepbeam")
        why = f"recomputed: {path} held another sweep ({changes})"
    reference = reference_sweep(result, formulation=formulation, out=path,
                                restart=os.path.exists(path), **sweep_options)
    reference.encoding["source"] = path  # what classify records as the reference's source
    return reference, f"{why} -> {path}"


def _reference_row(reference):
    """The row of a reference sweep to judge by: the first of REFERENCE_FORMULATIONS it has
    ("exact", "elastica", "proposed"), else its only one."""
    names = [str(f) for f in reference.formulation.values]
    preferred = next((name for name in REFERENCE_FORMULATIONS if name in names), None)
    if preferred is None and len(names) != 1:
        raise ValueError(f"reference sweep has formulations {names}: give one, or one with "
                         f"{', '.join(map(repr, REFERENCE_FORMULATIONS))}")
    return reference.sel(formulation=preferred or names[0])


def listed(values, at_most=6):
    """Grid values for a message: all of a few, the count and the ends of many."""
    values = list(values)
    return (", ".join(f"{v:g}" for v in values) if len(values) <= at_most else
            f"{len(values)} values from {values[0]:g} to {values[-1]:g}")


def _same_scenes(scenes, ref_scenes):
    """Refuse a reference sweep over other scenes than the result's, saying what differs."""
    mine, theirs = scenes.axes, ref_scenes.axes
    for axis in mine:
        if axis not in theirs:
            raise ValueError(f"reference has no {axis} dim, which the result is over: sweep the "
                             f"reference over the result's grid (classify.reference_sweep)")
        if not np.array_equal(mine[axis], theirs[axis]):
            raise ValueError(f"reference's {axis} values ({listed(theirs[axis])}) differ from "
                             f"the result's ({listed(mine[axis])}): the grids must be the same")
    extra = [axis for axis in theirs if axis not in mine]
    if extra:
        raise ValueError(f"reference is also over {', '.join(extra)}, which the result is not: "
                         f"select the result's value (reference.sel({extra[0]}=...))")
    changes = diff_configs(ref_scenes.description(), scenes.description())
    if changes:
        raise ValueError(f"reference's scenes differ from the result's (reference -> result: "
                         f"{'; '.join(changes)}): its error would not be the result's")


def _reference(result, scenes, reference, sweep_options):
    """(the reference's row, attrs that say what it is)."""
    if reference is not None and sweep_options:
        raise ValueError(f"{', '.join(sweep_options)} set the reference sweep that classify "
                         f"runs with reference=None; with a given reference nothing would "
                         f"use them")
    if isinstance(reference, str) and not reference.endswith(".nc"):
        names = [str(f) for f in result.formulation.values]
        if reference not in names:
            raise ValueError(f"reference formulation {reference!r} is not in the sweep "
                             f"({', '.join(names)}); or give a sweep Dataset over the same "
                             f"grid, the path of its file, or None (the exact beam)")
        return (result.sel(formulation=reference),
                {"reference": reference, "reference_source": f"the result's own {reference!r} row"})
    if reference is None:
        ref = reference_sweep(result, **sweep_options)
        source = "swept by classify"
    elif isinstance(reference, (str, os.PathLike)):
        source = f"the sweep in {os.fspath(reference)}"
        ref = open_sweep("reference", reference)
    elif isinstance(reference, xr.Dataset):
        if "formulation" not in reference.dims and reference.get("formulation") is not None:
            reference = reference.expand_dims("formulation")  # one row, selected
        ref = check_sweep("reference", reference)
        kept = reference.encoding.get("source")
        source = f"the sweep in {kept}" if kept else "a sweep Dataset given to classify"
    else:
        raise TypeError(f"reference must be None (the exact beam, swept now), the name of a "
                        f"formulation of the result, a sweep Dataset over the result's grid, or "
                        f"the path of a sweep file; got {type(reference).__name__}")
    _same_scenes(scenes, SweepScenes(ref, "reference"))
    row = _reference_row(ref)
    attrs = {"reference": _reference_name(row), "reference_source": source}
    if "config_hash" in ref.attrs:
        attrs["reference_config_hash"] = ref.attrs["config_hash"]
    return row, attrs


def _reference_name(ref):
    formulation = str(ref.formulation.values)
    if formulation in (EXACT, AUTO):
        return formulation
    if formulation == ELASTICA:  # its mode count is the config's, not the modal attr modes
        return f"{formulation}, modes {json.loads(ref.attrs['config'])['elastica_modes']}"
    return f"{formulation}, modes " + " ".join(map(str, ref.attrs.get("modes", ())))


def _blew_up(status):
    """Scenes that did not run to the end (a classified file may be classified again)."""
    return status.isin([DIVERGED, UNSTABLE_STEP])


def _peak(ds):
    """The probe's peak |u2| (m) from a sweep's extremes."""
    return np.maximum(abs(ds.u2_min), abs(ds.u2_max))


def probe_error(result, reference):
    """The probe's departure from the reference, as a fraction of the reference's peak |u2|.

    The larger of: the history error max |u2 - u2_ref| during the spin-up (t <= T_s; needs
    histories), and the error of the statistics that describe the rest of the run: the extremes
    u2_min, u2_max and the mean and standard deviation for t >= T_s.  After the spin-up the beam
    oscillates undamped, and a frequency error of 1 % shifts the phase by a whole period every
    100 periods: a point-by-point comparison would then call two runs of the same amplitude and
    mean different, while the statistics see what changes the outcome (a lower amplitude, a
    buckled beam staying in one well or snapping between both).  NaN where either run diverged.
    Returns (error, error_spin_up, error_steady).
    """
    peak = np.maximum(_peak(reference), DEFLECTION_FLOOR * result.L)
    statistics = [abs(result[name] - reference[name]) for name in
                  ("u2_min", "u2_max", "steady_mean", "steady_std")]
    steady = statistics[0]
    for term in statistics[1:]:
        steady = np.maximum(steady, term)
    steady = steady / peak
    if "u2_probe" in result and "u2_probe" in reference:
        ref = reference.u2_probe
        if not np.array_equal(ref.time.values, result.time.values):
            ref = ref.interp(time=result.time)
        during = result.time <= result.T_s
        spin_up = abs(result.u2_probe - ref).where(during).max("time") / peak
        spin_up = spin_up.fillna(0.0)  # T_s = 0: constant spin, no spin-up window
    else:
        spin_up = xr.zeros_like(steady)
    ran = ~_blew_up(result.status)
    return (variable("error", np.maximum(spin_up, steady).where(ran)),
            variable("error_spin_up", spin_up.where(ran)),
            variable("error_steady", steady.where(ran)))


def _positive(name, value, meaning):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number ({meaning}); got {type(value).__name__} "
                        f"{value!r}")
    if not 0 < value < math.inf:
        raise ValueError(f"{name} must be a finite number > 0 ({meaning}); got {value!r}")
    return float(value)


PEAK_TOLERANCE_MEANING = ("the largest accepted departure from the reference, a fraction of its "
                          "peak |u2|")


def check_peak_tolerance(value, name="peak_tolerance"):
    """classify's tolerance, checked (TypeError for a non-number, ValueError out of (0, inf))."""
    return _positive(name, value, PEAK_TOLERANCE_MEANING)


def _peak_tolerance(peak_tolerance, tolerance):
    """classify's tolerance by its name, or by its deprecated alias (with a FutureWarning)."""
    if tolerance is None:
        return check_peak_tolerance(DEFAULT_PEAK_TOLERANCE if peak_tolerance is None
                                    else peak_tolerance)
    if peak_tolerance is not None:
        raise TypeError("give peak_tolerance or its deprecated alias tolerance, not both")
    warnings.warn("classify(tolerance=) is now peak_tolerance= (the departure from the reference "
                  "as a fraction of its peak, not auto's tolerance of the history); tolerance= "
                  "will be removed", FutureWarning, stacklevel=3)
    return check_peak_tolerance(tolerance, "tolerance")


def _check_dynamics(dynamics):
    if not isinstance(dynamics, xr.Dataset):
        raise TypeError(f"dynamics must be None or the Dataset of linearized_dynamics(result); "
                        f"got {type(dynamics).__name__}")
    missing = [name for name in ("omega_max", "stable_physics") if name not in dynamics]
    if missing:
        raise ValueError(f"dynamics lacks {', '.join(missing)}: give the Dataset of "
                         f"linearized_dynamics(result) (or one like it)")
    return dynamics


def classify(result: "xr.Dataset | str | os.PathLike[str]",
             reference: "xr.Dataset | str | os.PathLike[str] | None" = None,
             peak_tolerance: float | None = None, rk4_limit: float = RK4_STEP_LIMIT,
             dynamics: "xr.Dataset | None" = None, *, tolerance: float | None = None,
             **sweep_options: object) -> xr.Dataset:
    """A copy of the sweep ``result`` with ``status`` set to ok / diverged / inaccurate /
    unstable_step / unverified, and the variables that decided it.

    result : a sweep Dataset (any the engine writes: fixed, auto or mixed rows, any grid of scene
        scalars, or a selection of one), or the path of its netCDF file.
    reference : None (sweep the exact beam over the result's scenes at its converged defaults,
        :func:`reference_config`; keyword ``sweep_options`` such as ``scheduler``, ``workers``,
        ``out`` go to that sweep), the name of a formulation in ``result``, or a sweep Dataset
        over the same scenes, or the path of its file (its "exact" row if it has one, else its
        "elastica" row, else its "proposed" row, else its only one).
    peak_tolerance : largest accepted departure from the reference, as a fraction of the
        reference's peak deflection (default 5 %).  Not auto's ``tolerance``, which is the error
        of the history that auto aims at in each scene; ``tolerance=`` is this one's deprecated
        old name.
    rk4_limit : dt * omega_max beyond which RK4 is unstable (judged on the scenes that ran RK4).
    dynamics : :func:`linearized_dynamics` of ``result`` if already at hand (e.g. computed on a
        coarser grid and interpolated, for a map of 10^4-10^5 scenes); default computed here.

    Adds ``error``, ``error_spin_up``, ``error_steady`` (see :func:`probe_error`),
    ``peak_deflection`` (m), ``omega_max`` (rad/s), ``dt_omega_max``, ``stable_physics``; attrs
    record the judgement: ``peak_tolerance``, ``rk4_step_limit``, ``reference`` (what it is),
    ``reference_source`` (where it came from) and ``reference_config_hash``.
    """
    peak_tolerance = _peak_tolerance(peak_tolerance, tolerance)
    rk4_limit = _positive("rk4_limit", rk4_limit, "the RK4 step limit on dt * omega_max")
    if dynamics is not None:
        _check_dynamics(dynamics)
    result = as_sweep("result", result)
    scenes = SweepScenes(result)
    ref, described = _reference(result, scenes, reference, sweep_options)
    out = result.copy()
    dynamics = linearized_dynamics(result) if dynamics is None else dynamics
    out.update(dynamics)
    out["dt_omega_max"] = variable("dt_omega_max", result.dt * dynamics.omega_max)
    out["peak_deflection"] = variable("peak_deflection", _peak(result))
    out["error"], out["error_spin_up"], out["error_steady"] = probe_error(result, ref)
    diverged = _blew_up(result.status)
    step_limited = (out.dt_omega_max > rk4_limit) & _ran_rk4(result, _dynamics_dims(result))
    # Only the step decides: a diverged scene whose steady state is stable is not evidence of
    # the integrator (measured: the proposed 14 m cantilever spun up to 6 rad/s in 5 s reaches
    # u2 = -45 m at t = 3.6 s with RK4 at 0.83 and 0.2 ms and with Newmark at 2 and 1 ms).
    # ... or the sweep's own flag: an exponential RK4 scene whose step its check flags
    # (sweepbeam/exponential_stability.py) and that diverged.
    integrator_failed = diverged & (step_limited | (result.status == UNSTABLE_STEP))
    status = xr.where(out.error > peak_tolerance, INACCURATE, OK)
    status = xr.where(out.error.isnull(), UNVERIFIED, status)  # ran, but the reference did not
    status = xr.where(diverged, DIVERGED, status)
    status = xr.where(integrator_failed, UNSTABLE_STEP, status)
    out["status"] = variable("status", status.transpose(*result.status.dims)).assign_attrs(
        comment=f"classified by sweepbeam.classify against {described['reference']} at "
                f"peak_tolerance {peak_tolerance:g}")
    # xr.where keeps no attrs, not even its coordinates', and assigning its result replaced them.
    out = out.assign_coords({name: result[name] for name in result.coords})
    history = result.attrs.get("history", "")
    out.attrs.update(
        history=(history + "\n" if history else "") + f"{now()} sweepbeam classify "
                f"(against {described['reference']}, peak_tolerance {peak_tolerance:g} of its "
                f"peak |u2|, rk4_step_limit {rk4_limit:g})",
        peak_tolerance=peak_tolerance, rk4_step_limit=rk4_limit, **described)
    return out


def reference_agreement(reference, truth, by_reference, by_truth):
    """How far a reference stands from the truth on the scenes both swept, and whether the
    statuses a result is given against it are those it is given against the truth: what says
    whether a map judged by a cheaper reference (the elastica on 40 000 pixels) is the map the
    truth (the exact beam, on a sample of them) would draw.

    reference, truth : sweeps over the same scenes (their rows to judge by are compared,
        :func:`_reference_row`).
    by_reference, by_truth : one result over those scenes classified against each
        (:func:`classify`).

    Returns a Dataset over the scenes: ``peak_difference``, |peak - the truth's peak| / the
    truth's peak |u2| (floored as classify floors it; NaN where either did not run to the end);
    ``reference_error``, the reference's :func:`probe_error` against the truth; over
    (formulation, scenes) the two classifications' ``status`` and ``status_truth``, ``error``
    and ``error_truth``, and ``same_status``.  A ValueError if the four are not over the same
    scene coordinates."""
    ref, true = (_reference_row(ds).drop_vars("formulation") for ds in (reference, truth))
    try:
        ref, true, mine, theirs = xr.align(ref, true, by_reference, by_truth, join="exact")
    except ValueError as err:
        raise ValueError(f"reference_agreement needs the same scenes in all four: {err}") from None
    ran = ~(_blew_up(ref.status) | _blew_up(true.status))
    floor = DEFLECTION_FLOOR * true.L
    difference = abs(_peak(ref) - _peak(true)) / np.maximum(_peak(true), floor)
    return xr.Dataset({
        "peak_difference": difference.where(ran),
        "reference_error": probe_error(ref, true)[0].where(ran),
        "status": mine.status, "status_truth": theirs.status,
        "error": mine.error, "error_truth": theirs.error,
        "same_status": mine.status == theirs.status,
    }, attrs={"reference": _reference_name(_reference_row(reference)),
              "truth": _reference_name(_reference_row(truth))})


def validity_limit(error, measure, limit):
    """The largest ``measure`` (e.g. peak deflection / L, over scenes) below which every scene's
    ``error`` is within ``limit``; a scene that diverged (NaN error) counts as beyond it.  NaN if
    even the scene of the smallest measure fails; the largest measure if none does."""
    error, measure = np.asarray(error).reshape(-1), np.asarray(measure).reshape(-1)
    order = np.argsort(measure)
    bad = ~(error[order] <= limit)
    if not bad.any():
        return float(measure[order][-1])
    first = int(np.argmax(bad))
    return float(measure[order][first - 1]) if first > 0 else float("nan")


def status_fractions(classified, **selection):
    """Fraction of scenes of each status over the selected part of the grid (dims as in sel)."""
    status = classified.status.sel(**selection)
    return {name: float((status == code).mean()) for code, name in enumerate(STATUS_NAMES)}


def step_limit(beam=None, support="cantilever", steps=20000, low=2.6, high=3.0, rtol=1e-4,
                   integrator="rk4"):
    """Measure the step limit: the smallest dt * omega_max (bisected in [low, high]) at which the
    beam at rest, perturbed in every mode, diverges within ``steps`` steps.

    The linear formulation at rest is an undamped linear system, so this isolates the integrator.
    With ``steps`` steps, divergence (amplitude x 1e4) is seen once the per-step growth exceeds
    ~9 / steps; for RK4 that is within 2e-4 above the true limit at 20000 steps.
    Returns (limit, omega_max); limit is nan if no divergence up to ``high`` (e.g. Newmark).
    """
    beam = beam or Beam(L=10.0, rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7)
    at_rest = straight_state(beam, support, "linear", 0.0)
    omega_max = float(at_rest.modes.frequency.max())
    n = at_rest.q.size
    y0 = np.zeros(2 * n)
    y0[:n] = 1e-3 * beam.L  # every coordinate a thousandth of L: all modes move

    def diverges(ratio):
        dt = ratio / omega_max
        scene = Scene(beam, support, ConstantSpin(0.0), steps * dt)
        run = simulate(scene, "linear", integrator=integrator, dt=dt, output_interval=steps * dt,
                       initial_state=y0)
        return run.attrs["status"] != "ok"

    if not diverges(high):
        return float("nan"), omega_max
    if diverges(low):
        raise ValueError(f"already unstable at dt * omega_max = {low}; lower 'low'")
    while high - low > rtol * high:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if diverges(mid) else (mid, high)
    return 0.5 * (low + high), omega_max
