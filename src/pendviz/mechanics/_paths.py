"""Prescribed pivot motions in the plane of motion (x right, y down; see docs/conventions.md).

Each path is plain data holding sympy expressions or symbols; ``position(t)`` returns the pivot's
(x, y) as sympy expressions of the time symbol ``t``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


def _sp() -> Any:
    import sympy

    return sympy


@dataclass(frozen=True)
class Fixed:
    """A pivot at rest at (x, y).

    Parameters
    ----------
    x, y : number or sympy expression
        The pivot's position, the model's length unit (y down).
    """

    x: Any = 0
    y: Any = 0
    kind = "fixed"

    def position(self, t: Any) -> tuple[Any, Any]:
        return (_sp().sympify(self.x), _sp().sympify(self.y))


@dataclass(frozen=True)
class Circle:
    """Uniform motion on a circle of radius ``radius`` about the origin:
    x = r sin(Ωt + φ), y = r cos(Ωt + φ) (seed 001's convention: at t = 0 straight below).

    Parameters
    ----------
    radius : sympy symbol or expression
        r, the model's length unit.
    rate : sympy symbol or expression
        Ω, rad per model time unit.
    phase : number or sympy expression
        φ, rad.
    """

    radius: Any
    rate: Any
    phase: Any = 0
    kind = "circle"

    def position(self, t: Any) -> tuple[Any, Any]:
        sp = _sp()
        arg = self.rate * t + self.phase
        return (self.radius * sp.sin(arg), self.radius * sp.cos(arg))


@dataclass(frozen=True)
class Ellipse:
    """Motion on an ellipse with semi-axes a (along x) and b (along y): x = a cos ωt, y = b sin ωt.

    Parameters
    ----------
    a, b : sympy symbol or expression
        The semi-axes, the model's length unit.
    rate : sympy symbol or expression
        ω, rad per model time unit.
    """

    a: Any
    b: Any
    rate: Any
    kind = "ellipse"

    def position(self, t: Any) -> tuple[Any, Any]:
        sp = _sp()
        return (self.a * sp.cos(self.rate * t), self.b * sp.sin(self.rate * t))


@dataclass(frozen=True)
class HarmonicLine:
    """Harmonic motion along a line at angle ``direction`` from +x towards +y:
    r = A sin(Ωt + φ) (cos δ, sin δ).

    Parameters
    ----------
    amplitude : sympy symbol or expression
        A, the model's length unit.
    frequency : sympy symbol or expression
        Ω, rad per model time unit.
    direction : number or sympy expression
        δ, rad (0: along +x; π/2: along +y, down).
    phase : number or sympy expression
        φ, rad.
    """

    amplitude: Any
    frequency: Any
    direction: Any = 0
    phase: Any = 0
    kind = "line"

    def position(self, t: Any) -> tuple[Any, Any]:
        sp = _sp()
        s = self.amplitude * sp.sin(self.frequency * t + self.phase)
        return (s * sp.cos(self.direction), s * sp.sin(self.direction))


@dataclass(frozen=True)
class Lissajous:
    """x = Ax sin(ωx t + φ), y = Ay sin(ωy t).

    Parameters
    ----------
    ax, ay : sympy symbol or expression
        The amplitudes Ax, Ay, the model's length unit.
    wx, wy : sympy symbol or expression
        The angular frequencies ωx, ωy, rad per model time unit.
    phase : number or sympy expression
        φ, rad.
    """

    ax: Any
    ay: Any
    wx: Any
    wy: Any
    phase: Any = 0
    kind = "lissajous"

    def position(self, t: Any) -> tuple[Any, Any]:
        sp = _sp()
        return (self.ax * sp.sin(self.wx * t + self.phase), self.ay * sp.sin(self.wy * t))


@dataclass(frozen=True)
class CustomPath:
    """Any motion: ``function(t)`` returns (x, y) as sympy expressions of ``t``.

    Parameters
    ----------
    function : callable
        t (a sympy symbol) → (x, y), sympy expressions in the model's length unit.
    """

    function: Callable[[Any], tuple[Any, Any]]
    kind = "custom"

    def position(self, t: Any) -> tuple[Any, Any]:
        x, y = self.function(t)
        return (_sp().sympify(x), _sp().sympify(y))


PivotPath = Fixed | Circle | Ellipse | HarmonicLine | Lissajous | CustomPath
