"""The right-hand side of a massless-junction system for the compiled integrators, appended as
text to the generated ``junction_terms_into``, ``junction_damped_rhs_into``, ``reduced_accel_into`` and the
junction's ``_N`` (massless direction) and ``_G`` (reduced rates). The state is (q, u) with
q' = G u + λ N; λ solves the junction equation N·f(q, q') = 0 — affine in λ with junction
damping; without it the junction is algebraic, q is projected onto N·f = 0 by Newton and λ follows
from its derivative. Not imported on its own."""
# ruff: noqa: F821  (the generated kernels define junction_terms_into, junction_damped_rhs_into, reduced_accel_into, _N, _G)

import numpy as _npj
from numba import njit as _njitj

_JITJ = dict(cache=True, error_model="numpy", fastmath={"contract", "nsz", "arcp"})
_terms = _njitj(**_JITJ)(junction_terms_into)
# inlined: every stage evaluates the damped path (a call passes arrays as structs); the algebraic
# path is a call
_damped = _njitj(**_JITJ, inline="always")(junction_damped_rhs_into)
_reduced = _njitj(**_JITJ)(reduced_accel_into)


@_njitj(**_JITJ)
def _algebraic(t, y, p, dy):
    """The right-hand side of an undamped (algebraic) junction: compiled once, called, not
    inlined where the right-hand side is (the integrators inline that into every stage loop)."""
    n = _N.size
    k = _G.shape[1]
    q = y[:n].copy()
    u = y[n:]
    qd = _npj.zeros(n)
    for i in range(n):
        for j in range(k):
            qd[i] += _G[i, j] * u[j]
    terms = _npj.empty(3)  # g = N·f, Nᵀ(∂f/∂q)N, Nᵀ(∂f/∂q)q'
    for _ in range(30):  # algebraic junction: project q onto N·f(q, q') = 0 (Newton along N)
        _terms(t, q, qd, p, terms)
        if terms[1] == 0.0 or not _npj.isfinite(terms[0]):
            break
        step = -terms[0] / terms[1]
        q += step * _N
        if abs(step) <= 1e-15 * (1.0 + _npj.abs(q).max()):
            break
    _terms(t, q, qd, p, terms)
    lam = -terms[2] / terms[1] if terms[1] != 0.0 else _npj.nan
    qd += lam * _N
    for i in range(n):
        dy[i] = qd[i]
    _reduced(t, q, qd, p, dy[n:])


def rhs_into(t, y, p, dy):
    if _damped(t, y, p, dy) == 0.0:  # no damping in the junction: project onto it
        _algebraic(t, y, p, dy)


def damped_rhs_into(t, y, p, dy):
    """The right-hand side for parameters whose junction is damped (``Model.algebraic_junction``
    false): the kernel module of such a model binds it as ``rhs_into``, so the algebraic path
    (≈ 3 s of first-call compile) is never compiled."""
    _damped(t, y, p, dy)
