"""The sweep's configuration: read (TOML or a mapping), checked and made canonical before any work.

A config is a small nested mapping (the same keys in a TOML file and in ``sweep(...)``)::

    support = "cantilever"                      # required: "cantilever" | "pinned"
    formulations = ["proposed", "hdv"]          # default ["auto"]: it chooses the model per
                                                # scene (sweepbeam/auto/)
    t_end = 20.0                                # s
    output_interval = 0.05                      # s; omit (or false) to keep no histories
    dt = "auto"                                 # and the other run options: docs/options.md
    [grid]                                      # each axis: a number, a list, or a range table
    omega_s = { start = 1, stop = 12, num = 12 }   # rad/s, >= 0
    T_s = [5, 10, 15]                              # s, >= 0; 0 is constant spin from t = 0
    L = { start = 5, stop = 20, step = 5 }         # m, > 0 (ranges include stop)
    tip_mass = [0.0, 1.0, 2.0]                     # kg: any scalar of a scene (_grid.SCALARS)
    [scene]                                     # fixed scalars, the spin and the bending plane
    spin = "spin_up"                            # | "constant" | "slew" | "ripple" | "tabulated"
    spin_table = "omega.csv"                    # tabulated only: t (s), omega (rad/s)
    bending = "chordwise"                       # | "flapwise"
    hub_radius = 0.5                            # m; any scalar not in [grid]
    [material]                                  # default the paper's Table 1
    rho = 1.2                                   # kg/m; also E (Pa), A (m^2), I (m^4)

The run options (``integrator``, ``dt``, ``modes``, ``axial``, ``output_interval``, ...) are the
rows of sweepbeam/_options.py that have a config key: their defaults, checks and the config's
spelling of "not given" (TOML has no null: ``dt = "auto"``, ``output_interval = false``) come
from there.  A key given a value other than its default that applies to none of the sweep's
formulations is refused (``elements`` without "exact", ``tolerance`` without "auto").

The dims are formulation, then omega_s, T_s and L (every grid has had them: an axis not given is
the paper's value as a one-value dim, unless fixed in [scene] or not a scalar of the spin), then
the other axes of [grid] in the config's order (``dims`` lists another order; the canonical form
keeps it).  Every value is checked by the Scene's own validation under its key (``grid.tip_mass
= -1.0: tip_mass must be ...``).

Every error is a ValueError (a wrong type: sweepbeam._validation.ParameterTypeError, a TypeError
too) that names the key (``grid.omega_s``, ``material.E`` ...) and the accepted range.  t_end
must be a whole number of output intervals (output_interval, else 10 ms; with a fixed dt the
interval must be a whole number of steps): a sweep ends exactly at t_end or is refused, never
rounded to a nearby end time.  A grid holds at most ``MAX_SCENES`` scenes and its results at most
``MAX_MEMORY_BYTES`` (_validation), checked before any value is made.  The canonical form
resolves ranges into their values, so two configs that describe the same scenes have the same
hash, and the hash is what resume compares.
"""
import hashlib
import json
import math
import numbers
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..auto import AUTO, DEFAULT_TOLERANCE
from ..elastica import DEFAULT_MODES as ELASTICA_MODES, REFUSED_SUPPORTS, check_quadrature
from ..exponential import EXPONENTIAL_RK4, check_axial
from ..formulations import ALL_FORMULATIONS, ELASTICA
from ..modes import SUPPORTS
from ..scenes import BENDING_PLANES, PAPER_T_END, as_modes
from ..steps import DEFAULT_OUTPUT_INTERVAL
from .._options import (CONFIG_NAMES, CONFIG_OPTIONS, config_default, config_settings,
                        refuse_inapplicable)
from .._validation import (MAX_SCENES, ParameterTypeError, check_memory, one_of, positive_finite,
                           whole_intervals, whole_steps)
from ._grid import (BEAM, CLASSIC_AXES, MATERIAL, SCALARS, SPIN_KINDS, SPIN_ONLY, UNITS, SceneGrid,
                    applicable, defaults, first_bad_scalar, load_table)

# The scene's keys, then the run options' (sweepbeam/_options.py).
TOP_KEYS = ("support", "formulations", "t_end", "grid", "material", "scene",
            "dims") + CONFIG_OPTIONS
