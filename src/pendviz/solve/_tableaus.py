"""scipy's Runge–Kutta coefficients as Python literals, written into each kernel file when it is
assembled: the kernels then import no scipy at run time (``import scipy.integrate`` costs 0.4 s,
a fifth of a warm ``pendviz record``)."""

from __future__ import annotations

import numpy as np

IMPORTS = {
    "from scipy.integrate._ivp import dop853_coefficients as _dc\n": ("_dc", ("A", "C", "E3", "E5", "D")),
    "from scipy.integrate._ivp.rk import RK45 as _RK45\n": ("_RK45", ("A", "B", "C", "E", "P")),
}
"""Each template import line, the name it binds and the arrays the kernels read from it."""


def inline(text: str) -> str:
    """``text`` with every import line of :data:`IMPORTS` replaced by a class holding the same
    arrays as literals (``repr`` of a float round-trips exactly)."""
    from scipy.integrate._ivp import dop853_coefficients
    from scipy.integrate._ivp.rk import RK45

    sources = {"_dc": dop853_coefficients, "_RK45": RK45}
    for line, (name, arrays) in IMPORTS.items():
        if text.count(line) != 1:
            raise RuntimeError(f"kernel template: expected one line {line.strip()!r}")
        body = [f"class {name}:  # scipy's coefficients, inlined by pendviz.solve._tableaus"]
        for array in arrays:
            values = np.asarray(getattr(sources[name], array), dtype=float)
            body.append(f"    {array} = _np.array({values.tolist()!r}, dtype=_np.float64)")
        text = text.replace(line, "\n".join(body) + "\n")
    return text
