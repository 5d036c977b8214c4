"""Every option of a run, described once: name, default, check, unit, the formulations it applies
to, help, and how it appears in a sweep config and on the command line.

``simulate`` resolves its keyword options here (:func:`resolve`: the given ones checked, the rest
the formulation's defaults, an option the formulation does not take refused by name), the sweep
config parser reads its run keys here (:func:`config_settings`), ``sweep`` checks its execution
options here, the CLI makes its flags from the rows (:func:`add_flags`) and passes each
formulation only the flags that apply to it (:func:`options_for_each`), and
``python -m sweepbeam._options`` writes the table of docs/options.md (:func:`markdown`), which a
test holds equal to this module.

A formulation's options are rows: a row names the formulations it applies to, so adding a
formulation is adding its name to the rows it shares (``dt``, ``output_interval``, ...) and rows of
its own; a name may have one row per group of formulations (a mode count that means another thing
for another model), each with its own check.  None means "not given" everywhere: the formulation's
default then applies (``default``, or what the run decides, said in ``default_text``).
"""
import argparse
import numbers
import os
import reprlib
import sys
import textwrap
import warnings
from dataclasses import dataclass, field
from types import MappingProxyType

from . import elastica
from .auto._choice import AUTO, DEFAULT_TOLERANCE, TOLERANCE_RANGE, check_tolerance
from .exact import DEFAULT_ELEMENTS, MAX_ELEMENTS, check_elements
from .formulations import ALL_FORMULATIONS, AXIAL_MODELS, ELASTICA, EXACT, FORMULATIONS
from .modal import INTEGRATORS
from .scenes import MAX_MODES
from .steps import DEFAULT_OUTPUT_INTERVAL, RK4_STABILITY_LIMIT
from ._validation import (DEFAULT_MAX_STEPS, ParameterTypeError, boolean, integer_in_range,
                          max_steps_setting, one_of, positive_finite)

MODAL = FORMULATIONS  # linear, hdv, naive, proposed: modal models on one kernel
STEPPED = MODAL + (EXACT, ELASTICA)  # the formulations that run as told (auto chooses its own)
EVERY = ALL_FORMULATIONS + (AUTO,)  # what ``formulation=`` accepts, "auto" last
SWEEP = "sweep"  # the applies-to of the options of ``sweep`` itself (how the scenes are run)
# How the local cluster of a sweep runs its tasks, by dask's names (engine/_executor.py).
SCHEDULERS = ("auto", "threads", "processes")
_NO_TOKEN = object()  # config_none of a key whose only "not given" is leaving it out


def _any(name, value):
    return value


def _choice(choices):
    return lambda name, value: one_of(name, value, choices)


def _positive(unit):
    return lambda name, value: positive_finite(name, value, unit)


def _count(low, high):
    return lambda name, value: integer_in_range(name, value, low, high)


def _mode_counts(name, value):
    """Four counts or a Modes; their ranges and the support's rules are the run's check
    (sweepbeam.scenes.as_modes), which needs the support."""
    if isinstance(value, (str, bytes)) or not (hasattr(value, "__iter__")
                                               or hasattr(value, "as_tuple")):
        raise ParameterTypeError(f"{name} must be (mu1, mu2, nu1, nu2); got {value!r}")
    return value


def _elastica_modes(name, value):
    return elastica.check_modes(value, name)


def _quadrature(name, value):
    """Gauss points; the bound below by the mode count (modes + 2) is the run's check, which
    knows the modes (sweepbeam.elastica.check_quadrature)."""
    expected = f"{name} must be an integer in [modes + 2, {elastica.MAX_QUADRATURE}]"
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ParameterTypeError(f"{expected}; got {value!r}")
    if not elastica.MIN_MODES + 2 <= value <= elastica.MAX_QUADRATURE:
        raise ValueError(f"{expected}; got {value!r}")
    return int(value)


def _max_steps(name, value):
    max_steps_setting(value, name)
    return value  # None stays "the default limit": check_work names it so


def _address(name, value):
    """A dask scheduler's address, checked before any work (dask's own errors come late and do
    not say which setting they are about)."""
    expected = f"{name} must be the address of a dask scheduler, e.g. 'tcp://host:8786'"
    if not isinstance(value, str):
        raise ParameterTypeError(f"{expected}; got {value!r}")
    if not value.strip() or any(c.isspace() for c in value):
        raise ValueError(f"{expected}; got {value!r}")
    from distributed.comm import registry
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(value)
        registry.get_backend(scheme)
        if scheme in ("tcp", "tls", "ws", "wss"):
            parse_host_port(location)
    except ValueError as err:
        raise ValueError(f"{expected}; got {value!r} ({err})") from None
    return value


