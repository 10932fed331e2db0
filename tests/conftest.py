"""Shared fixtures: models are loaded once per session (derivations are cached on disk)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz.record import record

# A cold run compiles first instead of starting on scipy (pendviz.solve._warmup), so that two runs
# of one test agree to rounding whichever ran first; tests/solve/test_warmup.py tests the handover.
os.environ["PENDVIZ_NO_BACKGROUND"] = "handover"

# The steady-state search's compiled kernels, built (or waited for) before any test runs, as every
# run after a machine's first uses them; tests/steady/test_native.py checks them against numpy.
from pendviz.steady import _native  # noqa: E402

_native.ensure()


@pytest.fixture
def rng() -> np.random.Generator:
    """A generator of its own for each test: its draws do not depend on which tests ran before it
    (under -n 2 the order differs from run to run)."""
    return np.random.default_rng(20261213)


@pytest.fixture(scope="session", params=pendviz.model_ids())
def model_id(request: pytest.FixtureRequest) -> str:
    return request.param


SHORT = {  # model time of the recordings shared by the record and replay tests
    "trbp": 20.0,
    "triple-pendulum": 3.0,
    "series-springs": 1.0,
    "spring-pendulum": 20.0,
    "rotating-spring-pendulum": 3.0,
    "duffing": 10.0,
    "elastic-pendulum": 5.0,
}


@pytest.fixture(scope="session")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("recordings")
    stems = {}
    for model_id, t_end in SHORT.items():
        stem = folder / model_id
        result = record(pendviz.load_model(model_id), t_end=t_end, out=stem, fps=30.0)
        assert result.status == 0, result.message
        stems[model_id] = stem
    return stems
