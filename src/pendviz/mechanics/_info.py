"""Plain-data descriptions of a model's parameters, coordinates and excitations (no sympy)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

from ..errors import InputError

PROVENANCES = ("printed", "garbled", "assumed", "derived", "declared")
"""Where a default comes from: printed in the paper, read from garbled text, assumed by pendviz
(never printed), derived from other values, or declared by the author of a model file (no paper
behind it)."""

ROLES = ("inertia", "geometry", "stiffness", "damping", "forcing", "frequency", "pivot", "frame", "gravity", "other")
"""What a parameter does; ``forcing`` and ``pivot`` amplitudes are zeroed by ``Model.unforced()``,
``damping`` coefficients by ``Model.undamped()``."""


@dataclass(frozen=True)
class ParameterInfo:
    """Metadata of one model parameter.

    Attributes
    ----------
    name : str
    default : float
        The value a model takes unless told otherwise, in ``unit``.
    unit : str
    description, symbol : str
    minimum, maximum : float
        The allowed range (infinite where open).
    exclusive_minimum, exclusive_maximum : bool
        Whether the bounds themselves are excluded.
    provenance, role : str
    """

    name: str
    """Public name, used by ``load_model(id, name=value)`` and ``--set name=value``."""
    default: float
    unit: str
    """SI unit, or ``"dimensionless"``."""
    description: str = ""
    symbol: str = ""
    """Symbol as printed in the paper (unicode)."""
    minimum: float = -math.inf
    maximum: float = math.inf
    exclusive_minimum: bool = False
    exclusive_maximum: bool = False
    provenance: str = "declared"
    """One of :data:`PROVENANCES`."""
    role: str = "other"
    """One of :data:`ROLES`."""

    def allowed(self) -> str:
        """The allowed range as text, e.g. ``"> 0"`` or ``"in [0, 1)"``."""
        lo, hi = self.minimum, self.maximum
        if lo == -math.inf and hi == math.inf:
            return "any finite number"
        if hi == math.inf:
            return f"{'>' if self.exclusive_minimum else '>='} {lo:g}"
        if lo == -math.inf:
            return f"{'<' if self.exclusive_maximum else '<='} {hi:g}"
        left = "(" if self.exclusive_minimum else "["
        right = ")" if self.exclusive_maximum else "]"
        return f"in {left}{lo:g}, {hi:g}{right}"

    def check(self, value: Any) -> float:
        """Return ``value`` as a float, or raise :class:`InputError` naming the parameter."""
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise InputError(f"parameter {self.name}={value!r} is not a number; allowed: {self.allowed()}") from None
        if not math.isfinite(x):
            raise InputError(f"parameter {self.name}={value!r} is not finite; allowed: {self.allowed()}")
        lo_bad = x < self.minimum or (self.exclusive_minimum and x == self.minimum)
        hi_bad = x > self.maximum or (self.exclusive_maximum and x == self.maximum)
        if lo_bad or hi_bad:
            raise InputError(f"parameter {self.name}={x:g} is out of range; allowed: {self.allowed()}")
        return x

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        for key in ("minimum", "maximum"):
            if math.isinf(d[key]):
                d[key] = "inf" if d[key] > 0 else "-inf"
        return d

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> ParameterInfo:
        d = dict(d)
        for key in ("minimum", "maximum"):
            if isinstance(d[key], str):
                d[key] = float(d[key])
        return cls(**d)


@dataclass(frozen=True)
class CoordinateInfo:
    """A generalized coordinate.

    Attributes
    ----------
    name : str
    unit : str
    description : str
        What the coordinate measures.
    symbol : str
        As printed in the paper (unicode).
    """

    name: str
    unit: str
    """``"rad"``, ``"m"``, or ``"dimensionless"``."""
    description: str = ""
    symbol: str = ""


@dataclass(frozen=True)
class ExcitationInfo:
    """A harmonic load ``amplitude * cos(frequency * t + phase)``, named by its parameters.

    Attributes
    ----------
    name : str
        How plots and recordings name it.
    kind : str
        ``"moment"``, ``"force"`` or ``"generalized"``.
    amplitude : str
        Parameter name of the amplitude.
    frequency : str
        Parameter (or derived value) name of the angular frequency.
    target : str
        Coordinate (moments, generalized forces) or point (forces) it acts on.
    """

    name: str
    kind: str
    amplitude: str
    frequency: str
    target: str


@dataclass(frozen=True)
class BodyInfo:
    """A massive element and how to draw it. Sizes are display-only unless the equations use them.

    Attributes
    ----------
    name : str
    kind : str
        ``"particle"`` or ``"rigid"``.
    point : str
        Name of the point at its centre of mass.
    shape : dict
        Display shape: ``{"type": "rod", "from": P, "to": Q, "width": w}``, ``{"type": "sphere",
        "radius": r}``, ``{"type": "box", ...}``; numbers in the model's length unit.
    """

    name: str
    kind: str
    point: str
    shape: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class SpringInfo:
    """A spring (and its parallel damper, if any) drawn between two named points.

    Attributes
    ----------
    name : str
    start, end : str
        The named points it joins.
    """

    name: str
    start: str
    end: str