def _scheduler(name, value):
    """dask's word: how a local cluster runs; an address given here is pointed to ``address``."""
    if isinstance(value, str) and value not in SCHEDULERS and (":" in value or "/" in value):
        raise ValueError(f"{name} is how the local cluster runs the tasks, as dask names it "
                         f"({', '.join(map(repr, SCHEDULERS))}); {value!r} looks like the "
                         f"address of a dask scheduler: pass it as address= (--address on the "
                         f"command line)")
    return one_of(name, value, SCHEDULERS)


def _progress(name, value):
    if value is not None and not isinstance(value, bool):
        raise ParameterTypeError(f"{name} must be True, False or None; got {value!r}")
    return value


def _max_steps_flag(text):
    """--max-steps: a count such as 5e10 or 50000000000."""
    try:
        number = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number of steps; got "
                                         f"{text!r}") from None
    if not number.is_integer() or number < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number of steps >= 1; got {text!r}")
    return int(number)


@dataclass(frozen=True)
class Option:
    """One row of the table: an option as simulate, a sweep config, sweep and the CLI see it."""

    name: str
    applies: tuple  # formulations (and SWEEP for sweep's own options)
    help: str
    check: object = _any  # (name, value) -> the value, checked; raises naming ``name``
    default: object = None  # when not given; a mapping formulation -> default where they differ
    default_text: str | None = None  # the default in words (where the run decides it)
    unit: str = ""
    accepts: str = ""  # the accepted values in words
    choices: tuple | None = None  # the accepted names, for a flag's choices
    # In a sweep config: the key is the name (config False: not a config key); ``config_none``
    # is the config's spelling of "not given" (TOML has no null), ``config_applies`` the
    # formulations a sweep honours it for where they differ from ``applies``, ``config_text``
    # what the key does in a sweep where it differs from simulate.
    config: bool = True
    config_none: object = _NO_TOKEN
    config_applies: tuple | None = None
    config_text: str = ""
    # On the command line: the flags (empty: ``--name``; None: no flag) and argparse settings.
    flags: tuple | None = ()
    cli: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    flag_text: str = ""  # the flag's help where it says another thing than ``help``
    # A keyword of simulate (and a flag of sweepbeam simulate); False: a sweep config's key
    # only (a sweep config runs several formulations at once: a key per meaning).
    simulate: bool = True
    # A deprecated name: the option that replaces it, and whether it is the same option renamed
    # (its value passes on as it is) or another meaning kept for old callers.
    deprecated_for: str | None = None
    renamed: bool = False
    # Formulation -> why the option is refused there, where the reason says more than
    # "it applies to ...".
    refusals: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))

    def default_for(self, formulation):
        if isinstance(self.default, MappingProxyType):
            return self.default[formulation]
        return self.default

    @property
    def flag_names(self):
        if self.flags is None:
            return ()
        return self.flags or ("--" + self.name.replace("_", "-"),)

    @property
    def flag(self):
        names = self.flag_names
        return names[0] if names else None

    @property
    def default_words(self):
        if self.default_text is not None:
            return self.default_text
        values = {repr(self.default_for(f)) for f in self.applies if f != SWEEP} or {
            repr(self.default)}
        return ", ".join(sorted(values))


def _by_formulation(**defaults):
    table = {}
    for group, value in defaults.items():
        for formulation in {"modal": MODAL, "auto": (AUTO,), "elastica": (ELASTICA,)}[group]:
            table[formulation] = value
    return MappingProxyType(table)


# A flag whose names the table's check takes, not argparse's choices: an address given as a
# scheduler gets the check's hint to use --address.
_NAMES_CHECKED = MappingProxyType({"metavar": "|".join(SCHEDULERS), "choices": None})

_AUTO_CHOOSES = ("cannot be set with formulation='auto' (it chooses the model; name a "
                 "formulation, e.g. formulation={example!r}, to fix it)")

