"""Near-resonances of a model up to third order: integer relations m·ω + k·Ω ≈ 0 between the
linear natural frequencies ω and the excitation frequencies Ω (harmonic loads and pivot motion),
with |m|₁ + |k|₁ ≤ 4 — the relations that quadratic and cubic terms of a multiple-scales expansion
to third order can make secular."""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..models import Model


@dataclass(frozen=True)
class Resonance:
    """One near-resonance.

    Attributes
    ----------
    kind
        "primary", "superharmonic", "subharmonic", "principal parametric",
        "internal 1:1", "internal 2:1", "internal 3:1" or "combination".
    relation
        text, e.g. ``"Omega ≈ ω[xi]"`` or ``"ω[xi] ≈ 2·ω[phi]"``.
    modes
        coefficient of each mode (by its dominant coordinate) on the left minus right.
    excitations
        coefficient of each excitation frequency.
    detuning
        σ = left − right, in the model's frequency unit.
    relative
        |σ| over the largest frequency in the relation.
    """

    kind: str
    relation: str
    modes: dict[str, int]
    excitations: dict[str, int]
    detuning: float
    relative: float


def mode_names(model: Model) -> list[str]:
    """Each linear mode named by the coordinate that holds most of its kinetic energy
    (v_i (M0 v)_i), each coordinate used once.

    Parameters
    ----------
    model : Model
        The model.

    Returns
    -------
    list of str
        A coordinate name per linear mode, in the order of the linearization's modes.
    """
    lin = model.linearization()
    return names_by_share(lin.modes, model.mass_matrix(0.0, lin.q0), model.coordinates)


def names_by_share(modes: np.ndarray, mass: np.ndarray, coordinates: Sequence[str]) -> list[str]:
    """Each mode (a column) named by the coordinate with the largest share v_i (M v)_i of its
    kinetic energy, each coordinate used once."""
    names: list[str] = []
    for j in range(modes.shape[1]):
        v = modes[:, j]
        for i in np.argsort(-np.abs(v * (mass @ v))):
            if coordinates[i] not in names:
                names.append(str(coordinates[i]))
                break
    return names


def excitation_frequencies(model: Model) -> dict[str, float]:
    """Frequencies of the harmonic loads (non-zero amplitude) and of the pivot motion, by
    parameter name.

    Parameters
    ----------
    model : Model
        The model.

    Returns
    -------
    dict of str to float
        Frequency parameter → its value, rad per model time unit.
    """
    values = {**model.parameters, **model.derived}
    out: dict[str, float] = {}
    for e in model.excitations:
        if values.get(e.amplitude, 0.0) != 0.0 and values.get(e.frequency, 0.0) > 0:
            out[e.frequency] = float(values[e.frequency])
    pivot = model.metadata["pivot"]
    if any(values.get(a, 0.0) for a in pivot["parameters"]):
        for f in pivot.get("frequencies", []):
            if values.get(f, 0.0) > 0:
                out[f] = float(values[f])
    return out


def resonance_kind(m: dict[str, int], k: dict[str, int]) -> str:
    mm = sorted((abs(v) for v in m.values() if v), reverse=True)
    kk = sorted((abs(v) for v in k.values() if v), reverse=True)
    if not kk:
        if mm == [1, 1]:
            return "internal 1:1"
        if mm == [2, 1]:
            return "internal 2:1"
        if mm == [3, 1]:
            return "internal 3:1"
        return "combination"
    if len(kk) == 1 and len(mm) == 1:
        if kk[0] == 1 and mm[0] == 1:
            return "primary"
        if kk[0] == 1 and mm[0] == 2:
            return "principal parametric"
        if kk[0] == 1 and mm[0] == 3:
            return "subharmonic"
        if kk[0] in (2, 3) and mm[0] == 1:
            return "superharmonic"
    return "combination"


def _side(terms: list[tuple[int, str]]) -> str:
    parts = [(f"{c}·" if c != 1 else "") + name for c, name in terms]
    return " + ".join(parts) if parts else "0"


def resonance_text(m: dict[str, int], k: dict[str, int]) -> str:
    left = [(v, n) for n, v in k.items() if v > 0] + [(v, f"ω[{n}]") for n, v in m.items() if v > 0]
    right = [(-v, n) for n, v in k.items() if v < 0] + [(-v, f"ω[{n}]") for n, v in m.items() if v < 0]
    return f"{_side(left)} ≈ {_side(right)}"


@functools.cache
def _relations(count: int, modes: int) -> np.ndarray:
    """Every coefficient vector (m, k) of a relation over ``modes`` mode frequencies and
    ``count − modes`` excitation frequencies: entries in −3 … 3, |m|₁ + |k|₁ from 2 to 4, at least
    one mode, its first nonzero entry positive and the entries coprime (one sign and reduced form
    per relation), at most one excitation; (relations, count), in ``itertools.product`` order."""
    rows = []
    for coeffs in itertools.product(range(-3, 4), repeat=count):
        total = sum(abs(c) for c in coeffs)
        if total < 2 or total > 4 or not any(coeffs[:modes]):
            continue
        first = next(c for c in coeffs if c)
        if first < 0 or math.gcd(*[abs(c) for c in coeffs if c]) != 1:
            continue
        if sum(1 for c in coeffs[modes:] if c) > 1:
            continue
        rows.append(coeffs)
    return np.array(rows, dtype=float).reshape(len(rows), count)


def resonances(
    model: Model,
    *,
    within: float = 0.1,
    frequencies: Sequence[float] | np.ndarray | None = None,
    modes: Sequence[str] | None = None,
) -> list[Resonance]:
    """Every relation m·ω + k·Ω ≈ 0 (|m|₁ + |k|₁ ≤ 4, at least one mode) whose detuning is within
    ``within`` of the largest frequency involved, closest first. ``frequencies`` and ``modes``
    replace the model's linear frequencies and mode names (e.g. a paper's unperturbed ones).

    Parameters
    ----------
    model : Model
        The model.
    within : float
        Relative detuning kept.
    frequencies : (n,) array_like, optional
        Mode frequencies to use instead of the linear ones.
    modes : sequence of str, optional
        Their names.

    Returns
    -------
    list of Resonance
        Each relation with its detuning, closest first.
    """
    freqs = model.natural_frequencies() if frequencies is None else np.asarray(frequencies, dtype=float)
    modes = mode_names(model) if modes is None else list(modes)
    exc = excitation_frequencies(model)
    names = modes + list(exc)
    values = np.concatenate([freqs, np.array(list(exc.values()))])
    found: dict[tuple[int, ...], Resonance] = {}
    table = _relations(len(names), len(modes))
    sigmas = table @ values
    scales = np.max(np.abs(table) * values, axis=1, initial=0.0)
    with np.errstate(invalid="ignore"):
        near = np.flatnonzero((scales > 0) & (np.abs(sigmas) <= within * scales))
    for row in near:
        coeffs = tuple(int(c) for c in table[row])
        k_part = coeffs[len(modes) :]
        sigma, scale = float(np.dot(coeffs, values)), float(scales[row])
        # write it as "excitations/ larger side ≈ the rest", with σ = left − right
        m = {n: int(c) for n, c in zip(modes, coeffs[: len(modes)]) if c}
        k = {n: int(c) for n, c in zip(exc, k_part) if c}
        if k and next(iter(k.values())) < 0:
            m, k, sigma = {n: -v for n, v in m.items()}, {n: -v for n, v in k.items()}, -sigma
        found[coeffs] = Resonance(resonance_kind(m, k), resonance_text(m, k), m, k, sigma, abs(sigma) / scale)
    return sorted(found.values(), key=lambda r: r.relative)
