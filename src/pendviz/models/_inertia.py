"""Whether a model's mass matrix is positive definite: refused when a model is built (a negative or
missing inertia at its initial state), diagnosed when a run stops where it is singular."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError

if TYPE_CHECKING:
    from ._model import Model

SINGULAR = 1e-10
"""An eigenvalue of the mass matrix at most this share of its largest counts as zero."""


def lost_inertia(model: Model, t: float, q: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """(eigenvalues ascending, eigenvectors) of the mass matrix at (t, q) where it is finite and not
    positive definite, else None (a massless junction's zero inertia is declared, not lost; an
    overflowing matrix is a divergence, which the run reports as one).

    Parameters
    ----------
    model : Model
        The model.
    t : float
        Time.
    q : (n,) ndarray
        The coordinates.

    Returns
    -------
    tuple of ndarray, or None
        The mass matrix's eigenvalues and eigenvectors where it lost positive definiteness.
    """
    if model.massless_junction or not np.all(np.isfinite(q)):
        return None
    with np.errstate(all="ignore"):
        M = np.asarray(model.mass_matrix(t, q), dtype=float)
        if not np.all(np.isfinite(M)):
            return None
        w, v = np.linalg.eigh((M + M.T) / 2)
    if not np.all(np.isfinite(w)) or w[0] > SINGULAR * max(abs(float(w[-1])), 1e-300):
        return None
    return w, v


def check_inertia(model: Model) -> None:
    """:class:`InputError` where the mass matrix is not positive definite at the initial state,
    naming the coordinate (a negative inertia, or none) and the inertia parameters: no integrator
    or analysis can run on it."""
    found = lost_inertia(model, 0.0, model.default_initial_state()[: model.n])
    if found is None:
        return
    w, v = found
    coordinate = model.coordinates[int(np.argmax(np.abs(v[:, 0])))]
    kind = "a negative inertia" if w[0] < -SINGULAR * max(abs(float(w[-1])), 1e-300) else "no inertia"
    info = model.parameter_info
    inertias = [
        f"{n}={x:g}" for n, x in model.parameters.items() if info[n].role == "inertia" or "kg" in (info[n].unit or "")
    ]
    named = f" (inertia parameters: {', '.join(inertias)})" if inertias else ""
    raise InputError(
        f"model {model.id!r}: the mass matrix is not positive definite at the initial state (coordinate "
        f"{coordinate} has {kind}: smallest eigenvalue {w[0]:.3g}); allowed: every coordinate with a positive "
        f"mass or moment of inertia{named}"
    )
