"""A package's public names imported on first use (PEP 562), so that importing the package costs
nothing until one is used: the command line starts its helper processes before the libraries
load."""

from __future__ import annotations

import importlib

TYPE_CHECKING = False  # not typing's: this module is imported before anything else is
if TYPE_CHECKING:
    from collections.abc import Callable, Mapping
    from typing import Any


def lazy_names(
    package: str, table: Mapping[str, str | None], namespace: dict[str, Any]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package``: each name of ``table`` imported on first use,
    then kept in the package's ``namespace``.

    Parameters
    ----------
    package
        The package's ``__name__``.
    table
        Public name → the submodule (relative to ``package``) that defines it, or ``None`` where
        the name is itself a submodule.
    namespace
        The package's ``globals()``.

    Returns
    -------
    tuple of (callable, callable)
        The package's ``__getattr__`` and ``__dir__``.
    """

    def getattr_(name: str) -> Any:
        if name in table:
            module = table[name]
            value = (
                importlib.import_module(f"{package}.{name}")
                if module is None
                else getattr(importlib.import_module(f"{package}.{module}"), name)
            )
            namespace[name] = value
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def dir_() -> list[str]:
        return sorted({*namespace, *table})

    return getattr_, dir_
