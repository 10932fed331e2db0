"""Numeric evaluation of the multiple-scales solution: the slow flow integrated in time and the
reconstructed motion q(t) = q0 + T Σ_k η^(k)(A(t), t)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import _series as S
from ._msm import Scales


def monomials(values: np.ndarray, exps: np.ndarray) -> np.ndarray:
    """Each term's monomial Π_k v_k^exps[t, k] at ``values`` (..., nvar): (..., terms); a zero
    exponent gives 1 whatever the value (0⁰, and the conjugate of an unused amplitude).

    Parameters
    ----------
    values : (..., nvar) ndarray
        The variables' values (complex or real).
    exps : (terms, nvar) ndarray of int
        Each term's exponents.

    Returns
    -------
    (..., terms) ndarray
        The monomials.
    """
    return np.prod(np.where(exps > 0, values[..., None, :] ** exps, 1.0), axis=-1)


class CompiledSeries:
    """A series as arrays, evaluated at many (variables, t) at once: the sum over its terms of
    coefficient · variables ** exponents · exp(i · frequency · t).

    Parameters
    ----------
    s : dict
        The series: a term's key (harmonic multipliers, exponents of the variables) → its complex
        coefficient.
    frequencies : (m,) ndarray
        The frequencies the harmonic multipliers multiply (rad per model time unit).
    nvar : int
        The number of variables (the exponents' length).
    """

    def __init__(self, s: S.Series, frequencies: np.ndarray, nvar: int):
        keys = list(s)
        self.coef = np.array([s[k] for k in keys], dtype=complex)
        self.exps = np.array([k[1] for k in keys], dtype=float).reshape(len(keys), nvar)
        self.freq = np.array([np.dot(k[0], frequencies) for k in keys], dtype=float)

    def __call__(self, variables: np.ndarray, t: np.ndarray | float) -> np.ndarray:
        """``variables``: (..., nvar) complex; ``t``: matching (...) → values (...)."""
        if not len(self.coef):
            return np.zeros(np.shape(variables)[:-1], dtype=complex)
        mono = monomials(np.asarray(variables), self.exps)
        phase = np.exp(1j * np.multiply.outer(np.asarray(t, dtype=float), self.freq))
        return (mono * phase) @ self.coef

    def harmonics(self, variables: np.ndarray, rates: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The series at A_j(t) = c_j e^{iλ_j t} as Σ_k C_k e^{iν_k t}, the terms of one frequency
        summed: (ν (K,), C (N, K)) for ``variables`` (N, nvar) = (c, c̄, parameters) at t = 0 and
        ``rates`` (nvar,) = (λ, −λ, 0 …)."""
        v = np.asarray(variables)
        if not len(self.coef):
            return np.zeros(0), np.zeros((len(v), 0), dtype=complex)
        mono = monomials(v, self.exps)
        nu = self.freq + self.exps @ rates
        _, first, index = np.unique(np.round(nu, 10), return_index=True, return_inverse=True)
        C = np.zeros((len(v), len(first)), dtype=complex)
        np.add.at(C.T, index, (self.coef * mono).T)
        return nu[first], C


class Reconstruction:
    """Evaluates the slow flow and the motion of a :class:`Scales` for given small parameters."""

    def __init__(self, sc: Scales, small_values: Sequence[float]):
        self.sc = sc
        self.p = np.asarray(small_values, dtype=float)
        W = sc.frequencies
        nvar = sc.nvar
        self.flow = [CompiledSeries(s, W, nvar) for s in sc.slow_flow()]
        self.eta = [CompiledSeries(S.add(*sc.eta[j]), W, nvar) for j in range(sc.r)]
        self.rate = [CompiledSeries(S.add(*sc.rates[j]), W, nvar) for j in range(sc.r)]
        self.z = CompiledSeries(S.add(*sc.junction), W, nvar) if sc.junction else None
        self.zd = CompiledSeries(S.add(*sc.junction_rates), W, nvar) if sc.junction else None

    def junction(self, t: np.ndarray, A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The junction displacement z and its rate along n (zeros without a junction)."""
        if self.z is None or self.zd is None:
            return np.zeros(len(t)), np.zeros(len(t))
        v = self.variables(A)
        return np.real(self.z(v, t)), np.real(self.zd(v, t))

    def variables(self, A: np.ndarray) -> np.ndarray:
        A = np.asarray(A, dtype=complex)
        p = np.broadcast_to(self.p, A.shape[:-1] + self.p.shape)
        return np.concatenate([A, np.conj(A), p], axis=-1)

    def dA(self, t: float, A: np.ndarray) -> np.ndarray:
        v = self.variables(A)
        return np.array([f(v, t) for f in self.flow])

    def steady(self, c: np.ndarray, rates: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """η (N, len(t), r) and the junction's z (N, len(t)) of the motions A_j(t) = c_j e^{iλ_j t}
        for each row of ``c`` (N, r) (``rates`` λ): each series summed once per motion as a
        trigonometric sum, then evaluated at ``t`` (many times cheaper than :meth:`modal` on A at
        every t)."""
        v = self.variables(np.asarray(c, dtype=complex))
        shift = np.concatenate([rates, -np.asarray(rates), np.zeros(len(self.p))])
        phase = np.asarray(t, dtype=float)

        def evaluate(series: CompiledSeries) -> np.ndarray:
            nu, C = series.harmonics(v, shift)
            return np.real(C @ np.exp(1j * np.multiply.outer(nu, phase)))

        eta = np.stack([evaluate(f) for f in self.eta], axis=-1)
        z = evaluate(self.z) if self.z is not None else np.zeros((len(v), len(phase)))
        return eta, z

    def modal(self, t: np.ndarray, A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """η and η' at times ``t`` (N,) for amplitudes ``A`` (N, r)."""
        v = self.variables(A)
        eta = np.stack([np.real(f(v, t)) for f in self.eta], axis=-1)
        rate = np.stack([np.real(f(v, t)) for f in self.rate], axis=-1)
        return eta, rate

    def integrate(self, t: np.ndarray, A0: np.ndarray, rtol: float = 1e-10) -> np.ndarray:
        """A(t) (N, r) from A(t[0]) = A0."""
        r = self.sc.r
        if not any(len(f.coef) for f in self.flow):
            return np.broadcast_to(np.asarray(A0, complex), (len(t), r)).copy()

        def rhs(tt: float, z: np.ndarray) -> np.ndarray:
            d = self.dA(tt, z[:r] + 1j * z[r:])
            return np.concatenate([np.real(d), np.imag(d)])

        from scipy.integrate import solve_ivp  # here: importing it costs 0.3 s that curves never need

        z0 = np.concatenate([np.real(A0), np.imag(A0)])
        sol = solve_ivp(
            rhs,
            (float(t[0]), float(t[-1])),
            z0,
            method="DOP853",
            t_eval=t,
            rtol=rtol,
            atol=1e-14 * max(1.0, float(np.abs(z0).max())),
        )
        z = sol.y.T
        if z.shape[0] < len(t):  # the slow flow blew up: keep what was computed
            z = np.vstack([z, np.full((len(t) - z.shape[0], 2 * r), np.nan)])
        return z[:, :r] + 1j * z[:, r:]

    def match(self, t0: float, eta0: np.ndarray, rate0: np.ndarray) -> np.ndarray:
        """A(t0) such that the reconstruction has η(t0) = eta0 and η'(t0) = rate0 (Newton)."""
        r = self.sc.r
        w = self.sc.frequencies[:r]
        A = 0.5 * (eta0 - 1j * rate0 / w) * np.exp(-1j * w * t0)
        target = np.concatenate([eta0, rate0])
        scale = max(1e-300, float(np.abs(target).max()))

        def residual(z: np.ndarray) -> np.ndarray:
            a = (z[:r] + 1j * z[r:])[None, :]
            e, v = self.modal(np.array([t0]), a)
            return np.concatenate([e[0], v[0]]) - target

        z = np.concatenate([A.real, A.imag])
        for _ in range(30):
            f = residual(z)
            if np.abs(f).max() <= 1e-13 * scale:
                break
            J = np.empty((2 * r, 2 * r))
            h = 1e-7 * max(1e-12, float(np.abs(z).max()))
            for i in range(2 * r):
                dz = np.zeros(2 * r)
                dz[i] = h
                J[:, i] = (residual(z + dz) - residual(z - dz)) / (2 * h)
            z = z - np.linalg.lstsq(J, f, rcond=None)[0]
        return z[:r] + 1j * z[r:]
