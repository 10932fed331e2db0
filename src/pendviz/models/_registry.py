"""The model registry: ids → definitions, and binding parameter values to derived code."""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ..errors import InputError, unknown
from ..mechanics import Compiled, ModelDefinition, build, cache_writable, is_cached
from ..startup import await_derivation, spawn_derivation
from ._sources import from_file, from_plugin, is_file_spec, loaded_from, plugins

if TYPE_CHECKING:
    from ._model import Model

_MODULES = {
    "trbp": "trbp",
    "triple-pendulum": "triple_pendulum",
    "series-springs": "series_springs",
    "spring-pendulum": "spring_pendulum",
    "rotating-spring-pendulum": "rotating_spring_pendulum",
    "duffing": "duffing",
    "elastic-pendulum": "elastic_pendulum",
}
_COMPILED: dict[tuple[str, int], Compiled] = {}


def model_ids() -> list[str]:
    """The ids of the built-in models, then those installed packages add (entry-point group
    ``pendviz.models``).

    Returns
    -------
    list of str
        Ids that :func:`load_model` accepts, built-in ones first.
    """
    return list(_MODULES) + sorted(k for k in plugins() if k not in _MODULES)


def models() -> list[str]:
    """Deprecated name of :func:`model_ids` (``pendviz.models`` is the package of the models)."""
    import warnings

    warnings.warn("pendviz.models() is deprecated: use pendviz.model_ids()", DeprecationWarning, stacklevel=2)
    return model_ids()


def definition(model_id: str) -> ModelDefinition:
    """The :class:`ModelDefinition` of a model: a built-in or package id, ``PATH.py`` or
    ``PATH.py:NAME`` (a file defining it, ``DEFINITION`` by default), or the id of a file model
    loaded before in this process.

    Parameters
    ----------
    model_id : str
        An id, ``PATH.py`` or ``PATH.py:NAME``.

    Returns
    -------
    ModelDefinition
        Its declaration and hooks; :class:`InputError` for an unknown one.
    """
    if not isinstance(model_id, str):
        raise unknown("model", str(model_id), model_ids())
    if model_id in _MODULES:
        return importlib.import_module(f"{__package__}.{_MODULES[model_id]}").DEFINITION
    if is_file_spec(model_id):
        return from_file(model_id)
    found = loaded_from(model_id) or from_plugin(model_id)
    if found is None:
        raise unknown("model", model_id, model_ids())
    return found


def prestart_derivation(model_id: str) -> bool:
    """Start deriving ``model_id`` in another process when it is a built-in or package id whose
    cache entry is missing from a writable cache (the command line does this before its imports;
    :func:`compiled` then waits for that entry); whether it started.

    Parameters
    ----------
    model_id : str
        What the command line names.

    Returns
    -------
    bool
        Whether a derivation started.
    """
    if is_file_spec(model_id):  # a file model runs the user's code: once, in the command
        return False
    try:
        defn = definition(model_id)
    except InputError:  # the command says what is wrong with it
        return False
    return not is_cached(defn) and cache_writable() and spawn_derivation(model_id)  # unwritable: it would derive twice


def compiled(defn: ModelDefinition) -> Compiled:
    """The derived code of a definition (memoized in the process, cached on disk)."""
    key = (defn.id, id(defn.declare))
    if key not in _COMPILED:
        if defn.truncate is None:
            await_derivation(defn.id)  # a process started by the command line derives it: its cache entry
        _COMPILED[key] = build(defn)
    return _COMPILED[key]


