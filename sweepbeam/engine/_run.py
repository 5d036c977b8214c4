"""``sweep``: a grid of scenes over (formulation, omega_s, T_s, L) to one xarray Dataset.

The pieces: :mod:`._config` checks the config, :mod:`._plan` numbers the scenes and
fits their steps, :mod:`._batch` is the dask task, :mod:`._executor` runs the tasks,
:mod:`._checkpoint` keeps finished batches on disk and :mod:`._dataset` assembles the
result.  Results depend only on the config: not on batch size, workers, scheduler or on how
many times the sweep was interrupted and resumed (only ``kernel_time``, ``created`` and ``history``
differ).
"""
import functools
import json
import math
import os
import socket
import sys
import time
import warnings
from collections.abc import Mapping
from contextlib import contextmanager

from ..netcdf import open_dataset, process_alive, write_netcdf
from ._checkpoint import MANIFEST, Checkpoints, checkpoint_folder
from ._config import diff_configs, load_config, parse_config
from ._grid import SCALARS
from ._dataset import SceneResults
from ._executor import dask_client, run_batches, warm_workers, worker_threads
from ._batch import warm_job
from ._plan import ScenePlan
from .._options import rows, warn_deprecated
from .._validation import ParameterTypeError, output_path

# A batch should keep a worker busy for a good while (dask and the checkpoint cost a fixed
# amount per task, comparable to a scene) yet leave every thread many batches: the last ones
# then finish close together, the progress bar moves, and a kill loses little work.
MIN_BATCH_SIZE = 8
MAX_BATCH_SIZE = 256
BATCHES_PER_THREAD = 16
# Failed scenes listed in the error message per batch (all of them are in SweepFailed.failed).
LISTED_SCENES = 5
# Without a terminal (logs, CI, nohup) a line of progress this often, instead of a bar.
PROGRESS_LINE_SECONDS = 10.0


class SweepFailed(RuntimeError):
    """Some batches raised.  ``failed`` lists (start, stop, scenes, message) for each; the other
    batches are checkpointed (when the sweep has an output file), so a rerun retries only these."""

    def __init__(self, message, failed):
        super().__init__(message)
        self.failed = failed


def resolve_config(config=None, **settings):
    """The checked :class:`SweepConfig` of a TOML path or mapping, updated by keyword settings.

    Any scalar of a scene (``omega_s``, ``T_s``, ``L``, ``tip_mass`` ...: _grid.SCALARS) may be
    given as a keyword; it goes to the ``grid`` table.
    """
    if config is None:
        mapping = {}
    elif isinstance(config, (str, os.PathLike)):
        mapping = load_config(config)
    elif isinstance(config, Mapping):
        mapping = dict(config)
    else:
        raise ParameterTypeError(f"config must be a TOML file path or a mapping; got "
                                 f"{config!r}")
    axes = {axis: settings.pop(axis) for axis in SCALARS if axis in settings}
    mapping.update(settings)
    if axes:
        grid = mapping.get("grid", {})
        mapping["grid"] = {**grid, **axes} if isinstance(grid, Mapping) else grid
    return parse_config(mapping)


def _check_output(out):
    """Every problem of the output path found before any work (the result would be lost)."""
    out = output_path("out", out)
    folder = checkpoint_folder(out)
    if os.path.exists(folder) and not os.path.isdir(folder):
        raise ValueError(f"{folder} exists and is not a folder: it is where the checkpoints of "
                         f"out = {out!r} go; remove it or choose another output file")
    return out


def _lock_holder(path):
    """(pid, host) written in a lock file, or None if it cannot be read."""
    try:
        with open(path) as f:
            pid, host = f.read().split()
        return int(pid), host
    except (OSError, ValueError):
        return None


def _alive(pid, host):
    # Another machine's process cannot be seen from here: its lock is never taken over.
    return host != socket.gethostname() or process_alive(pid)


@contextmanager
def output_lock(out):
    """Hold ``OUT.lock`` (naming this process) while a sweep writes ``out``: a second sweep on
    the same output is refused instead of crashing when the first one removes its checkpoints.
    A lock left by a process that died (kill -9) is taken over."""
    path = out + ".lock"
    mine = (os.getpid(), socket.gethostname())
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    for _ in range(3):
        if _take(path, mine):
            break
        holder = _lock_holder(path)
        if holder is not None and _alive(*holder):
            raise ValueError(
                f"out = {out!r} is being written by another sweep (pid {holder[0]} on "
                f"{holder[1]}, lock file {path}); wait for it to finish or choose another output "
                f"file (if that process is gone, remove {path})")
        try:  # its process is gone (or it is not a lock this code wrote): take it over
            os.remove(path)
        except FileNotFoundError:
            pass
        except IsADirectoryError:
            raise ValueError(f"{path} is a folder; it is the lock file of out = {out!r}: "
                             f"remove it or choose another output file") from None
    else:
        raise ValueError(f"cannot take the lock file {path} of out = {out!r}; remove it if no "
                         f"sweep is writing that output")
    try:
        yield
    finally:
        if _lock_holder(path) == mine:
            os.remove(path)


