"""PNG figures of results (matplotlib, the ``plots`` extra): time histories, asymptotic against
numerical, modulation amplitudes and phases, phase planes, 3D (t, q, q') curves, Poincaré maps,
response curves and basins of attraction. A figure only draws arrays it is given."""

from ._backbone import backbone_png as backbone_png
from ._basins import basins_png as basins_png
from ._bifurcation_set import bifurcation_set_png as bifurcation_set_png
from ._figures import bifurcation as bifurcation
from ._figures import compare as compare
from ._figures import curves_3d as curves_3d
from ._figures import modulation as modulation
from ._figures import phase_planes as phase_planes
from ._figures import poincare as poincare
from ._figures import time_histories as time_histories
from ._periodic import periodic_png as periodic_png
from ._response import response_png as response_png
