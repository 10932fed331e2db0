"""pendviz: equations of motion, asymptotics, recordings and a 3D viewer for pendulum-like machines.

>>> import pendviz
>>> model = pendviz.load_model("trbp", f3=0.05)
>>> run = pendviz.simulate(model, t_end=100.0, dt=0.1)

Every name below is imported on first use (PEP 562): ``import pendviz`` costs a millisecond, so
the command line can start its helpers before numpy, the models and the integrators load.
"""

import sys as _sys
import types as _types

from .version import __version__ as __version__

TYPE_CHECKING = False  # not typing's: importing typing (re, enum) would lengthen the start before Ctrl-C is caught

if TYPE_CHECKING:  # for type checkers; at run time imported on first use by __getattr__
    from . import replay as replay
    from .asymptotics import asymptotic as asymptotic
    from .chaos import lyapunov as lyapunov
    from .errors import InputError as InputError
    from .mechanics import ModelDefinition as ModelDefinition
    from .models import Linearization as Linearization
    from .models import Model as Model
    from .models import build_model as build_model
    from .models import load_model as load_model
    from .models import models as models
    from .record import stream as stream
    from .solve import METHODS as METHODS
    from .solve import Trajectory as Trajectory
    from .solve import integrate as integrate
    from .solve import simulate as simulate
    from .solve import simulate_batch as simulate_batch
    from .steady import frequency_response as frequency_response
    from .steady import numerical_sweeps as numerical_sweeps

_LAZY = {
    "InputError": ("errors", "InputError"),
    "ModelDefinition": ("mechanics", "ModelDefinition"),
    "Linearization": ("models", "Linearization"),
    "Model": ("models", "Model"),
    "build_model": ("models", "build_model"),
    "load_model": ("models", "load_model"),
    "models": ("models", "models"),
    "METHODS": ("solve", "METHODS"),
    "Trajectory": ("solve", "Trajectory"),
    "integrate": ("solve", "integrate"),
    "simulate": ("solve", "simulate"),
    "simulate_batch": ("solve", "simulate_batch"),
    "replay": ("replay", None),
    "asymptotic": ("asymptotics", "asymptotic"),
    "frequency_response": ("steady", "frequency_response"),
    "numerical_sweeps": ("steady", "numerical_sweeps"),
    "lyapunov": ("chaos", "lyapunov"),
    "stream": ("record", "stream"),
}


def __getattr__(name: str):  # type: ignore[no-untyped-def]
    """The public names, each imported on first use (the analyses pull in scipy and sympy)."""
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        found = importlib.import_module(f"{__name__}.{module}")
        value = found if attr is None else getattr(found, attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})


class _Package(_types.ModuleType):
    """The package's module: ``pendviz.models`` stays the listing function when the import system
    binds the submodule of that name on its first import (reach the submodule by
    ``from pendviz.models import …``, as before)."""

    def __setattr__(self, name: str, value: object) -> None:
        if name == "models" and isinstance(value, _types.ModuleType):
            return
        super().__setattr__(name, value)


_sys.modules[__name__].__class__ = _Package


__all__ = [
    "InputError",
    "Linearization",
    "asymptotic",
    "frequency_response",
    "lyapunov",
    "numerical_sweeps",
    "METHODS",
    "Model",
    "ModelDefinition",
    "Trajectory",
    "__version__",
    "build_model",
    "integrate",
    "load_model",
    "models",
    "replay",
    "simulate",
    "simulate_batch",
    "stream",
]

if "IPython" in _sys.modules:  # in a notebook or IPython: curves and runs show as figures
    from . import notebook as _notebook

    _notebook.register()
