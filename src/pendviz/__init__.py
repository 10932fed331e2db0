"""pendviz: equations of motion, asymptotics, recordings and a 3D viewer for pendulum-like machines.

>>> import pendviz
>>> model = pendviz.load_model("trbp", f3=0.05)
>>> run = pendviz.simulate(model, t_end=100.0, dt=0.1)

Every name below is imported on first use (PEP 562): ``import pendviz`` costs a millisecond, so
the command line can start its helpers before numpy, the models and the integrators load.
"""

import sys as _sys

from .lazy import lazy_names as _lazy_names
from .version import __version__ as __version__

TYPE_CHECKING = False  # not typing's: importing typing (re, enum) would lengthen the start before Ctrl-C is caught

if TYPE_CHECKING:  # for type checkers; at run time imported on first use by __getattr__
    from . import models as models
    from . import replay as replay
    from .asymptotics import asymptotic as asymptotic
    from .chaos import basins as basins
    from .chaos import lyapunov as lyapunov
    from .errors import InputError as InputError
    from .mechanics import ModelDefinition as ModelDefinition
    from .models import Linearization as Linearization
    from .models import Model as Model
    from .models import build_model as build_model
    from .models import load_model as load_model
    from .models import model_ids as model_ids
    from .record import stream as stream
    from .solve import METHODS as METHODS
    from .solve import Trajectory as Trajectory
    from .solve import integrate as integrate
    from .solve import simulate as simulate
    from .solve import simulate_batch as simulate_batch
    from .steady import frequency_response as frequency_response
    from .steady import numerical_sweeps as numerical_sweeps

_LAZY: dict[str, str | None] = {
    "InputError": "errors",
    "ModelDefinition": "mechanics",
    "Linearization": "models",
    "Model": "models",
    "build_model": "models",
    "load_model": "models",
    "model_ids": "models",
    "models": None,
    "METHODS": "solve",
    "Trajectory": "solve",
    "integrate": "solve",
    "simulate": "solve",
    "simulate_batch": "solve",
    "replay": None,
    "asymptotic": "asymptotics",
    "frequency_response": "steady",
    "numerical_sweeps": "steady",
    "lyapunov": "chaos",
    "basins": "chaos",
    "stream": "record",
}
"""Public name → the subpackage that defines it (None: the name is the subpackage)."""

__getattr__, __dir__ = _lazy_names(__name__, _LAZY, globals())

__all__ = [
    "InputError",
    "Linearization",
    "asymptotic",
    "basins",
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
    "model_ids",
    "models",
    "replay",
    "simulate",
    "simulate_batch",
    "stream",
]

if "IPython" in _sys.modules:  # in a notebook or IPython: curves and runs show as figures
    from . import notebook as _notebook

    _notebook.register()
