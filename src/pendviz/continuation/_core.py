"""The pseudo-arclength loop: from a point along its tangent, predict (first or second order),
correct on the hyperplane normal to the tangent, take the new tangent, and control the step by
the corrector's work, until the branch leaves the region, closes on itself, stalls (the corrector
fails at the smallest step) or reaches its budget of points.

A problem supplies its corrector and its points (:class:`Problem`): the slow flow's
(:mod:`pendviz.steady`) and the periodic orbits' shooting residual (:mod:`pendviz.periodic`) are
two, each with its compiled corrector as a backend. Ctrl-C raises ``KeyboardInterrupt`` between
two corrections (a compiled corrector returns within milliseconds)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Generic, Protocol, TypeVar

import numpy as np

P = TypeVar("P")

ENDS = ("left", "closed", "stalled", "truncated")
"""How a trace ends: the last point left the region (it is :attr:`Traced.beyond`, not in the
points), the branch came back to its first point, the corrector failed at the smallest step, or
the budget of points was reached."""


@dataclass(frozen=True)
class Corrected(Generic[P]):
    """A corrector's result.

    Attributes
    ----------
    point : P
        The problem's own point (a steady state, a periodic orbit, ...).
    at : (n + 1,) ndarray
        Its position X = (u, λ) in the continuation's (scaled) unknowns.
    iterations : int
        The Newton iterations it took (the step control reads them).
    """

    point: P
    at: np.ndarray
    iterations: int


class Problem(Protocol[P]):
    """What the loop needs of a problem F(X) = 0, X = (u, λ) in the continuation's coordinates
    (scaled so that its inner product is the plain dot product).

    Methods
    -------
    correct(prediction, direction)
        The :class:`Corrected` point on F = 0 from ``prediction`` (n + 1,) on the hyperplane
        through it normal to ``direction``; None where the corrector fails.
    position(point)
        The point's X, (n + 1,).
    tangent(point)
        The point's unit tangent, (n + 1,).
    """

    def correct(self, prediction: np.ndarray, direction: np.ndarray) -> Corrected[P] | None:
        """The point on F = 0 from ``prediction`` on the hyperplane through it normal to
        ``direction``, its tangent oriented like ``direction``; None where the corrector fails."""
        ...

    def position(self, point: P) -> np.ndarray:
        """The point's X (n + 1,)."""
        ...

    def tangent(self, point: P) -> np.ndarray:
        """The point's unit tangent (n + 1,)."""
        ...


@dataclass(frozen=True)
class Steps:
    """Step control, in the continuation's arclength.

    Attributes
    ----------
    first : float
        The first step (also the scale of the closing test: a branch travels 4 × first before it
        can close).
    largest : float
        Steps grow up to this.
    smallest : float
        A failed correction at a step of at most this ends the trace ("stalled"); above it the step
        is halved and tried again.
    grow : float
        The factor a step grows by after a correction of at most ``grow_within`` iterations.
    grow_within, shrink_beyond : int
        Above ``shrink_beyond`` iterations the next step is halved; in between it is kept.
    second_order : bool
        Predict with the tangent's change over the last step (X + h·t + h²/2·dt/ds).
    closes : bool
        Look for a return to the first point (a closed branch, an isola).
    """

    first: float
    largest: float
    smallest: float
    grow: float = 1.3
    grow_within: int = 1 << 30
    shrink_beyond: int = 1 << 30
    second_order: bool = False
    closes: bool = False

    def after(self, h: float, iterations: int) -> float:
        """The step after a correction at step ``h`` that took ``iterations``."""
        if iterations <= self.grow_within:
            return min(self.largest, h * self.grow)
        return h / 2 if iterations > self.shrink_beyond else h


@dataclass
class Traced(Generic[P]):
    """A traced half-branch.

    Attributes
    ----------
    points : list of P
        Its points from the start (included).
    end : str
        How it ended, one of :data:`ENDS`.
    beyond : P or None
        Where it left the region, the first point beyond it (not in ``points``).
    """

    points: list[P]
    end: str
    beyond: P | None = None


def trace(
    problem: Problem[P],
    first: P,
    direction: np.ndarray,
    steps: Steps,
    *,
    inside: Callable[[P], bool],
    max_points: int,
    settle: Callable[[list[P]], bool] | None = None,
) -> Traced[P]:
    """Continue a branch from a point.

    Parameters
    ----------
    problem : Problem
        The corrector and the points' coordinates.
    first : point of the problem
        The start, on the branch.
    direction : (n + 1,) float array
        The unit direction to go along (± the start's tangent).
    steps : Steps
        The step control.
    inside : callable(point) → bool
        Whether a point lies in the region (a parameter range, a bound on the state).
    max_points : int
        The budget of points, the start included.
    settle : callable(points) → bool, optional
        Called with the points so far after each new one; True where it changed the coordinates
        (a rescaling): the second-order predictor then starts afresh.

    Returns
    -------
    Traced
        The points and how the trace ended.
    """
    points = [first]
    start = problem.position(first)
    t = direction
    h = steps.first
    bend: np.ndarray | None = None
    travelled = 0.0
    while len(points) < max_points:
        base = problem.position(points[-1])
        guess = base + h * t if bend is None else base + h * t + (0.5 * h * h) * bend
        out = problem.correct(guess, t)
        if out is None:
            if h <= steps.smallest:
                return Traced(points, "stalled")
            h /= 2
            continue
        previous, t = t, problem.tangent(out.point)
        if not inside(out.point):
            return Traced(points, "left", out.point)
        points.append(out.point)
        if settle is not None and settle(points):
            t, bend = problem.tangent(out.point), None
        elif steps.second_order:
            bend = (t - previous) / float(np.linalg.norm(out.at - base))
        travelled += h
        if steps.closes and travelled > 4 * steps.first and np.linalg.norm(out.at - start) < 1.5 * h:
            return Traced(points, "closed")
        h = steps.after(h, out.iterations)
    return Traced(points, "truncated")


def both_ways(
    problem: Problem[P],
    first: P,
    steps: Steps,
    *,
    inside: Callable[[P], bool],
    max_points: int,
    turned: Callable[[P], P],
) -> list[P]:
    """A whole branch through a point: traced along ± its tangent, the backward half reversed (its
    points given the forward orientation by ``turned``, which returns a point with its tangent
    negated) and joined to the forward one; a branch that closes on itself is its one loop.

    Parameters
    ----------
    problem : Problem
        The corrector and the points' coordinates.
    first : point of the problem
        A point on the branch.
    steps : Steps
        The step control.
    inside : callable(point) → bool
        Whether a point lies in the region.
    max_points : int
        The budget of points per direction.
    turned : callable(point) → point
        The point with its tangent negated.

    Returns
    -------
    list of points
        Ordered along the branch, ``first`` once.
    """
    t = problem.tangent(first)
    ahead = trace(problem, first, t, steps, inside=inside, max_points=max_points)
    if ahead.end == "closed":
        return ahead.points
    back = trace(problem, first, -t, steps, inside=inside, max_points=max_points)
    if back.end == "closed":
        return [turned(p) for p in back.points[::-1]]
    return [turned(p) for p in back.points[:0:-1]] + ahead.points
