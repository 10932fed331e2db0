"""Sweeps are independent tasks: the same numbers, bit for bit, in this process, on a local pool
and on a real Dask cluster (two worker processes started here); a failing task is reported."""

from __future__ import annotations

import numpy as np
import pytest

import pendviz
from pendviz import InputError
from pendviz.solve import run_tasks
from pendviz.steady import numerical_sweeps
from tests.components import require

VALUES = np.linspace(0.97, 1.05, 9)


def _model():
    return pendviz.load_model("duffing", alpha=0.1, mu=0.01, F=0.02)


def _same(a, b) -> None:
    for x, y in zip(a, b):
        assert np.array_equal(x.values, y.values)
        for c in x.harmonic:
            assert np.array_equal(x.harmonic[c], y.harmonic[c]) and np.array_equal(x.peak[c], y.peak[c])


def test_local_pool_equals_serial_bit_for_bit():
    serial = numerical_sweeps(_model(), "Omega", VALUES, workers=1, transient=30, measure=5)
    pooled = numerical_sweeps(_model(), "Omega", VALUES, workers=2, transient=30, measure=5)
    _same(serial, pooled)


def _fails_on_three(x: int) -> int:
    if x == 3:
        raise ValueError("three")
    return x * x


def test_a_failing_task_is_returned_with_the_others():
    out = run_tasks(_fails_on_three, [(i,) for i in range(5)], workers=2)
    assert out[:3] == [0, 1, 4] and isinstance(out[3], ValueError) and out[4] == 16


def test_dask_local_cluster_equals_the_local_pool():
    try:
        from distributed import LocalCluster
    except ImportError:
        require("dask.distributed", None)
    local = numerical_sweeps(_model(), "Omega", VALUES, workers=2, transient=30, measure=5)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        remote = numerical_sweeps(
            _model(), "Omega", VALUES, scheduler=cluster.scheduler_address, transient=30, measure=5
        )
    _same(local, remote)


def test_unreachable_scheduler_is_one_clear_error():
    try:
        import distributed  # noqa: F401
    except ImportError:
        require("dask.distributed", None)
    with pytest.raises(InputError, match="scheduler 'tcp://127.0.0.1:1' is unreachable"):
        numerical_sweeps(_model(), "Omega", VALUES, scheduler="tcp://127.0.0.1:1")
