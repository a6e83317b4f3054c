"""One interface for parallel work: in-process, local processes, or a Dask cluster.

An executor maps a function over a list of argument tuples and yields
``(index, result)`` as results arrive, in any order. Callers that need a result
independent of the schedule order the results by index themselves.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from multiscale.errors import ParameterError

__all__ = ["DaskExecutor", "ProcessExecutor", "SerialExecutor", "make_executor"]

log = logging.getLogger(__name__)


class SerialExecutor:
    """Runs everything in this process (one worker)."""

    engine = "serial"
    workers = 1

    def map_unordered(self, fn: Callable, tasks: Sequence[tuple]) -> Iterator[tuple[int, object]]:
        for i, args in enumerate(tasks):
            yield i, fn(*args)

    def close(self) -> None:
        pass


class ProcessExecutor:
    """Local worker processes; at most ``2 * workers`` tasks in flight."""

    engine = "processes"

    def __init__(self, workers: int):
        self.workers = workers
        self._pool = ProcessPoolExecutor(max_workers=workers)

    def map_unordered(self, fn: Callable, tasks: Sequence[tuple]) -> Iterator[tuple[int, object]]:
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
    """Tasks on a Dask distributed cluster (``pip install 'multiscale[dask]'``)."""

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

    def map_unordered(self, fn: Callable, tasks: Sequence[tuple]) -> Iterator[tuple[int, object]]:
        from distributed import as_completed

        futures = {self._client.submit(fn, *args, pure=False): i for i, args in enumerate(tasks)}
        for future in as_completed(futures):
            yield futures[future], future.result()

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
