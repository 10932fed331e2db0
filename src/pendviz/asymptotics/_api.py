"""``pendviz.asymptotic``: the multiple-scales analysis of a model, from its derived equations to
the modulation equations and the approximate solution."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ..errors import InputError
from ..models import Model
from ..solve import Trajectory
from ._auto import TABLE_WITHIN, declared, resonance_weight
from ._cache import derivation_key, junction_direction, load_cached, store_cached
from ._expand import expand, frequency_aliases, frequency_basis
from ._msm import Lattice, multiple_scales
from ._ordering import (
    as_resonance,
    default_ordering,
    parse_relation,
    resolve_ordering,
    small_parameters,
    unit_modes,
    unperturbed_modes,
    vector_of,
)
from ._resonance import Resonance, excitation_frequencies, mode_names
from ._resonance import resonances as find_resonances
from ._result import Asymptotic

ORDERS = (2, 3, 4, 5)


def asymptotic(
    model: Model,
    *,
    resonances: str | Sequence[str | Resonance] = "auto",
    order: int = 3,
    ordering: str | Mapping[str, int] | None = None,
    weights: Mapping[str, int] | None = None,
    within: float = 0.1,
    use_cache: bool = True,
    over: tuple[str, Sequence[float]] | None = None,
) -> Asymptotic:
    """Multiple scales for ``model`` about its equilibrium.

    Parameters
    ----------
    model : Model
        Any pendviz model with a stable equilibrium; a massless junction is eliminated order by
        order from its balance (algebraic, or first-order with junction dampers).
    resonances : str or sequence of str or Resonance
        ``"auto"`` declares every near-resonance whose mode detuning is below half the
        gap to the next frequency that could drive the same mode (see :mod:`._auto`; the
        reason is kept in :attr:`Asymptotic.reasons`), closest first, as long as they stay
        independent in their mode parts (at most one modified phase per mode, so a Cartesian
        form exists); ``"none"`` or ``[]`` the
        non-resonant case; or relations such as ``"Omega ≈ ω[x]"``, ``"ω[xi] = 2·ω[phi]"``, or
        :class:`Resonance` objects of :func:`resonances`.
    order : int
        Expansion order, 2 to 5 (3: cubic nonlinearities and three time scales).
    ordering : str or mapping, optional
        ``None``/``"modal"`` (exact linear modes, damping and excitations ordered from
        the resonances), ``"paper"`` (the seed paper's ordering its model definition carries, :attr:`Model.paper_ordering`;
        its resonances too unless given), or weights to override (parameter → weight ≥ 1). A
        weight on a structural parameter (inertia, coupling, stiffness group) makes it a
        perturbation: the modes are then those of the linear system without it.
    weights : mapping of str to int, optional
        Weights applied on top of ``ordering`` (e.g. ``ordering="paper"`` with one change).
    within : float
        Relative detuning up to which near-resonances are listed in the table.
    use_cache : bool
        Reuse a solution cached on disk for the same model, values and options.
    over : (str, sequence of float), optional
        (parameter, values): with ``"auto"``, declare what qualifies at *any* of these
        values (a response curve's range), so the relations hold across the whole range.

    Returns
    -------
    Asymptotic
        The modes, the ordering, the modulation equations in complex, polar and Cartesian forms,
        the approximate solution and its validity (``.text()``, ``.to_dict()``, ``.latex()``).
    """
    if order not in ORDERS:
        raise InputError(f"order={order!r} is not supported; allowed: {', '.join(map(str, ORDERS))}")
    ordering, resonances, label = resolve_ordering(model, ordering, resonances)
    if weights:
        ordering = {**(ordering or {}), **weights}
    small = small_parameters(model)
    values = {**model.parameters, **model.derived}
    q0, T, freqs, names, normalize = _expansion_modes(model, ordering or {}, small, values)
    table = find_resonances(model, within=within, frequencies=freqs, modes=names)
    reasons: dict[str, str] = {}
    basis_names = list(frequency_basis(model))
    aliases = frequency_aliases(model)
    used, vectors = _declare(model, resonances, freqs, names, order, over, reasons, basis_names, aliases)
    chosen = _weights(used, vectors, small, ordering or {}, order, names, basis_names, aliases)
    chosen = {k: w for k, w in chosen.items() if values.get(k, 0.0) != 0.0}
    key = derivation_key(model, order, chosen, vectors)
    scales = load_cached(key) if use_cache else None
    if scales is None:
        try:
            ex = expand(model, T, q0, chosen, order, junction=junction_direction(model), normalize=normalize)
            scales = multiple_scales(ex, freqs, vectors, order, names)
        except (ValueError, KeyError) as e:  # what the model or the ordering does not allow, in one line
            raise InputError(f"model {model.id}: {str(e).strip(chr(39))}") from None
        if use_cache:
            store_cached(key, scales)
    return Asymptotic(
        model,
        order,
        {k: chosen[k] for k in scales.small},
        T,
        names,
        freqs,
        q0,
        table,
        used,
        scales,
        list(scales.warnings) + _alias_notes(aliases),
        ordering_label=label,
        reasons={r.relation: reasons[r.relation] for r in used if r.relation in reasons},
        cache_key=key if use_cache else None,
    )


def _alias_notes(aliases: Mapping[str, tuple[str, int]]) -> list[str]:
    """What the analysis says of each excitation expressed through another's frequency."""
    return [
        f"{a} = {'' if k == 1 else f'{k}·'}{b}: the excitation at {a} is expressed through {b} in the expansion "
        f"(a resonance with {b} keeps both; varying {b} moves both)"
        for a, (b, k) in aliases.items()
    ]


def _declare(
    model: Model,
    resonances: str | Sequence[str | Resonance],
    freqs: np.ndarray,
    names: list[str],
    order: int,
    over: tuple[str, Sequence[float]] | None,
    reasons: dict[str, str],
    basis_names: list[str],
    aliases: Mapping[str, tuple[str, int]],
) -> tuple[list[Resonance], list[np.ndarray]]:
    """The declared relations and their vectors over (modes, basis frequencies)."""
    exc = {**frequency_basis(model), **excitation_frequencies(model)}
    auto = isinstance(resonances, str) and resonances == "auto"
    rivals: list[Resonance] = []
    if auto:
        candidates, rivals = _auto_candidates(model, freqs, names, order, over, reasons, exc)
    else:
        candidates = _candidates(resonances, names, dict(zip(names, freqs)), exc)
    return _independent(candidates, names, basis_names, auto, aliases, rivals)


def _auto_candidates(
    model: Model,
    freqs: np.ndarray,
    names: list[str],
    order: int,
    over: tuple[str, Sequence[float]] | None,
    reasons: dict[str, str],
    exc: dict[str, float],
) -> tuple[list[Resonance], list[Resonance]]:
    """What ``"auto"`` declares at the model's values, or at any of ``over``'s (the strongest —
    lowest order |m|₁ + |k|₁ — first, then the closest), with the reasons filled in; and the
    rivals: the relations of the table it does not declare, which the declared ones must not imply."""
    fmap = dict(zip(names, freqs))
    models = [model]
    if over is not None and over[0] in model.parameters:
        grid = np.asarray(over[1], dtype=float)
        pick = np.unique(np.linspace(0, len(grid) - 1, min(len(grid), 9)).round().astype(int))
        models = [model.with_parameters(**{over[0]: float(grid[i])}) for i in pick]
    best: dict[str, Resonance] = {}
    name = over[0] if over is not None else ""
    table = find_resonances(model, within=TABLE_WITHIN, frequencies=freqs, modes=names)
    for m in models:
        wide = table if m is model else find_resonances(m, within=TABLE_WITHIN, frequencies=freqs, modes=names)
        for r, why in declared(wide, fmap, order):
            if r.relation not in best or r.relative < best[r.relation].relative:
                best[r.relation] = r
                reasons[r.relation] = why + (f" (at {name} = {m.parameters[name]:g})" if m is not model else "")
    out = [
        as_resonance(r.modes, r.excitations, fmap, exc) if r.excitations.keys() <= exc.keys() else r
        for r in best.values()
    ]
    rivals = [r for r in table if r.relation not in best and resonance_weight(r) <= order + 1]
    return sorted(out, key=lambda r: (resonance_weight(r), r.relative)), rivals


def _expansion_modes(
    model: Model, ordering: Mapping[str, int], small: Mapping[str, str], values: Mapping[str, float]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str], np.ndarray | None]:
    """(q0, mode matrix, frequencies, mode names, modal normalization) of the expansion: the
    exact linear modes, or with structural small parameters those of the system without them."""
    structural = {k: v for k, v in ordering.items() if k not in small}
    for k in structural:
        if k not in values:
            raise InputError(
                f"ordering: {k!r} is not a small parameter of {model.id}; allowed: "
                f"{', '.join(small) or 'none'}, or any parameter as a structural perturbation"
            )
    if structural and getattr(model, "massless_junction", False):
        raise InputError("structural small parameters are not supported with a massless junction")
    normalize = None
    if structural:
        q0 = model.equilibrium()
        T, freqs, normalize, names = unperturbed_modes(model, q0, structural)
    else:
        q0, T, freqs = unit_modes(model)
        names = mode_names(model)
    if np.any(freqs <= 0):
        raise InputError(
            f"model {model.id}: the equilibrium is not stable (ω² = {np.round(np.sign(freqs) * freqs**2, 6)}); "
            "multiple scales needs oscillatory linear modes"
        )
    return q0, T, freqs, names, normalize


