"""The benchmark harness of sweeps/: what every benchmark script measures with, and how its
figures reach docs/benchmarks.md.

A script imports it as a sibling: ``python sweeps/NAME.py`` puts sweeps/ first on sys.path, and
pytest's ``pythonpath`` setting (pyproject.toml) does the same for the tests::

    import _harness as harness

Timing (one clock, :data:`CLOCK`, everywhere)
    ``timed(call, repeats=1, *, warm=False, clock=None, budget=None, until=None) -> Timing``
        ``repeats`` calls of ``call()``; ``warm``: one untimed call first (compiles or loads the
        kernels, fills the caches); ``clock(result)``: the seconds a call reports of itself
        (:func:`kernel_time`, :func:`solver_time`) instead of CLOCK around the whole call;
        ``budget``: stop once the timed seconds add up to more; ``until(result)``: stop after a
        call for which it is true (a diverged run is not repeated).
    ``Timing``: ``.seconds`` and ``.results`` (of every call, in order), ``.best``,
        ``.median``, ``.best_result`` (the result of the best call), ``.result`` (the last).
    ``kernel_time(ds)``, ``step_time(ds)``, ``solver_time(ds)``: the clocks a sweepbeam Dataset
        carries (the compiled loop's own, and per step) and a SciPy baseline Dataset carries
        (solve_ivp's call alone).
    ``time_sweep(config, *, workers=1, warm=True, repeats=1, **options) -> SweepTiming``: the
        whole ``sweepbeam.sweep`` call (the local cluster's start, planning, dask, the Dataset:
        what a user waits for), after a warm sweep of a few of the grid's scenes; best of
        ``repeats``.  ``SweepTiming``: ``.seconds``, ``.dataset``, ``.scenes``, ``.per_scene``,
        ``.kernel`` (the scenes' kernel time summed), ``.ok`` (scenes of status ok).
    ``time_baseline(scene, *, method, rtol, formulation="proposed", repeats=2, budget=None,
        clock=None) -> Timing``: ``sweepbeam.baseline.solve_scene`` (SciPy's solve_ivp), the
        whole call unless ``clock=solver_time``; a failed solve is not repeated.

Accuracy
    ``history_error(times, u2, reference) -> float``: max |u2 - u2_ref| (m) over the run's own
        samples, the reference (a simulate Dataset) read at the run's times: the package's
        ``sweepbeam.reference.max_change``, the measure the step-converged references are
        converged by; inf if the run diverged (a NaN).
    ``run_error(ds, reference)``: the same of a run's Dataset; inf unless its status is "ok".
    ``peak_error(u2, reference)``: |peak u2 - peak u2_ref| (m), sweepbeam.reference.peak.
    ``relative_error(run, reference, length)``: ``sweepbeam.auto.history_error`` itself, max
        |u - u_ref| / max |u_ref| of two simulate Datasets.

Arithmetic bounds
    ``scalar_rates(n, repeats) -> (throughput, latency-bound)``: this machine's scalar rates now
        (flop/s: independent multiply-adds, and one dependent chain).
    ``rk4_step_flops(model) -> (flops, counts by instruction) | None``: the floating-point
        operations of one RK4 step of a specialized model, counted in the compiled loop's
        machine code; ``step_flops(model, loop, module, lanes)``, ``count_flops(listing,
        function)`` underneath; ``vector_lanes()``: doubles a vector register holds.

Provenance and docs/benchmarks.md
    ``add_docs_flag(parser)``: the ``--write-docs`` flag (off by default: a trial or quick run
        leaves the published figures alone).
    ``Report(section, title, *, script, argv=None, prefix="")``: made at the start of a run
        (it records the load average then).  ``.line(text)``, ``.block(text)`` (preformatted)
        and ``.table(columns, widths=None)`` -> ``Table`` with ``.row(*cells)`` print as they
        go and keep a Markdown copy; ``.write(enabled)`` (at the end) replaces the section
        ``section`` of docs/benchmarks.md with it, headed by :func:`provenance` and the command
        that regenerates it (``prefix``: environment settings the command needs).
    ``provenance() -> dict``: commit (short hash, and the files changed outside docs/ if the
        tree is dirty), CPU model, cores, load average, the scalar rate at the moment, Python,
        NumPy, SciPy and Numba versions.
    ``shown(path)``: a path as a section shows it (relative to the repository when inside it).
    ``write_section(name, body, path=BENCHMARKS)``: replaces what lies between the markers
        ``<!-- benchmark NAME -->`` and ``<!-- /benchmark NAME -->`` (appends the section if
        it is not there yet); every other section stays as it was.

A benchmark built on it (tests/test_sweeps_scripts.py checks that every script answers --help
and that the main benchmarks offer --write-docs)::

    def main(argv=None):
        parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
        harness.add_docs_flag(parser)
        args = parser.parse_args(argv)
        report = harness.Report("NAME", "What it measures", script=__file__, argv=argv)
        reference, _ = sweepbeam.reference.step_converged(scene)
        table = report.table(["setting", "whole call (ms)", "max error (m)"])
        for name, setting in SETTINGS.items():
            run = harness.timed(lambda: sweepbeam.simulate(scene, **setting), 7, warm=True)
            table.row(name, f"{run.best * 1e3:.3f}",
                      f"{harness.run_error(run.result, reference):.1e}")
        report.write(args.write_docs)

Progress that the docs need not keep (a round's figure, "compiling ...") is a plain print.
"""
import fcntl
import glob
import inspect
import os
import pickle
import platform
import re
import shlex
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from datetime import datetime, timezone

