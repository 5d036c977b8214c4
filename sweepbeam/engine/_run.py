"""``sweep``: a grid of scenes over (formulation, omega_s, T_s, L) to one xarray Dataset.

The pieces: :mod:`._config` checks the config, :mod:`._plan` numbers the scenes and
fits their steps, :mod:`._batch` is the dask task, :mod:`._executor` runs the tasks,
:mod:`._checkpoint` keeps finished batches on disk and :mod:`._dataset` assembles the
result.  Results depend only on the config: not on batch size, workers, scheduler or on how
many times the sweep was interrupted and resumed (only ``wall_time`` and ``created`` differ).
"""
import json
import math
import os
import warnings
from collections.abc import Mapping

import xarray as xr

from ..netcdf import write_netcdf
from ._checkpoint import Checkpoints
from ._config import GRID_AXES, diff_configs, load_config, parse_config
from ._dataset import SceneResults
from ._executor import (EXECUTORS, dask_client, run_batches, warm_workers, worker_threads)
from ._batch import warm_job
from ._plan import ScenePlan
from .._validation import integer_in_range, one_of

# A batch should keep a worker busy for a good while (dask and the checkpoint cost a few ms per
# task, a scene a few ms or more) yet leave every thread many batches: the last ones then finish
# close together, the progress bar moves, and a kill loses little work.
MIN_BATCH_SIZE = 8
MAX_BATCH_SIZE = 256
BATCHES_PER_THREAD = 16
# Failed scenes listed in the error message per batch (all of them are in SweepFailed.failed).
LISTED_SCENES = 5


class SweepFailed(RuntimeError):
    """Some batches raised.  ``failed`` lists (start, stop, scenes, message) for each; the other
    batches are checkpointed (when the sweep has an output file), so a rerun retries only these."""

    def __init__(self, message, failed):
        super().__init__(message)
        self.failed = failed


def resolve_config(config=None, **settings):
    """The checked :class:`SweepConfig` of a TOML path or mapping, updated by keyword settings.

    ``omega_s``, ``T_s`` and ``L`` may be given as keywords; they go to the ``grid`` table.
    """
    if config is None:
        mapping = {}
    elif isinstance(config, (str, os.PathLike)):
        mapping = load_config(config)
    elif isinstance(config, Mapping):
        mapping = dict(config)
    else:
        raise ValueError(f"config must be a TOML file path or a mapping; got {config!r}")
    axes = {axis: settings.pop(axis) for axis in GRID_AXES if axis in settings}
    mapping.update(settings)
    if axes:
        grid = mapping.get("grid", {})
        mapping["grid"] = {**grid, **axes} if isinstance(grid, Mapping) else grid
    return parse_config(mapping)


def _finished_output(out, cfg, restart):
    """The dataset already in ``out`` if it is this sweep's; refuse to overwrite another one."""
    if restart or not os.path.exists(out):
        return None
    try:
        with xr.open_dataset(out, engine="netcdf4") as existing:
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
    checkpoints.open()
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


def _progress_bar(progress, total, initial):
    from tqdm import tqdm

    # progress=None: a bar when stderr is a terminal (tqdm's own rule), none in logs and tests.
    return tqdm(total=total, initial=initial, unit="scene", desc="sweep", smoothing=0.1,
                disable=None if progress is None else not progress)


def _failure_report(plan, failed, checkpoints):
    n_scenes = sum(stop - start for start, stop, _, _ in failed)
    lines = [f"{len(failed)} batch(es) failed ({n_scenes} scenes); the others finished"
             + (f" and are checkpointed in {checkpoints.folder}: rerun the same command to retry "
                f"only the failed ones" if checkpoints else "")]
    for start, stop, scenes, message in failed:
        listed = ", ".join(f"({f}, omega_s={w:g}, T_s={t:g}, L={l:g})"
                           for f, w, t, l in scenes[:LISTED_SCENES])
        more = f" and {len(scenes) - LISTED_SCENES} more" if len(scenes) > LISTED_SCENES else ""
        lines.append(f"- scenes {start}..{stop - 1}: {listed}{more}\n  {message.strip()}")
    return "\n".join(lines)


