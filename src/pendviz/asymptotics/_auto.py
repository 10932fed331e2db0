"""``resonances="auto"``: which near-resonances to declare, by the physics of the spectrum rather
than a fixed percentage.

A relation m·ω + k·Ω ≈ 0 drives its mode j (the one with the largest |m_j|·ω_j) at the combination
frequency ν = ω_j − σ/m_j. It is declared when the mode's detuning |σ/m_j| is below half the gap
between ν and the nearest *other* frequency at which the same source could drive the same mode
(the rivals: the other relations of the table among the same modes and excitations — super- and
subharmonics of a primary resonance, the other ratios of an internal one — within the
expansion's order): the excitation is then closer to this resonance than to any rival, and the
resonant slow flow — which contains the non-resonant one — is the better answer. A relation
further off than :data:`LIMIT` of the mode's frequency is never declared automatically.
"""

from __future__ import annotations

from collections.abc import Sequence

from ._resonance import Resonance

LIMIT = 0.15
"""…and declared only while its detuning stays below this fraction of the mode's frequency: the
resonant (soft-excitation) treatment errs by about |δ|/(2ω) in the linear response itself, so a
relation further off is better left to the non-resonant expansion (its small denominators are
then reported as warnings)."""

TABLE_WITHIN = 1.0
"""Relative detuning up to which relations are looked at as candidates and competitors."""


def resonance_weight(r: Resonance) -> int:
    """|m|₁ + |k|₁: the order of the terms that make the relation secular (2 for primary)."""
    return sum(abs(c) for c in (*r.modes.values(), *r.excitations.values()))


def _mode(r: Resonance, freqs: dict[str, float]) -> str:
    return max(r.modes, key=lambda n: abs(r.modes[n]) * freqs[n])


def _drive(r: Resonance, mode: str, freqs: dict[str, float]) -> float:
    """ν: the frequency at which ``r`` drives ``mode``."""
    return freqs[mode] - r.detuning / r.modes[mode]


def declared(table: Sequence[Resonance], freqs: dict[str, float], order: int) -> list[tuple[Resonance, str]]:
    """The relations of ``table`` that ``"auto"`` declares, closest first, each with the reason."""
    out = []
    for r in table:
        if resonance_weight(r) > order + 1:
            continue
        j = _mode(r, freqs)
        nu = _drive(r, j, freqs)
        delta = abs(r.detuning / r.modes[j])
        rivals = [
            (abs(_drive(o, j, freqs) - nu), o)
            for o in table
            if o is not r
            and j in o.modes
            and o.modes.keys() <= r.modes.keys()
            and o.excitations.keys() == r.excitations.keys()
            and resonance_weight(o) <= order + 1
        ]
        rivals = [(d, o) for d, o in rivals if d > 1e-9 * max(abs(nu), 1e-300)]
        if rivals:
            gap, nearest = min(rivals, key=lambda x: x[0])
            if delta < 0.5 * gap and delta < LIMIT * freqs[j]:
                out.append(
                    (
                        r,
                        f"the detuning of mode {j}, {delta:.4g}, is below half the gap {gap:.4g} between its drive "
                        f"frequency {nu:.6g} and the next one ({nearest.relation}, {_drive(nearest, j, freqs):.6g})",
                    )
                )
        elif delta < LIMIT * freqs[j]:
            out.append((r, f"the detuning of mode {j}, {delta:.4g}, is below {LIMIT:.0%} of its frequency (no rival)"))
    return out