import numba
import numpy as np
import scipy

import sweepbeam as sb
from sweepbeam import auto
from sweepbeam.baseline import solve_scene
from sweepbeam.engine import resolve_config
from sweepbeam.kernels.model import is_condensed
from sweepbeam.reference import max_change, peak

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BENCHMARKS = os.path.join(ROOT, "docs", "benchmarks.md")

# The one clock of every benchmark: monotonic, the highest resolution Python has (and the one
# simulate's and solve_scene's own wall_time attrs are taken with).
CLOCK = time.perf_counter


# --- timing -------------------------------------------------------------------------------

@dataclass(frozen=True)
class Timing:
    """The seconds and results of repeated calls, in the order they ran."""

    seconds: tuple
    results: tuple

    @property
    def best(self):
        return min(self.seconds)

    @property
    def median(self):
        return float(np.median(self.seconds))

    @property
    def best_result(self):
        return self.results[int(np.argmin(self.seconds))]

    @property
    def result(self):
        return self.results[-1]


def timed(call, repeats=1, *, warm=False, clock=None, budget=None, until=None):
    """:class:`Timing` of ``repeats`` calls of ``call()`` (at least one); see the module's
    docstring for ``warm``, ``clock``, ``budget`` and ``until``."""
    if warm:
        call()
    seconds, results = [], []
    for _ in range(max(1, repeats)):
        started = CLOCK()
        result = call()
        elapsed = CLOCK() - started
        seconds.append(elapsed if clock is None else clock(result))
        results.append(result)
        if (budget is not None and sum(seconds) > budget) or (until is not None
                                                               and until(result)):
            break
    return Timing(tuple(seconds), tuple(results))


def kernel_time(ds):
    """The compiled loop's own clock of a simulate run (s): no checks, planning or Dataset."""
    return ds.attrs["kernel_time"]


def step_time(ds):
    """The compiled loop's own clock per step of a simulate run (s)."""
    return ds.attrs["kernel_time"] / ds.attrs["steps"]


def solver_time(ds):
    """solve_ivp's call alone in a SciPy baseline run (s): no model or Dataset."""
    return ds.attrs["wall_time"]


def failed(ds):
    """True for a run whose status is not "ok" (diverged, failed)."""
    return ds.attrs.get("status") != "ok"


@dataclass(frozen=True)
class SweepTiming:
    """The whole sweep call: its wall time (s) and its Dataset."""

    seconds: float
    dataset: object

    @property
    def scenes(self):
        return int(self.dataset.status.size)

    @property
    def per_scene(self):
        return self.seconds / self.scenes

    @property
    def kernel(self):
        return float(self.dataset.kernel_time.sum())

    @property
    def ok(self):
        return int((self.dataset.status == 0).sum())


# Issue 23's beam of a user's own (a 6 m aluminium blade: rho 2.7 kg/m, E 70 GPa, A 1e-3 m^2,
# I 2e-7 m^4), whose axial strain at speed is ten times the paper's beam's: the default path's
# grid (b) and the elastica's held-out scenes.
BLADE = dict(rho=2.7, E=7.0e10, A=1.0e-3, I=2.0e-7)

# Scenes of the warm-up sweep: enough for a batch in SIMD lanes (kernels/batch.LANES), so that
# the timed sweep loads no loop the warm one did not.
WARM_SCENES = 8


