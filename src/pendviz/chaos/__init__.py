"""Dynamics of the full equations beyond one orbit: Lyapunov exponents from the variational
equations, bifurcation diagrams (:mod:`._bifurcation`; Poincaré maps and stroboscopic maps are in
:mod:`pendviz.solve`), and basins of attraction over a grid of initial states (:mod:`._basins`)."""

from ._basins import MAX_CELLS as MAX_CELLS
from ._basins import MAX_PERIODS as MAX_PERIODS
from ._basins import Attractor as Attractor
from ._basins import Basins as Basins
from ._basins import basins as basins
from ._basins import parse_axis as parse_axis
from ._bifurcation import Bifurcation as Bifurcation
from ._bifurcation import bifurcation as bifurcation
from ._bifurcation import off_strobe as off_strobe
from ._lyapunov import Lyapunov as Lyapunov
from ._lyapunov import lyapunov as lyapunov