OPTIONS = (
    # --- what runs: simulate's keyword options, a sweep config's keys, simulate's flags ---
    Option("modes", MODAL, "mode counts (mu1, mu2, nu1, nu2): axial modes, bending modes, axial "
           "strain functions, curvature functions", check=_mode_counts, unit="1",
           default_text="the paper's: (2, 3, 2, 3) cantilever, (2, 3, 3, 3) pinned",
           accepts=f"four integers in [1, {MAX_MODES}]; nu1 >= mu1 (pinned with the constant "
                   f"strain: mu1 + 1), nu2 >= mu2",
           cli=MappingProxyType(dict(type=int, nargs=4, metavar=("MU1", "MU2", "NU1", "NU2")))),
    Option("modes", (ELASTICA,), "the tangent angle's modes (the slopes of the clamped-free "
           "beam's; with a tip body two polynomial shapes replace the last two)",
           check=_elastica_modes, unit="1", default=elastica.DEFAULT_MODES,
           accepts=f"one integer in [{elastica.MIN_MODES}, {elastica.MAX_MODES}]", config=False,
           cli=MappingProxyType(dict(type=int, metavar="N"))),
    Option("integrator", MODAL, f"rk4: fixed-step classical Runge-Kutta (stable for dt * "
           f"omega_max < {RK4_STABILITY_LIMIT}, omega_max the model's highest frequency); "
           f"newmark: average acceleration with Newton iterations (unconditionally stable); "
           f"etdrk4: exponential RK4, with axial 'condensed' only (the bending modes' "
           f"linearization at the highest spin rate integrated exactly: a step past RK4's "
           f"limit stays stable, its accuracy that of the slow motion)",
           check=_choice(tuple(INTEGRATORS)), default="rk4", choices=tuple(INTEGRATORS)),
    Option("integrator", (ELASTICA,), "etdab3: exponential Adams-Bashforth of order 3 (the "
           "straight beam's linearization at the step's spin level integrated exactly, one "
           "evaluation a step, steps far past RK4's limit); rk4: classical Runge-Kutta",
           check=_choice(tuple(elastica.INTEGRATORS)), default=elastica.DEFAULT_INTEGRATOR,
           choices=tuple(elastica.INTEGRATORS), config=False),
    Option("dt", STEPPED, "time step", check=_positive("s"), unit="s",
           cli=MappingProxyType(dict(type=float, metavar="SECONDS")),
           default_text="from the model's highest frequency (rk4, etdrk4: half RK4's stability "
                        "limit; newmark: 0.1 rad a step of the stiffest bending mode; exact: "
                        "0.025 rad of the first bending frequency at speed; elastica's etdab3: "
                        "10 ms up to six modes, shorter past them and at high spin) and the "
                        "drive's (0.1 rad a step of a ripple's, the base's or a table's "
                        "frequency; exact: 0.025 rad), shortened to divide the output interval; "
                        "attrs dt_set_by say which",
           accepts="a finite number > 0; exact: at most 1 rad of its first bending frequency "
                   "at speed",
           config_none="auto", config_text='"auto" (the default) or a step in s'),
    Option("output_interval", EVERY, "time between output samples: the default step is "
           "shortened to divide it; with a given dt it must be a whole number of steps; t_end "
           "must be a whole number of intervals; auto: the interval its step ladder divides "
           "(its samples are max(dt, output_interval) apart)", check=_positive("s"), unit="s",
           default_text=f"{DEFAULT_OUTPUT_INTERVAL:g} s (a sweep: no histories, steps fitted "
                        f"to {DEFAULT_OUTPUT_INTERVAL:g} s)",
           accepts="a finite number > 0", config_none=False,
           cli=MappingProxyType(dict(type=float, metavar="SECONDS")),
           config_text="the probe histories are kept at this interval; leave it out (or false) "
                       "to keep the summaries only"),
    Option("constant_strain", MODAL, "keep the constant axial strain function of the pinned "
           "beam (an ablation switch)", check=boolean, default=True, accepts="True or False",
           flags=("--no-constant-strain",), flag_text="drop the constant axial strain function "
                                                       "of the pinned beam (an ablation)",
           cli=MappingProxyType(dict(action="store_const", const=False))),
    Option("initial_state", MODAL, "initial modal coordinates and rates (q1, q2, q1', q2')",
           unit="m, m/s", default_text="the beam at rest, undeformed",
           accepts="2 (mu1 + mu2) finite numbers", config=False, flags=None,
           refusals=MappingProxyType({
               EXACT: "is not supported for formulation='exact' (it holds modal coordinates; "
                      "the exact beam starts straight and at rest)",
               ELASTICA: "is not supported for formulation='elastica' (it holds the modal "
                         "models' coordinates; the elastica starts straight and at rest)"})),
    Option("axial", MODAL, "dynamic: axial modes with their inertia; condensed: they follow the "
           "bending quasi-statically (q1 solves the axial equation without inertia, so the "
           "default RK4 step is set by the bending alone; q1, q1' of initial_state are then "
           "ignored)", check=_choice(AXIAL_MODELS), choices=AXIAL_MODELS,
           default_text="per scene: condensed where auto's condensation bound is <= 1e-4 of the "
                        "peak (a smooth spin-up), dynamic where a load starts abruptly or an "
                        "initial_state is given; condensed with etdrk4 "
                        "(sweepbeam.condensation)",
           config_none="per_scene", config_text='"per_scene" (the default: each scene its own, '
                                                'the model variable says which) or a model'),
    Option("specialize", MODAL + (ELASTICA, AUTO), "compile the step loop for the model's mode "
           "counts: the same results to the last bit, cheaper steps, one compilation (then "
           "cached on disk) per mode set, axial model and integrator", check=boolean,
           default=_by_formulation(modal=False, elastica=True, auto=None),
           default_text="False; elastica: True (its sweeps too); auto: where the compilation "
                        "pays (sweepbeam.auto.should_specialize)", accepts="True or False",
           config_applies=MODAL, config_text="fixed formulations (auto decides by the sweep's "
                                             "workload)",
           cli=MappingProxyType(dict(action="store_const", const=True))),
    Option("max_steps", EVERY + (SWEEP,), "the most integration steps a run may take, a sweep's "
           "scenes together; more is refused before anything runs, so that a typo in t_end, dt "
           "or L costs a message, not days (raise it if you mean it)", check=_max_steps,
           default_text=f"{DEFAULT_MAX_STEPS:.0e} (hours of computing)", unit="steps",
           accepts="an integer >= 1", config=False,
           cli=MappingProxyType(dict(type=_max_steps_flag, metavar="N"))),
    Option("elements", (EXACT,), "cable elements of the exact beam",
           check=lambda name, value: check_elements(value),
           default_text=f"converged ({DEFAULT_ELEMENTS})", unit="1",
           accepts=f"an integer in [2, {MAX_ELEMENTS}]",
           cli=MappingProxyType(dict(type=int, metavar="N"))),
    Option("elastica_modes", (ELASTICA,), "the elastica's modes in a sweep config (a sweep's "
           "modes key is the modal formulations')", check=_elastica_modes, unit="1",
           default=elastica.DEFAULT_MODES, simulate=False, flags=None,
           accepts=f"one integer in [{elastica.MIN_MODES}, {elastica.MAX_MODES}]"),
    Option("quadrature", (ELASTICA,), "Gauss points along the beam of the elastica's integrals "
           "(the mass matrix, the loads, the running position)", check=_quadrature, unit="1",
           default_text="modes + 4 (converged far ahead of the modes, docs/elastica.md)",
           accepts=f"an integer in [modes + 2, {elastica.MAX_QUADRATURE}]",
           cli=MappingProxyType(dict(type=int, metavar="N"))),
    Option("tolerance", (AUTO,), "relative error of the probe's peak and history that auto's "
           "choice meets", check=lambda name, value: check_tolerance(value),
           default=DEFAULT_TOLERANCE, unit="1",
           accepts=f"a number in [{TOLERANCE_RANGE[0]:g}, {TOLERANCE_RANGE[1]:g}]",
           cli=MappingProxyType(dict(type=float))),
    # --- how a sweep runs: sweep's keyword options, sweepbeam sweep's flags ---
    Option("client", (SWEEP,), "a distributed.Client to run on (Python only)", config=False,
           flags=None, default_text="none: a local cluster made for the sweep"),
    Option("address", (SWEEP,), "address of a running dask.distributed scheduler to run on",
           check=_address, default_text="none: a local cluster on this machine",
           accepts="an address such as tcp://host:8786", config=False,
           cli=MappingProxyType(dict(metavar="ADDRESS"))),
    Option("scheduler", (SWEEP,), "how the local cluster runs the tasks, as dask names it: "
           "threads (one process; the kernels release the GIL) or processes; auto: threads",
           check=_scheduler, default="auto", choices=SCHEDULERS, config=False,
           cli=_NAMES_CHECKED),
    Option("workers", (SWEEP,), "local worker threads (or processes)", check=_count(1, 4096),
           default_text="all usable cores", unit="1", accepts="an integer in [1, 4096]",
           config=False, cli=MappingProxyType(dict(type=int, metavar="N"))),
    Option("batch_size", (SWEEP,), "scenes per dask task (results do not depend on it)",
           check=_count(1, 10**7), default_text="8 to 256, so that every worker thread gets "
                                                "~16 tasks",
           unit="1", accepts="an integer in [1, 1e7]", config=False,
           cli=MappingProxyType(dict(type=int, metavar="N"))),
    Option("restart", (SWEEP,), "discard the checkpoints of an earlier run and overwrite the "
           "output, even if they come from a different config", check=boolean, default=False,
           accepts="True or False", config=False, flags=("--restart", "--overwrite"),
           cli=MappingProxyType(dict(action="store_const", const=True))),
    Option("progress", (SWEEP,), "True: a progress bar; False: nothing (--quiet: no summary "
           "either); None: a bar on a terminal, else a line to stderr every 10 s",
           check=_progress, default_text="None", accepts="True, False or None", config=False,
           flags=("--quiet", "-q"), cli=MappingProxyType(dict(action="store_const", const=False)),
           flag_text="no progress (a bar on a terminal, else a line every 10 s to stderr) and "
                     "no summary"),
    # --- deprecated names, kept for old callers ---
    Option("output_every", STEPPED, "output stride; with no dt the default step is shortened "
           "to fit a whole number of samples into t_end, by at most 2x",
           check=_count(1, 10**9), unit="steps", accepts="an integer in [1, 1e9]",
           default_text="none (output_interval)", config=False,
           deprecated_for="output_interval", cli=MappingProxyType(dict(type=int, metavar="N"))),
    Option("history_interval", EVERY, "the config key of output_interval", check=_positive("s"),
           unit="s", config_none=False, flags=None, deprecated_for="output_interval",
           renamed=True),
    Option("executor", (SWEEP,), "the name of scheduler before it took dask's name",
           check=_scheduler, default_text="none (scheduler)", choices=SCHEDULERS, config=False,
           cli=_NAMES_CHECKED, deprecated_for="scheduler", renamed=True),
)