# sweepbeam.sweep's own keywords (the rest of its keywords are config settings).
_SWEEP_KEYWORDS = {name for name, p in inspect.signature(sb.sweep).parameters.items()
                   if p.kind is not p.VAR_KEYWORD}


def warm_grid(config, **options):
    """The first values of the grid axes of ``sweep(config, **options)`` (as many as make
    WARM_SCENES scenes)."""
    settings = {k: v for k, v in options.items() if k not in _SWEEP_KEYWORDS}
    axes = resolve_config(config, **settings).axes
    grid, n = {}, 1
    for name, values in axes.items():
        take = max(1, min(len(values), -(-WARM_SCENES // n)))
        grid[name] = [float(v) for v in values[:take]]
        n *= take
    return grid


def time_sweep(config, *, workers=1, warm=True, repeats=1, **options):
    """:class:`SweepTiming` of ``sweepbeam.sweep(config, workers=workers, **options)`` (no
    progress bar), best of ``repeats``; ``warm``: after a sweep of a few of its scenes."""
    if warm:
        sb.sweep(config, workers=workers, progress=False, **{**options, **warm_grid(config,
                                                                                  **options)})
    runs = timed(lambda: sb.sweep(config, workers=workers, progress=False, **options), repeats)
    return SweepTiming(runs.best, runs.best_result)


def time_baseline(scene, *, method, rtol, formulation="proposed", repeats=2, budget=None,
                  clock=None):
    """:class:`Timing` of the SciPy baseline (sweepbeam.baseline.solve_scene) on ``scene``."""
    return timed(lambda: solve_scene(scene, formulation, method=method, rtol=rtol), repeats,
                 clock=clock, budget=budget, until=failed)


# --- accuracy -----------------------------------------------------------------------------

def history_error(times, u2, reference):
    """max |u2 - u2_ref| (m) over the samples of ``u2`` at ``times`` that the simulate Dataset
    ``reference`` covers, read at the same times; inf if u2 has a NaN (diverged)."""
    times, u2 = np.asarray(times), np.asarray(u2)
    inside = times <= reference.time.values[-1] + 1e-9
    ref_u2 = reference.u2_probe.sel(time=times[inside], method="nearest", tolerance=1e-9)
    return max_change(u2[inside], ref_u2.values)


def run_error(ds, reference):
    """:func:`history_error` of a run's Dataset; inf unless the run's status is "ok"."""
    if failed(ds):
        return np.inf
    return history_error(ds.time.values, ds.u2_probe.values, reference)


def peak_error(u2, reference):
    """|peak u2 - peak u2_ref| (m), the peak the sample of largest |u2|; inf if u2 diverged."""
    u2 = np.asarray(u2)
    if np.isnan(u2).any():
        return np.inf
    return abs(peak(u2) - peak(reference.u2_probe.values))


relative_error = auto.history_error


# --- arithmetic bounds --------------------------------------------------------------------

# The compiled batch loops of the specialized RK4 schemes (kernels/batch.py), and the state
# derivative compiled as a function of its own for the same model (kernels/integrators.py:
# called_condensed_state_derivative, called_dynamic_state_derivative), as (module, function).
RK4_LOOPS = {True: "_rk4_condensed_scenes_inlined", False: "_rk4_scenes_inlined"}
ONE_DERIVATIVE = {True: ("motion", "condensed_state_derivative"),
                  False: ("integrators", "dynamic_state_derivative")}


@numba.njit(cache=True, fastmath=False)
def _independent_multiply_adds(n, x):
    """8 independent chains of a = a * x + c: the scalar throughput, free of latency stalls."""
    a0, a1, a2, a3, a4, a5, a6, a7 = 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7
    c = 1e-9
    for _ in range(n):
        a0 = a0 * x + c
        a1 = a1 * x + c
        a2 = a2 * x + c
        a3 = a3 * x + c
        a4 = a4 * x + c
        a5 = a5 * x + c
        a6 = a6 * x + c
        a7 = a7 * x + c
    return a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7


@numba.njit(cache=True, fastmath=False)
def _dependent_multiply_adds(n, x):
    """One chain: the latency of a multiply-add, the rate of a short dot product's reduction."""
    a = 1.0
    c = 1e-9
    for _ in range(n):
        a = a * x + c
    return a


def _rate(kernel, chains, n, repeats):
    kernel(10, 0.999999)  # compiled, or loaded from the cache
    best = timed(lambda: kernel(n // chains, 0.999999), repeats).best
    return 2.0 * (n // chains) * chains / best


def scalar_rates(n=50_000_000, repeats=3):
    """(throughput, latency-bound) rates in flop/s of this machine now; a multiply-add counts
    as two flops."""
    return (_rate(_independent_multiply_adds, 8, n, repeats),
            _rate(_dependent_multiply_adds, 1, n, repeats))


def vector_lanes():
    """Doubles a vector register of this CPU holds: 8 with AVX-512, 4 with AVX2, else 2."""
    try:
        with open("/proc/cpuinfo") as f:
            flags = set(next(line for line in f if line.startswith("flags")).split())
    except (OSError, StopIteration):
        return 2
    return 8 if "avx512f" in flags else 4 if "avx2" in flags else 2


def step_flops(model, loop=RK4_LOOPS[True], module="batch", lanes=None):
    """Floating-point operations in the machine code of the compiled function ``loop`` of
    kernels/``module`` for ``model`` (its Numba type picks the entry of the cache index), read
    from Numba's disk cache with objdump (Numba does not disassemble cached code): (flops,
    counts by instruction), or None where the cache entry or objdump is missing.

    A static count of the whole function: for a batch loop, the step (inlined, its small loops
    unrolled for the mode counts) and the once-a-scene and once-a-sample code around it.  An
    FMA would count twice and a packed instruction once per lane; the kernels have no FMA (no
    fastmath, so LLVM does not contract), and the lane loops of kernels/lanes.py
    (``module="lanes"``, ``lanes`` their width W) are packed, W scenes a step."""
    folder = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.path.dirname(sb.kernels.batch.__file__), "__pycache__")
    model_type = numba.typeof(model)
    raw = None
    for index in glob.glob(os.path.join(folder, "**", f"{module}.{loop}-*.nbi"), recursive=True):
        with open(index, "rb") as f:
            pickle.load(f)  # Numba's version
            overloads = pickle.loads(f.read())[1]
        for key, name in overloads.items():
            # the first argument: the driver's owned tuple (model, workspace, state) or a
            # scheme function's model
            first = key[0][0]
            owned = first.types[0] if isinstance(first, numba.types.BaseTuple) and not \
                isinstance(first, numba.types.NamedTuple) else first
            if owned == model_type and (lanes is None or key[0][4].count == lanes):
                with open(os.path.join(os.path.dirname(index), name), "rb") as f:
                    raw = f.read()
    if raw is None:
        return None
    start = raw.find(b"\x7fELF")  # the object code inside the pickled cache entry
    if start < 0:
        return None
    with tempfile.NamedTemporaryFile(suffix=".o") as obj:
        obj.write(raw[start:])
        obj.flush()
        try:
            listing = subprocess.run(["objdump", "-d", "--no-show-raw-insn", obj.name],
                                     capture_output=True, text=True, check=True).stdout
        except (OSError, subprocess.CalledProcessError):
            return None
    return count_flops(listing, loop)


def rk4_step_flops(model):
    """Flops of one RK4 step of the specialized ``model`` with its scene loop around it, counted
    in the compiled loop's machine code (:func:`step_flops`), or None if the loop, or the
    function holding one derivative for the same model, is not in the cache.

    Why this count, and not one by hand from the kernels' source loops: the bound it gives is
    the time that the instructions the CPU runs need at the measured rate, so it counts those
    instructions.  A count by hand counts the source as its author read it, for one model (the
    dynamic model of the paper's equations, not the condensed one), misses what the compiled
    step does beyond the equations (the spin rates of each stage, the base loads) and what
    LLVM removes or adds, and goes stale silently with every kernel change; this one follows
    the compiled code.  For example 1's dynamic model the count by hand said 1238 flops and
    the compiled step holds 1494 (528 in the loop, 3 x 322 added; Numba 0.68.1), and the
    condensed step 2270 (722 + 3 x 516): the README quoted 1238 and 2270 side by side, two
    counters and two models.  Its limits: specialized models only (their loops over modes are
    unrolled, so the static count is the executed one; a generic model's step does the same
    IEEE operations, as their bit-identical results show); it includes the code run once a
    scene or once a sample: an upper estimate of a step's flops, so the bound errs high rather
    than low.

    kernels/integrators.rk4_step calls the derivative once, in a loop over the four stages,
    which LLVM may keep or unroll: a loop whose static count is below twice one derivative's
    (kernels/integrators.called_condensed_state_derivative for a condensed model, compiled for
    the same model by a specialized run's start, called_dynamic_state_derivative for a dynamic
    one, by a specialized Newmark run's) kept it, and the other three
    evaluations are added (seen both ways: 722 + 3 x 516 and 2448 flops for example 1's
    condensed model)."""
    condensed = bool(is_condensed(model))
    step = step_flops(model, RK4_LOOPS[condensed])
    if step is None:
        return None
    module, function = ONE_DERIVATIVE[condensed]
    one = step_flops(model, function, module=module)
    if one is not None and step[0] >= 2 * one[0]:
        return step
    if one is None:
        return None
    counts = dict(step[1])
    for name, count in one[1].items():
        counts[name] = counts.get(name, 0) + 3 * count
    return step[0] + 3 * one[0], counts


def count_flops(listing, function):
    """(flops, counts by instruction) of ``function`` in an objdump listing, or None if it has
    none: a scalar instruction is one flop a lane, a packed one one per lane of its register
    (xmm 2, ymm 4, zmm 8), a fused multiply-add two."""
    body = next((part for part in re.split(r"\n(?=[0-9a-f]+ <)", listing)
                 if function in part.split("\n", 1)[0]), "")
    counts, flops = {}, 0
    for name, kind, operand in re.findall(r"^\s+[0-9a-f]+:\s+(v?(?:fn?m(?:add|sub)\d+|add|"
                                          r"sub|mul|div|sqrt)([sp])d)\s+(\S+)", body, re.M):
        counts[name] = counts.get(name, 0) + 1
        lanes = 1 if kind == "s" else 8 if "zmm" in operand else 4 if "ymm" in operand else 2
        flops += lanes * (2 if name.lstrip("v").startswith("f") else 1)
    return (flops, counts) if flops else None


# --- provenance ---------------------------------------------------------------------------

def shown(path):
    """A path as the docs show it: relative to the repository when inside it."""
    path = os.path.abspath(path)
    inside = os.path.commonpath([path, ROOT]) == ROOT
    return os.path.relpath(path, ROOT) if inside else path


def _git(*args):
    try:
        return subprocess.run(["git", "-C", ROOT, *args], capture_output=True, text=True,
                              check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None


def _cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def provenance():
    """The commit and the machine a measurement is made on (a dict of strings and numbers),
    with the machine's speed at the moment (``rate``: the scalar rate of :func:`scalar_rates`,
    in flop/s, which other work on the machine lowers as the load average does not show: a
    virtual machine's host shares its cores too).

    ``dirty`` lists the files that differ from the commit outside docs/ (what the benchmarks
    write is in docs/: a section written a minute ago does not make the code another); None
    without git."""
    commit = _git("rev-parse", "--short", "HEAD")
    status = _git("status", "--porcelain", "--", ".", ":(exclude)docs")
    return dict(
        commit=commit.strip() if commit else "unknown",
        dirty=None if status is None else [line[3:] for line in status.splitlines()],
        date=datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        cpu=_cpu_model(), cores=os.cpu_count(), usable_cores=len(os.sched_getaffinity(0)),
        load=os.getloadavg(), rate=_rate(_independent_multiply_adds, 8, 20_000_000, 3),
        python=platform.python_version(), numpy=np.__version__,
        scipy=scipy.__version__, numba=numba.__version__, sweepbeam=sb.__version__)


def header(facts, command, load_at_end=None):
    """The Markdown lines that head a section: commit, machine, load, versions, command."""
    changed = facts["dirty"]
    dirty = (", tree state unknown (no git)" if changed is None else
             f", **dirty**: {len(changed)} file(s) changed outside docs/ "
             f"({', '.join(changed[:5])}{' ...' if len(changed) > 5 else ''})" if changed
             else ", clean tree")
    load = " / ".join(f"{x:.2f}" for x in facts["load"])
    end = f"; {load_at_end[0]:.2f} at the end" if load_at_end is not None else ""
    return [
        f"Measured {facts['date']} at commit `{facts['commit']}`{dirty}.",
        "",
        f"Machine: {facts['cpu']}, {facts['cores']} cores ({facts['usable_cores']} usable); "
        f"load average {load} (1, 5, 15 min) at the start{end}: a machine shared with other "
        f"work, whose load slows these figures; its scalar rate at the start "
        f"{facts['rate'] / 1e9:.2f} Gflop/s (independent multiply-adds, "
        f"sweeps/_harness.scalar_rates).  Python {facts['python']}, NumPy "
        f"{facts['numpy']}, SciPy {facts['scipy']}, Numba {facts['numba']}, sweepbeam "
        f"{facts['sweepbeam']}.",
        "",
        "Regenerate with:",
        "",
        f"    {command}",
        "",
    ]


# --- docs/benchmarks.md -------------------------------------------------------------------

def _markers(name):
    return f"<!-- benchmark {name} -->", f"<!-- /benchmark {name} -->"


def write_section(name, body, path=BENCHMARKS):
    """Replace the section ``name`` of ``path`` (between its markers) with ``body`` (Markdown);
    append it if the file has none yet.  Other sections stay byte for byte.  Holds a lock on
    the folder while it reads and writes, and replaces the file atomically."""
    begin, end = _markers(name)
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    lock = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except FileNotFoundError:
            text = "# Benchmarks\n"
        section = f"{begin}\n{body.strip()}\n{end}"
        pattern = re.compile(re.escape(begin) + r".*?" + re.escape(end), re.S)
        if pattern.search(text):
            text = pattern.sub(lambda _: section, text, count=1)
        else:
            text = text.rstrip("\n") + "\n\n" + section + "\n"
        scratch = f"{path}.{os.getpid()}.tmp"
        with open(scratch, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(scratch, path)
    finally:
        fcntl.flock(lock, fcntl.LOCK_UN)
        os.close(lock)
    return path


def read_section(name, path=BENCHMARKS):
    """The body of the section ``name`` of ``path``, or None."""
    begin, end = _markers(name)
    with open(path, encoding="utf-8") as f:
        found = re.search(re.escape(begin) + r"\n(.*?)\n" + re.escape(end), f.read(), re.S)
    return found.group(1) if found else None


def add_docs_flag(parser):
    parser.add_argument("--write-docs", action="store_true",
                        help="replace this run's section of docs/benchmarks.md with its figures, "
                             "headed by the commit, the machine and this command (off by "
                             "default: a trial run leaves the published figures alone)")
    return parser


def _is_item(text):
    return isinstance(text, str) and text.startswith("- ")


def _cell(text):
    return str(text).replace("|", "\\|")


class Table:
    """A table printed row by row as it is measured, kept in Markdown for the docs."""

    def __init__(self, columns, widths=None):
        self.columns = list(columns)
        widths = list(widths or [])
        self.widths = [max(len(c), w) for c, w in
                       zip(self.columns, widths + [0] * (len(self.columns) - len(widths)))]
        self.rows = []
        print(self._line(self.columns), flush=True)

    def _line(self, cells):
        return "  ".join(str(c).ljust(w) if i == 0 else str(c).rjust(w)
                         for i, (c, w) in enumerate(zip(cells, self.widths)))

    def row(self, *cells):
        if len(cells) != len(self.columns):
            raise ValueError(f"a row of {len(self.columns)} cells expected; got {len(cells)}")
        self.rows.append([str(c) for c in cells])
        print(self._line(cells), flush=True)

    def markdown(self):
        lines = ["| " + " | ".join(_cell(c) for c in self.columns) + " |",
                 "|" + "---|" * len(self.columns)]
        lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in self.rows]
        return "\n".join(lines)


class Report:
    """What a benchmark run prints, kept for its section of docs/benchmarks.md.

    Made at the start of the run: the commit, the machine and the load average are taken then
    (the load again when the section is written)."""

    def __init__(self, section, title, *, script, argv=None, prefix=""):
        self.section, self.title = section, title
        argv = sys.argv[1:] if argv is None else list(argv)
        where = shown(script)
        self.command = " ".join(filter(None, [prefix, "python", where, shlex.join(argv)]))
        self.facts = provenance()
        self.parts = []

    def line(self, text=""):
        print(text, flush=True)
        self.parts.append(text)

    def block(self, text):
        """Preformatted lines (a convergence table, a list of figures)."""
        print(text, flush=True)
        self.parts.append("\n".join("    " + line for line in str(text).splitlines()))

    def table(self, columns, widths=None):
        table = Table(columns, widths)
        self.parts.append(table)
        return table

    def markdown(self):
        lines = [f"## {self.title}", ""] + header(self.facts, self.command, os.getloadavg())
        previous = None
        for part in self.parts:
            text = part.markdown() if isinstance(part, Table) else part
            if _is_item(text) and _is_item(previous):
                lines.pop()  # the items of one list, without blank lines between them
            lines += [text, ""]
            previous = text
        return "\n".join(lines)

    def write(self, enabled, path=BENCHMARKS):
        """Write the section if ``enabled`` (the --write-docs flag); returns the path or None."""
        if not enabled:
            return None
        write_section(self.section, self.markdown(), path)
        print(f"-> section {self.section!r} of {shown(path)}", flush=True)
        return path