def _candidates(
    resonances: str | Sequence[str | Resonance], names: list[str], fmap: dict[str, float], exc: dict[str, float]
) -> list[Resonance]:
    """The resonances asked for: none, or the given relations."""
    if isinstance(resonances, str):
        if resonances in ("none", ""):
            return []
        return [as_resonance(*parse_relation(x, names, list(exc)), fmap, exc) for x in resonances.split(";")]
    return [
        x if isinstance(x, Resonance) else as_resonance(*parse_relation(str(x), names, list(exc)), fmap, exc)
        for x in resonances
    ]


def _independent(
    candidates: Sequence[Resonance],
    names: list[str],
    basis_names: list[str],
    auto: bool,
    aliases: Mapping[str, tuple[str, int]],
    rivals: Sequence[Resonance] = (),
) -> tuple[list[Resonance], list[np.ndarray]]:
    """The candidates kept (independent relations; with ``auto`` also independent in their mode
    parts) and their integer vectors over (modes, excitation frequencies)."""
    for r in candidates:
        for k in r.excitations:
            if aliases.get(k, (k, 1))[0] not in basis_names:
                raise InputError(f"resonance {r.relation!r}: {k} does not drive the equations")
    used: list[Resonance] = []
    vectors: list[np.ndarray] = []
    for r in candidates:
        v = vector_of(r, names, basis_names, aliases)
        if any(np.array_equal(v, w) for w in vectors):
            continue  # the same relation through a shared frequency (an alias): already declared
        trial = np.array(vectors + [v])
        modal = trial[:, : len(names)]
        if np.linalg.matrix_rank(trial) == len(trial) and (not auto or np.linalg.matrix_rank(modal) == len(trial)):
            if auto and _implies(trial, [vector_of(o, names, basis_names, aliases) for o in rivals]):
                continue  # with the others it would make a far-from-resonant relation secular
            used.append(r)
            vectors.append(v)
        elif not auto:
            raise InputError(f"resonance {r.relation!r} depends on the others declared; declare independent relations")
    return used, vectors


