"""The batched stability verdicts of a branch equal the point-by-point ones: the same eigenvalues,
characteristic polynomials and Hurwitz determinants (to rounding) and the same eigenvalue and
Routh–Hurwitz verdicts, the borderline points (a lightly damped oscillator's, too close to call in
floating point) included."""

from __future__ import annotations

import numpy as np
import pytest

from pendviz.steady._stability import stabilities, stability


@pytest.mark.parametrize("n", [2, 4, 6])
def test_a_stack_of_jacobians_gets_the_point_by_point_verdicts(n: int) -> None:
    rng = np.random.default_rng(n)
    Js = rng.normal(size=(300, n, n)) - 0.3 * np.eye(n)
    damping = np.array([1e-13, 1e-11, 1e-9, 0.0, -1e-11])  # around the tolerance's 1e-10 ρ
    for k, c in enumerate(damping):
        block = np.zeros((n, n))
        for j in range(0, n, 2):
            block[j, j + 1], block[j + 1, j], block[j + 1, j + 1] = 1.0, -1.0, -c
        Js[k] = block
    one_by_one = [stability(J) for J in Js]
    together = stabilities(Js)
    assert [s.stable_eigen for s in together] == [s.stable_eigen for s in one_by_one]
    assert [s.stable_rh for s in together] == [s.stable_rh for s in one_by_one]
    for a, b in zip(together, one_by_one):
        assert np.array_equal(a.eigenvalues, b.eigenvalues)
        assert np.allclose(a.coefficients, b.coefficients, rtol=1e-12, atol=1e-12)
        assert np.allclose(a.hurwitz, b.hurwitz, rtol=1e-10, atol=1e-12)
    assert len({s.stable_rh for s in together[: len(damping)]}) == 2  # the borderline ones both ways


def test_an_empty_branch_has_no_verdicts() -> None:
    assert stabilities(np.zeros((0, 2, 2))) == []
