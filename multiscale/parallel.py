"""One interface for parallel work: in-process, local processes, or a Dask cluster.

An executor maps a function over an iterable of argument tuples and yields
``(index, result)`` as results arrive, in any order. Callers that need a result
independent of the schedule order the results by index themselves. The tasks
are drawn lazily, a bounded number in flight, so an iterable of 10^10 tasks
costs no memory. Local worker processes die with the process that started them.

Each local worker's BLAS (OpenBLAS, MKL: numpy's and scipy's linear algebra) runs on
its share of the cores, ``cpu_count // workers`` threads (:func:`limit_blas_threads`),
and so does each Dask task. Left alone, every worker starts as many BLAS threads as
there are cores; on 2 cores two workers' four threads spin against each other and
against the compiled kernels: the 7-particle ring's bulk ramp with its stability checks
(one eigendecomposition a step) took 99 s in each of two processes at once, 17.7 s with
one BLAS thread each.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import logging
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from multiscale.errors import ParameterError

__all__ = ["DaskExecutor", "ProcessExecutor", "SerialExecutor", "die_with_parent",
           "limit_blas_threads", "make_executor"]

log = logging.getLogger(__name__)

#: ``prctl`` option of Linux: the signal this process gets when its parent dies.
PR_SET_PDEATHSIG = 1
#: How often (s) a worker's watchdog checks that its parent is alive.
PARENT_POLL_S = 1.0


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - someone else's process of that id
        return True
    return True


def _set_parent_death_signal() -> bool:
    """Ask Linux to SIGKILL this process when its parent dies; False where not possible."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        return libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):  # pragma: no cover - no libc prctl
        return False


def _watch_parent(main_pid: int, parent_pid: int, poll_s: float) -> None:
    while True:
        time.sleep(poll_s)
        if os.getppid() != parent_pid or not _alive(main_pid):
            os._exit(1)


def die_with_parent(main_pid: int, poll_s: float = PARENT_POLL_S) -> None:
    """Make this (worker) process end when ``main_pid``, the process that started it, ends.

    Two guards: Linux's parent-death signal (``prctl(PR_SET_PDEATHSIG, SIGKILL)``:
    immediate), and a watchdog thread that exits when the parent changes (the
    worker was re-parented) or ``main_pid`` is gone (every ``poll_s`` seconds;
    everywhere). Used as the initializer of :class:`ProcessExecutor`'s workers, so
    that a main process killed with SIGKILL leaves no worker computing for minutes.
    """
    _set_parent_death_signal()
    parent = os.getppid()
    if not _alive(main_pid):  # the main process died before the signal was armed
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(main_pid, parent, poll_s), daemon=True,
                     name="watch-parent").start()


#: The variables that set the BLAS libraries' threads when they are loaded.
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS")


def limit_blas_threads(threads: int) -> None:
    """Let this process's BLAS libraries use at most ``threads`` threads.

    Those already loaded are limited at once (:func:`threadpoolctl.threadpool_limits`,
    the standard tool for it, which finds OpenBLAS, MKL and BLIS however they were
    loaded); those loaded later read the environment variables set here.
    """
    from threadpoolctl import threadpool_limits

    for name in BLAS_THREAD_VARIABLES:
        os.environ[name] = str(threads)
    import scipy.linalg  # noqa: F401  (loads scipy's own OpenBLAS, so that it is limited)

    threadpool_limits(limits=threads, user_api="blas")


def _start_worker(main_pid: int, blas_threads: int) -> None:
    """Initializer of :class:`ProcessExecutor`'s workers."""
    die_with_parent(main_pid)
    limit_blas_threads(blas_threads)


def _one_blas_thread(fn: Callable, *args):
    """Run ``fn(*args)`` with one BLAS thread (a Dask task beside the worker's others)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        return fn(*args)


class SerialExecutor:
    """Runs everything in this process (one worker)."""

    engine = "serial"
    workers = 1

    def map_unordered(self, fn: Callable, tasks: Iterable[tuple]) -> Iterator[tuple[int, object]]:
        for i, args in enumerate(tasks):
            yield i, fn(*args)

    def close(self) -> None:
        pass


class ProcessExecutor:
    """Local worker processes; at most ``2 * workers`` tasks in flight.

    The workers die with this process (:func:`die_with_parent`) and share the cores'
    BLAS threads (:func:`limit_blas_threads`, ``cpu_count // workers`` each).
    """

    engine = "processes"

    def __init__(self, workers: int):
        self.workers = workers
        self.blas_threads = max(1, (os.cpu_count() or 1) // workers)
        self._pool = ProcessPoolExecutor(max_workers=workers, initializer=_start_worker,
                                         initargs=(os.getpid(), self.blas_threads))

    def map_unordered(self, fn: Callable, tasks: Iterable[tuple]) -> Iterator[tuple[int, object]]:
        pending = {}
        queue = iter(enumerate(tasks))
        for i, args in queue:
            pending[self._pool.submit(fn, *args)] = i
            if len(pending) >= 2 * self.workers:
                break
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                i = pending.pop(future)
                yield i, future.result()
                nxt = next(queue, None)
                if nxt is not None:
                    pending[self._pool.submit(fn, *nxt[1])] = nxt[0]

    def close(self) -> None:
        self._pool.shutdown(cancel_futures=True)


class DaskExecutor:
    """Tasks on a Dask distributed cluster (``pip install 'multiscale[dask]'``), each with
    one BLAS thread (a Dask worker runs one task per thread)."""

    engine = "dask"

    def __init__(self, address: str):
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - depends on the environment
            raise ParameterError(
                "--scheduler needs dask.distributed: pip install 'multiscale[dask]'") from None
        try:
            self._client = Client(address, timeout="10s")
        except OSError as exc:
            raise ParameterError(f"cannot reach the Dask scheduler at {address!r}: {exc}") from None
        self.workers = max(1, len(self._client.scheduler_info().get("workers", {})))

    def map_unordered(self, fn: Callable, tasks: Iterable[tuple]) -> Iterator[tuple[int, object]]:
        """At most ``2 * workers`` tasks in flight, like :class:`ProcessExecutor`."""
        from distributed import as_completed

        queue = iter(enumerate(tasks))
        index = {}
        for i, args in queue:
            index[self._client.submit(_one_blas_thread, fn, *args, pure=False)] = i
            if len(index) >= 2 * self.workers:
                break
        running = as_completed(list(index))
        for future in running:
            yield index.pop(future), future.result()
            nxt = next(queue, None)
            if nxt is not None:
                new = self._client.submit(_one_blas_thread, fn, *nxt[1], pure=False)
                index[new] = nxt[0]
                running.add(new)

    def close(self) -> None:
        self._client.close()


def make_executor(workers: int | None = None, scheduler: str | None = None):
    """The executor for ``--workers`` / ``--scheduler`` (default: all local cores)."""
    if scheduler:
        return DaskExecutor(scheduler)
    if workers is None:
        workers = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError(f"workers must be an integer >= 1, got {workers!r}")
    return SerialExecutor() if workers == 1 else ProcessExecutor(workers)
