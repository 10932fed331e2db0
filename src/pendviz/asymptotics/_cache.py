"""The on-disk cache of multiple-scales solutions, keyed by the engine's source, the model's
derived equations, its parameter values and the options."""

from __future__ import annotations

import hashlib
import json
import pickle
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..files import write_bytes_atomic
from ..mechanics import cache_dir
from ..models import Model
from ._msm import Scales


def derivation_key(model: Model, order: int, weights: Mapping[str, int], vectors: Sequence[np.ndarray]) -> str:
    h = hashlib.sha256()
    here = Path(__file__).parent
    for f in sorted(here.glob("*.py")):
        h.update(f.read_bytes())
    h.update(json.dumps(model.metadata["srepr"], sort_keys=True).encode())
    h.update(
        json.dumps(
            {"p": model.parameters, "order": order, "w": dict(weights), "rel": [v.tolist() for v in vectors]},
            sort_keys=True,
        ).encode()
    )
    return h.hexdigest()[:24]


def _cache_path(key: str) -> Any:
    return cache_dir() / "asymptotic" / f"{key}.pkl"


def load_cached(key: str) -> Scales | None:
    path = _cache_path(key)
    try:
        with open(path, "rb") as f:
            obj = pickle.load(f)
        return obj if isinstance(obj, Scales) else None
    except (OSError, pickle.PickleError, EOFError, AttributeError):
        return None


def store_cached(key: str, scales: Scales) -> None:
    path = _cache_path(key)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_bytes_atomic(path, pickle.dumps(scales))
    except (OSError, InputError):
        pass  # an unwritable cache only costs speed


def junction_direction(model: Model) -> np.ndarray | None:
    return model.junction_direction if getattr(model, "massless_junction", False) else None


def load_form(key: str, name: str) -> tuple[bool, Any]:
    """(found, form) of the slow-flow form ``name`` cached beside the analysis ``key``."""
    try:
        with open(_cache_path(key).with_suffix(f".{name}.pkl"), "rb") as f:
            return True, pickle.load(f)
    except Exception:  # unreadable, truncated or from another sympy: derived again
        return False, None


def store_form(key: str, name: str, form: Any) -> None:
    path = _cache_path(key).with_suffix(f".{name}.pkl")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_bytes_atomic(path, pickle.dumps(form))
    except (OSError, InputError, pickle.PicklingError, TypeError, AttributeError):
        pass  # an unwritable cache (or an unpicklable form) only costs speed
