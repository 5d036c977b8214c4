"""The sweep machinery: a grid of scenes checked, planned, batched onto dask, checkpointed and
assembled into one Dataset.

``_config`` reads and checks the config, ``_plan`` numbers the scenes and fits their steps,
``_batch`` is what one dask task runs, ``_executor`` runs the tasks (threads, processes or any
dask.distributed cluster), ``_checkpoint`` keeps finished batches on disk, ``_dataset`` assembles
the CF-annotated result and ``_run`` ties them into :func:`sweep`.
"""
from ._config import load_config, parse_config
from ._executor import EXECUTORS, quiet_cancellation_for_good
from ._run import SweepFailed, output_lock, resolve_config, sweep

__all__ = ["EXECUTORS", "SweepFailed", "load_config", "output_lock", "parse_config",
           "quiet_cancellation_for_good",
           "resolve_config", "sweep"]
