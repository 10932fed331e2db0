"""Lyapunov exponents from the variational equations: y' = f(t, y), Φ' = J(t, y) Φ with the
model's generated analytic Jacobian J, k tangent vectors re-orthonormalized (QR) every
``renormalize`` time units; λ_i = (1/T) Σ log |R_ii| (Benettin et al. 1980).

Integrated by compiled classical RK4 (the model's numba kernels) with ``steps`` steps per
renormalization interval, or by scipy's DOP853 at ``rtol`` when numba is missing; the result's
``convergence`` and a run at half the step size are the checks on it."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..asymptotics import excitation_frequencies
from ..errors import InputError
from ..models import Model
from ..solve import jacobian, simulate, variational_stepper


@dataclass(frozen=True)
class Lyapunov:
    """Lyapunov exponents (per model time unit), largest first.

    Attributes
    ----------
    exponents : (k,) ndarray
        The k exponents over the whole averaging time.
    history : (ndarray, ndarray)
        (times, running estimate of each exponent), to judge convergence.
    convergence : float
        |λ₁(T) − λ₁(T/2)|, the change of the largest estimate over the second half.
    t_transient, t_average : float
        Time integrated before averaging, and the averaging time (model time units).
    """

    exponents: np.ndarray
    history: tuple[np.ndarray, np.ndarray]
    convergence: float
    t_transient: float
    t_average: float

    @property
    def largest(self) -> float:
        return float(self.exponents[0])


def lyapunov(
    model: Model,
    *,
    t_end: float,
    y0: Sequence[float] | np.ndarray | None = None,
    t_transient: float = 0.0,
    count: int = 1,
    renormalize: float | None = None,
    rtol: float = 1e-9,
    atol: float = 1e-11,
    seed: int = 0,
    steps: int = 200,
    progress: Callable[[float], None] | None = None,
) -> Lyapunov:
    """The ``count`` largest Lyapunov exponents of ``model`` from ``y0`` averaged over ``t_end``
    (after ``t_transient``), from the variational equations with QR renormalization.

    Parameters
    ----------
    model : Model
        A state-space model (no massless junction).
    t_end : float
        The averaging time (model time unit).
    y0 : (state_size,) array_like, optional
        The initial state (default the model's).
    t_transient : float
        Time integrated before averaging.
    count : int
        How many exponents, 1 to state_size.
    renormalize : float, optional
        Time between renormalizations (default the shortest period among the linear modes and the
        excitations).
    rtol, atol : float
        Tolerances of the integration.
    seed : int
        Seed of the random initial perturbations.
    steps : int
        Points of the running estimate kept in ``history``.
    progress : callable(fraction), optional
        Called after each renormalization.

    Returns
    -------
    Lyapunov
        The exponents (1/model time unit), largest first, their history and convergence.
    """
    if model.massless_junction:
        raise InputError(f"model {model.id}: Lyapunov exponents need a state-space ODE (massless junction)")
    n = model.state_size
    if not (isinstance(count, int) and 1 <= count <= n):
        raise InputError(f"count={count!r} is out of range; allowed: 1 to {n}")
    if not (math.isfinite(t_end) and t_end > 0):
        raise InputError(f"t_end={t_end!r} is out of range; allowed: > 0")
    if renormalize is None:
        w = np.concatenate([model.natural_frequencies(), list(excitation_frequencies(model).values())])
        w = w[w > 0]
        renormalize = float(2 * math.pi / w.max()) if w.size else 1.0
    y = model.default_initial_state() if y0 is None else np.asarray(y0, dtype=float)
    if t_transient > 0:
        run = simulate(model, t_end=t_transient, y0=y, dt=t_transient, rtol=rtol, atol=atol)
        if not run.success:
            raise InputError(f"the transient run diverged: {run.message}")
        y = run.y[-1]
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(n, count)))

    def rhs(t: float, z: np.ndarray) -> np.ndarray:
        yy = z[:n]
        Phi = z[n:].reshape(n, count)
        return np.concatenate([model.rhs(t, yy), (jacobian(model, t, yy) @ Phi).ravel()])

    compiled = variational_stepper(model)
    t = t_transient
    t_stop = t_transient + t_end
    sums = np.zeros(count)
    times, estimates = [], []
    while t < t_stop - 1e-12:
        t_next = min(t + renormalize, t_stop)
        if compiled is not None:
            y = np.array(y, dtype=float)
            Phi = np.ascontiguousarray(Q, dtype=float)
            m = max(1, int(round(steps * (t_next - t) / renormalize)))
            if not compiled(t, y, Phi, (t_next - t) / m, m):
                raise InputError(f"the run diverged before t = {t_next:.6g}")
            Z = Phi
        else:
            sol = solve_ivp(rhs, (t, t_next), np.concatenate([y, Q.ravel()]), method="DOP853", rtol=rtol, atol=atol)
            if not sol.success or not np.all(np.isfinite(sol.y[:, -1])):
                raise InputError(f"the run diverged at t = {sol.t[-1]:.6g}")
            y = sol.y[:n, -1]
            Z = sol.y[n:, -1].reshape(n, count)
        Q, R = np.linalg.qr(Z)
        d = np.abs(np.diag(R))
        sums += np.log(d)
        signs = np.sign(np.diag(R))
        Q = Q * signs
        t = t_next
        times.append(t)
        estimates.append(sums / (t - t_transient))
        if progress is not None:
            progress((t - t_transient) / t_end)
    est = np.array(estimates)
    half = len(est) // 2
    conv = float(abs(est[-1, 0] - est[half, 0])) if half else float("nan")
    return Lyapunov(np.sort(est[-1])[::-1], (np.array(times), est), conv, float(t_transient), float(t_end))
