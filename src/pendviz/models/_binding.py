"""Checking parameter values given for a model definition against the parameters' ranges."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..errors import unknown
from ..mechanics import Compiled, ModelDefinition


def checked_values(defn: ModelDefinition, compiled: Compiled, values: Mapping[str, Any]) -> dict[str, float]:
    """Every parameter's value from ``values`` (names or the definition's aliases), each checked
    against its range, aliases resolved by the definition; raises :class:`InputError` naming the
    first unknown name or bad value."""
    info = {p.name: p for p in compiled.parameters}
    allowed = set(info) | set(defn.aliases)
    for name in values:
        if name not in allowed:
            raise unknown(f"parameter of {defn.id}", name, allowed)
    checked: dict[str, Any] = {}
    for name, value in values.items():
        checked[name] = info[name].check(value) if name in info else value
    given = {k: v for k, v in checked.items() if k in defn.aliases}
    plain = {k: v for k, v in checked.items() if k in info}
    if defn.resolve is not None:
        plain = defn.resolve(given, plain)
        for name, value in plain.items():
            info[name].check(value)
    return plain
