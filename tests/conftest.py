"""Shared fixtures: models are loaded once per session (derivations are cached on disk)."""

from __future__ import annotations

import numpy as np
import pytest

import pendviz


@pytest.fixture(scope="session")
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


@pytest.fixture(scope="session", params=pendviz.models())
def model_id(request: pytest.FixtureRequest) -> str:
    return request.param
