"""The continuation's Newton corrector in compiled code (``shoot_correct`` of the model's kernels):
single shooting where the kernel parameters are a quadratic in the varied parameter λ and the
forcing frequency affine in it (a frequency, a detuning, an amplitude, a damping, a stiffness as
ω₀² … — fitted at three values of the range and checked at three more over and beyond it, else the
Python corrector runs). One call per continuation step instead of a Python round of integrations
and linear algebra per Newton iteration."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..continuation import quadratic_through
from ..errors import InputError
from ..models import Model
from ..solve import kernel_parameters, shooting_corrector
from ._shooting import Flow

MAX_WORK = 1 << 16
"""Largest steps per period × state size² run by the compiled corrector (trbp: 1820 steps, a few
ms a call): Ctrl-C is seen when a compiled call returns, and the Python corrector returns after
each integration — above this, a call of up to 12 Newton iterations could hold it for seconds."""

LAW_TOL = 1e-12
"""Relative misfit of the fitted law at its check points above which it is not used."""


@dataclass
class CompiledCorrector:
    """``shoot_correct`` with the tracer's law: with s = λ − λ_a, p(λ) = p_a + s·dp + s²·ddp and
    1/T(λ) = ν_a + s·dν."""

    kernel: Callable[..., int]
    p_a: np.ndarray
    dp: np.ndarray
    ddp: np.ndarray
    law: np.ndarray
    steps: int
    state_size: int

    @classmethod
    def of(
        cls,
        model: Model,
        vary: str,
        bounds: tuple[float, float],
        flow_at: Callable[[float], Flow],
        steps: int,
        tolerances: tuple[float, float],
    ) -> CompiledCorrector | None:
        """The compiled corrector of single shooting of ``model`` in ``vary`` over ``bounds``
        (``flow_at``: the period map at a value; ``tolerances``: the step and residual tests), or
        None where the kernel is missing, the law does not hold or the work per call passes :data:`MAX_WORK`."""
        kernel = shooting_corrector(model)
        if kernel is None or steps * model.state_size**2 > MAX_WORK:
            return None
        lo, hi = bounds
        width = hi - lo
        info = model.parameter_info[vary]
        low = info.minimum if not info.exclusive_minimum else math.nextafter(info.minimum, math.inf)
        high = info.maximum if not info.exclusive_maximum else math.nextafter(info.maximum, -math.inf)
        probes, rows = [], []
        for x in (lo, lo + 0.5 * width, hi, lo + 0.37 * width, lo - 0.61 * width, hi + 0.83 * width):
            try:
                flow = flow_at(x) if low <= x <= high else None
            except InputError:  # a value (or a value it derives) not allowed: not probed
                flow = None
            if flow is not None:
                probes.append(x)
                rows.append(np.concatenate([kernel_parameters(flow.model), [1.0 / flow.T]]))
        if len(probes) < 4 or probes[:3] != [lo, lo + 0.5 * width, hi]:
            return None
        table = np.array(rows)
        s = np.array(probes) - lo
        _, dp, ddp = quadratic_through(0.5 * width, table[:3])  # p(s) = p_a + s·dp + s²·ddp
        fitted = table[0] + s[:, None] * (dp + s[:, None] * ddp)
        misfit = np.abs(fitted - table) / (1.0 + np.abs(table))
        if float(misfit.max()) > LAW_TOL or abs(float(ddp[-1])) > LAW_TOL * abs(float(table[0, -1])) / width**2:
            return None  # not the law, or a frequency that is not affine
        law = np.array([lo, table[0, -1], dp[-1], max(lo - width, low), min(hi + width, high), high, *tolerances])
        c = np.ascontiguousarray
        return cls(kernel, c(table[0, :-1]), c(dp[:-1]), c(ddp[:-1]), law, steps, model.state_size)

    def period(self, lam: float) -> float:
        """T(λ) of the law: the period the kernel integrates over at λ (bit for bit)."""
        s = lam - float(self.law[0])
        return 1.0 / (float(self.law[1]) + s * float(self.law[2]))

    def parameters(self, lam: float) -> np.ndarray:
        """The kernel parameters p(λ) of the law (the kernel's own at λ)."""
        s = lam - float(self.law[0])
        return self.p_a + s * (self.dp + s * self.ddp)

    def correct(
        self, Z0: np.ndarray, direction: np.ndarray, weights: np.ndarray, iterations: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int] | None:
        """(scaled point, ∂G/∂X, monodromy, iterations) from the scaled prediction Z0 on the
        hyperplane normal to ``direction``, or None."""
        n = self.state_size
        Z = np.array(Z0, dtype=float)
        J, M = np.empty((n, n + 1)), np.empty((n, n))
        start = np.ascontiguousarray(Z0, dtype=float)
        d = np.ascontiguousarray(direction, dtype=float)
        w = np.ascontiguousarray(weights, dtype=float)
        k = int(self.kernel(Z, start, d, w, self.p_a, self.dp, self.ddp, self.law, self.steps, iterations, J, M))
        return (Z, J, M, k) if k > 0 else None
