"""Compiled corrector of a periodic orbit's continuation step (numba), appended as text after
``_kernel_template_rk45.py`` to each model's generated kernels. Not imported on its own.

One call runs the whole pseudo-arclength Newton corrector of single shooting on the state and the
varied parameter λ: each iteration integrates the state and its monodromy matrix over one period
(``variational_dop853``), the state alone at λ + h for ∂G/∂λ, and solves the bordered system —
the loop :meth:`pendviz.periodic._branch.Tracer.correct` runs in Python, without a Python call
per iteration. The parameters depend on λ as a quadratic, p(λ) = p_a + s·dp + s²·ddp with
s = λ − λ_a, and the forcing frequency affinely, 1/T(λ) = ν_a + s·dν (the caller checks both).
"""
# ruff: noqa: F821  (variational_dop853, _np and _njit are defined by the text this is appended to)


@_njit(**_JIT)
def _solve_in_place(A, b):
    """b ← A⁻¹ b by Gaussian elimination with partial pivoting (A is overwritten); False where A
    is singular or not finite."""
    m = b.size
    for c in range(m):
        pivot = c
        big = abs(A[c, c])
        for r in range(c + 1, m):
            if abs(A[r, c]) > big:
                big = abs(A[r, c])
                pivot = r
        if not (big > 0.0 and big < _np.inf):
            return False
        if pivot != c:
            for k in range(m):
                A[c, k], A[pivot, k] = A[pivot, k], A[c, k]
            b[c], b[pivot] = b[pivot], b[c]
        for r in range(c + 1, m):
            f = A[r, c] / A[c, c]
            if f != 0.0:
                for k in range(c + 1, m):
                    A[r, k] -= f * A[c, k]
                b[r] -= f * b[c]
    for c in range(m - 1, -1, -1):
        acc = b[c]
        for k in range(c + 1, m):
            acc -= A[c, k] * b[k]
        b[c] = acc / A[c, c]
    return True


@_njit(**_JIT)
def _period_at(law, lam, p_a, dp, ddp, p):
    """The period at λ (p filled with the parameters there), or 0 where the frequency is not > 0."""
    s = lam - law[0]
    nu = law[1] + s * law[2]
    for i in range(p.size):
        p[i] = p_a[i] + s * (dp[i] + s * ddp[i])
    return 1.0 / nu if nu > 0.0 else 0.0


@_njit(**_JIT)
def shoot_correct(Z, Z0, d, w, p_a, dp, ddp, law, steps, iterations, J, M):
    """Newton on G(X) = y(T(λ); y₀, λ) − y₀ = 0 and d·(Z − Z0) = 0 from the scaled point Z = X·w
    (updated in place), ``law`` = (λ_a, ν_a, dν, λ_min, λ_max, λ_forward, step_tol, residual_tol):
    λ must stay in [λ_min, λ_max]; ∂G/∂λ is differenced forwards unless λ + h passes λ_forward.
    Returns the iteration at which it converged (J = ∂G/∂X and M the monodromy matrix at the last
    point integrated), or 0 when it did not."""
    n = Z.size - 1
    y = _np.empty(n)
    y0 = _np.empty(n)
    ys = _np.empty(n)
    Q = _np.empty((n, n))
    none = _np.empty((n, 0))
    p = _np.empty(p_a.size)
    A = _np.empty((n + 1, n + 1))
    r = _np.empty(n + 1)
    previous = _np.inf
    for k in range(1, iterations + 1):
        lam = Z[n] / w[n]
        if not (law[3] <= lam <= law[4]):
            return 0
        h = 1e-7 * max(1.0, abs(lam))
        if lam + h > law[5]:
            h = -h
        T_shift = _period_at(law, lam + h, p_a, dp, ddp, p)
        big = 0.0
        for i in range(n):
            y0[i] = Z[i] / w[i]
            ys[i] = y0[i]
            big = max(big, abs(y0[i]))
        if T_shift == 0.0 or not variational_dop853(0.0, ys, none, T_shift / steps, steps, p):
            return 0
        T = _period_at(law, lam, p_a, dp, ddp, p)
        for i in range(n):
            y[i] = y0[i]
            for j in range(n):
                Q[i, j] = 1.0 if i == j else 0.0
        if T == 0.0 or not variational_dop853(0.0, y, Q, T / steps, steps, p):
            return 0
        residual = 0.0
        for i in range(n):
            for j in range(n):
                M[i, j] = Q[i, j]
                J[i, j] = Q[i, j] - (1.0 if i == j else 0.0)
            J[i, n] = (ys[i] - y[i]) / h
            if not _np.isfinite(J[i, n]):
                return 0
            r[i] = y0[i] - y[i]
            residual = max(residual, abs(r[i]))
        if residual <= law[7] * (1.0 + big) and k > 1:
            return k
        along = 0.0
        for j in range(n + 1):
            A[n, j] = d[j]
            along += d[j] * (Z[j] - Z0[j])
            for i in range(n):
                A[i, j] = J[i, j] / w[j]
        r[n] = -along
        if not _solve_in_place(A, r):
            return 0
        size = 0.0
        top = 0.0
        for j in range(n + 1):
            Z[j] += r[j]
            if not _np.isfinite(Z[j]):
                return 0
            size = max(size, abs(r[j]))
            top = max(top, abs(Z[j]))
        if k > 1 and size <= law[6] * (1.0 + top) and size <= 1e-2 * previous:
            return k
        previous = size
    return 0