def _implies(relations: np.ndarray, others: list[np.ndarray]) -> bool:
    """Whether the integer lattice of ``relations`` holds any of ``others``."""
    lattice = Lattice(list(relations), relations.shape[1])
    return any(lattice.coordinates(v) is not None for v in others if v.any())


def _weights(
    used: Sequence[Resonance],
    vectors: list[np.ndarray],
    small: Mapping[str, str],
    ordering: Mapping[str, int],
    order: int,
    names: list[str],
    basis_names: list[str],
    aliases: Mapping[str, tuple[str, int]],
) -> dict[str, int]:
    """The ordering weights: the default from the resonances (an excitation resonant with a mode
    not at first order), then the given weights."""
    weights = default_ordering(used, small, order)
    lattice = Lattice(vectors, len(names) + len(basis_names))
    for name, owner in small.items():
        owner, multiple = aliases.get(owner, (owner, 1))
        if weights.get(name) == 1 and owner in basis_names:
            ef = np.zeros(len(names) + len(basis_names), dtype=int)
            ef[len(names) + basis_names.index(owner)] = multiple
            for j in range(len(names)):
                ej = np.zeros_like(ef)
                ej[j] = 1
                if lattice.coordinates(ef - ej) is not None or lattice.coordinates(ef + ej) is not None:
                    weights[name] = min(2, order)  # resonant with a mode: not at first order
    for k, v in ordering.items():
        if not isinstance(v, (int, np.integer)) or not 1 <= int(v) <= order:
            raise InputError(f"ordering: {k}={v!r} is not allowed; allowed: an integer weight in [1, {order}]")
        weights[k] = int(v)
    return weights


def accuracy(approx: Trajectory, run: Trajectory) -> dict[str, dict[str, float]]:
    """RMS and max error of an approximate run against a numerical one on the same grid, per
    coordinate, and relative to the numerical run's RMS deviation from its mean.

    Parameters
    ----------
    approx : Trajectory
        The approximate solution.
    run : Trajectory
        The numerical run on the same times.

    Returns
    -------
    dict
        Coordinate → ``{"rms", "max", "relative_rms"}``.
    """
    n = min(len(approx), len(run))
    if n == 0:
        return {}
    out: dict[str, dict[str, float]] = {}
    for i, c in enumerate(run.coordinates):
        err = approx.q[:n, i] - run.q[:n, i]
        ref = run.q[:n, i] - run.q[:n, i].mean()
        rms_ref = float(np.sqrt(np.mean(ref**2))) or math.nan
        rms = float(np.sqrt(np.mean(err**2)))
        out[c] = {"rms": rms, "max": float(np.abs(err).max()), "relative_rms": rms / rms_ref}
    return out
