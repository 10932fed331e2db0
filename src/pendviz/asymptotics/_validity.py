"""Where a multiple-scales answer can be believed: a validity figure ρ for any amplitudes A.

ρ = max(corrections, shift), both dimensionless:
- corrections: the last order kept against the first-order motion, ‖η^(order)‖ / ‖η^(1)‖ (the
  last term of a series estimates what its truncation drops), each ‖·‖ the largest over the
  modes of Σ_terms |c|·Π|v|^e (a bound of that order's amplitude, whatever the phases); the last
  order's terms free of amplitudes (the exact linear response to the excitations) do not count;
- shift: the nonlinear part of the slow flow against the fast motion it modulates,
  ‖dA_j/dt (terms of degree ≥ 2 in the amplitudes)‖ / (ω_j max_i |A_i|), the largest over the
  modes — the relative frequency (and amplitude) change per radian of fast phase, against the
  largest amplitude (so a mode barely moving, driven by the others, does not dominate).

The expansion assumes both small; pendviz believes a result where ρ < :data:`VALIDITY_LIMIT`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import _series as S
from ._approximate import monomials
from ._msm import Scales

VALIDITY_LIMIT = 0.1
"""A result is drawn and reported as believable where its validity figure ρ is below this: the
neglected orders are then of the order of ρ² or smaller relative to the motion."""


class _Magnitudes:
    """Σ |c| Π |v|^e of a series, for many |v| at once."""

    def __init__(self, s: S.Series, nvar: int, r: int, degree: int = 0):
        """Only the terms of at least ``degree`` in the amplitudes (A, Ā)."""
        keys = [k for k in s if sum(k[1][: 2 * r]) >= degree]
        self.coef = np.array([abs(s[k]) for k in keys], dtype=float)
        self.exps = np.array([k[1] for k in keys], dtype=float).reshape(len(keys), nvar)

    def __call__(self, v: np.ndarray) -> np.ndarray:
        if not len(self.coef):
            return np.zeros(v.shape[0])
        return monomials(v, self.exps) @ self.coef


class Validity:
    """The validity figure of a :class:`Scales` at given small-parameter values."""

    def __init__(self, sc: Scales, small_values: Sequence[float]):
        self.r = sc.r
        self.p = np.abs(np.asarray(small_values, dtype=float))
        self.omega = np.asarray(sc.frequencies[: sc.r], dtype=float)
        nvar = sc.nvar
        self.first = [_Magnitudes(sc.eta[j][0], nvar, sc.r) for j in range(sc.r)]
        self.higher = [_Magnitudes(sc.eta[j][-1], nvar, sc.r, degree=1) for j in range(sc.r)]
        self.flow = [_Magnitudes(f, nvar, sc.r, degree=2) for f in sc.slow_flow()]

    def __call__(self, A: np.ndarray) -> np.ndarray:
        """ρ at each row of complex amplitudes ``A`` (N, r) (only |A_j| matters)."""
        a = np.abs(np.atleast_2d(np.asarray(A)))
        v = np.concatenate([a, a, np.broadcast_to(self.p, (a.shape[0], len(self.p)))], axis=1)
        first = np.max([m(v) for m in self.first], axis=0)
        higher = np.max([m(v) for m in self.higher], axis=0)
        with np.errstate(divide="ignore", invalid="ignore"):
            corrections = np.where(first > 1e-300, higher / first, 0.0)
            top = a.max(axis=1, keepdims=True)
            shift = np.stack([m(v) for m in self.flow], axis=1) / (self.omega * top)
        shift = np.where(top > 1e-300, shift, 0.0).max(axis=1)
        return np.maximum(corrections, shift)
