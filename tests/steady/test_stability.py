"""The batched stability verdicts of a branch equal independent point-by-point computations: numpy's
eigenvalues and characteristic polynomial, the Hurwitz determinants of that polynomial, the
eigenvalue verdict, and the Routh–Hurwitz verdict in 60-digit arithmetic — the borderline points (a
lightly damped oscillator's, too close to call in floating point) included."""

from __future__ import annotations

import numpy as np
import pytest

from pendviz.steady._stability import _charpoly_mp, _hurwitz_positive, hurwitz_determinants, stabilities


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
    together = stabilities(Js)
    tol = 1e-10
    for J, s in zip(Js, together):
        eig = np.linalg.eigvals(J)
        rho = float(np.abs(eig).max()) or 1.0
        c = np.real(np.poly(J))[1:]
        assert np.array_equal(s.eigenvalues, eig)
        assert s.stable_eigen == bool(np.all(eig.real < -tol * rho))
        assert np.allclose(s.coefficients, c, rtol=1e-12, atol=1e-12)
        assert np.allclose(s.hurwitz, hurwitz_determinants(c), rtol=1e-10, atol=1e-12)
        assert s.stable_rh == _hurwitz_positive(_charpoly_mp(J + tol * rho * np.eye(n)))
    assert len({s.stable_rh for s in together[: len(damping)]}) == 2  # the borderline ones both ways


def test_an_empty_branch_has_no_verdicts() -> None:
    assert stabilities(np.zeros((0, 2, 2))) == []
