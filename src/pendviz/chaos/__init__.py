"""Chaos tools: Lyapunov exponents from the variational equations; Poincaré maps and bifurcation
diagrams are in :mod:`pendviz.solve` (sections, stroboscopic maps) and :mod:`._bifurcation`."""

from ._bifurcation import Bifurcation as Bifurcation
from ._bifurcation import bifurcation as bifurcation
from ._bifurcation import off_strobe as off_strobe
from ._lyapunov import Lyapunov as Lyapunov
from ._lyapunov import lyapunov as lyapunov
