"""Pseudo-arclength continuation, one core for every branch pendviz traces: the loop
(:func:`trace`: predictor, corrector, tangent, step control, budgets) behind a small problem
protocol (:class:`Problem`), the correctors of problems given as callables, the tangent without an
SVD (:func:`null_direction`), and the test functions and their location between two points
(:func:`sign_changes`, :func:`crossing`, :func:`fold_between`). The slow flow's steady states
(:mod:`pendviz.steady`) and the periodic orbits' shooting residual (:mod:`pendviz.periodic`) are
its problems."""

from ._core import ENDS as ENDS
from ._core import Corrected as Corrected
from ._core import Problem as Problem
from ._core import Steps as Steps
from ._core import Traced as Traced
from ._core import both_ways as both_ways
from ._core import trace as trace
from ._correctors import augmented as augmented
from ._correctors import bordered_newton as bordered_newton
from ._correctors import newton as newton
from ._correctors import on_plane as on_plane
from ._correctors import pseudo_arclength as pseudo_arclength
from ._correctors import second_direction as second_direction
from ._correctors import tangent as tangent
from ._events import crossing as crossing
from ._events import sign_changes as sign_changes
from ._hermite import fold_between as fold_between
from ._hermite import hermite_turn as hermite_turn
from ._hermite import hermite_value as hermite_value
from ._linalg import NullKernel as NullKernel
from ._linalg import null_direction as null_direction
from ._linalg import quadratic_through as quadratic_through
from ._linalg import solve_small as solve_small
