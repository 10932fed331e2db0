"""Truncated Fourier–polynomial series: sums of c · x^m · exp(i ν·w t) with complex c, integer
exponent vectors m over a list of variables and integer frequency vectors ν over a list of
frequencies w.

A series is a plain dict ``{(nu, m): c}``. Products are truncated at a total weight (a weight per
variable; the weight of a monomial is ``m · weights``), which makes the series the jets of a
multivariate Taylor expansion: evaluating an expression tree in them gives its Taylor polynomial
without symbolic differentiation.
"""

from __future__ import annotations

import cmath
import math
from collections.abc import Iterable, Sequence

Key = tuple[tuple[int, ...], tuple[int, ...]]
Series = dict[Key, complex]

PRUNE = 1e-13
"""Coefficients below this fraction of the largest one of a result are dropped (round-off of
cancellations such as cos² + sin² − 1)."""


def zero_key(nfreq: int, nvar: int) -> Key:
    return (0,) * nfreq, (0,) * nvar


def constant(value: complex, nfreq: int, nvar: int) -> Series:
    return {zero_key(nfreq, nvar): complex(value)} if value != 0 else {}


def variable(index: int, nfreq: int, nvar: int, coefficient: complex = 1.0) -> Series:
    m = [0] * nvar
    m[index] = 1
    return {((0,) * nfreq, tuple(m)): complex(coefficient)}


def harmonic(nu: Sequence[int], nvar: int) -> Series:
    """exp(i ν·w t)."""
    return {(tuple(nu), (0,) * nvar): 1.0 + 0j}


def add(*terms: Series) -> Series:
    out: Series = {}
    for s in terms:
        for k, c in s.items():
            out[k] = out.get(k, 0) + c
    return prune(out)


def scale(s: Series, factor: complex) -> Series:
    if factor == 0:
        return {}
    return {k: c * factor for k, c in s.items()}


def prune(s: Series, rel: float = PRUNE) -> Series:
    if not s:
        return s
    top = max(abs(c) for c in s.values())
    cut = rel * top
    return {k: c for k, c in s.items() if abs(c) > cut}


def weight(m: tuple[int, ...], weights: Sequence[float]) -> float:
    return sum(e * w for e, w in zip(m, weights) if e)


def mul(a: Series, b: Series, weights: Sequence[float] | None = None, limit: float = math.inf) -> Series:
    """a·b, keeping monomials of weight ≤ ``limit``."""
    if not a or not b:
        return {}
    out: Series = {}
    if weights is None or limit == math.inf:
        for (na, ma), ca in a.items():
            for (nb, mb), cb in b.items():
                k = (tuple(x + y for x, y in zip(na, nb)), tuple(x + y for x, y in zip(ma, mb)))
                out[k] = out.get(k, 0) + ca * cb
        return prune(out)
    wb = sorted(((weight(mb, weights), (nb, mb), cb) for (nb, mb), cb in b.items()), key=lambda x: x[0])
    for (na, ma), ca in a.items():
        wa = weight(ma, weights)
        if wa > limit + 1e-9:
            continue
        for w2, (nb, mb), cb in wb:
            if wa + w2 > limit + 1e-9:
                break
            k = (tuple(x + y for x, y in zip(na, nb)), tuple(x + y for x, y in zip(ma, mb)))
            out[k] = out.get(k, 0) + ca * cb
    return prune(out)


def split_constant(s: Series) -> tuple[complex, Series]:
    """The constant term (no frequency, no variable) and the rest."""
    c = 0j
    rest: Series = {}
    for k, v in s.items():
        if not any(k[0]) and not any(k[1]):
            c += v
        else:
            rest[k] = v
    return c, rest


def _power_series(
    rest: Series, coefficients: Iterable[complex], weights: Sequence[float], limit: float, nfreq: int, nvar: int
) -> Series:
    """Σ_k coefficients[k] · rest^k, truncated (``rest`` must have no weight-0 term)."""
    if any(weight(m, weights) <= 1e-12 for (_, m) in rest):
        raise ValueError("a series of a non-small quantity (weight-0 term) cannot be truncated")
    out: Series = {}
    power = constant(1.0, nfreq, nvar)
    for k, ck in enumerate(coefficients):
        if k > 0:
            power = mul(power, rest, weights, limit)
            if not power:
                break
        if ck != 0:
            for key, v in power.items():
                out[key] = out.get(key, 0) + ck * v
    return prune(out)


def _max_power(rest: Series, weights: Sequence[float], limit: float) -> int:
    if not rest:
        return 0
    lowest = min(weight(m, weights) for (_, m) in rest)
    return math.floor(limit / lowest + 1e-9) if lowest > 0 else 0


def expi(s: Series, weights: Sequence[float], limit: float, nfreq: int, nvar: int) -> Series:
    """exp(i·s) for a series ``s`` without frequencies."""
    c, rest = split_constant(s)
    kmax = _max_power(rest, weights, limit)
    coeffs = [(1j) ** k / math.factorial(k) for k in range(kmax + 1)]
    return scale(_power_series(rest, coeffs, weights, limit, nfreq, nvar), cmath.exp(1j * c))


def power(s: Series, exponent: float, weights: Sequence[float], limit: float, nfreq: int, nvar: int) -> Series:
    """s**exponent for a series with a non-zero constant term (binomial series)."""
    c, rest = split_constant(s)
    if c == 0:
        raise ValueError("power of a series without a constant term")
    kmax = _max_power(rest, weights, limit)
    coeffs = []
    binom = 1.0
    for k in range(kmax + 1):
        coeffs.append(binom / c**k)
        binom *= (exponent - k) / (k + 1)
    return scale(_power_series(rest, coeffs, weights, limit, nfreq, nvar), c**exponent)


def conjugate(s: Series, swap: Sequence[int]) -> Series:
    """Complex conjugate, with variable ``i`` conjugate to variable ``swap[i]`` (real: itself)."""
    out: Series = {}
    for (nu, m), c in s.items():
        mm = [0] * len(m)
        for i, e in enumerate(m):
            if e:
                mm[swap[i]] += e
        out[(tuple(-x for x in nu), tuple(mm))] = c.conjugate()
    return out


def derivative(s: Series, index: int) -> Series:
    """∂s/∂x_index."""
    out: Series = {}
    for (nu, m), c in s.items():
        e = m[index]
        if e:
            mm = list(m)
            mm[index] -= 1
            k = (nu, tuple(mm))
            out[k] = out.get(k, 0) + c * e
    return out


def max_abs(s: Series) -> float:
    return max((abs(c) for c in s.values()), default=0.0)
