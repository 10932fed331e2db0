"""Orderings and resonance relations: parsing declared relations, the small parameters and their
default weights, the paper orderings the model definitions carry, and the modes the expansion uses."""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence

import numpy as np

from ..errors import InputError
from ..models import Model
from ._expand import expand, linear_part
from ._resonance import Resonance, names_by_share, resonance_kind, resonance_text


def unit_modes(model: Model) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    lin = model.linearization()
    T = lin.modes.copy()
    for j in range(T.shape[1]):
        T[:, j] /= T[int(np.argmax(np.abs(T[:, j]))), j]
    return lin.q0, T, lin.frequencies


_TERM = re.compile(r"^\s*(\d*)\s*[*·]?\s*(.+?)\s*$")


def parse_relation(
    text: str, modes: Sequence[str], excitations: Sequence[str]
) -> tuple[dict[str, int], dict[str, int]]:
    """``"Omega ≈ omega[x]"``, ``"ω[xi] = 2*ω[phi]"`` → (mode coefficients, excitation coefficients).

    Parameters
    ----------
    text : str
        The relation.
    modes : sequence of str
        The mode names ``ω[...]`` may name.
    excitations : sequence of str
        The excitation frequencies it may name.

    Returns
    -------
    tuple of dict
        Mode → coefficient, excitation → coefficient; :class:`InputError` for a bad relation.
    """
    parts = re.split(r"≈|==|=|~", text)
    if len(parts) != 2:
        raise InputError(f"resonance {text!r} is not a relation; allowed: e.g. 'Omega ≈ ω[x]' or 'ω[a] = 2·ω[b]'")
    m: dict[str, int] = {}
    k: dict[str, int] = {}
    for sign, side in ((1, parts[0]), (-1, parts[1])):
        for term in re.split(r"\+", side.replace("-", "+-")):
            term = term.strip()
            if not term or term == "0":
                continue
            s = sign
            if term.startswith("-"):
                s, term = -s, term[1:]
            match = _TERM.match(term)
            assert match is not None
            c = int(match.group(1) or 1) * s
            name = match.group(2)
            mode = re.fullmatch(r"(?:ω|omega|w)\[(.+)\]", name)
            if mode:
                if mode.group(1) not in modes:
                    raise InputError(
                        f"resonance {text!r}: mode {mode.group(1)!r} is unknown; allowed: "
                        + ", ".join(f"ω[{x}]" for x in modes)
                    )
                m[mode.group(1)] = m.get(mode.group(1), 0) + c
            elif name in excitations:
                k[name] = k.get(name, 0) + c
            else:
                raise InputError(
                    f"resonance {text!r}: {name!r} is neither a mode nor an excitation "
                    f"frequency of the model; allowed: " + ", ".join([f"ω[{x}]" for x in modes] + list(excitations))
                )
    if not any(m.values()):
        raise InputError(f"resonance {text!r} involves no mode")
    return {a: b for a, b in m.items() if b}, {a: b for a, b in k.items() if b}


def as_resonance(m: dict[str, int], k: dict[str, int], freqs: dict[str, float], exc: dict[str, float]) -> Resonance:
    sigma = sum(c * freqs[n] for n, c in m.items()) + sum(c * exc[n] for n, c in k.items())
    scale = max([abs(c) * freqs[n] for n, c in m.items()] + [abs(c) * exc[n] for n, c in k.items()])
    return Resonance(resonance_kind(m, k), resonance_text(m, k), m, k, sigma, abs(sigma) / scale if scale else 0.0)


def vector_of(
    res: Resonance, modes: Sequence[str], exc: Sequence[str], aliases: Mapping[str, tuple[str, int]] | None = None
) -> np.ndarray:
    """The relation over (modes, basis frequencies), an alias k·W counted as k times W."""
    alias = aliases or {}
    k = [
        sum(
            c * alias.get(name, (name, 1))[1]
            for name, c in res.excitations.items()
            if alias.get(name, (name, 1))[0] == n
        )
        for n in exc
    ]
    return np.array([res.modes.get(n, 0) for n in modes] + k, dtype=int)


