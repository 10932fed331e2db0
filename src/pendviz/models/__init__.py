"""The built-in models (one module each) and the registry."""

from ._model import Linearization as Linearization
from ._model import Model as Model
from ._model import check_finite_state as check_finite_state
from ._prederive import cancel_derivations as cancel_derivations
from ._registry import build_model as build_model
from ._registry import definition as definition
from ._registry import load_model as load_model
from ._registry import models as models
from ._registry import prestart_derivation as prestart_derivation
from ._sources import source_of as source_of