def _take(path, holder):
    """Create the lock file with its content in one step (a hard link of a finished file), so
    that no reader ever sees it empty; False if it exists."""
    tmp = f"{path}.{holder[0]}.tmp"
    with open(tmp, "w") as f:
        f.write(f"{holder[0]} {holder[1]}\n")
    try:
        os.link(tmp, path)
        return True
    except FileExistsError:
        return False
    except OSError:  # a file system without hard links: create it exclusively, then write
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            return False
        with os.fdopen(fd, "w") as f:
            f.write(f"{holder[0]} {holder[1]}\n")
        return True
    finally:
        os.remove(tmp)


def _finished_output(out, cfg, restart):
    """The dataset already in ``out`` if it is this sweep's; refuse to overwrite another one."""
    if restart or not os.path.exists(out):
        return None
    try:
        with open_dataset(out) as existing:
            old_config = existing.attrs.get("config")
            if existing.attrs.get("config_hash") == cfg.hash and old_config is not None:
                return existing.load()
    except OSError as err:
        raise ValueError(f"{out} exists and cannot be read as netCDF ({err}); pass --restart "
                         f"(restart=True) to overwrite it") from None
    changes = "; ".join(diff_configs(json.loads(old_config), cfg.canonical())) if old_config else (
        "it is not a sweepbeam sweep")
    raise ValueError(f"{out} exists and holds another sweep (changed: {changes}); pass --restart "
                     f"(restart=True) to overwrite it, or choose another output file")


def _resume(out, cfg, restart, results):
    """The checkpoints of ``out``, with every batch they already hold stored in ``results``."""
    checkpoints = Checkpoints(out, cfg)
    if restart:
        checkpoints.remove()
    try:
        checkpoints.open()
    except (json.JSONDecodeError, UnicodeDecodeError, OSError) as err:
        manifest = os.path.join(checkpoints.folder, MANIFEST)
        raise ValueError(f"checkpoint manifest {manifest} cannot be read ({err}); pass --restart "
                         f"(restart=True) to discard the checkpoints and start over") from None
    for batch in checkpoints.load():
        try:
            results.store(batch)
        except (ValueError, KeyError) as err:
            warnings.warn(f"ignoring a checkpoint that does not fit this sweep: {err}")
    return checkpoints


def _batch_size(batch_size, n_todo, threads):
    if batch_size is not None:
        return batch_size
    share = math.ceil(n_todo / (BATCHES_PER_THREAD * threads))
    return max(MIN_BATCH_SIZE, min(MAX_BATCH_SIZE, share))


class _Progress:
    """A tqdm bar on a terminal; without one (progress=None in a log, CI, nohup) a line to
    stderr every PROGRESS_LINE_SECONDS, so that a long sweep is never silent."""

    def __init__(self, progress, label, total, initial):
        from tqdm import tqdm

        self.label, self.total, self.done, self.initial = label, total, initial, initial
        self.started = self.last = self.timed_from = time.monotonic()
        self.lines = progress is None and not sys.stderr.isatty()
        self.bar = tqdm(total=total, initial=initial, unit="scene", desc=label, smoothing=0.1,
                        disable=self.lines or (None if progress is None else not progress))
        if self.lines:
            kept = f", {initial} from checkpoints" if initial else ""
            self._say(f"{total - initial} scenes to compute{kept}")

    def _say(self, text):
        print(f"{self.label}: {text}", file=sys.stderr, flush=True)

    def update(self, n, **postfix):
        self.done += n
        self.bar.update(n)
        self.bar.set_postfix(**postfix, refresh=False)
        now = time.monotonic()
        if self.lines and now - self.last >= PROGRESS_LINE_SECONDS:
            self.last = now
            rate = (self.done - self.initial) / max(now - self.timed_from, 1e-9)
            left = (self.total - self.done) / rate if rate > 0 else math.inf
            counts = "".join(f", {v} {k}" for k, v in postfix.items() if v)
            self._say(f"{self.done}/{self.total} scenes ({100 * self.done / self.total:.0f} %)"
                      f"{counts}, {now - self.started:.0f} s elapsed, about {left:.0f} s left")

    def running(self):
        """The kernels are loaded: the rate (and the time left) is measured from here."""
        self.timed_from = time.monotonic()

    def postfix(self, **postfix):
        self.bar.set_postfix(**postfix, refresh=False)

    def close(self):
        self.bar.close()
        if self.lines:
            how = "done" if self.done == self.total else "stopped"
            self._say(f"{self.done}/{self.total} scenes {how} after "
                      f"{time.monotonic() - self.started:.1f} s")


