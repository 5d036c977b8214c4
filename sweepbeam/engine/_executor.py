"""Running batches on dask: the local default, a given client or a scheduler's address, all alike.

Every sweep runs through a dask.distributed Client, so the default local run and a cluster run
are the same code: the default is a LocalCluster made for the sweep and closed after it.  Tasks are
submitted a few at a time (twice the worker threads) and handled as they complete, so memory holds
the batches in flight, never the whole sweep's task graph.
"""
import logging
import os
import signal
import traceback
from contextlib import contextmanager

from ._batch import integrate_job, warm_job
from .._options import SCHEDULERS
from .._version import code_changes, provenance

EXECUTORS = SCHEDULERS  # the names by which ``executor=`` (now ``scheduler=``) was imported
# Threads (measured with sweeps/bench_scaling.py; figures in docs/speed.md, "Sweep throughput"): the
# kernels release the GIL, so threads in one process scale like processes, and they skip what
# processes pay on every sweep: spawning interpreters that import sweepbeam and load the Numba
# cache, and pickling every job and result.
DEFAULT_SCHEDULER = "threads"
TASKS_IN_FLIGHT_PER_THREAD = 2
# After Ctrl-C run_batches cancels the tasks in flight: a worker then logs a warning for each
# task it was running, and a nanny one for a worker process still busy in a compiled loop (it is
# killed).  And when Ctrl-C lands inside distributed's own sync() before the future it waits on
# exists, that function's cancel callback fails on the event loop with a NameError (a flaw in
# distributed itself, harmless: the interrupt goes on as usual), which tornado logs with its
# traceback.  Those lines would bury the resume message; nothing else from these loggers is
# hidden.
CANCELLATION_NOISE = {"distributed.worker.state_machine": "CancelledError",
                      "distributed.nanny": "still alive after",
                      "tornado.application": "sync.<locals>.cancel"}


class _DropCancellation(logging.Filter):
    def __init__(self, text):
        super().__init__()
        self.text = text

    def filter(self, record):
        return self.text not in record.getMessage()


def quiet_worker_cancellation():
    """Run in each worker process of a local process cluster (they live only for the sweep).

    A terminal's Ctrl-C reaches the whole process group: the workers leave it to the sweep's
    process, which cancels their tasks and closes them, instead of each printing a traceback."""
    quiet_cancellation_for_good()
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # not the process's main thread: its traceback is the lesser evil
        pass


def quiet_cancellation_for_good():
    """The same filters for the rest of the process (the CLI's sweep command, which exits with
    its sweep): distributed's event loop thread may still log after the sweep has returned."""
    for name, text in CANCELLATION_NOISE.items():
        logger = logging.getLogger(name)
        if not any(isinstance(f, _DropCancellation) and f.text == text for f in logger.filters):
            logger.addFilter(_DropCancellation(text))


@contextmanager
def _quiet_cancellation():
    filters = [(logging.getLogger(name), _DropCancellation(text))
               for name, text in CANCELLATION_NOISE.items()]
    for logger, quiet in filters:
        logger.addFilter(quiet)
    try:
        yield
    finally:
        for logger, quiet in filters:
            logger.removeFilter(quiet)


def local_cores():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


@contextmanager
def dask_client(client=None, address=None, scheduler="auto", workers=None):
    """The Client a sweep runs on: ``client`` as given, one connected to the dask scheduler at
    ``address``, or a LocalCluster of ``workers`` threads (``scheduler`` "threads" or "auto") or
    processes that lives as long as the sweep."""
    from distributed import Client, LocalCluster  # imported late: `sweepbeam` imports fast

    if client is not None:
        yield client
        return
    if address is not None:
        try:
            remote = Client(address, timeout="10s")
        except (OSError, TimeoutError) as err:
            raise ValueError(f"cannot connect to the dask scheduler at {address!r}: "
                             f"{err}") from None
        with remote:
            yield remote
        return
    kind = DEFAULT_SCHEDULER if scheduler == "auto" else scheduler
    # ":0": the scheduler's HTTP server takes any free port, so concurrent sweeps do not collide
    # on 8787.
    n = workers or local_cores()
    if kind == "threads":
        cluster = LocalCluster(n_workers=1, threads_per_worker=n, processes=False,
                               dashboard_address=":0")
    else:
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=":0")
    with _quiet_cancellation(), cluster, Client(cluster) as local:
        if kind == "processes":  # their workers log in their own processes
            local.run(quiet_worker_cancellation)
        yield local


def worker_threads(client):
    return max(1, sum(client.nthreads().values()))


def warm_workers(client, job):
    """Load the compiled kernels on every worker: first on one, then on the rest.

    Workers that share a disk share the Numba cache; letting one fill it before the others read
    avoids several processes writing one cache file at once (which can crash Numba).  Also checks
    that the workers run this very code (sweepbeam version, kernel sources, Numba): mixed code
    could give mixed results.
    """
    workers = list(client.scheduler_info()["workers"])
    # A worker in another process (processes, a cluster) takes BLAS on one thread for good: the
    # parent's limit (engine/_run.single_threaded_blas) does not reach it, and it is the
    # sweep's own process.
    job = None if job is None else dict(job, client_pid=os.getpid())
    versions = dict(client.run(warm_job, job, workers=workers[:1]))
    if len(workers) > 1:
        versions.update(client.run(warm_job, job, workers=workers[1:]))
    here = provenance()
    wrong = {worker: code_changes(here, theirs) for worker, theirs in versions.items()}
    wrong = {worker: changes for worker, changes in wrong.items() if changes}
    if wrong:
        listed = "; ".join(f"{worker}: {changes}" for worker, changes in wrong.items())
        raise ValueError(f"dask workers run other code than this process (this -> worker: "
                         f"{listed}); install the same sweepbeam and Numba on the cluster")


def run_batches(client, plan, ranges, on_result, on_failure):
    """Integrate the batches ``ranges`` (start, stop) of ``plan``; call ``on_result(out)`` for
    each finished one and ``on_failure(start, stop, message)`` for each that raised."""
    from distributed import as_completed

    ranges = iter(ranges)
    pending = {}
    completed = as_completed()

    def submit_next():
        batch = next(ranges, None)
        if batch is None:
            return
        future = client.submit(integrate_job, plan.job(*batch), pure=False)
        pending[future] = batch
        completed.add(future)

    for _ in range(TASKS_IN_FLIGHT_PER_THREAD * worker_threads(client)):
        submit_next()
    try:
        for future in completed:
            start, stop = pending.pop(future)
            if future.status == "finished":
                on_result(future.result())
            else:
                err = future.exception()
                where = "".join(traceback.format_tb(future.traceback())[-2:])
                on_failure(start, stop, f"{type(err).__name__}: {err}\n{where}")
            future.release()
            submit_next()
    finally:
        if pending:  # interrupted: do not leave work running on a shared cluster
            client.cancel(list(pending))
