"""The forcing period of a model: the common period of its excitations (harmonic loads with a
non-zero amplitude and the pivot motion), when their frequencies are commensurate; and whether
orbits of some forcing periods can hold the multiple-scales motion."""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

import numpy as np

from ..asymptotics import excitation_frequencies
from ..errors import InputError
from ..models import Model

MAX_DENOMINATOR = 12
"""Frequency ratios are recognized as p/q with q up to this (within 1e-9 relative)."""


def base_frequency(model: Model) -> float:
    """The largest ω with every excitation frequency an integer multiple of it (rad per unit
    time); :class:`InputError` when the model is unforced or its frequencies are incommensurate.

    Parameters
    ----------
    model : Model
        A forced model.

    Returns
    -------
    float
        The common base frequency ω, rad per model time unit.
    """
    freqs = excitation_frequencies(model)
    if not freqs:
        raise InputError(
            f"model {model.id} has no excitation with a non-zero amplitude and frequency: its periodic "
            "motions are free oscillations of unknown period; allowed: a forced model (set an amplitude)"
        )
    names = list(freqs)
    f0 = freqs[names[0]]
    if len(names) == 1:
        return f0
    ratios = {}
    for n in names:
        r = Fraction(freqs[n] / f0).limit_denominator(MAX_DENOMINATOR)
        if abs(float(r) * f0 - freqs[n]) > 1e-9 * freqs[n]:
            listed = ", ".join(f"{k} = {v:g}" for k, v in freqs.items())
            raise InputError(
                f"the excitations of {model.id} have no common period ({listed}: {n}/{names[0]} is not a "
                f"ratio p/q with q <= {MAX_DENOMINATOR}); allowed: commensurate excitation frequencies"
            )
        ratios[n] = r
    lcm_den = math.lcm(*(r.denominator for r in ratios.values()))
    g = math.gcd(*(r.numerator * lcm_den // r.denominator for r in ratios.values()))
    return f0 * g / lcm_den


def forcing_period(model: Model, multiple: int = 1) -> float:
    """``multiple`` times the common period 2π/ω of the excitations (model time units).

    Parameters
    ----------
    model : Model
        A forced model.
    multiple : int
        How many common periods.

    Returns
    -------
    float
        ``multiple`` · 2π/ω, model time units.
    """
    return multiple * 2 * math.pi / base_frequency(model)


def period_mismatch(res: Any, asymptotic_curve: Any, vary: str, multiple: int) -> str | None:
    """Why orbits of ``multiple`` forcing periods cannot hold the multiple-scales motion, or None:
    a mode excited on some branch responds at k·Ω with k = p/q (its relations) and repeats only
    after q forcing periods (the 2:1 pendulum's swing at Ω/2: orbits of 1 period miss its
    swinging branch, and their comparison reads θ ≡ 0 against a swing)."""

    from ..steady import measured_frequency

    frequency = measured_frequency(res.model, vary)
    excited = {
        j
        for b in asymptotic_curve.branches
        for j, name in enumerate(asymptotic_curve.amplitude_names)
        if float(np.max(b.amplitudes[name], initial=0.0)) > 0
    }
    ratios = {j: k for j, k in res.response_ratios(frequency).items() if j in excited}
    need = math.lcm(*(k.denominator for k in ratios.values())) if ratios else 1
    if multiple % need == 0:
        return None
    slow = ", ".join(f"{res.mode_names[j]} at {frequency}·{k}" for j, k in ratios.items() if k.denominator > 1)
    return (
        f"the multiple-scales motion repeats only after {need} forcing periods ({slow}): orbits of {multiple} "
        f"cannot follow it and its branches are not found here; allowed: multiple={need} (--multiple {need})"
    )