_BY_NAME = {}
for _row in OPTIONS:
    _BY_NAME.setdefault(_row.name, []).append(_row)
NAMES = tuple(_BY_NAME)


def rows(name):
    """The rows of option ``name`` (one per group of formulations that reads it its own way)."""
    return tuple(_BY_NAME[name])


def applies_of(name):
    """Every formulation (and SWEEP) that option ``name`` applies to, in the table's order."""
    seen = []
    for row in _BY_NAME[name]:
        seen += [f for f in row.applies if f not in seen]
    return tuple(seen)


def row_for(name, formulation):
    """The row of option ``name`` for ``formulation``, or None if it does not apply."""
    for row in _BY_NAME.get(name, ()):
        if formulation in row.applies:
            return row
    return None


# simulate's keyword options (output_every, deprecated, last), sweep's own, a config's keys.
SIMULATE_OPTIONS = tuple(n for n in NAMES if any(f in EVERY for f in applies_of(n))
                         and not rows(n)[0].renamed and rows(n)[0].simulate)
SWEEP_OPTIONS = tuple(n for n in NAMES if SWEEP in applies_of(n))
CONFIG_OPTIONS = tuple(n for n in NAMES if rows(n)[0].config)  # the keys, deprecated included
CONFIG_NAMES = tuple(n for n in CONFIG_OPTIONS if not rows(n)[0].renamed)  # the options


