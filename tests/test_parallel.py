"""The executors' workers share the cores' BLAS threads (multiscale.parallel)."""

from __future__ import annotations

import os

import numpy as np
import pytest
from threadpoolctl import threadpool_info

from multiscale.parallel import ProcessExecutor, limit_blas_threads


def _blas_threads(_: int) -> list[int]:
    """The threads of every BLAS library loaded in this process, after a product of
    two matrices (numpy's BLAS) and an eigendecomposition (scipy's)."""
    import scipy.linalg

    a = np.random.default_rng(0).normal(size=(200, 200))
    scipy.linalg.eigh(a + a.T)
    return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]


def test_process_workers_run_their_share_of_blas_threads():
    pool = ProcessExecutor(2)
    try:
        got = dict(pool.map_unordered(_blas_threads, [(i,) for i in range(4)]))
    finally:
        pool.close()
    share = max(1, (os.cpu_count() or 1) // 2)
    assert pool.blas_threads == share
    for threads in got.values():
        assert threads and all(n == share for n in threads), got


def test_limit_blas_threads_limits_the_loaded_libraries_and_the_environment(monkeypatch):
    for name in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS"):
        monkeypatch.delenv(name, raising=False)
    before = {lib["filepath"]: lib["num_threads"] for lib in threadpool_info()
              if lib["user_api"] == "blas"}
    try:
        limit_blas_threads(1)
        assert _blas_threads(0) and all(n == 1 for n in _blas_threads(0))
        assert os.environ["OPENBLAS_NUM_THREADS"] == "1"
    finally:
        from threadpoolctl import ThreadpoolController

        controller = ThreadpoolController()
        for lib in controller.lib_controllers:
            if lib.filepath in before:
                lib.set_num_threads(before[lib.filepath])


def test_dask_tasks_run_one_blas_thread():
    distributed = pytest.importorskip("distributed")
    from multiscale.parallel import DaskExecutor

    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=True,
                                  dashboard_address=None) as cluster:
        ex = DaskExecutor(cluster.scheduler_address)
        try:
            got = dict(ex.map_unordered(_blas_threads, [(i,) for i in range(2)]))
        finally:
            ex.close()
    for threads in got.values():
        assert threads and all(n == 1 for n in threads), got
