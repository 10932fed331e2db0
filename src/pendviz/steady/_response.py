"""Steady states of the slow flow against a varied parameter: every branch of the frequency- (or
force-) response curve, its stability (eigenvalues and Routh–Hurwitz), folds, Hopf and branch
points. Any model parameter may vary: frequencies, detunings and small parameters directly in the
slow flow, structural ones by re-deriving it along the range (:class:`RederivedFlow`).

The fixed points are those of the Cartesian modulation equations (p_j, q_j), regular at a_j = 0,
so trivial and single-mode branches need no special phase handling; a_j = √(p_j² + q_j²). Varying
an excitation frequency Ω moves each detuning σ_k = r_k·(ω, Ω) linearly; the coefficients of the
slow flow stay those of the analysed parameter set (the usual multiple-scales practice), unless
they depend on Ω (a sub- or superharmonic's Λ = F/(ω² − Ω²)): then the analysis is re-derived
along the range (:class:`RederivedFlow`). :func:`analysed_in_range` picks the analysed set inside
the range (``pendviz frequency-response`` and ``pendviz.periodic`` use it).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..asymptotics import VALIDITY_LIMIT, Asymptotic
from ..continuation import newton, on_plane, tangent
from ..errors import InputError
from ..models import Model
from ._continuation import Path, continue_branch
from ._curve import Branch, Point, ResponseCurve
from ._detection import branch_points, folds, hopf_points
from ._homotopy import MAX_PATHS
from ._seeds import both_ways, on_branch, seed_values, steady_states
from ._stability import stabilities
from ._systems import SlowFlowSystem, slow_flow_system


def analysed_in_range(model: Model, vary: str, values: Sequence[float] | np.ndarray) -> Model:
    """``model`` to derive a response curve's slow flow from: as given where its value of ``vary``
    lies in [min, max] of ``values``, else with ``vary`` at the range's middle. Derived at
    Duffing's default Ω = 1 for a 1/3 subharmonic's range about 3, the primary resonance was exact
    there and the analysis refused; and the analysis is the curve's reference (its modes, the
    reconstructed motion, the table of resonances).

    Parameters
    ----------
    model : Model
        The model as loaded.
    vary : str
        The parameter the curve varies.
    values : sequence of float
        The curve's range.

    Returns
    -------
    Model
        ``model``, or a copy with ``vary`` at the range's middle.
    """
    vals = np.asarray(values, dtype=float)
    if vary not in model.parameters or not vals.size or not np.all(np.isfinite(vals)):
        return model
    lo, hi = float(vals.min()), float(vals.max())
    return model if lo <= model.parameters[vary] <= hi else model.with_parameters(**{vary: 0.5 * (lo + hi)})


def _thin(path: Path, points: int) -> Path:
    """About ``points`` points evenly spaced in arclength, the first and last kept and, at each
    turn in λ, the path's point on either side of it (thinned past, a fold's tip was cut off:
    drawn short, and the comparison with exact orbits had no asymptotic orbit there)."""
    X = np.column_stack([np.array(path.x), np.array(path.lam)])
    if len(X) <= points:
        return path
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(X, axis=0), axis=1))])
    t = np.array([tangent[-1] for tangent in path.tangents])
    turns = np.flatnonzero(t[:-1] * t[1:] < 0)
    even = np.searchsorted(s, np.linspace(0, s[-1], points)).clip(0, len(X) - 1)
    keep = np.unique(np.concatenate([even, turns, turns + 1]))
    return Path([path.x[i] for i in keep], [path.lam[i] for i in keep], [path.tangents[i] for i in keep])


def _branch_from_path(sys: SlowFlowSystem, path: Path, kind: str, result: Asymptotic) -> Branch:
    xs = np.array(path.x)
    lam = np.array(path.lam)
    stab = stabilities(np.array([sys.J(x, l) for x, l in zip(xs, lam)]).reshape(len(xs), len(sys.variables), -1))
    amps = sys.amplitudes(xs)
    return Branch(
        kind,
        lam,
        {n: amps[:, j] for j, n in enumerate(sys.amplitude_names)},
        xs,
        np.array([s.stable_eigen for s in stab]),
        np.array([s.stable_rh for s in stab]),
        np.array([s.eigenvalues for s in stab]),
        result.validity(amps / 2),
    )


def frequency_response(
    result: Asymptotic,
    vary: str,
    values: Sequence[float] | np.ndarray,
    *,
    points: int = 400,
    max_branches: int = 24,
    all_solutions: bool = True,
    max_paths: int = MAX_PATHS,
) -> ResponseCurve:
    """Every branch of steady states of ``result``'s slow flow for ``vary`` in [min, max] of
    ``values``: the trivial branch or the branch continued from the linear response at the start,
    the branches leaving each branch point, and (``all_solutions``) every branch through a steady
    state at :data:`SEEDS` values spread over the range — all real roots of the fixed-point system
    there, by a total-degree homotopy — so detached branches and isolas are found too; stability by
    eigenvalues and Routh–Hurwitz; folds, Hopf points and branch points located on the branches.
    Phase-shifted copies of one response (the k copies of a 1/k subharmonic) count as one branch.
    A fixed-point system needing more than ``max_paths`` homotopy paths is not seeded (a warning
    says so: branches reached neither from the start nor from a branch point may then be missing).

    Parameters
    ----------
    result : Asymptotic
        The multiple-scales analysis whose slow flow is continued.
    vary : str
        The parameter varied: a model parameter or a detuning of the analysis.
    values : (N,) array_like
        Its range, [min, max] of these values.
    points : int
        Sets the continuation's step: about this many points across the range.
    max_branches : int
        The budget of branches.
    all_solutions : bool
        Seed branches from every steady state at :data:`SEEDS` values (isolas, detached branches).
    max_paths : int
        The budget of homotopy paths per seed value.

    Returns
    -------
    ResponseCurve
        Branches with their amplitudes (the coordinates' units), stability and eigenvalues, the
        folds, Hopf and branch points, and warnings for anything cut or missing.

    Examples
    --------
    >>> import pendviz
    >>> from pendviz.asymptotics import asymptotic
    >>> res = asymptotic(pendviz.load_model("duffing", alpha=0.1, mu=0.01, F=0.02), resonances=["Omega ≈ ω[x]"])
    >>> res.order, res.mode_names
    (3, ['x'])
    >>> curve = frequency_response(res, "Omega", (0.95, 1.08), points=120)
    >>> [round(p.value, 4) for p in curve.folds]  # the two folds of the hardening resonance
    [1.0382, 1.0265]
    >>> path = curve.save("curve.json")  # versioned JSON; curve.csv would be a table
    >>> [round(p.value, 4) for p in type(curve).load(path).folds]
    [1.0382, 1.0265]
    """
    if vary in result.model.parameters:
        result.model.check_sweep(vary, values)
    vals = np.asarray(values, dtype=float)
    if vals.size < 2 or not np.all(np.isfinite(vals)) or vals.min() == vals.max():
        raise InputError(f"range of {vary}: needs two different finite values; allowed: START:STOP:N with N >= 2")
    if not isinstance(points, int) or not 2 <= points <= MAX_POINTS:
        raise InputError(f"points={points!r} is out of range; allowed: an integer in [2, {MAX_POINTS:,}]")
    lo, hi = float(vals.min()), float(vals.max())
    sys = slow_flow_system(result, vary, lo, hi)
    step = (hi - lo) / max(points, 10)
    curve = ResponseCurve(
        vary, sys.variables, sys.amplitude_names, modes=result.mode_labels(), system=sys, model_id=result.model.id,
        parameters=dict(result.model.parameters), mode_names=list(result.mode_names),
        resonances=[r.relation for r in result.used],
    )  # fmt: skip
    paths: list[tuple[Path, str]] = [_first_path(sys, vary, lo, hi, np.linspace(lo, hi, max(points, 10)), step)]
    done = _switch_all(sys, curve, paths, 0, step, (lo, hi), max_branches)
    if all_solutions:
        _seed(sys, curve, paths, step, (lo, hi), max_branches, max_paths)
        _switch_all(sys, curve, paths, done, step, (lo, hi), max_branches)
    if len(paths) >= max_branches:
        curve.warnings.append(
            f"the curve reached its budget of {max_branches} branches: branches beyond them may be missing "
            "(raise max_branches)"
        )
    for full, kind in paths:
        if full.truncated:
            curve.warnings.append(
                f"a {kind} branch reached its budget of {len(full.x)} points at {vary} = {full.lam[-1]:.6g} before "
                "leaving the range: it is cut there (fewer points, N, give longer steps)"
            )
        branch = _branch_from_path(sys, _thin(full, points), kind, result)
        curve.branches.append(branch)
        if kind != "trivial":
            curve.points += folds(sys, full, lo, hi)
        curve.points += hopf_points(branch, len(sys.variables))
    _validity_note(curve)
    return curve


def _validity_note(curve: ResponseCurve) -> None:
    """Say where the curve leaves the validity of the expansion (it is drawn faded there)."""
    count = sum(int((b.validity >= VALIDITY_LIMIT).sum()) for b in curve.branches)
    if count:
        total = sum(len(b.values) for b in curve.branches)
        top = max(float(b.validity.max()) for b in curve.branches)
        curve.warnings.append(
            f"{count} of {total} points lie beyond the validity of the expansion (ρ ≥ {VALIDITY_LIMIT:g}, up to "
            f"{top:.3g}): the weakly nonlinear theory cannot be believed there (drawn faded)"
        )


def _switch_all(
    sys: SlowFlowSystem,
    curve: ResponseCurve,
    paths: list[tuple[Path, str]],
    done: int,
    step: float,
    bounds: tuple[float, float],
    max_branches: int,
) -> int:
    """Branch switching at every branch point of the paths from index ``done`` on (new paths
    included); returns how many paths are then done."""
    while done < len(paths) and len(paths) < max_branches:
        path, kind = paths[done]
        done += 1
        for _, xm, lm, direction in branch_points(sys, path, kind):
            starts = _switch(sys, paths, xm, lm, direction, step, bounds, max_branches)
            curve.points.append(_branch_point(sys, starts, xm, lm))
    return done


def _seed(
    sys: SlowFlowSystem,
    curve: ResponseCurve,
    paths: list[tuple[Path, str]],
    step: float,
    bounds: tuple[float, float],
    max_branches: int,
    max_paths: int,
) -> None:
    """Every steady state at the seed values that no path found so far holds, continued both ways."""
    budget = _branch_budget(step, *bounds)
    lams = seed_values(*bounds)
    try:
        found, failed = steady_states(sys, lams, max_paths)
    except InputError as e:
        curve.warnings.append(
            f"not seeded from all steady states ({e}): branches reached neither from the start of the range nor "
            "from a branch point may be missing"
        )
        return
    for lam, states in zip(lams, found):
        for x in states:
            if len(paths) >= max_branches:
                break  # the caller warns of the branch budget
            if not any(on_branch(sys, x, float(lam), p) for p, _ in paths):
                path = both_ways(sys, x, float(lam), bounds, step, budget)
                paths.append((path, "isola" if path.closed else "from all-solutions seed"))
    if failed:
        curve.warnings.append(
            f"{failed} homotopy paths failed before reaching a root at the seed values: a steady state may be missing"
        )


MAX_POINTS = 100_000
"""Budget of N, the points of a response curve across its range (raise it with ``points=`` only
knowing that each branch may take up to 20 N continuation steps)."""


def _branch_budget(step: float, lo: float, hi: float) -> int:
    """Continuation steps allowed per branch: 20 times the steps across the range, at least 20000."""
    return max(20_000, int(20 * (hi - lo) / step))


def _first_path(
    sys: SlowFlowSystem, vary: str, lo: float, hi: float, grid: np.ndarray, step: float
) -> tuple[Path, str]:
    """The trivial branch where x = 0 solves the slow flow all along, else the branch continued
    from the linear response at the start of the range."""
    n = len(sys.variables)
    zero = np.zeros(n)
    if all(np.abs(sys.F(zero, l)).max() < 1e-12 for l in (lo, 0.5 * (lo + hi), hi)):
        return Path(
            x=[zero.copy() for _ in grid], lam=list(grid), tangents=[np.eye(n + 1)[-1] for _ in grid]
        ), "trivial"
    try:
        guess = np.linalg.solve(sys.J(zero, lo), -sys.F(zero, lo))
    except np.linalg.LinAlgError:
        guess = zero
    x0 = newton(sys.F, sys.J, guess, lo)
    if x0 is None:
        raise InputError(f"no steady state found at {vary} = {lo:g} from the linear response")
    t0 = tangent(sys.J, sys.dlam, x0, lo, np.eye(n + 1)[-1])
    path = continue_branch(
        sys.F, sys.J, sys.dlam, x0, lo, t0, (lo, hi), step=step, max_points=_branch_budget(step, lo, hi),
        law=sys.law(lo, hi),
    )  # fmt: skip
    return path, "from linear"


def _switch(
    sys: SlowFlowSystem,
    paths: list[tuple[Path, str]],
    xm: np.ndarray,
    lm: float,
    direction: np.ndarray,
    step: float,
    bounds: tuple[float, float],
    max_branches: int,
) -> list[np.ndarray]:
    """Branch switching at a branch point: a start on either side along ``direction``, each
    continued as a new path unless it lies on a branch already found; returns the starts."""
    n = len(sys.variables)
    starts = []
    for sign in (1.0, -1.0):
        if len(paths) >= max_branches:
            break
        X0 = np.concatenate([xm, [lm]])
        found = on_plane(sys.F, sys.J, sys.dlam, X0 + sign * 5 * step * direction, direction)
        if found is None or _on_any(found, paths, 2 * step):
            continue
        starts.append(found)
        if any(on_branch(sys, found[:n], float(found[n]), p) for p, _ in paths):
            continue  # the mirror image of a branch just found (a pitchfork's phase copy): counted, not redrawn
        t1 = tangent(sys.J, sys.dlam, found[:n], found[n], sign * direction)
        budget = _branch_budget(step, *bounds)
        path = continue_branch(
            sys.F, sys.J, sys.dlam, found[:n], found[n], t1, bounds, step=step, max_points=budget, law=sys.law(*bounds)
        )
        paths.append((path, "from branch point"))
    return starts


def _branch_point(sys: SlowFlowSystem, starts: list[np.ndarray], xm: np.ndarray, lm: float) -> Point:
    """A pitchfork where the two new branches are mirror images (same amplitudes, same λ), as
    where a mode's phase symmetry breaks; otherwise a generic branch point."""
    n = len(sys.variables)
    mirror = (
        len(starts) == 2
        and abs(starts[0][n] - starts[1][n]) < 1e-6 * (1 + abs(lm))
        and np.allclose(sys.amplitudes(starts[0][:n]), sys.amplitudes(starts[1][:n]), rtol=1e-6, atol=1e-12)
    )
    amplitudes = dict(zip(sys.amplitude_names, sys.amplitudes(xm)[0].tolist()))
    return Point("pitchfork" if mirror else "branch point", lm, amplitudes)


def _on_any(X: np.ndarray, paths: list[tuple[Path, str]], radius: float) -> bool:
    """Whether (x, λ) = X lies within ``radius`` of a point of a branch already found."""
    for path, _ in paths:
        pts = np.column_stack([np.array(path.x), np.array(path.lam)])
        if np.min(np.linalg.norm(pts - X, axis=1)) < radius:
            return True
    return False


def backbone(result: Asymptotic, mode: str, amplitudes: Sequence[float]) -> np.ndarray:
    """Backbone curve of one mode: the frequency ω_j + β_j'(a) of its free, undamped single-mode
    oscillation at each amplitude a (modal, unit dominant coordinate), from the slow flow with
    every small parameter and every other amplitude zero.

    Parameters
    ----------
    result : Asymptotic
        A multiple-scales solution.
    mode : str
        The mode (its name in ``result.mode_names``).
    amplitudes : sequence of float
        Modal amplitudes a (the dominant coordinate's unit).

    Returns
    -------
    (N,) ndarray
        The free oscillation's frequency at each amplitude, rad per model time unit.
    """
    from ..asymptotics import CompiledSeries, monomials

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
        mono = monomials(v, flow.exps)
        s = complex(np.sum(flow.coef[keep] * mono[keep]))
        out.append(result.frequencies[j] + (s / (a / 2)).imag if a > 0 else result.frequencies[j])
    return np.array(out)
