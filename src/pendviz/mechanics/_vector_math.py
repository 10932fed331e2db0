"""Sines and cosines four at a time, for generated code. In plain Python these are the ``math``
functions; compiled (``pendviz.solve._vector_math``) they become one SIMD call each where the
machine has a vector math library, which costs about what one scalar call does."""

from __future__ import annotations

from math import cos, sin

WIDTH = 4
TRIG_WIDTH = WIDTH  # the public name
"""Arguments per call; generated code pads the last call with 0.0."""


def vsin4(a: float, b: float, c: float, d: float) -> tuple[float, float, float, float]:
    """(sin a, sin b, sin c, sin d).

    Parameters
    ----------
    a, b, c, d : float
        Angles, rad.

    Returns
    -------
    tuple of float
        The four values.
    """
    return sin(a), sin(b), sin(c), sin(d)


def vcos4(a: float, b: float, c: float, d: float) -> tuple[float, float, float, float]:
    """(cos a, cos b, cos c, cos d).

    Parameters
    ----------
    a, b, c, d : float
        Angles, rad.

    Returns
    -------
    tuple of float
        The four values.
    """
    return cos(a), cos(b), cos(c), cos(d)