def _listed(names, word="formulation"):
    names = [f"{n!r}" for n in names]
    if len(names) == 1:
        return f"{word} {names[0]}"
    return f"{word}s {', '.join(names[:-1])} and {names[-1]}"


def _short(value):
    return reprlib.repr(value)


def refusal(name, formulation, value):
    """The message that refuses option ``name`` given to ``formulation``, which it does not
    apply to: why, and the formulations it applies to."""
    applies = tuple(f for f in applies_of(name) if f != SWEEP)
    reason = rows(name)[0].refusals.get(formulation)
    if reason is None and formulation == AUTO:
        example = "proposed" if "proposed" in applies else applies[0]
        reason = _AUTO_CHOOSES.format(example=example)
    listed = reason is None  # the reasons below name the formulations
    if reason is None and applies == (AUTO,):
        reason = "applies to formulation='auto' only"
    elif reason is None:
        reason = f"applies to {_listed(applies)} only"
    return (f"{name} {reason}; got {name} = {_short(value)} with formulation {formulation!r}"
            + ("" if listed else f" ({name} applies to {_listed(applies)})"))


def deprecation(name, where="option"):
    """The FutureWarning text of a deprecated name."""
    row = rows(name)[0]
    new = rows(row.deprecated_for)[0]
    if row.renamed:
        return (f"the {where} {name} is now called {new.name}: use {new.name}; {name} will be "
                f"removed in a future version")
    return (f"the {where} {name} ({row.unit}) is deprecated: use {new.name} ({new.unit}), "
            f"{new.help.split(':')[0]}; {name} will be removed in a future version")


def warn_deprecated(name, where="option"):
    """The FutureWarning of a deprecated name, at the caller's line (the first frame outside
    sweepbeam: simulate, sweep, a config read through either, the CLI)."""
    warnings.warn(deprecation(name, where), FutureWarning, stacklevel=_outside_sweepbeam())


