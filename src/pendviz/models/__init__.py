"""The built-in models (one module each) and the registry. Each name is imported on first use
(PEP 562): a model's derivation in a process of its own (:mod:`pendviz.startup`) reads its definition
without importing numpy and the :class:`Model` class."""

import sys
import types
import warnings
from typing import TYPE_CHECKING

from ..lazy import lazy_names

if TYPE_CHECKING:  # for type checkers; at run time imported on first use by __getattr__
    from ._inertia import lost_inertia as lost_inertia
    from ._model import Linearization as Linearization
    from ._model import Model as Model
    from ._model import check_finite_state as check_finite_state
    from ._registry import build_model as build_model
    from ._registry import definition as definition
    from ._registry import load_model as load_model
    from ._registry import model_ids as model_ids
    from ._registry import models as models
    from ._registry import prestart_derivation as prestart_derivation
    from ._sources import source_of as source_of

_LAZY = {
    "lost_inertia": "_inertia",
    "Linearization": "_model",
    "Model": "_model",
    "check_finite_state": "_model",
    "build_model": "_registry",
    "definition": "_registry",
    "load_model": "_registry",
    "model_ids": "_registry",
    "models": "_registry",
    "prestart_derivation": "_registry",
    "source_of": "_sources",
}


__getattr__, __dir__ = lazy_names(__name__, _LAZY, globals())


class _Package(types.ModuleType):
    """This package; calling it, ``pendviz.models()``, is the deprecated name of
    :func:`pendviz.model_ids` (it was a function before it was this package's name)."""

    def __call__(self) -> list[str]:
        warnings.warn("pendviz.models() is deprecated: use pendviz.model_ids()", DeprecationWarning, stacklevel=2)
        from ._registry import model_ids

        return model_ids()


sys.modules[__name__].__class__ = _Package

__all__ = [
    "Linearization",
    "Model",
    "build_model",
    "check_finite_state",
    "definition",
    "load_model",
    "lost_inertia",
    "model_ids",
    "models",
    "prestart_derivation",
    "source_of",
]