# The hash is of the canonical form as first written, when output_interval was history_interval:
# the files and checkpoints of sweeps run before keep being reused and resumed.
HASHED_NAMES = {"output_interval": "history_interval"}
# The axial model of a config that gives none, in its hash and attrs: each scene's by
# sweepbeam.condensation.default_axial (the model variable says which ran).
PER_SCENE = "per_scene"
SCENE_KEYS = tuple(SCALARS) + ("spin", "spin_table", "bending")
# The axes of the classic grid (and of trace_boundaries); every scalar is a grid axis now.
GRID_AXES = CLASSIC_AXES
GRID_UNITS = UNITS
# omega_s = 0 is a beam at rest and T_s = 0 a constant spin from t = 0: both are valid scenes
# (the spin-up's grid rule, _grid.make_spin); the other axes are bounded by the Scene itself.
GRID_ALLOWS_ZERO = {"omega_s": True, "T_s": True, "L": False}
RANGE_KEYS = ("start", "stop", "num", "step")
MATERIAL_UNITS = {name: UNITS[name] for name in MATERIAL}
CLASSIC_DIMS = ("formulation",) + CLASSIC_AXES


@dataclass(frozen=True)
class SweepConfig:
    support: str
    formulations: tuple
    integrator: str
    dt: object  # "auto" or a step in s
    t_end: float
    modes: tuple  # (mu1, mu2, nu1, nu2)
    constant_strain: bool
    history_interval: object  # the config's output_interval: None (no histories kept) or s
    axes: dict  # grid axis name -> its values, in dims order (after formulation)
    fixed: dict  # every other scalar of the scenes -> its value
    spin: str = "spin_up"
    spin_table: object = None  # the TabulatedSpin of spin "tabulated"
    bending: str = "chordwise"
    axial: str | None = None  # None: per scene (sweepbeam.condensation.default_axial)
    # How the scenes are run, not what they give (bit-identical results): not in the hash.
    specialize: bool = False
    # Cable elements of the exact formulation (None: its converged default).
    elements: object = None
    tolerance: float = DEFAULT_TOLERANCE  # of the "auto" formulation
    # The elastica's mode count and Gauss points (None: its default for the modes).
    elastica_modes: int = ELASTICA_MODES
    quadrature: object = None

    @property
    def dims(self):
        return ("formulation",) + tuple(self.axes)

    @property
    def shape(self):
        return (len(self.formulations),) + tuple(len(v) for v in self.axes.values())

    @property
    def n_scenes(self):
        return math.prod(self.shape)

    def values_of(self, name):
        """The values a scalar takes in the sweep: its axis, its fixed value, or none."""
        if name in self.axes:
            return self.axes[name]
        return (self.fixed[name],) if name in self.fixed else ()

    # The classic axes by name (boundaries, warnings, tests).
    omega_s = property(lambda self: self.values_of("omega_s"))
    T_s = property(lambda self: self.values_of("T_s"))
    L = property(lambda self: self.values_of("L"))

    @property
    def material(self):
        """The fixed material scalars (all four unless some are grid axes)."""
        return {name: self.fixed[name] for name in MATERIAL if name in self.fixed}

    @property
    def is_classic(self):
        """The grid of every sweep before issue 15: dims (formulation, omega_s, T_s, L), the
        paper's spin-up, material on [material], nothing else of a scene set."""
        return self.dims == CLASSIC_DIMS and not self._scene_settings()

    def grid(self):
        """The :class:`SceneGrid` that makes the sweep's scenes from their grid index."""
        return SceneGrid(self.support, self.t_end, self.spin, self.spin_table, self.bending,
                         self.fixed, self.axes)

    @property
    def output_interval(self):
        """The interval that steps are fitted to: the config's output_interval, else simulate's
        default (so that a sweep without histories has the same steps, and summaries, as one
        with)."""
        return DEFAULT_OUTPUT_INTERVAL if self.history_interval is None else self.history_interval

    def _scene_settings(self):
        """The [scene] table of the canonical form: what is not the paper's (and the classic
        axes that are fixed, not dims)."""
        paper = defaults(self.support)
        scene = {}
        if self.spin != "spin_up":
            scene["spin"] = self.spin
        if self.spin_table is not None:
            scene["spin_table"] = dict(times=self.spin_table.times.tolist(),
                                       omega=self.spin_table.omega.tolist())
        if self.bending != "chordwise":
            scene["bending"] = self.bending
        for name, value in self.fixed.items():
            if name not in MATERIAL and (name in CLASSIC_AXES or value != paper[name]):
                scene[name] = value
        return scene

    def canonical(self):
        """A JSON-able dict of every setting that changes a result (not how it is run)."""
        scene = self._scene_settings()
        return dict(
            support=self.support, formulations=list(self.formulations),
            integrator=self.integrator, dt=self.dt, t_end=self.t_end, modes=list(self.modes),
            constant_strain=self.constant_strain, output_interval=self.history_interval,
            grid={axis: list(values) for axis, values in self.axes.items()},
            material=self.material,
            # Only when not the default, so that configs written before the key existed keep
            # their hash (and their checkpoints stay resumable).
            axial=self.axial or PER_SCENE,
            **({} if self.elements is None else {"elements": self.elements}),
            **({"tolerance": self.tolerance} if AUTO in self.formulations else {}),
            **({"elastica_modes": self.elastica_modes,
                "quadrature": check_quadrature(self.quadrature, self.elastica_modes)}
               if ELASTICA in self.formulations else {}),
            **({"scene": scene} if scene else {}),
            # JSON sorts the grid's keys: the order of the dims is kept here.
            **({} if tuple(self.axes) == CLASSIC_AXES else {"dims": list(self.dims)}))

    def to_json(self):
        return json.dumps(self.canonical(), sort_keys=True)

    @property
    def hash(self):
        hashed = {HASHED_NAMES.get(key, key): value for key, value in self.canonical().items()
                  # the dynamic axial modes were the default, left out of the hash: their
                  # sweeps' checkpoints stay resumable
                  if (key, value) != ("axial", "dynamic")}
        return hashlib.sha256(json.dumps(hashed, sort_keys=True).encode()).hexdigest()


