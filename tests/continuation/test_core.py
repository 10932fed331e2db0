"""The continuation core on problems whose branches are known in closed form: a circle traced
through both of its folds closes on itself with unit tangents normal to the gradient; a branch
leaving the region hands back the point beyond; the budget truncates; a corrector that always
fails stalls after halving down to the smallest step; the step grows and shrinks with the
corrector's iterations; and the test functions locate a fold and a crossing where they are."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pendviz.continuation import (
    Corrected,
    Steps,
    crossing,
    fold_between,
    null_direction,
    pseudo_arclength,
    quadratic_through,
    sign_changes,
    solve_small,
    trace,
)

Point = tuple[np.ndarray, np.ndarray]


def _F(x: np.ndarray, lam: float) -> np.ndarray:
    return np.array([x[0] ** 2 + lam**2 - 1.0])


def _J(x: np.ndarray, lam: float) -> np.ndarray:
    return np.array([[2 * x[0]]])


def _dlam(x: np.ndarray, lam: float) -> np.ndarray:
    return np.array([2 * lam])


@dataclass
class Circle:
    """x² + λ² = 1 as a problem; ``iterations`` overrides what the corrector reports, ``fails``
    makes every correction fail."""

    iterations: int | None = None
    fails: bool = False
    steps: list[float] = field(default_factory=list)

    def correct(self, prediction: np.ndarray, direction: np.ndarray) -> Corrected[Point] | None:
        self.steps.append(float(np.linalg.norm(prediction)))
        out = None if self.fails else pseudo_arclength(_F, _J, _dlam, prediction, direction)
        if out is None:
            return None
        Y, k = out
        t = null_direction(np.array([[2 * Y[0], 2 * Y[1]]]), direction)
        return Corrected((Y, t), Y, self.iterations or k)

    def position(self, point: Point) -> np.ndarray:
        return point[0]

    def tangent(self, point: Point) -> np.ndarray:
        return point[1]


def _start() -> Point:
    return np.array([1.0, 0.0]), np.array([0.0, 1.0])


def test_a_circle_closes_through_its_two_folds_with_exact_tangents() -> None:
    """Every point on x² + λ² = 1, every tangent the unit vector normal to (x, λ); λ turns back twice."""
    steps = Steps(first=0.05, largest=0.2, smallest=1e-9, closes=True)
    first = _start()
    traced = trace(Circle(), first, first[1], steps, inside=lambda p: True, max_points=10_000)
    assert traced.end == "closed" and len(traced.points) > 20
    X = np.array([p[0] for p in traced.points])
    T = np.array([p[1] for p in traced.points])
    assert np.abs(np.hypot(X[:, 0], X[:, 1]) - 1).max() < 1e-10
    assert np.abs(np.einsum("ij,ij->i", X, T)).max() < 1e-9 and np.abs(np.linalg.norm(T, axis=1) - 1).max() < 1e-12
    assert int(sign_changes(T[:, 1]).sum()) == 2  # the folds: λ turns back at λ = 1 and λ = -1
    assert int(sign_changes(T[:, 0]).sum()) == 1  # x turns back at x = -1 (at x = 1 the loop closes)


def test_leaving_the_region_hands_back_the_point_beyond() -> None:
    first = _start()
    steps = Steps(first=0.05, largest=0.05, smallest=1e-9)
    traced = trace(Circle(), first, first[1], steps, inside=lambda p: p[0][1] <= 0.5, max_points=1000)
    assert traced.end == "left" and traced.beyond is not None
    assert traced.beyond[0][1] > 0.5 and all(p[0][1] <= 0.5 for p in traced.points)


def test_the_budget_truncates_the_branch() -> None:
    first = _start()
    steps = Steps(first=0.01, largest=0.01, smallest=1e-9)
    traced = trace(Circle(), first, first[1], steps, inside=lambda p: True, max_points=7)
    assert traced.end == "truncated" and len(traced.points) == 7


def test_a_failing_corrector_stalls_after_halving_to_the_smallest_step() -> None:
    """Steps 1, 1/2, 1/4, 1/8 are tried: the fourth is at most the smallest step (1/8), so it ends."""
    first, problem = _start(), Circle(fails=True)
    traced = trace(problem, first, first[1], Steps(first=1.0, largest=1.0, smallest=0.125), inside=lambda p: True,
                   max_points=100)  # fmt: skip
    assert traced.end == "stalled" and len(traced.points) == 1 and len(problem.steps) == 4


def test_the_step_follows_the_correctors_work() -> None:
    """At most ``grow_within`` iterations the step grows by ``grow`` up to ``largest``; beyond
    ``shrink_beyond`` it halves; in between it is kept."""
    steps = Steps(first=1.0, largest=3.0, smallest=1e-3, grow=1.5, grow_within=3, shrink_beyond=6)
    assert [steps.after(1.0, k) for k in (1, 3, 4, 6, 7)] == [1.5, 1.5, 1.0, 1.0, 0.5]
    assert steps.after(2.5, 1) == 3.0


def test_a_fold_is_located_on_a_parabola_to_rounding() -> None:
    """λ = 1 − σ'² along the chord from σ' = −0.3 to 0.5 (σ' = 0.8σ − 0.3): the Hermite cubic is
    exact for a quadratic, so the turn is at σ = 0.375, λ = 1."""
    lam = lambda s: 1 - (0.8 * s - 0.3) ** 2  # noqa: E731
    slope = lambda s: -2 * (0.8 * s - 0.3) * 0.8  # noqa: E731
    sigma, value = fold_between(lam(0.0), lam(1.0), slope(0.0), slope(1.0))
    assert abs(sigma - 0.375) < 1e-12 and abs(value - 1.0) < 1e-12


def test_test_functions_change_sign_where_they_cross_zero() -> None:
    assert sign_changes(np.array([1.0, 2.0, -1.0, -3.0, 0.5])).tolist() == [False, True, False, True]
    assert crossing(1.0, -3.0) == 0.25 and crossing(2.0, 2.0) == 0.5


def test_small_systems_and_parameter_laws() -> None:
    """A singular system has no solution; a regular one its own; the quadratic through three
    values of s² − 2s + 3 is that quadratic."""
    assert solve_small(np.array([[1.0, 2.0], [2.0, 4.0]]), np.array([1.0, 0.0])) is None
    assert np.allclose(solve_small(np.array([[2.0, 1.0], [1.0, 3.0]]), np.array([3.0, 4.0])), [1.0, 1.0])
    s = np.array([0.0, 0.5, 1.0])
    assert np.allclose(quadratic_through(0.5, s**2 - 2 * s + 3), [3.0, -2.0, 1.0])
