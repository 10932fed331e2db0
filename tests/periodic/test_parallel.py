"""The seeds' branches traced in parallel — local processes or a real Dask cluster of local
processes — are the branches traced one by one, bit for bit."""

from __future__ import annotations

import numpy as np

import pendviz
from pendviz.periodic import periodic
from tests.components import require

VALUES = np.linspace(0.95, 1.12, 50)


def _curve(**kw):  # type: ignore[no-untyped-def]
    model = pendviz.load_model("duffing", mu=0.01, alpha=0.1, F=0.03)
    return periodic(model, "Omega", VALUES, resonances=["Omega ≈ ω[x]"], **kw)


def _same(a, b) -> None:  # type: ignore[no-untyped-def]
    assert len(a.branches) == len(b.branches) and len(a.bifurcations) == len(b.bifurcations)
    for x, y in zip(a.branches, b.branches):
        assert x.kind == y.kind
        np.testing.assert_array_equal(x.values, y.values)
        np.testing.assert_array_equal(np.array([p.state for p in x.points]), np.array([p.state for p in y.points]))
        np.testing.assert_array_equal(
            np.array([p.multipliers for p in x.points]), np.array([p.multipliers for p in y.points])
        )
    assert [b.value for b in a.bifurcations] == [b.value for b in b.bifurcations]


def test_two_local_workers_equal_one() -> None:
    _same(_curve(workers=1), _curve(workers=2))


def test_dask_local_cluster_equals_one_worker() -> None:
    try:
        from distributed import LocalCluster
    except ImportError:
        require("dask.distributed", None)
    serial = _curve(workers=1)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        remote = _curve(scheduler=cluster.scheduler_address)
    _same(serial, remote)


def test_a_model_not_built_in_needs_one_worker() -> None:
    """Workers rebuild the model by id: a declared model is refused with workers > 1."""
    import pytest

    from pendviz.mechanics import ModelDefinition
    from pendviz.models import definition

    duffing = definition("duffing")
    mine = pendviz.build_model(
        ModelDefinition("my-duffing", duffing.declare, initial_state=duffing.initial_state), mu=0.01, F=0.03
    )
    with pytest.raises(pendviz.InputError, match="not built in"):
        periodic(mine, "Omega", VALUES, seeds="simulation", workers=2)
