"""Steady states and their stability: frequency-response curves of the slow flow (every branch,
eigenvalue and Routh–Hurwitz stability, folds, Hopf and branch points)."""

from ._bifurcation_set import BifurcationSet as BifurcationSet
from ._bifurcation_set import SetCurve as SetCurve
from ._bifurcation_set import bifurcation_set as bifurcation_set
from ._curve import Branch as Branch
from ._curve import Point as Point
from ._curve import ResponseCurve as ResponseCurve
from ._fixed import FixedPoint as FixedPoint
from ._fixed import fixed_points as fixed_points
from ._homotopy import MAX_PATHS as MAX_PATHS
from ._response import SlowFlowSystem as SlowFlowSystem
from ._response import analysed_in_range as analysed_in_range
from ._response import backbone as backbone
from ._response import frequency_response as frequency_response
from ._stability import Stability as Stability
from ._stability import hurwitz_determinants as hurwitz_determinants
from ._stability import stability as stability
from ._sweep import Sweep as Sweep
from ._sweep import measured_frequency as measured_frequency
from ._sweep import numerical_sweeps as numerical_sweeps
from ._sweep import sweep_task as sweep_task
