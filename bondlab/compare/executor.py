"""One ``concurrent.futures.Executor`` for sweeps and batches: local processes or Dask.

* default: a :class:`~concurrent.futures.ProcessPoolExecutor` (``spawn`` start method: no
  fork of a threaded parent);
* ``workers=1``: run in this process, one task after the other (no pool start-up cost);
  Ctrl-C stops the task that is running and is not turned into a task failure;
* ``scheduler=ADDRESS`` (``tcp://host:8786``), or a ``distributed.Client`` /
  ``LocalCluster``: the same code on a Dask cluster, through
  ``distributed.Client.get_executor()`` (needs ``bondlab[dask]``).

The pool's workers ignore SIGINT: Ctrl-C in a terminal reaches the whole process group,
and only the parent decides what stops (a batch cancels the pending tasks and lets the
running ones finish, :func:`bondlab.batch.run_batch`).

Examples
--------
>>> with open_executor(workers=1) as ex:
...     ex.submit(pow, 2, 10).result()
1024
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
from collections.abc import Iterator
from concurrent.futures import Executor, Future, ProcessPoolExecutor

from bondlab._validate import ARGUMENT
from bondlab.errors import InputError

__all__ = ["InlineExecutor", "open_executor"]


class InlineExecutor(Executor):
    """Runs every task at once in the calling process (``workers=1``)."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:  # delivered through the future, like a pool would
            future.set_exception(exc)
        # KeyboardInterrupt and SystemExit propagate: Ctrl-C stops the caller's loop
        return future


def _ignore_sigint() -> None:
    """Pool worker initializer: Ctrl-C is the parent's to handle."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def open_executor(workers: int | None = None, scheduler=None) -> Iterator[Executor]:
    """Open the executor a sweep or batch runs on, and close it afterwards.

    Parameters
    ----------
    workers : int, optional
        Local worker processes (default: the CPU count); 1 runs in this process.
    scheduler : str, distributed.Client or distributed.LocalCluster, optional
        A Dask scheduler address, or a client/cluster object; ``workers`` is then ignored.

    Yields
    ------
    concurrent.futures.Executor
    """
    if scheduler is not None:
        try:
            import distributed
        except ImportError:
            raise InputError(ARGUMENT, "scheduler",
                             "bondlab[dask] installed (pip install 'bondlab[dask]')",
                             str(scheduler)) from None
        own_client = not isinstance(scheduler, distributed.Client)
        if isinstance(scheduler, distributed.Client):
            client = scheduler
        elif isinstance(scheduler, str):
            try:
                client = distributed.Client(scheduler, timeout="10s")
            except (OSError, ValueError, TypeError) as exc:  # unreachable or malformed
                raise InputError(ARGUMENT, "scheduler",
                                 f"a reachable Dask scheduler address tcp://host:port ({exc})",
                                 scheduler) from None
        else:
            client = distributed.Client(scheduler)
        try:
            yield client.get_executor(pure=False)
        finally:
            if own_client:
                client.close()
        return
    if workers is not None and workers < 1:
        raise InputError(ARGUMENT, "workers", "an integer >= 1", workers)
    if workers == 1:
        yield InlineExecutor()
        return
    n = workers or os.cpu_count() or 1
    with ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                             initializer=_ignore_sigint) as pool:
        yield pool