def load_config(path):
    """Read a TOML config file (errors name the file)."""
    path = os.fspath(path)
    if os.path.isdir(path):
        raise ValueError(f"config file {path!r} is a folder; give the path of a TOML file")
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise ValueError(f"config file {path!r} does not exist") from None
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"config file {path!r} is not valid TOML: {err}") from None
    except UnicodeDecodeError:  # tomllib reads UTF-8 text only
        raise ValueError(f"config file {path!r} is not valid TOML: it is not UTF-8 text (a "
                         f"binary file?)") from None
    except OSError as err:
        raise ValueError(f"config file {path!r} cannot be read: {err.strerror}") from None


def _number(key, value):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterTypeError(f"{key} must be a number; got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{key} must be finite; got {value!r}")
    return value


def _check_keys(where, mapping, accepted):
    if not isinstance(mapping, Mapping):
        raise ParameterTypeError(f"{where} must be a table (mapping) of "
                                 f"{', '.join(accepted)}; got {mapping!r}")
    unknown = [k for k in mapping if k not in accepted]
    if unknown:
        raise ValueError(f"unknown key {unknown[0]!r} in {where}; accepted keys: "
                         f"{', '.join(accepted)}")


def _check_axis_size(key, count):
    """Before the values are made: a range of 1e9 values would exhaust memory right here."""
    if count > MAX_SCENES:
        raise ValueError(f"{key} range has {count:.3g} values; a sweep holds at most "
                         f"{MAX_SCENES:.0e} scenes in all: use fewer values (num) or a larger "
                         f"step")