def _outside_sweepbeam():
    """The stacklevel of this function's caller's first caller outside the package."""
    frame, level = sys._getframe(1), 1
    while frame is not None and frame.f_code.co_filename.startswith(_PACKAGE):
        frame, level = frame.f_back, level + 1
    return level


_PACKAGE = os.path.dirname(os.path.abspath(__file__)) + os.sep


def check_formulation(formulation, name="formulation"):
    return one_of(name, formulation, EVERY)


def resolve(formulation, given):
    """The options of a run of ``formulation``: each given one (not None) checked, every other
    its default for the formulation (None where the run decides it).  An option given that does
    not apply to the formulation is refused by name, with the formulations it applies to."""
    for name, value in given.items():
        if value is not None and row_for(name, formulation) is None:
            raise ValueError(refusal(name, formulation, value))
    resolved = {}
    for name in SIMULATE_OPTIONS:
        row = row_for(name, formulation)
        if row is None:
            continue
        value = given.get(name)
        resolved[name] = row.default_for(formulation) if value is None else row.check(name,
                                                                                     value)
    return resolved


# --- a sweep config -------------------------------------------------------------------------

def _config_value(key, row, raw):
    """The checked value of config key ``key`` (row ``row``), or None for "not given"."""
    token = row.config_none
    if raw is None or raw is token or (isinstance(token, str) and raw == token):
        return None
    if row.check is boolean and not isinstance(raw, bool):  # TOML spells them true and false
        raise ParameterTypeError(f"{key} must be true or false; got {raw!r}")
    if isinstance(token, str) and isinstance(raw, str) and not row.choices:
        unit = f" ({row.unit})" if row.unit else ""
        raise ParameterTypeError(f"{key} must be {token!r} or {row.accepts.split(';')[0]}{unit}; "
                                 f"got {raw!r}")
    try:
        return row.check(row.name, raw)
    except (TypeError, ValueError) as err:
        if key == row.name:
            raise
        raise type(err)(f"{key}: {err}") from None


def config_settings(mapping):
    """{option: value} of the run keys a sweep config gives (``mapping``), each checked (errors
    name the key as written); the config's "not given" (no key, "auto" for dt, false for
    output_interval) is left out.  A deprecated key is read as its new name with a
    FutureWarning; both at once are refused.  Also returns {option: the key as written}."""
    settings, keys = {}, {}
    for key in CONFIG_OPTIONS:
        row = rows(key)[0]
        if key not in mapping:
            continue
        name = row.deprecated_for if row.renamed else key
        if name in keys:
            raise ValueError(f"give {name} or {key}, not both ({key} is its deprecated name)")
        if row.renamed:
            warn_deprecated(key, "config key")
        value = _config_value(key, row, mapping[key])
        keys[name] = key
        if value is not None:
            settings[name] = value
    return settings, keys


def config_default(name):
    """What a config's option ``name`` is when not given: its default (the same for every
    formulation a sweep honours it for), or the config's spelling of "not given" ("auto")."""
    row = rows(name)[0]
    value = row.default_for(config_applies(name)[0])
    return row.config_none if value is None and isinstance(row.config_none, str) else value


def config_applies(name):
    row = rows(name)[0]
    return row.config_applies or row.applies


def refuse_inapplicable(name, key, formulations):
    """A config key given with a value other than its default that applies to none of the
    sweep's formulations: refused."""
    applies = tuple(f for f in config_applies(name) if f != SWEEP)
    if not set(applies) & set(formulations):
        raise ValueError(f"{key} applies to {_listed(applies)} only, not to the sweep's "
                         f"{_listed(formulations)}; leave it out or add a formulation it "
                         f"applies to")


# --- the command line -----------------------------------------------------------------------

def _with_unit(text, unit):
    """``text`` with `` (unit)`` after its first clause (up to a colon or semicolon)."""
    if not unit or unit == "1":
        return text
    cut = min((i for i in (text.find(":"), text.find(";")) if i >= 0), default=len(text))
    return f"{text[:cut]} ({unit}){text[cut:]}"


def flag_help(name, context=""):
    if len(rows(name)) > 1:  # each group of formulations' reading, one after the other
        return context + " | ".join(
            f"--formulation {_applies_words(r.applies)}: "
            f"{_with_unit(r.flag_text or r.help, r.unit)}; default {r.default_words}"
            for r in rows(name))
    row = rows(name)[0]
    applies = tuple(f for f in applies_of(name) if f != SWEEP)
    only = "" if not applies or set(applies) == set(EVERY) else (
        f"; --formulation {', '.join(applies)} only")
    text = _with_unit(row.flag_text or row.help, row.unit)
    if row.deprecated_for:
        return f"deprecated: use {rows(row.deprecated_for)[0].flag}; {text}{only}"
    if row.cli.get("action") == "store_const":
        return f"{context}{text}{only}"
    return f"{context}{text}; default {row.default_words}{only}"