def load_model(model_id: str, *, truncate: int | None = None, **overrides: Any) -> Model:
    """Load a model with parameter overrides, e.g. ``load_model("trbp", f3=0.05)``; ``model_id``
    may also be ``"PATH.py"`` or ``"PATH.py:NAME"`` (your own :class:`ModelDefinition`, see
    :func:`definition`).

    ``truncate=3`` gives the equations Taylor-expanded to cubic order about the equilibrium (the
    system the papers integrate as their "numerical solution"; see
    :mod:`pendviz.mechanics._truncate`).

    Parameters
    ----------
    model_id : str
        A registered id (``pendviz models`` lists them), ``"PATH.py"`` or ``"PATH.py:NAME"``.
    truncate : int, optional
        The Taylor order of the equations about the equilibrium (3: cubic), or None (exact).
    **overrides : float
        Parameter values in the model's units (``pendviz show MODEL`` lists them with their ranges).

    Returns
    -------
    Model
        Its equations derived (from the derivation cache after the first time) and bound to the
        parameter values.

    Raises
    ------
    InputError
        An unknown id or parameter, or a value that is not a finite number in the parameter's
        allowed range.

    Examples
    --------
    >>> import pendviz
    >>> model = pendviz.load_model("duffing", alpha=0.1, mu=0.01, F=0.02)
    >>> model.coordinates, model.state_names, model.time_unit
    (('x',), ('x', 'x_dot'), 'dimensionless')
    >>> model.natural_frequencies()  # rad per model time unit
    array([1.])
    """
    defn = definition(model_id)
    if truncate is not None:
        defn = truncated(defn, truncate)
    return build_model(defn, **overrides)


_TRUNCATED: dict[tuple[str, int, int], ModelDefinition] = {}


def truncated(defn: ModelDefinition, order: int) -> ModelDefinition:
    """The polynomial truncation of order ``order`` (2 to 5) of a definition."""
    if isinstance(order, bool) or not isinstance(order, int) or not 2 <= order <= 5:
        raise InputError(f"truncate={order!r} is not allowed; allowed: an integer order in [2, 5]")
    key = (defn.id, id(defn.declare), order)
    if key in _TRUNCATED:
        return _TRUNCATED[key]
    base = defn

    def declare(s: Any) -> None:
        base.declare(s)
        s.title = f"{s.title} (truncated to order {order})"
        s.description = (
            f"{s.description} Equations Taylor-expanded to order {order} in the deviations from "
            "the equilibrium and the rates (excitations exact in amplitude); energy of the full system."
        )
        for c in list(s.coordinates):
            s.derived(f"q0_{c.name}")

    declare.__wrapped__ = base.declare  # type: ignore[attr-defined]  (hashed into the cache key)

    def derived(p: Any) -> dict[str, float]:
        values = dict(base.derived(p)) if base.derived else {}
        full = _bound(base, dict(p))
        values.update({f"q0_{c}": float(x) for c, x in zip(full.coordinates, full.equilibrium())})
        return values

    import dataclasses

    out = dataclasses.replace(defn, declare=declare, derived=derived, truncate=order)
    _TRUNCATED[key] = out
    return out


def build_model(defn: ModelDefinition, **overrides: Any) -> Model:
    """A :class:`Model` from any definition (built-in or your own), with parameter overrides.

    Parameters
    ----------
    defn : ModelDefinition
        The declaration (``ModelDefinition(id, declare, ...)``).
    **overrides : float
        Parameter values in the model's units.

    Returns
    -------
    Model

    Raises
    ------
    InputError
        An unknown parameter, a value out of its range, contradicting aliases, or a coordinate
        the declaration gives no inertia.
    """
    from ._binding import check_overrides
    from ._inertia import check_inertia
    from ._model import Model  # not at import: a derivation elsewhere reads definitions without numpy

    c = compiled(defn)
    defaults = {p.name: p.default for p in c.parameters}
    check_overrides(defn, defaults, overrides)
    model = Model.bind(defn, c, {**defaults, **overrides})
    check_inertia(model)
    return model


def _bound(defn: ModelDefinition, values: dict[str, Any]) -> Model:
    """The model of ``defn`` at ``values`` (checked against the ranges), without the declaration
    checks :func:`build_model` makes once for a user (a truncation's derived values bind the full
    model at every parameter change)."""
    from ._model import Model

    c = compiled(defn)
    return Model.bind(defn, c, {**{p.name: p.default for p in c.parameters}, **values})
