"""Steady states of the slow flow against a varied parameter: every branch of the frequency- (or
force-) response curve, its stability (eigenvalues and Routh–Hurwitz), folds, Hopf and branch
points. Any model parameter may vary: frequencies, detunings and small parameters directly in the
slow flow, structural ones by re-deriving it along the range (:class:`RederivedFlow`).

The fixed points are those of the Cartesian modulation equations (p_j, q_j), regular at a_j = 0,
so trivial and single-mode branches need no special phase handling; a_j = √(p_j² + q_j²). Varying
an excitation frequency Ω moves each detuning σ_k = r_k·(ω, Ω) linearly; the coefficients of the
slow flow stay those of the analysed parameter set (the usual multiple-scales practice).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from ._continuation import Path, continue_branch, newton, second_direction, tangent
from ._stability import stability


@dataclass
class Branch:
    """One branch: parameter values, modal amplitudes a_j and stability at each point."""

    kind: str
    """``"trivial"``, ``"from linear"`` or ``"from branch point"``."""
    values: np.ndarray
    amplitudes: dict[str, np.ndarray]
    states: np.ndarray
    """(N, 2k) fixed points (p, q of the k modes in declared relations, in that order)."""
    stable: np.ndarray
    """By the eigenvalues."""
    stable_rh: np.ndarray
    """By Routh–Hurwitz."""
    eigenvalues: np.ndarray


@dataclass
class Point:
    kind: str
    """``"fold"`` (saddle-node), ``"hopf"``, ``"pitchfork"`` (two mirror-image branches leave) or
    ``"branch point"`` (any other crossing of branches)."""
    value: float
    amplitudes: dict[str, float]


@dataclass
class ResponseCurve:
    """A frequency- or force-response curve of the slow flow."""

    vary: str
    variables: list[str]
    amplitude_names: list[str]
    branches: list[Branch] = field(default_factory=list)
    points: list[Point] = field(default_factory=list)

    @property
    def folds(self) -> list[Point]:
        return [p for p in self.points if p.kind == "fold"]

    @property
    def hopf(self) -> list[Point]:
        return [p for p in self.points if p.kind == "hopf"]

    def to_dict(self) -> dict[str, Any]:
        return {
            "branches": [
                {
                    "kind": b.kind,
                    "values": b.values.tolist(),
                    "amplitudes": {k: v.tolist() for k, v in b.amplitudes.items()},
                    "stable": b.stable.tolist(),
                    "stable_routh_hurwitz": b.stable_rh.tolist(),
                }
                for b in self.branches
            ],
            "folds": [{"value": p.value, "amplitudes": p.amplitudes} for p in self.folds],
            "hopf": [{"value": p.value, "amplitudes": p.amplitudes} for p in self.hopf],
            "pitchforks": [
                {"value": p.value, "amplitudes": p.amplitudes} for p in self.points if p.kind == "pitchfork"
            ],
            "branch_points": [
                {"value": p.value, "amplitudes": p.amplitudes} for p in self.points if p.kind == "branch point"
            ],
        }


class _CartesianFixedPoints:
    """What both slow-flow systems share: the modes in declared relations (the others sit at
    a = 0, an invariant set whose stability is their own damping), the variables (p, q of those
    modes) and the amplitudes a_j of every mode at fixed points."""

    def _set_modes(self, scales: Any) -> None:
        r = scales.r
        self.r = r
        self.active = [j for j in range(r) if any(rel[j] for rel in scales.relations)] or list(range(r))
        self.variables = [f"p{j + 1}" for j in self.active] + [f"q{j + 1}" for j in self.active]
        self.amplitude_names = [f"a{j + 1}" for j in range(r)]

    def amplitudes(self, x: np.ndarray) -> np.ndarray:
        """a_j of every mode (zero for the modes left out) at fixed points ``x`` (N, 2·active)."""
        x = np.atleast_2d(x)
        k = len(self.active)
        out = np.zeros((x.shape[0], self.r))
        out[:, self.active] = np.sqrt(x[:, :k] ** 2 + x[:, k:] ** 2)
        return out


class SlowFlowSystem(_CartesianFixedPoints):
    """The Cartesian slow flow as numeric F(x, λ), its Jacobian and ∂F/∂λ for a varied parameter."""

    def __init__(self, result: Any, vary: str):
        import sympy as sp

        cart = result.cartesian()
        if cart is None:
            raise InputError(
                "the declared resonances have dependent mode parts: no Cartesian slow flow to "
                "find steady states in; declare at most one relation per mode"
            )
        self.result = result
        self._set_modes(result.scales)
        r = self.r
        syms = [sp.Symbol(v) for v in self.variables]
        params = dict(cart.parameters)
        model = result.model
        lam = sp.Symbol("__lambda")
        subs: dict[Any, Any] = {}
        if vary in model.parameters and model.parameter_info[vary].role in ("frequency",):
            from ..asymptotics import frequency_slopes

            base = model.parameters[vary]
            dW = np.array(list(frequency_slopes(model, vary).values()))
            nm = len(result.frequencies)
            for k, rel in enumerate(result.scales.relations):
                slope = float(np.dot(rel[nm:], dW))
                name = f"sigma{k + 1}"
                subs[sp.Symbol(name)] = params[name] + slope * (lam - base)
            self.start = base
        elif vary in params:
            subs[sp.Symbol(vary)] = lam
            self.start = params[vary]
        else:
            from ..asymptotics import symbol_names

            small_names = symbol_names(result.scales.small, len(result.scales.relations), r)
            if vary in small_names and small_names[vary] in params:
                subs[sp.Symbol(small_names[vary])] = lam
                self.start = params[small_names[vary]]
            else:
                allowed = list(model.parameters) + list(params)
                raise InputError(
                    f"vary {vary!r}: not a parameter of {model.id} nor of its slow flow; allowed: "
                    f"{', '.join(dict.fromkeys(allowed))}"
                )
        for name, value in params.items():
            s = sp.Symbol(name)
            if s not in subs:
                subs[s] = value
        for j in range(r):
            if j not in self.active:
                subs[sp.Symbol(f"p{j + 1}")] = 0
                subs[sp.Symbol(f"q{j + 1}")] = 0
        exprs = [cart.equations[v].xreplace(subs) for v in self.variables]
        jac = sp.Matrix(exprs).jacobian(syms)
        dl = sp.Matrix(exprs).diff(lam)
        self._f = sp.lambdify([syms, lam], exprs, "numpy")
        self._j = sp.lambdify([syms, lam], jac, "numpy")
        self._dl = sp.lambdify([syms, lam], list(dl), "numpy")
        self.vary = vary

    def F(self, x: np.ndarray, lam: float) -> np.ndarray:
        return np.array(self._f(list(x), lam), dtype=float).reshape(-1)

    def J(self, x: np.ndarray, lam: float) -> np.ndarray:
        return np.array(self._j(list(x), lam), dtype=float).reshape(len(x), len(x))

    def dlam(self, x: np.ndarray, lam: float) -> np.ndarray:
        return np.array(self._dl(list(x), lam), dtype=float).reshape(-1)


def _thin(path: Path, points: int) -> Path:
    """About ``points`` points evenly spaced in arclength (first and last kept)."""
    X = np.column_stack([np.array(path.x), np.array(path.lam)])
    if len(X) <= points:
        return path
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(X, axis=0), axis=1))])
    keep = np.unique(np.searchsorted(s, np.linspace(0, s[-1], points)).clip(0, len(X) - 1))
    return Path([path.x[i] for i in keep], [path.lam[i] for i in keep], [path.tangents[i] for i in keep])


def _branch_from_path(sys: SlowFlowSystem, path: Path, kind: str) -> Branch:
    xs = np.array(path.x)
    lam = np.array(path.lam)
    stab = [stability(sys.J(x, l)) for x, l in zip(xs, lam)]
    amps = sys.amplitudes(xs)
    return Branch(
        kind,
        lam,
        {n: amps[:, j] for j, n in enumerate(sys.amplitude_names)},
        xs,
        np.array([s.stable_eigen for s in stab]),
        np.array([s.stable_rh for s in stab]),
        np.array([s.eigenvalues for s in stab]),
    )


def frequency_response(
    result: Any, vary: str, values: Sequence[float] | tuple[float, float], *, points: int = 400, max_branches: int = 8
) -> ResponseCurve:
    """Every branch of steady states of ``result``'s slow flow for ``vary`` in [min, max] of
    ``values``: trivial branch, the branch continued from the linear response, and the branches
    leaving each branch point; stability by eigenvalues and Routh–Hurwitz; folds, Hopf points and
    branch points located on the branches."""
    vals = np.asarray(values, dtype=float)
    if vals.size < 2 or not np.all(np.isfinite(vals)) or vals.min() == vals.max():
        raise InputError(f"range of {vary}: needs two different finite values; allowed: START:STOP:N with N >= 2")
    lo, hi = float(vals.min()), float(vals.max())
    sys = _system(result, vary, lo, hi)
    n = len(sys.variables)
    step = (hi - lo) / max(points, 10)
    curve = ResponseCurve(vary, sys.variables, sys.amplitude_names)
    grid = np.linspace(lo, hi, max(points, 10))
    zero = np.zeros(n)
    paths: list[tuple[Path, str]] = []
    trivial = all(np.abs(sys.F(zero, l)).max() < 1e-12 for l in (lo, 0.5 * (lo + hi), hi))
    if trivial:
        tp = Path(x=[zero.copy() for _ in grid], lam=list(grid), tangents=[np.eye(n + 1)[-1] for _ in grid])
        paths.append((tp, "trivial"))
    else:
        J0 = sys.J(zero, lo)
        try:
            guess = np.linalg.solve(J0, -sys.F(zero, lo))
        except np.linalg.LinAlgError:
            guess = zero
        x0 = newton(sys.F, sys.J, guess, lo)
        if x0 is None:
            raise InputError(f"no steady state found at {vary} = {lo:g} from the linear response")
        t0 = tangent(sys.J, sys.dlam, x0, lo, np.eye(n + 1)[-1])
        paths.append((continue_branch(sys.F, sys.J, sys.dlam, x0, lo, t0, (lo, hi), step=step), "from linear"))
    done = 0
    while done < len(paths) and len(paths) < max_branches:
        path, kind = paths[done]
        done += 1
        dets = [np.linalg.det(sys.J(x, l)) for x, l in zip(path.x, path.lam)]
        for k in range(len(path.x) - 1):
            da, db = dets[k], dets[k + 1]
            fold = path.tangents[k][-1] * path.tangents[k + 1][-1] < 0
            if da * db < 0 and not fold:
                xm = 0.5 * (path.x[k] + path.x[k + 1])
                lm = 0.5 * (path.lam[k] + path.lam[k + 1])
                if kind == "trivial":
                    _, _, vt = np.linalg.svd(sys.J(xm, lm))
                    direction = np.concatenate([vt[-1], [0.0]])
                else:
                    direction = second_direction(sys.J, sys.dlam, xm, lm, path.tangents[k])
                starts = []
                for sign in (1.0, -1.0):
                    if len(paths) >= max_branches:
                        break
                    X0 = np.concatenate([xm, [lm]])
                    found = _corrected(sys, X0 + sign * 5 * step * direction, direction)
                    if found is None or _on_any(found, paths, 2 * step):
                        continue
                    starts.append(found)
                    t1 = tangent(sys.J, sys.dlam, found[:n], found[n], sign * direction)
                    paths.append(
                        (
                            continue_branch(sys.F, sys.J, sys.dlam, found[:n], found[n], t1, (lo, hi), step=step),
                            "from branch point",
                        )
                    )
                # a pitchfork: the two new branches are mirror images (same amplitudes, same λ),
                # as where a mode's phase symmetry breaks; otherwise a generic branch point
                mirror = (
                    len(starts) == 2
                    and abs(starts[0][n] - starts[1][n]) < 1e-6 * (1 + abs(lm))
                    and np.allclose(sys.amplitudes(starts[0][:n]), sys.amplitudes(starts[1][:n]), rtol=1e-6, atol=1e-12)
                )
                curve.points.append(
                    Point(
                        "pitchfork" if mirror else "branch point",
                        lm,
                        dict(zip(sys.amplitude_names, sys.amplitudes(xm)[0].tolist())),
                    )
                )
    for full, kind in paths:
        path = _thin(full, points)
        branch = _branch_from_path(sys, path, kind)
        curve.branches.append(branch)
        flam, ftan = np.array(full.lam), np.array(full.tangents)
        famp = sys.amplitudes(np.array(full.x))
        for k in range(len(flam) - 1):
            if ftan[k][-1] * ftan[k + 1][-1] < 0 and kind != "trivial":
                w = abs(ftan[k][-1]) / (abs(ftan[k][-1]) + abs(ftan[k + 1][-1]))
                val = float(flam[k] + w * (flam[k + 1] - flam[k]))
                amps = {
                    a: float(famp[k, j] + w * (famp[k + 1, j] - famp[k, j])) for j, a in enumerate(sys.amplitude_names)
                }
                if lo <= val <= hi:
                    curve.points.append(Point("fold", val, amps))
        lam = branch.values
        for k in range(len(lam) - 1):
            e_a, e_b = branch.eigenvalues[k], branch.eigenvalues[k + 1]
            if n >= 2 and branch.stable[k] != branch.stable[k + 1]:
                # a Hopf point: the stability change is a complex pair crossing (det J keeps its sign)
                complex_a = np.abs(e_a[np.argmax(e_a.real)].imag) > 1e-9 * (1 + np.abs(e_a).max())
                complex_b = np.abs(e_b[np.argmax(e_b.real)].imag) > 1e-9 * (1 + np.abs(e_b).max())
                d_a = np.prod(e_a).real
                d_b = np.prod(e_b).real
                if complex_a and complex_b and d_a * d_b > 0:
                    h_a, h_b = e_a.real.max(), e_b.real.max()
                    w = abs(h_a) / (abs(h_a) + abs(h_b))
                    val = float(lam[k] + w * (lam[k + 1] - lam[k]))
                    curve.points.append(
                        Point(
                            "hopf", val, {a: float(v[k] + w * (v[k + 1] - v[k])) for a, v in branch.amplitudes.items()}
                        )
                    )
    return curve


def _corrected(sys: SlowFlowSystem, pred: np.ndarray, direction: np.ndarray) -> np.ndarray | None:
    """Newton on F = 0 with the point held on the hyperplane through ``pred`` normal to ``direction``."""
    n = len(pred) - 1
    Y = pred.copy()
    for _ in range(40):
        g = np.concatenate([sys.F(Y[:n], Y[n]), [np.dot(direction, Y - pred)]])
        if not np.all(np.isfinite(g)):
            return None
        if np.abs(g).max() < 1e-11:
            return Y
        A = np.vstack([np.column_stack([sys.J(Y[:n], Y[n]), sys.dlam(Y[:n], Y[n])]), direction])
        try:
            Y = Y + np.linalg.solve(A, -g)
        except np.linalg.LinAlgError:
            return None
    return None


def _on_any(X: np.ndarray, paths: list[tuple[Path, str]], radius: float) -> bool:
    """Whether (x, λ) = X lies within ``radius`` of a point of a branch already found."""
    for path, _ in paths:
        pts = np.column_stack([np.array(path.x), np.array(path.lam)])
        if np.min(np.linalg.norm(pts - X, axis=1)) < radius:
            return True
    return False


def backbone(result: Any, mode: str, amplitudes: Sequence[float]) -> np.ndarray:
    """Backbone curve of one mode: the frequency ω_j + β_j'(a) of its free, undamped single-mode
    oscillation at each amplitude a (modal, unit dominant coordinate), from the slow flow with
    every small parameter and every other amplitude zero."""
    from ..asymptotics import CompiledSeries

    if mode not in result.mode_names:
        raise InputError(f"mode {mode!r} is unknown; allowed: {', '.join(result.mode_names)}")
    j = result.mode_names.index(mode)
    sc = result.scales
    flow = CompiledSeries(sc.slow_flow()[j], sc.frequencies, sc.nvar)
    keep = np.abs(flow.freq) < 1e-15  # slow factors of declared relations need other modes or forcing
    out = []
    for a in np.asarray(amplitudes, dtype=float):
        v = np.zeros(sc.nvar, dtype=complex)
        v[j], v[sc.r + j] = a / 2, a / 2
        mono = np.prod(np.where(flow.exps > 0, v**flow.exps, 1.0), axis=-1)
        s = complex(np.sum(flow.coef[keep] * mono[keep]))
        out.append(result.frequencies[j] + (s / (a / 2)).imag if a > 0 else result.frequencies[j])
    return np.array(out)


class RederivedFlow(_CartesianFixedPoints):
    """The Cartesian slow flow for a *structural* varied parameter (a stiffness, a mass, …): the
    analysis is re-derived at Chebyshev points of the range and every numeric coefficient (and each
    detuning) is interpolated in the parameter, so F(x, λ) is smooth for continuation. Jacobians
    by central differences. The modal amplitudes refer to each λ's own modes."""

    POINTS = 17

    def __init__(self, result: Any, vary: str, lo: float, hi: float):
        from numpy.polynomial import chebyshev as C

        from ..asymptotics import CompiledSeries, asymptotic, phase_rates

        sc = result.scales
        self._set_modes(sc)
        k = len(self.active)
        self.vary = vary
        span = hi - lo
        self.lo, self.hi = lo - 0.02 * span, hi + 0.02 * span
        nodes = np.cos(np.pi * (np.arange(self.POINTS) + 0.5) / self.POINTS)
        lams = 0.5 * (self.lo + self.hi) + 0.5 * (self.hi - self.lo) * nodes
        lam_matrix = phase_rates(sc)
        if lam_matrix is None:
            raise InputError("the declared resonances have dependent mode parts: no Cartesian slow flow")
        self._L = lam_matrix
        model = result.model
        keys: list[list[tuple[Any, ...]]] = [[] for _ in range(sc.r)]
        samples = []
        for lam in lams:
            other = asymptotic(
                model.with_parameters(**{vary: float(lam)}),
                resonances=list(result.used),
                order=result.order,
                ordering=dict(result.ordering) or None,
            )
            o = other.scales
            if o.r != sc.r or len(o.relations) != len(sc.relations):
                raise InputError(f"vary {vary!r}: the analysis changes structure inside the range")
            flow = o.slow_flow()
            values = {**other.model.parameters, **other.model.derived}
            p = np.array([values[n] for n in o.small])
            sig = np.array([float(np.dot(rel, o.frequencies)) for rel in o.relations])
            per_mode = []
            for j in range(sc.r):
                comp = CompiledSeries(flow[j], o.frequencies, o.nvar)
                per_mode.append({tuple(e.astype(int)): c for e, c in zip(comp.exps, comp.coef)})
                for key in per_mode[-1]:
                    if key not in keys[j]:
                        keys[j].append(key)
            samples.append((per_mode, sig, p))
        self._exps = [np.array(kj, dtype=float).reshape(len(kj), sc.nvar) for kj in keys]
        self._coef = []
        for j in range(sc.r):
            table = np.array([[s[0][j].get(key, 0.0) for key in keys[j]] for s in samples])
            self._coef.append(C.chebfit(nodes, table, self.POINTS - 1))
        self._sig = C.chebfit(nodes, np.array([s[1] for s in samples]), self.POINTS - 1)
        self._p = samples[0][2]
        self._C = C
        self._k = k

    def _x(self, lam: float) -> float:
        return (2 * lam - (self.lo + self.hi)) / (self.hi - self.lo)

    def F(self, x: np.ndarray, lam: float) -> np.ndarray:
        C, r, k = self._C, self.r, self._k
        u = self._x(lam)
        sig = np.atleast_1d(C.chebval(u, self._sig))
        rates = self._L @ sig if self._L.size else np.zeros(r)
        B = np.zeros(r, dtype=complex)
        B[self.active] = 0.5 * (x[:k] - 1j * x[k:])
        v = np.concatenate([B, np.conj(B), self._p])
        out_p, out_q = [], []
        for j in self.active:
            coef = C.chebval(u, self._coef[j])
            mono = np.prod(np.where(self._exps[j] > 0, v ** self._exps[j], 1.0), axis=-1)
            dB = -1j * rates[j] * B[j] + np.sum(coef * mono)
            out_p.append(2 * dB.real)
            out_q.append(-2 * dB.imag)
        return np.array(out_p + out_q)

    def J(self, x: np.ndarray, lam: float) -> np.ndarray:
        n = len(x)
        out = np.empty((n, n))
        h = 1e-7 * max(1.0, float(np.abs(x).max()))
        for i in range(n):
            e = np.zeros(n)
            e[i] = h
            out[:, i] = (self.F(x + e, lam) - self.F(x - e, lam)) / (2 * h)
        return out

    def dlam(self, x: np.ndarray, lam: float) -> np.ndarray:
        h = 1e-7 * max(1.0, abs(lam), self.hi - self.lo)
        return (self.F(x, lam + h) - self.F(x, lam - h)) / (2 * h)


def _system(result: Any, vary: str, lo: float, hi: float) -> Any:
    model = result.model
    if vary in model.parameters and model.parameter_info[vary].role not in ("frequency", "damping", "forcing", "pivot"):
        return RederivedFlow(result, vary, lo, hi)
    return SlowFlowSystem(result, vary)