def _range_values(key, spec):
    """{start, stop, num} (numpy.linspace) or {start, stop, step}; both include stop."""
    _check_keys(key, spec, RANGE_KEYS)
    for needed in ("start", "stop"):
        if needed not in spec:
            raise ValueError(f"{key} range needs 'start' and 'stop' and one of 'num', 'step'; "
                             f"'{needed}' is missing")
    if ("num" in spec) == ("step" in spec):
        raise ValueError(f"{key} range needs exactly one of 'num' (count) and 'step' (spacing)")
    start, stop = _number(f"{key}.start", spec["start"]), _number(f"{key}.stop", spec["stop"])
    if stop < start:
        raise ValueError(f"{key} range is empty: stop = {stop} < start = {start}")
    if "num" in spec:
        num = spec["num"]
        if isinstance(num, bool) or not isinstance(num, numbers.Integral) or num < 1:
            raise ValueError(f"{key}.num must be an integer >= 1; got {num!r}")
        _check_axis_size(key, num)
        if num > 1 and stop == start:
            raise ValueError(f"{key} range has num = {num} but start = stop = {start}")
        return np.linspace(start, stop, int(num))
    step = _number(f"{key}.step", spec["step"])
    if step <= 0:
        raise ValueError(f"{key}.step must be > 0; got {step!r}")
    # The small tolerance keeps stop when (stop - start) / step is an integer up to round-off.
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    _check_axis_size(key, count)
    return start + step * np.arange(count)


def grid_axis(axis, spec, key=None):
    """The values of one grid axis (a number, a non-empty list, or a range), checked."""
    key = key or f"grid.{axis}"
    if isinstance(spec, Mapping):
        values = _range_values(key, spec)
    elif isinstance(spec, (list, tuple, np.ndarray)):
        if len(spec) == 0:
            raise ValueError(f"{key} is an empty list; give at least one value")
        values = np.array([_number(f"{key}[{i}]", v) for i, v in enumerate(spec)])
    else:
        values = np.array([_number(key, spec)])
    low = float(values.min())
    if axis in GRID_ALLOWS_ZERO and (low < 0 or (low == 0 and not GRID_ALLOWS_ZERO[axis])):
        bound = ">= 0" if GRID_ALLOWS_ZERO[axis] else "> 0"
        raise ValueError(f"{key} values must be {bound} ({GRID_UNITS[axis]}); got {low!r}")
    if len(np.unique(values)) != len(values):
        raise ValueError(f"{key} has repeated values; each value must appear once")
    return tuple(float(v) for v in values)


def _formulations(value):
    names = [value] if isinstance(value, str) else value
    if not isinstance(names, (list, tuple)) or not names:
        error = ParameterTypeError if not isinstance(names, (list, tuple)) else ValueError
        raise error(f"formulations must be a non-empty list of "
                    f"{', '.join(ALL_FORMULATIONS + (AUTO,))}; got {value!r}")
    for name in names:
        one_of("formulations", name, ALL_FORMULATIONS + (AUTO,))
    if len(set(names)) != len(names):
        raise ValueError(f"formulations lists a formulation twice: {names!r}")
    return tuple(names)


def _material(value):
    _check_keys("material", value, MATERIAL)
    return {name: positive_finite(f"material.{name}", v, MATERIAL_UNITS[name])
            for name, v in value.items()}


def _scene_table(value):
    """The [scene] table: (spin, table, bending, fixed scalars), each checked by its key."""
    _check_keys("[scene]", value, SCENE_KEYS)
    spin = one_of("scene.spin", value.get("spin", "spin_up"), SPIN_KINDS)
    bending = one_of("scene.bending", value.get("bending", "chordwise"), BENDING_PLANES)
    table = None
    if spin == "tabulated":
        if "spin_table" not in value:
            raise ValueError("scene.spin_table is required with spin = 'tabulated': the path of "
                             "a CSV file of t (s) and omega (rad/s)")
        try:
            table = load_table("scene.spin_table", value["spin_table"])
        except ValueError as err:
            raise ValueError(f"scene.spin_table: {err}") from None
    elif "spin_table" in value:
        raise ValueError(f"scene.spin_table applies to spin = 'tabulated' only; got spin = "
                         f"{spin!r}")
    fixed = {name: _number(f"scene.{name}", v) for name, v in value.items()
             if name in SCALARS}
    for name in set(fixed) & set(GRID_ALLOWS_ZERO):  # the grid's own bounds, as on an axis
        grid_axis(name, fixed[name], f"scene.{name}")
    return spin, table, bending, fixed


