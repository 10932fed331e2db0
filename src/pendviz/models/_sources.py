"""Models from outside pendviz: a Python file defining a :class:`ModelDefinition`
(``PATH.py`` or ``PATH.py:NAME``, ``DEFINITION`` by default), and packages that add models through
the entry-point group ``pendviz.models`` (each entry point names a ``ModelDefinition``, or a module
holding ``DEFINITION``)."""

from __future__ import annotations

import functools
import importlib.util
import sys
from importlib.metadata import entry_points
from pathlib import Path
from types import ModuleType
from typing import Any

from ..errors import InputError
from ..mechanics import ModelDefinition

ENTRY_POINTS = "pendviz.models"
DEFAULT_NAME = "DEFINITION"
_FILES: dict[str, tuple[Path, str]] = {}
"""Model id → (file, name) of the file models loaded in this process (so that a worker process, or
a recording's replay, finds them again by id)."""


def is_file_spec(text: str) -> bool:
    """Whether ``text`` names a model file (``PATH.py`` or ``PATH.py:NAME``)."""
    path = text.rsplit(":", 1)[0] if ":" in text and not text.endswith(".py") else text
    return path.endswith(".py")


def from_file(text: str) -> ModelDefinition:
    """The definition ``NAME`` (default ``DEFINITION``) of the Python file in ``text``; one-line
    :class:`InputError` when the file is missing, fails to import or defines no such model."""
    path_text, name = (text.rsplit(":", 1) + [DEFAULT_NAME])[:2] if not text.endswith(".py") else (text, DEFAULT_NAME)
    path = Path(path_text).expanduser().resolve()
    if not path.is_file():
        raise InputError(f"model file {path_text!r} does not exist; allowed: a model id or PATH.py[:NAME]")
    module = _import(path)
    found = getattr(module, name, None)
    if not isinstance(found, ModelDefinition):
        names = sorted(k for k, v in vars(module).items() if isinstance(v, ModelDefinition))
        raise InputError(
            f"{path_text} defines no ModelDefinition named {name!r}"
            + (f"; it defines: {', '.join(names)} (use {path_text}:NAME)" if names else "")
        )
    _FILES[found.id] = (path, name)
    return found


def loaded_from(model_id: str) -> ModelDefinition | None:
    """The definition of a file model loaded earlier in this process (or its parent), by id."""
    if model_id not in _FILES:
        return None
    path, name = _FILES[model_id]
    return from_file(f"{path}:{name}")


def source_of(model_id: str) -> str | None:
    """``PATH.py:NAME`` of a file model loaded in this process, else None.

    Parameters
    ----------
    model_id : str
        A model's id.

    Returns
    -------
    str or None
        ``PATH.py:NAME``, or None.
    """
    return f"{_FILES[model_id][0]}:{_FILES[model_id][1]}" if model_id in _FILES else None


@functools.cache
def _import(path: Path) -> ModuleType:
    name = f"pendviz_user_model_{abs(hash(str(path)))}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise InputError(f"{path} cannot be imported as Python")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses and pickling look the module up by name
    try:
        spec.loader.exec_module(module)
    except Exception as e:
        sys.modules.pop(name, None)
        detail = str(e).splitlines()[0] if str(e) else ""
        raise InputError(f"{path}: importing it failed: {type(e).__name__}{': ' + detail if detail else ''}") from None
    return module


@functools.lru_cache(maxsize=1)
def plugins() -> dict[str, Any]:
    """Entry points of the group ``pendviz.models``, by model id (not loaded yet)."""
    return {ep.name: ep for ep in entry_points(group=ENTRY_POINTS)}


def from_plugin(model_id: str) -> ModelDefinition | None:
    """The definition a package adds under ``model_id``, or None."""
    ep = plugins().get(model_id)
    if ep is None:
        return None
    try:
        found = ep.load()
    except Exception as e:
        raise InputError(f"model {model_id!r} of package entry point {ep.value!r} fails to load: {e}") from None
    found = getattr(found, DEFAULT_NAME, found)
    if not isinstance(found, ModelDefinition):
        raise InputError(f"entry point {ep.value!r} of model {model_id!r} is no ModelDefinition")
    return found
