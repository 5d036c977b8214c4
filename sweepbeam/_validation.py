"""Checks at the edge: every bad input names its parameter and the accepted range.

Besides single values, the work a call would do is bounded here (:func:`check_work`,
:func:`check_memory`) and output paths are checked before anything is computed
(:func:`output_path`), so that a typo costs a message, not hours or a lost result.
"""
import math
import numbers
import os
import sys
import tempfile

import numpy as np

# Integration steps one call may take unless told otherwise (``max_steps=``, ``--max-steps``):
# at 0.2-2 us a step (docs/speed.md) about 1-10 core-hours, far beyond any of the project's own
# runs (a full stability map is ~1e8 steps) and far below the days that a typo (dt = 1e-12,
# t_end = 1e9, L = 1e-6) would ask for.
DEFAULT_MAX_STEPS = 2 * 10**10
# Arrays one call may hold in memory (histories, per-scene results); beyond this the machine
# would swap or raise MemoryError deep inside NumPy.
MAX_MEMORY_BYTES = 4 * 2**30
# Scenes one sweep may hold: planning takes two small eigenvalue problems (60 us) per
# (formulation, omega_s, L), so a grid of this many distinct ones plans in about a minute.
MAX_SCENES = 10**6
# An end time counts as a whole number of output intervals when it is one to this fraction of
# an interval (round-off of t_end / interval is ~1e-16 * the count).
WHOLE_INTERVALS_TOLERANCE = 1e-6


class ParameterTypeError(TypeError, ValueError):
    """A parameter of the wrong type (a str where a number belongs, a bool where a count does).

    It is a TypeError, as Python's own are for a wrong type, and a ValueError too: every bad
    input was a ValueError before the two were told apart, so callers that catch ValueError
    (scripts, tests, the CLI, which turns it into a message and exit 2) still catch a wrong type,
    and new code may catch TypeError.  numpy's AxisError is a ValueError and an IndexError for
    the same reason.
    """


def _finite_real(name, value, unit, bound, accepted):
    suffix = f" ({unit})" if unit else ""
    # bools refused: True is not a length, nor False a speed.  A float needs no ABC check (the
    # slow part of making the Scenes of a sweep's batch).
    if type(value) is not float and (isinstance(value, bool)
                                     or not isinstance(value, numbers.Real)):
        raise ParameterTypeError(f"{name} must be a finite number {bound}{suffix}; got "
                                 f"{value!r}")
    value = float(value)
    if not (math.isfinite(value) and accepted(value)):
        raise ValueError(f"{name} must be a finite number {bound}{suffix}; got {value!r}")
    if 0.0 < value < sys.float_info.min:  # subnormal: its digits are gone, 1 / value is infinite
        raise ValueError(f"{name} must be a finite number {bound}{suffix} in the normal float "
                         f"range (>= {sys.float_info.min:.3g}); got {value!r}")
    return value


def positive_finite(name, value, unit=""):
    """``value`` as a float, or a ValueError naming ``name`` and the range (0, inf)."""
    return _finite_real(name, value, unit, "> 0", lambda v: v > 0.0)


def non_negative_finite(name, value, unit=""):
    """``value`` as a float >= 0."""
    return _finite_real(name, value, unit, ">= 0", lambda v: v >= 0.0)


