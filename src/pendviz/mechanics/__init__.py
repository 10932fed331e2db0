"""The planar modelling layer: declare a system from kinematics and energies, derive Lagrange's
equations with ``sympy.physics.mechanics`` and generate cached numeric code.

Importing this package does not import sympy; :class:`PlanarSystem` is imported on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import lazy_names as _lazy_names
from ._build import Compiled as Compiled
from ._build import ModelDefinition as ModelDefinition
from ._build import PaperOrdering as PaperOrdering
from ._build import Summary as Summary
from ._build import build as build
from ._build import cache_dir as cache_dir
from ._build import cache_writable as cache_writable
from ._build import is_cached as is_cached
from ._build import summary as summary
from ._info import BodyInfo as BodyInfo
from ._info import CoordinateInfo as CoordinateInfo
from ._info import ExcitationInfo as ExcitationInfo
from ._info import ParameterInfo as ParameterInfo
from ._info import SpringInfo as SpringInfo
from ._paths import Circle as Circle
from ._paths import CustomPath as CustomPath
from ._paths import Ellipse as Ellipse
from ._paths import Fixed as Fixed
from ._paths import HarmonicLine as HarmonicLine
from ._paths import Lissajous as Lissajous
from ._vector_math import TRIG_WIDTH as TRIG_WIDTH
from ._vector_math import vcos4 as vcos4
from ._vector_math import vsin4 as vsin4

if TYPE_CHECKING:  # for type checkers; at run time imported on first use by __getattr__
    from ._derive import derive as derive
    from ._system import PlanarSystem as PlanarSystem

__getattr__, __dir__ = _lazy_names(__name__, {"PlanarSystem": "_system", "derive": "_derive"}, globals())
