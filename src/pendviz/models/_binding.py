"""Checking parameter values given for a model definition against the parameters' ranges."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, Self

from ..errors import InputError, unknown
from ..mechanics import Compiled, ModelDefinition, ParameterInfo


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


def check_overrides(defn: ModelDefinition, defaults: Mapping[str, float], overrides: Mapping[str, Any]) -> None:
    """:class:`InputError` where an alias given (e.g. trbp's ``P1``) sets a parameter that is also
    given (``sigma1``: P1 = 1 + σ₁) to another value: which one the user meant cannot be told."""
    aliases = {k: v for k, v in overrides.items() if k in defn.aliases}
    plain = {k: v for k, v in overrides.items() if k not in defn.aliases}
    if not aliases or not plain or defn.resolve is None:
        return
    for alias, value in aliases.items():
        try:
            resolved = defn.resolve({alias: float(value)}, {**defaults, **{k: float(v) for k, v in plain.items()}})
        except (TypeError, ValueError):
            return  # a bad value: the range check names it
        for name, given in plain.items():
            if name in resolved and abs(resolved[name] - float(given)) > 1e-9 * max(1.0, abs(float(given))):
                raise InputError(
                    f"parameters {alias}={value} and {name}={given} of {defn.id} contradict each other "
                    f"({alias} sets {name} to {resolved[name]:.6g}); allowed: one of the two"
                )


def derived_values(
    definition: ModelDefinition, compiled: Compiled, parameters: dict[str, float]
) -> tuple[dict[str, float], tuple[float, ...]]:
    """The derived values of ``parameters`` and every value in the kernels' order (the
    parameters, then the derived values in the order of ``metadata["derived"]``)."""
    names = compiled.meta["derived"]
    if not names and not definition.derived:
        return {}, tuple(parameters.values())  # in the parameters' order: the dict was made in it
    derived = dict(definition.derived(parameters)) if definition.derived else {}
    missing = [n for n in names if n not in derived]
    if missing:
        raise RuntimeError(f"model {compiled.meta['id']}: derived values missing: {missing}")
    return derived, tuple(parameters[p.name] for p in compiled.parameters) + tuple(derived[n] for n in names)


class RebindingMixin:
    """One parameter changed fast, for :class:`pendviz.Model` (a continuation binds two values per
    Newton step)."""

    parameter_info: dict[str, ParameterInfo]
    parameters: dict[str, float]
    derived: dict[str, float]
    _p: tuple[float, ...]
    _definition: ModelDefinition
    _compiled: Compiled

    with_parameters: Callable[..., Self]
    """The general path, defined by the model class."""

    def check_parameter(self, name: str, value: float) -> None:
        """Raise :class:`~pendviz.errors.InputError` where ``with_parameter(name, value)`` would,
        without building the model (a few µs: a continuation checks every value it visits)."""
        if name not in self.parameter_info or self._compiled.meta.get("junction"):
            self.with_parameters(**{name: value})
        else:
            self._checked(name, value)

    def _checked(self, name: str, value: float) -> dict[str, float]:
        """The parameter values with ``name`` = ``value``, checked (and resolved, where the
        definition derives some from others)."""
        info = self.parameter_info
        values = {**self.parameters, name: info[name].check(value)}
        if self._definition.resolve is not None:  # no alias given: only what it derives may change
            resolved = self._definition.resolve({}, values)
            for k, v in resolved.items():
                if v != values.get(k):
                    info[k].check(v)
            values = resolved
        return values

    def with_parameter(self, name: str, value: float) -> Self:
        """``with_parameters(**{name: value})`` for one parameter, in a few µs instead of ≈ 25:
        checked the same, sharing with this model everything that does not depend on the values.
        Definitions with a junction (whose form depends on a value) take the general path."""
        if name not in self.parameter_info or self._compiled.meta.get("junction"):
            return self.with_parameters(**{name: value})
        values = self._checked(name, value)
        info = self.parameter_info
        new = object.__new__(type(self))
        new.__dict__.update(self.__dict__)
        new.parameters = {k: float(values[k]) for k in info}
        new.derived, new._p = derived_values(self._definition, self._compiled, new.parameters)
        return new