def integer_in_range(name, value, low, high):
    """``value`` as an int in [low, high] (a bool is not a count: refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ParameterTypeError(f"{name} must be an integer in [{low}, {high}]; got {value!r}")
    if not low <= value <= high:
        raise ValueError(f"{name} must be an integer in [{low}, {high}]; got {value!r}")
    return int(value)


def one_of(name, value, choices):
    """``value`` if it is one of ``choices``; a value of another type than the choices' (a list
    or a number where a name belongs) is a ParameterTypeError, an unknown name a ValueError."""
    try:
        known = value in choices
    except TypeError:  # unhashable, e.g. a list where a name belongs
        known = False
    if not known:
        message = f"{name} must be one of {', '.join(map(repr, choices))}; got {value!r}"
        if not any(isinstance(value, type(choice)) for choice in choices):
            raise ParameterTypeError(message)
        raise ValueError(message)
    return value


def boolean(name, value):
    """True or False only: None, "no" or 0 would be read as a choice the caller did not make."""
    if not isinstance(value, (bool, np.bool_)):
        raise ParameterTypeError(f"{name} must be True or False; got {value!r}")
    return bool(value)


def max_steps_setting(value, name="max_steps"):
    """The ``max_steps`` override: None (the default limit) or an integer >= 1."""
    if value is None:
        return DEFAULT_MAX_STEPS
    if isinstance(value, float) and value.is_integer():
        value = int(value)  # 1e11 from a user who means it
    return integer_in_range(name, value, 1, 10**18)


def check_work(n_steps, max_steps, what, cause, at_least=False):
    """Refuse a call that would take more than ``max_steps`` integration steps; ``cause`` names
    the parameters that set the count, ``what`` the call; ``at_least``: the count is a bound."""
    limit = max_steps_setting(max_steps)
    if n_steps > limit:
        default = " (hours of computing)" if max_steps is None else ""
        raise ValueError(
            f"{what} would take {'at least ' if at_least else ''}{n_steps:.3g} integration "
            f"steps ({cause}), more than max_steps = {limit:.3g}{default}; check those "
            f"parameters, or pass max_steps= (--max-steps) a larger limit if you mean it")


def check_memory(n_bytes, what, advice):
    if n_bytes > MAX_MEMORY_BYTES:
        raise ValueError(f"{what} would hold {n_bytes / 2**30:.3g} GiB in memory (limit "
                         f"{MAX_MEMORY_BYTES / 2**30:.0f} GiB); {advice}")


def whole_intervals(t_end, interval, interval_name):
    """The number of output intervals in ``t_end``, refusing an end time that is not a whole
    number of them: rounding it would run to another end time than the one asked for."""
    count = t_end / interval
    if not math.isfinite(count):
        raise ValueError(f"t_end = {t_end!r} s over {interval_name} = {interval!r} s is not a "
                         f"finite count of output samples")
    whole = round(count)
    if whole < 1:
        raise ValueError(f"t_end = {t_end!r} s is shorter than one output interval "
                         f"({interval_name} = {interval!r} s)")
    if abs(count - whole) > WHOLE_INTERVALS_TOLERANCE:
        below, above = math.floor(count), math.ceil(count)
        options = " or ".join(f"{n * interval:.12g}" for n in (below, above) if n >= 1)
        raise ValueError(f"t_end = {t_end!r} s is not a whole number of output intervals "
                         f"({interval_name} = {interval!r} s; {count:.6g} of them): the run "
                         f"would end at another time than t_end; use t_end = {options} s, or "
                         f"an interval that divides t_end")
    return whole


def whole_steps(interval, dt, interval_name="output_interval"):
    """The number of steps ``dt`` in an output ``interval``, refusing an interval that is not a
    whole number of them: the samples would be another interval apart than the one asked for."""
    count = interval / dt
    whole = round(count) if math.isfinite(count) else 0
    if whole < 1 or abs(count - whole) > WHOLE_INTERVALS_TOLERANCE:
        options = " or ".join(f"{n * dt:.12g}" for n in sorted({max(1, math.floor(count)),
                                                                max(1, math.ceil(count))}))
        raise ValueError(f"{interval_name} = {interval!r} s is not a whole number of steps of "
                         f"dt = {dt!r} s ({count:.6g} of them): the samples would be another "
                         f"interval apart; use {interval_name} = {options} s, or a dt that "
                         f"divides it")
    return whole


def output_path(name, path, suffix=None):
    """``path`` as a str if a file can be written there: refuse before any work a path that is
    empty, not a path, an existing folder, or inside a folder that cannot be written (the
    folders still missing are created on writing).  ``suffix``: the extension it must have."""
    if isinstance(path, bool) or not isinstance(path, (str, os.PathLike)):
        raise ParameterTypeError(f"{name} must be a file path (str or os.PathLike); got "
                                 f"{path!r}")
    path = os.fspath(path)
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    if not path.strip():
        raise ValueError(f"{name} must be a file path; got an empty string")
    if suffix is not None and not path.endswith(suffix):
        raise ValueError(f"{name} must end with {suffix}; got {path!r}")
    if os.path.isdir(path):
        raise ValueError(f"{name} = {path!r} is a folder; give a file path inside it")
    folder = os.path.dirname(os.path.abspath(path))
    existing = folder
    while not os.path.exists(existing):
        existing = os.path.dirname(existing)
    if not os.path.isdir(existing):
        raise ValueError(f"{name} = {path!r} cannot be written: {existing!r} is a file, not a "
                         f"folder")
    if existing == folder:
        _check_writable(name, path, folder)
    else:  # the missing folders will be made by the writer: the first existing one must allow it
        _check_writable(name, path, existing)
    return path


def _check_writable(name, path, folder):
    # A trial file rather than os.access: access() says yes to root on a read-only mount.
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as err:
        raise ValueError(f"{name} = {path!r} cannot be written: folder {folder!r} is not "
                         f"writable ({err.strerror})") from None