def add_flags(parser, names, context=None):
    """A flag for each option of ``names`` that has one (the table's flags, types, choices and
    help; ``context``: name -> words in front of its help); every default None: not given."""
    context = context or {}
    for name in names:
        row = rows(name)[0]
        if row.flags is None:
            continue
        kwargs = dict(row.cli)
        if len({tuple(sorted(map(str, r.cli.items()))) for r in rows(name)}) > 1:
            # rows that read the flag differently (four counts, one count): it takes values,
            # and each formulation's row reads them (check_flag)
            kwargs = {"nargs": "+", "type": row.cli.get("type", str), "metavar": "N"}
        if row.choices is not None and "choices" not in kwargs:
            # every row's names (an integrator of each formulation): each row checks its own
            kwargs["choices"] = tuple(dict.fromkeys(c for r in rows(name) for c in r.choices))
        if kwargs.get("choices", 0) is None:
            del kwargs["choices"]
        parser.add_argument(*row.flag_names, dest=name, default=None,
                            help=flag_help(name, context.get(name, "")), **kwargs)


def given_flags(args, names):
    """{option: value} of the flags of ``names`` given on the command line, deprecated flags
    read as their new option with a FutureWarning; values checked, errors naming the flag."""
    given = {}
    for name in names:
        row = rows(name)[0]
        value = getattr(args, name, None)
        if value is None or row.flags is None:
            continue
        if row.renamed:  # (another meaning passes on, and the API says it is deprecated)
            new = rows(row.deprecated_for)[0].flag
            warnings.warn(f"{row.flag} is deprecated: use {new}", FutureWarning,
                          stacklevel=_outside_sweepbeam())
            if getattr(args, row.deprecated_for, None) is not None:
                raise ValueError(f"give {new} or {row.flag}, not both")
            name = row.deprecated_for
        # one row: checked here; several: by each formulation's (options_for_each)
        given[name] = check_flag(name, value) if len(rows(name)) == 1 else value
    return given


def check_flag(name, value, formulation=None):
    """``value`` of option ``name`` as its row reads it (the formulation's, where rows differ:
    a row of one value takes one of the flag's values), checked; a bad one is refused naming
    the flag."""
    row = rows(name)[0] if formulation is None else row_for(name, formulation)
    flag = rows(name)[0].flag
    if isinstance(value, list) and "nargs" not in row.cli:
        if len(value) != 1:
            raise ValueError(f"{flag} takes one value for --formulation {formulation}; got "
                             f"{' '.join(map(str, value))}")
        value = value[0]
    try:
        row.check(name, value)
    except (TypeError, ValueError) as err:
        raise type(err)(f"{flag}: {err}") from None
    return value


def options_for_each(given, formulations):
    """{formulation: the options of ``given`` that apply to it}; an option that applies to none
    of ``formulations`` is refused, naming its flag and the formulations it applies to."""
    unused = [name for name in given
              if not any(row_for(name, f) is not None for f in formulations)]
    if unused:
        flags = ", ".join(rows(name)[0].flag for name in unused)
        if set(formulations) == {AUTO}:
            where = "; ".join(f"{rows(n)[0].flag}: --formulation "
                              f"{', '.join(applies_of(n))}" for n in unused)
            raise ValueError(f"{flags} fix a model: they do not apply to --formulation auto "
                             f"(the default), which chooses it; add a --formulation they apply "
                             f"to ({where})")
        raise ValueError("; ".join(
            f"{rows(n)[0].flag} applies to --formulation "
            f"{', '.join(f for f in applies_of(n) if f != SWEEP)} only" for n in unused))
    each = {}
    for formulation in formulations:
        each[formulation] = {name: check_flag(name, value, formulation)
                             for name, value in given.items()
                             if row_for(name, formulation) is not None}
    return each


# --- the docs: simulate's docstring and docs/options.md --------------------------------------

def _applies_words(applies):
    applies = [f for f in applies if f != SWEEP]
    if set(applies) == set(EVERY):
        return "all"
    if set(MODAL) <= set(applies):
        rest = [f for f in applies if f not in MODAL]
        return ", ".join(["modal"] + rest)
    return ", ".join(applies)


def _cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def _config_cell(row):
    name = row.name
    if not row.config:
        return ""
    if row.renamed:
        return f"`{name}` (deprecated: `{row.deprecated_for}`)"
    text = f"`{name}`"
    if row.config_text:
        text += f": {row.config_text}"
    elif row.config_applies:
        text += f" ({_applies_words(row.config_applies)})"
    return text