def _scene_axes(mapping, support):
    """(spin, table, bending, fixed scalars, grid axes in dims order) of the config."""
    grid_spec = mapping.get("grid", {})
    _check_keys("[grid]", grid_spec, tuple(SCALARS))
    spin, table, bending, fixed = _scene_table(mapping.get("scene", {}))
    material = _material(mapping.get("material", {}))
    for name in material:
        if name in fixed:
            raise ValueError(f"{name} is given twice, as material.{name} and scene.{name}; "
                             f"give it once")
    fixed.update(material)
    exists = applicable(spin)
    for name in list(grid_spec) + list(fixed):
        where = "grid" if name in grid_spec else "scene"
        if name in grid_spec and name in fixed:
            raise ValueError(f"grid.{name} is also fixed (scene.{name} or material.{name}); a "
                             f"scalar is either a grid axis or fixed")
        if name not in exists:
            raise ValueError(f"{where}.{name} does not apply to spin = {spin!r} (its scalars: "
                             f"{', '.join(n for n in exists if n in SPIN_ONLY) or 'none'})")
    names = [a for a in CLASSIC_AXES if a in exists and a not in fixed]
    names += [a for a in grid_spec if a not in names]
    if "dims" in mapping:
        order = mapping["dims"]
        expected = ["formulation"] + sorted(names)
        if (not isinstance(order, (list, tuple)) or not order or order[0] != "formulation"
                or sorted(order[1:]) != expected[1:] or len(set(order)) != len(order)):
            raise ValueError(f"dims must list formulation first and then the grid's axes "
                             f"({', '.join(names)}) once each; got {order!r}")
        names = list(order[1:])
    paper = defaults(support)
    fixed = {name: fixed.get(name, paper[name]) for name in exists if name not in names}
    axes = {name: grid_axis(name, grid_spec.get(name, paper[name])) for name in names}
    return spin, table, bending, fixed, axes


def _check_scenes(cfg, fixed_keys):
    """Every value through the Scene's own checks, named by its key, before any work: the
    scenes that see every value (SceneGrid.probes) are made."""
    grid = cfg.grid()
    for axis, index in grid.probes():
        try:
            grid.scene(index)
        except ValueError as err:
            if axis is None:  # the first scene: find the first scalar that breaks it
                name, why = first_bad_scalar(cfg.support, cfg.t_end, cfg.spin, cfg.spin_table,
                                             cfg.bending, grid.values(index))
                key = "[scene]" if name is None else fixed_keys.get(name, f"grid.{name}")
                shown = "" if name is None else f" = {grid.values(index)[name]!r}"
                raise ValueError(f"{key}{shown}: {why}") from None
            if axis == "beam":
                beam_axes = [f"grid.{n}" for n in grid.names if n in BEAM]
                raise ValueError(f"{' x '.join(beam_axes)} (the beam's extremes): {err}") from None
            raise ValueError(f"grid.{axis} = {grid.values(index)[axis]!r}: {err}") from None


def _run_options(mapping, support, formulations):
    """The run options of the config, checked and with their defaults: (values by option name,
    the keys as written by option name)."""
    given, keys = config_settings(mapping)
    defaults = {name: config_default(name) for name in CONFIG_NAMES}
    defaults["modes"] = as_modes(None, support).as_tuple()
    options = {**defaults, **given}
    try:
        options["modes"] = as_modes(given.get("modes"), support,
                                    options["constant_strain"]).as_tuple()
    except ValueError as err:
        raise type(err)(f"modes = {given.get('modes')!r}: {err}") from None
    if options["axial"] == PER_SCENE:
        options["axial"] = None
    if options["axial"] is None and options["integrator"] == EXPONENTIAL_RK4:
        options["axial"] = "condensed"  # the only axial model it runs (a per-scene choice else)
    if options["quadrature"] is not None:  # its lower bound is the mode count's
        check_quadrature(options["quadrature"], options["elastica_modes"])
    if AUTO in formulations:
        if options["dt"] != "auto":
            raise ValueError(f"dt must be 'auto' when formulations include 'auto' (it chooses "
                             f"each scene's step; formulations default to ['auto']: give "
                             f"formulations = ['proposed'] for a fixed step); got "
                             f"{options['dt']!r}")
        if not options["constant_strain"]:
            raise ValueError("constant_strain = false is an ablation of a fixed model, not for "
                             "formulation 'auto'")
    for name in given:
        if options[name] != defaults[name]:
            refuse_inapplicable(name, keys[name], formulations)
    # After the keys that apply to none of the formulations are refused: an exact sweep given
    # integrator = "etdrk4" hears that integrator is not its option, not which axial it needs.
    if options["axial"] is not None:
        check_axial(options["integrator"], options["axial"])
    return options, keys


