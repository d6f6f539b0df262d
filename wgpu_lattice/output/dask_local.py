"""A local Dask cluster, for `render --workers N`: started where it can start, and stopped after
an interrupt without a word of Dask's own.

- Its worker processes start in the working folder (multiprocessing's spawn asks for it): a
  folder deleted under the shell is one line saying so, not Dask's "Nanny failed to start" and a
  traceback; another failure to start is one line with Dask's reason.
- multiprocessing's resource tracker, which outlives the workers, warns on its exit of the
  semaphores of workers that were killed ("There appear to be 2 leaked semaphore objects"), and
  then cleans them up. After an interrupt the workers are killed on purpose (stop_workers), so
  the tracker starts with its stderr on /dev/null, and with the terminal's signals blocked (a
  hangup killed it, and its stand-in printed a traceback for every semaphore it did not know).
- A terminal's Ctrl-C (or hangup, or Ctrl-\\) goes to its whole process group: the workers took
  it too, and printed their KeyboardInterrupt tracebacks (one each, where it landed as they
  started). They start with those signals blocked, as the thread that starts them inherits them
  from the main thread while the cluster starts (the main thread takes any that came meanwhile once
  it is up); the client alone acts on them, and kills the workers (stop_workers).
- After an interrupt, Dask's own logs (a worker's connection closed under it: CommClosedError)
  are silenced while the cluster closes.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading
from collections.abc import Iterator

from .. import signals
from ..plural import counted
from .dask_job import ClusterError

DASK_LOGGERS = ("distributed", "tornado", "asyncio")


def _check_folder() -> None:
    try:
        os.getcwd()
    except FileNotFoundError:
        raise ClusterError(
            "the working folder no longer exists (was it deleted?): a local Dask cluster cannot start its "
            "workers in it; cd to a folder that exists"
        ) from None


def _quiet_tracker() -> None:
    """multiprocessing's resource tracker started with /dev/null on its descriptor 2, which a child
    always inherits from this process's (the stderr it is passed is only kept open)."""
    from multiprocessing import resource_tracker

    saved = os.dup(2)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 2)
        resource_tracker.ensure_running()
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(null)


@contextlib.contextmanager
def _silenced() -> Iterator[None]:
    loggers = [logging.getLogger(name) for name in DASK_LOGGERS]
    levels = [log.level for log in loggers]
    for log in loggers:
        log.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for log, level in zip(loggers, levels, strict=True):
            log.setLevel(level)


def stop_workers(cluster) -> None:
    """End a local cluster's worker processes at once (SIGKILL): after an interrupt their chunks
    are cancelled and nothing of theirs is kept, and the cluster's close is then quick, where a
    graceful one waits seconds for each worker."""
    for nanny in list(cluster.workers.values()):
        pid = getattr(nanny, "pid", None)
        if pid:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)


TERMINAL_SIGNALS = (signal.SIGINT, signal.SIGHUP, signal.SIGQUIT)  # a terminal's, sent to its process group


@contextlib.contextmanager
def _blocked() -> Iterator[None]:
    """The terminal's signals blocked in this thread, and so in the threads it starts and the
    processes they start, for the block's length; delivered at its end."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, TERMINAL_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _started(dask, workers: int):
    try:
        with _blocked():
            return dask.LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR,
            )  # fmt: skip
    except signals.Interrupted:
        raise
    except Exception as err:
        signals.check()  # a worker that a Ctrl-C ended as it started: the interrupt
        cause = err.__cause__ or err
        said = (str(cause).strip().splitlines() or [type(cause).__name__])[0]
        raise ClusterError(f"the local Dask cluster of {counted(workers, 'worker')} did not start: {said}") from None


@contextlib.contextmanager
def local_cluster(dask, workers: int) -> Iterator:
    """A client of a local cluster of `workers` processes (see the module), closed after."""
    _check_folder()
    with _blocked():  # its own handlers ignore SIGINT and SIGTERM only: a hangup killed it
        _quiet_tracker()
    cluster = _started(dask, workers)
    client = dask.Client(cluster, set_as_default=False)
    try:
        yield client
    except signals.Interrupted:
        with _silenced():
            stop_workers(cluster)
            client.close()
            cluster.close()
        raise
    finally:  # (closing twice is a no-op)
        with _silenced() if signals.pending() else contextlib.nullcontext():
            client.close()
            cluster.close()