def _failure_report(plan, failed, checkpoints):
    n_scenes = sum(stop - start for start, stop, _, _ in failed)
    lines = [f"{len(failed)} batch(es) failed ({n_scenes} scenes); the others finished"
             + (f" and are checkpointed in {checkpoints.folder}: rerun the same command to retry "
                f"only the failed ones" if checkpoints else "")]
    for start, stop, scenes, message in failed:
        listed = ", ".join(scenes[:LISTED_SCENES])
        more = f" and {len(scenes) - LISTED_SCENES} more" if len(scenes) > LISTED_SCENES else ""
        lines.append(f"- scenes {start}..{stop - 1}: {listed}{more}\n  {message.strip()}")
    return "\n".join(lines)


def _compute(plan, results, checkpoints, client, address, scheduler, workers, batch_size,
             progress, label):
    # Compile or load the kernels here, before any worker starts: each formulation's (the exact
    # beam runs other kernels than the modal ones).
    warm = list(plan.first_jobs(results.done))
    failed = []
    # The bar (or the first line) comes before the kernels load: a compilation takes a minute.
    bar = _Progress(progress, label, plan.n_scenes, int(results.done.sum()))

    def on_result(out):
        if checkpoints is not None:
            checkpoints.save(out)
        results.store(out)
        bar.update(out["stop"] - out["start"], diverged=results.n_diverged)

    def on_failure(start, stop, message):
        failed.append((start, stop, plan.scene_labels(start, stop), message))
        bar.postfix(diverged=results.n_diverged, failed=len(failed))

    try:
        for job in warm:
            warm_job(job)
        with dask_client(client, address, scheduler, workers) as dask:
            for job in warm:
                warm_workers(dask, job)
            n_todo = int((~results.done).sum())
            size = _batch_size(batch_size, n_todo, worker_threads(dask))
            bar.running()
            run_batches(dask, plan, plan.batches(results.done, size), on_result, on_failure)
    finally:
        bar.close()
    if failed:
        raise SweepFailed(_failure_report(plan, failed, checkpoints), failed)