def parse_config(mapping):
    """Check a config mapping and return its :class:`SweepConfig` (ValueError naming the key)."""
    _check_keys("the config", mapping, TOP_KEYS)
    if "support" not in mapping:
        raise ValueError(f"support is required: one of {', '.join(map(repr, SUPPORTS))}")
    support = one_of("support", mapping["support"], tuple(SUPPORTS))
    formulations = _formulations(mapping.get("formulations", AUTO))
    if ELASTICA in formulations and support in REFUSED_SUPPORTS:
        raise ValueError(f"formulations: 'elastica' does not take support {support!r}: "
                         f"{REFUSED_SUPPORTS[support]}")
    t_end = positive_finite("t_end", mapping.get("t_end", PAPER_T_END), "s")
    options, keys = _run_options(mapping, support, formulations)
    dt, history_interval = options["dt"], options["output_interval"]
    interval_key = keys.get("output_interval", "output_interval")
    interval = DEFAULT_OUTPUT_INTERVAL if history_interval is None else history_interval
    if dt == "auto":  # a fixed dt fits its own interval: checked with the steps (_plan)
        whole_intervals(t_end, interval, interval_key if history_interval is not None
                        else "the default output interval")
    elif history_interval is not None:
        whole_steps(history_interval, dt, interval_key)
    spin, table, bending, fixed, axes = _scene_axes(mapping, support)
    n_scenes = len(formulations) * math.prod(len(values) for values in axes.values())
    if n_scenes > MAX_SCENES:
        sizes = " x ".join(str(len(v)) for v in ([formulations] + list(axes.values())))
        names = " x ".join(["formulations"] + [f"grid.{a}" for a in axes])
        raise ValueError(f"the grid has {n_scenes:.3g} scenes ({names} = {sizes}), more than a "
                         f"sweep may hold ({MAX_SCENES:.0e}); use fewer values or split the "
                         f"sweep")
    config = SweepConfig(support, formulations, options["integrator"], dt, t_end,
                         options["modes"], options["constant_strain"], history_interval,
                         axes=axes, fixed=fixed, spin=spin, spin_table=table, bending=bending,
                         axial=options["axial"], specialize=options["specialize"],
                         elements=options["elements"], tolerance=options["tolerance"],
                         elastica_modes=options["elastica_modes"],
                         quadrature=options["quadrature"])
    given = {**{n: f"scene.{n}" for n in mapping.get("scene", {})},
             **{n: f"material.{n}" for n in mapping.get("material", {})}}
    _check_scenes(config, given)
    n_history = 0 if history_interval is None else int(round(t_end / history_interval)) + 1
    # Per scene: the summaries, status, steps and wall time (~60 bytes), two histories; the
    # Dataset made at the end holds a second copy.
    check_memory(2 * config.n_scenes * (64 + 2 * 8 * n_history),
                 f"the results of {config.n_scenes} scenes"
                 + (f" with histories every {interval_key} = {history_interval} s"
                    if n_history else ""),
                 f"use a coarser {interval_key} (or none), a smaller grid, or a shorter t_end")
    return config


def diff_configs(old, new):
    """Human-readable lines for the settings that differ between two canonical dicts."""
    def flat(d, prefix=""):
        for key, value in d.items():
            if isinstance(value, dict):
                yield from flat(value, f"{prefix}{key}.")
            else:
                yield f"{prefix}{key}", value

    def short(value):
        if isinstance(value, list) and len(value) > 4:
            return f"{len(value)} values from {value[0]} to {value[-1]}"
        return repr(value)

    # A config written before output_interval had its name (HASHED_NAMES) compares by the new one.
    renamed = {new_name: old_name for new_name, old_name in HASHED_NAMES.items()}
    old = {next((n for n, o in renamed.items() if o == key), key): value
           for key, value in old.items()}
    a, b = dict(flat(old)), dict(flat(new))
    return [f"{key}: {short(a.get(key))} -> {short(b.get(key))}"
            for key in sorted(set(a) | set(b)) if a.get(key) != b.get(key)]