def _flag_cell(row):
    name = row.name
    if not row.flag_names:
        return ""
    metavar = row.cli.get("metavar")
    if row.cli.get("action") == "store_const":
        shown = ""
    elif isinstance(metavar, tuple):
        shown = " " + " ".join(metavar)
    elif row.choices and metavar is None:
        shown = " " + "|".join(row.choices)
    else:
        shown = " " + (metavar or name.upper())
    return ", ".join(f"`{flag}{shown}`" for flag in row.flag_names)


def docstring(names, indent=""):
    """One line or so per option of ``names`` for a docstring: help, unit, default, and the
    formulations it applies to where that is not every one."""
    lines = []
    for name in names:
        for row in rows(name):  # one per group of formulations that reads it its own way
            applies = _applies_words(row.applies)
            where = "" if applies in ("all", "") else f" [{applies}]"
            text = _with_unit(row.help, row.unit)
            if row.deprecated_for:
                text = f"deprecated: use {row.deprecated_for}; {text}"
            else:
                text = f"{text}; default {row.default_words}"
            lines.append(textwrap.fill(f"{name}{where} : {text}", 96, initial_indent=indent,
                                       subsequent_indent=indent + "    "))
    return "\n".join(lines).lstrip()


def markdown():
    """The table of docs/options.md, as ``python -m sweepbeam._options`` prints it."""
    lines = [
        "<!-- Generated by `python -m sweepbeam._options > docs/options.md` from the table in",
        "sweepbeam/_options.py; tests/test_options.py holds the two equal. Do not edit. -->",
        "# Options",
        "",
        "Every option of a run, from the one table that `simulate`'s checks, the sweep config's "
        "keys and the command line's flags are made from (`sweepbeam/_options.py`). In "
        "`simulate` every option is keyword-only after the scene and the formulation, and None "
        "(the default) means not given: the formulation's own default applies. An option given "
        "to a formulation it does not apply to is refused by name, as is a config key that "
        "applies to none of a sweep's formulations (unless it has its default value: TOML has "
        "no null, and a config's canonical form writes every key). A wrong type raises "
        "TypeError, a wrong value ValueError, both naming the option and the accepted range; "
        "the command line exits with status 2 and the message.",
        "",
        "Applies to: *modal* is linear, hdv, naive and proposed; *all* is those, exact and "
        "auto; *sweep* is `sweep()` and `sweepbeam sweep` (and `sweepbeam plot`'s reference "
        "sweep).",
        "",
    ]
    header = ("| option | applies to | default | unit | accepts | sweep config | command line | "
              "what it does |")
    rule = "|---|---|---|---|---|---|---|---|"

    def row_line(name):
        return "\n".join(_row_line(row) for row in rows(name))

    def _row_line(row):
        applies = _applies_words(row.applies)
        if SWEEP in row.applies:
            applies = "sweep" if applies == "" else f"{applies}; sweep"
        accepts = row.accepts or (", ".join(map(repr, row.choices)) if row.choices else "")
        cells = (f"`{row.name}`", applies, row.default_words, row.unit, accepts,
                 _config_cell(row), _flag_cell(row), row.help)
        return "| " + " | ".join(_cell(c) for c in cells) + " |"

    current = [n for n in NAMES if rows(n)[0].deprecated_for is None]
    run = [n for n in current if any(f in EVERY for f in applies_of(n))]
    execution = [n for n in current if n not in run]
    lines += ["## What runs", "", "`simulate(scene, formulation, ...)`, a sweep config's "
              "top-level keys, `sweepbeam simulate`'s flags.", "", header, rule]
    lines += [row_line(n) for n in run]
    lines += ["", "## How a sweep runs", "", "`sweep(config, out, ...)` and `sweepbeam sweep`'s "
              "flags; results do not depend on them.", "", header, rule]
    lines += [row_line(n) for n in execution]
    lines += ["", "## Deprecated names", "",
              "Still accepted, with a FutureWarning that names the option to use.", "",
              "| name | use instead | where |", "|---|---|---|"]
    for name in NAMES:
        row = rows(name)[0]
        if row.deprecated_for is None:
            continue
        where = [w for w, present in (("simulate", row.applies != (SWEEP,) and not row.renamed),
                                      ("sweep config", row.config),
                                      ("sweep()", row.applies == (SWEEP,)),
                                      ("command line", bool(row.flag_names))) if present]
        same = "renamed" if row.renamed else f"another unit ({row.unit}): {row.help}"
        lines.append(f"| `{name}` | `{row.deprecated_for}` ({same}) | {', '.join(where)} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(markdown(), end="")