def small_parameters(model: Model) -> dict[str, str]:
    """Small parameter → what it belongs to: "damping", or the excitation frequency it drives."""
    out: dict[str, str] = {}
    for n, p in model.parameter_info.items():
        if p.role == "damping":
            out[n] = "damping"
    for e in model.excitations:
        out[e.amplitude] = e.frequency
    pivot = model.metadata["pivot"]
    freqs = pivot.get("frequencies", [])
    for n in pivot["parameters"]:
        out[n] = freqs[0] if freqs else "pivot"
    for n, p in model.parameter_info.items():
        if p.role == "forcing" and n not in out:
            out[n] = "forcing"
    return out


def default_ordering(used: Sequence[Resonance], small: Mapping[str, str], order: int) -> dict[str, int]:
    """Ordering weights: damping at ε^(s−1) and each excitation at the weakest order that still
    makes its resonance secular at ε^s, where s = 2 with a quadratic internal resonance and 3
    otherwise (weak, non-resonant excitations at ε^s)."""
    quadratic = any(not r.excitations and sum(abs(c) for c in r.modes.values()) == 3 for r in used)
    s = min(order, 2 if quadratic else 3)
    out: dict[str, int] = {}
    for name, owner in small.items():
        if owner == "damping":
            out[name] = max(1, s - 1)
            continue
        w = s
        for r in used:
            k = abs(r.excitations.get(owner, 0))
            if k:
                m = sum(abs(c) for c in r.modes.values())
                w = min(w, max(1, (s - m + 1) // k))
        out[name] = w
    return out


def unperturbed_modes(
    model: Model, q0: np.ndarray, structural: Mapping[str, int]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Modes, frequencies, modal masses and names of the linear part without the structural
    small parameters (a paper's "uncoupled" system)."""
    from scipy.linalg import eigh

    ex = expand(model, np.eye(model.n), q0, {k: 1 for k in structural}, 1, normalize=np.ones(model.n))
    Mm, Cm, Km = linear_part(ex)
    w2, vecs = eigh((Km + Km.T) / 2, (Mm + Mm.T) / 2)
    if np.any(w2 <= 0):
        raise InputError(f"model {model.id}: without {', '.join(structural)} the linear system is not oscillatory")
    T = vecs.copy()
    for j in range(T.shape[1]):
        T[:, j] /= T[int(np.argmax(np.abs(T[:, j]))), j]
    return T, np.sqrt(w2), np.diag(T.T @ Mm @ T), names_by_share(T, Mm, model.coordinates)


def resolve_ordering(
    model: Model, ordering: str | Mapping[str, int] | None, resonances: str | Sequence[str | Resonance]
) -> tuple[dict[str, int] | None, str | Sequence[str | Resonance], str]:
    """(weights or None, resonances, label) for ``ordering``: ``None``/``"modal"``, ``"paper"``
    (the model definition's :class:`pendviz.mechanics.PaperOrdering`, with its resonances unless
    given) or a dict of weights."""
    if not isinstance(ordering, str):
        return (dict(ordering) if ordering is not None else None), resonances, "modal"
    if ordering == "modal":
        return None, resonances, "modal"
    if ordering != "paper":
        raise InputError(f"ordering={ordering!r} is unknown; allowed: 'modal', 'paper' or a dict of weights")
    paper = model.paper_ordering
    if paper is None:
        why = f" ({model.no_paper_ordering})" if model.no_paper_ordering else ""
        raise InputError(
            f"ordering='paper': no printed ordering is known for {model.id}{why}; allowed: "
            "'modal', a dict of weights, or 'paper' for a model whose definition has one (trbp)"
        )
    if isinstance(resonances, str) and resonances == "auto":
        resonances = list(paper.resonances)
    return dict(paper.weights), resonances, "paper: " + paper.source