def _compute(plan, results, checkpoints, client, scheduler, executor, workers, batch_size,
             progress):
    first = next(plan.batches(results.done, 1))
    warm_job(plan.job(*first))  # compile or load the kernels here, before any worker starts
    failed = []

    def on_result(out):
        if checkpoints is not None:
            checkpoints.save(out)
        results.store(out)
        bar.update(out["stop"] - out["start"])
        bar.set_postfix(diverged=results.n_diverged, refresh=False)

    def on_failure(start, stop, message):
        failed.append((start, stop, plan.scene_labels(start, stop), message))
        bar.set_postfix(diverged=results.n_diverged, failed=len(failed), refresh=False)

    with dask_client(client, scheduler, executor, workers) as dask:
        warm_workers(dask, plan.job(*first))
        n_todo = int((~results.done).sum())
        size = _batch_size(batch_size, n_todo, worker_threads(dask))
        with _progress_bar(progress, plan.n_scenes, int(results.done.sum())) as bar:
            run_batches(dask, plan, plan.batches(results.done, size), on_result, on_failure)
    if failed:
        raise SweepFailed(_failure_report(plan, failed, checkpoints), failed)


def sweep(config=None, out=None, *, client=None, scheduler=None, executor="auto", workers=None,
          batch_size=None, progress=None, restart=False, **settings):
    """Run every scene of a grid and return the results as an ``xarray.Dataset``.

    Parameters
    ----------
    config : path of a TOML file, or a mapping with the same keys (see :mod:`._config`);
        keyword ``settings`` override its keys (``omega_s=``, ``T_s=``, ``L=`` set grid axes).
    out : netCDF file to write (atomically).  With ``out``, finished batches are checkpointed
        in ``OUT.partial/`` and calling again with the same config resumes: only missing scenes
        are computed.  A different config is refused unless ``restart=True``, which discards the
        checkpoints and overwrites ``out``.  If ``out`` already holds this very sweep it is
        returned without computing.
    client : a ``distributed.Client`` to run on; or ``scheduler``: the address of one.  By
        default a LocalCluster of ``workers`` (default: the usable cores) threads, or processes
        with ``executor="processes"``, is made for the sweep.
    batch_size : scenes per dask task; default 8 to 256, so that each thread gets ~16 tasks.
    progress : a tqdm bar; None shows it when stderr is a terminal.

    Returns the Dataset with dims (formulation, omega_s, T_s, L): the summaries ``u2_min``,
    ``u2_max``, ``t_u2_min``, ``steady_mean``, ``steady_std``, ``status`` (CF flags ok,
    diverged, inaccurate, unstable_step, unverified), ``t_diverged``, ``steps``, ``wall_time``, the step
    ``dt`` and frequency bounds over (formulation, omega_s, L), and with ``history_interval`` the
    probe histories ``u2_probe``, ``u1_probe`` over an extra ``time`` dim.  With the formulation
    "auto" (sweepbeam/auto.py, at the config's ``tolerance``) every scene of it is decided before
    the sweep runs (in this process, a few runs of generic kernels each), scenes that end with
    the same model run in the same batches, and ``model``, ``error_estimate`` and
    ``error_estimate_strain`` are variables over all four dims (``dt`` too).  Raises ValueError
    for a bad config (before computing anything) and :class:`SweepFailed` if some batch raised.
    """
    cfg = resolve_config(config, **settings)
    one_of("executor", executor, EXECUTORS)
    if workers is not None:
        integer_in_range("workers", workers, 1, 4096)
    if batch_size is not None:
        integer_in_range("batch_size", batch_size, 1, 10**7)
    if client is not None and scheduler is not None:
        raise ValueError("give either client or scheduler, not both")
    if (client is not None or scheduler is not None) and (workers is not None
                                                          or executor != "auto"):
        raise ValueError("workers and executor choose the local cluster; with a client or "
                         "scheduler the cluster's own workers run the sweep")
    out = None if out is None else os.fspath(out)
    plan = ScenePlan(cfg)
    results = SceneResults(plan)
    checkpoints = None
    if out is not None:
        finished = _finished_output(out, cfg, restart)
        if finished is not None:
            Checkpoints(out, cfg).remove()  # left if a run was killed after writing out
            return finished
        checkpoints = _resume(out, cfg, restart, results)
    if not results.done.all():
        _compute(plan, results, checkpoints, client, scheduler, executor, workers, batch_size,
                 progress)
    ds = results.to_dataset()
    if out is not None:
        write_netcdf(ds, out)
        checkpoints.remove()
    return ds


__all__ = ["SweepFailed", "resolve_config", "sweep"]