def sweep(config=None, out=None, *, client=None, address: str | None = None,
          scheduler: str = "auto", workers: int | None = None, batch_size: int | None = None,
          progress: bool | None = None, restart: bool = False, max_steps: int | None = None,
          label: str = "sweep", executor: str | None = None,
          **settings) -> "xarray.Dataset":  # noqa: F821
    """Run every scene of a grid and return the results as an ``xarray.Dataset``.

    Parameters
    ----------
    config : path of a TOML file, or a mapping with the same keys (see :mod:`._config`; the
        run options among them are docs/options.md's); keyword ``settings`` override its keys
        (``omega_s=``, ``T_s=``, ``L=`` and any scalar of a scene set grid axes).
    out : netCDF file to write (atomically).  With ``out``, finished batches are checkpointed
        in ``OUT.partial/`` and calling again with the same config resumes: only missing scenes
        are computed.  A different config is refused unless ``restart=True``, which discards the
        checkpoints and overwrites ``out``.  If ``out`` already holds this very sweep it is
        returned without computing.

    How the sweep runs (``client``, ``address``, ``scheduler``, ``workers``, ``batch_size``,
    ``progress``, ``restart``, ``max_steps``: results do not depend on them) is the table of
    docs/options.md, "How a sweep runs": by default a LocalCluster of ``workers`` threads
    (``scheduler="processes"``: processes) made for the sweep; ``client`` a
    ``distributed.Client`` or ``address`` a dask scheduler's address run it elsewhere.
    ``executor`` is the deprecated name of ``scheduler``.  ``label``: the name of the sweep in
    progress lines and messages (e.g. "reference sweep").

    While it writes ``out`` the sweep holds ``OUT.lock`` (naming its pid): a second sweep on the
    same output is refused; the lock of a process that died is taken over.

    Returns the Dataset with dims (formulation, omega_s, T_s, L, the other axes): the summaries
    ``u2_min``, ``u2_max``, ``t_u2_min``, ``steady_mean``, ``steady_std``, ``status`` (CF flags
    ok, diverged, inaccurate, unstable_step, unverified), ``t_diverged``, ``steps``,
    ``kernel_time`` (the compiled loop's clock per scene), the step ``dt`` and frequency bounds
    over (formulation, omega_s, L), and with the config's ``output_interval`` the probe
    histories ``u2_probe``, ``u1_probe`` over an extra ``time`` dim; attrs with the settings and
    the code that ran (see :mod:`sweepbeam._variables`).  With the formulation "auto"
    (sweepbeam/auto/, at the config's ``tolerance``) every scene of it is decided before the
    sweep runs (in this process, on ``workers`` threads or every core it may use, a few runs of
    generic kernels each; the decisions do not depend on the threads), scenes that end with the
    same model run in the same batches, and ``model``, ``error_estimate`` and
    ``error_estimate_strain`` are variables over all the dims (``dt`` too).  Raises ValueError
    for a bad config or option (before computing anything; a wrong type is also a TypeError)
    and :class:`SweepFailed` if some batch raised.
    """
    if executor is not None:
        warn_deprecated("executor")
        if scheduler != "auto":
            raise ValueError(f"give scheduler or executor (its deprecated name), not both; got "
                             f"scheduler = {scheduler!r} and executor = {executor!r}")
        scheduler = rows("executor")[0].check("executor", executor)
    cfg = resolve_config(config, **settings)
    execution = dict(client=client, address=address, scheduler=scheduler, workers=workers,
                     batch_size=batch_size, progress=progress, restart=restart,
                     max_steps=max_steps)
    for name, value in execution.items():
        if value is not None:
            rows(name)[0].check(name, value)
    if client is not None and address is not None:
        raise ValueError("give either client or address, not both")
    if (client is not None or address is not None) and (workers is not None
                                                         or scheduler != "auto"):
        raise ValueError("workers and scheduler choose the local cluster; with a client or "
                         "address the cluster's own workers run the sweep")
    if not isinstance(label, str):
        raise ParameterTypeError(f"label must be a str; got {label!r}")
    if out is None:
        with single_threaded_blas():
            return _run(cfg, None, client, address, scheduler, workers, batch_size, progress,
                        restart, max_steps, label)
    out = _check_output(out)
    with output_lock(out), single_threaded_blas():
        return _run(cfg, out, client, address, scheduler, workers, batch_size, progress,
                    restart, max_steps, label)


def single_threaded_blas():
    """BLAS on one thread for the sweep's duration (this process's: the local cluster's threads
    and the client's planning): a sweep's matrices are tiny (6 x 6 to 50 x 50), and OpenBLAS's
    own threads, spinning beside the sweep's workers on the same cores, made a 24 x 24 matrix
    exponential cost 11-20 ms instead of 0.01-0.07 ms on a loaded 2-core machine, and slowed
    the kernels beside them (docs/speed.md).  Restored when the sweep ends."""
    return _blas_controller().limit(limits=1, user_api="blas")


@functools.lru_cache(maxsize=1)
def _blas_controller():
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()  # inspects the loaded libraries once (~10 ms)


def _run(cfg, out, client, address, scheduler, workers, batch_size, progress, restart,
         max_steps, label):
    # A finished output is known before any planning: an "auto" sweep's plan is its decisions.
    finished = None if out is None else _finished_output(out, cfg, restart)
    if finished is not None:
        Checkpoints(out, cfg).remove()  # left if a run was killed after writing out
        if progress is not False:
            print(f"{label}: {out} already holds this sweep ({math.prod(cfg.shape)} scenes): "
                  f"reused it, nothing computed (restart=True, --restart, recomputes it)",
                  file=sys.stderr, flush=True)
        return finished
    # workers=N asks for N cores: the decisions of "auto" keep to them too
    plan = ScenePlan(cfg, max_steps, threads=workers)
    for message in plan.warnings():
        warnings.warn(message, UserWarning, stacklevel=3)
    results = SceneResults(plan)
    checkpoints = None if out is None else _resume(out, cfg, restart, results)
    if not results.done.all():
        _compute(plan, results, checkpoints, client, address, scheduler, workers, batch_size,
                 progress, label)
    ds = results.to_dataset()
    if out is not None:
        write_netcdf(ds, out)
        checkpoints.remove()
    return ds


__all__ = ["SweepFailed", "output_lock", "resolve_config", "sweep"]
