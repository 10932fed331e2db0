"""Exact periodic responses of the full equations: shooting with the compiled variational
equations, pseudo-arclength continuation in any parameter, Floquet multipliers, bifurcations
(fold, period doubling with the doubled branch, Neimark–Sacker, branch points)."""

from ._api import periodic as periodic
from ._backbones import Backbone as Backbone
from ._backbones import Backbones as Backbones
from ._backbones import backbones as backbones
from ._branch import OrbitPoint as OrbitPoint
from ._curve import PeriodicBranch as PeriodicBranch
from ._curve import PeriodicCurve as PeriodicCurve
from ._detect import Bifurcation as Bifurcation
from ._fold_curves import exact_curves as exact_curves
from ._orbit import OrbitOverlay as OrbitOverlay
from ._orbit import orbit_from_json as orbit_from_json
from ._period import base_frequency as base_frequency
from ._period import forcing_period as forcing_period
from ._report import Comparison as Comparison
from ._report import compare as compare
