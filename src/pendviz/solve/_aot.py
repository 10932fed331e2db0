"""Ahead-of-time machine code for a model's default run: its right-hand side, DOP853's first step
and DOP853's loop, built from the same numba kernels by numba's ``pycc`` into a CPython extension
module beside the kernel file in the derivation cache.

Why: a warm ``pendviz record trbp`` spent ≈ 0.6–0.8 s of its ≈ 2 s importing numba and letting it
load its registries before it could read the cached machine code; the extension module imports in
milliseconds and needs no numba (its code is numba's, so runs agree bit for bit). Built by the
background process of :mod:`._warmup` after the JIT compilation, for this host's CPU (the file's
name carries a digest of the CPU's flags, so a cache moved to another machine is not used). Where
``numba.pycc`` or a C compiler is missing, or ``PENDVIZ_NO_BACKGROUND=aot``, nothing is built and runs use
numba's JIT cache as before.
"""

from __future__ import annotations

import functools
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from ..startup import buildable as buildable
from ..startup import compile_module, extension_suffix, host_digest, load_extension, new_module
from ..startup import take_lock as take_lock

EXPORTS = ("rhs", "first_step", "dop853_run")
"""The kernels a DOP853 run calls (:func:`pendviz.solve._compiled.dop853_chunks`)."""
VARIATIONAL = ("jac", "variational_dop853", "variational_rk4", "shoot_correct")
"""Also built where the model has a kernel Jacobian: the Jacobian and the fixed-step integrators of
the variational equations (periodic orbits' shooting, Lyapunov exponents) and the shooting's
corrector, so that those runs do not import numba either (≈ 1 s to load them from numba's cache)."""
_VEC, _MAT = "f8[::1]", "f8[:, ::1]"
"""The exported signatures' arrays: C-contiguous vectors and matrices of float64."""
_SHIFT = 1 << 32
"""``dop853_run`` returns (code, written); the exported form packs them as code·2³² + written."""


@functools.lru_cache(maxsize=1)
def _host() -> str:
    """A digest of this machine's architecture and CPU flags (the code is built for this CPU)."""
    exports = ",".join(EXPORTS + VARIATIONAL)  # a module built with fewer kernels is another file
    return host_digest(exports)


def module_name(kernel: Path) -> str:
    return f"{kernel.stem}_aot"


def path(kernel: Path) -> Path:
    """The extension module of the kernel file ``kernel`` on this host."""
    return kernel.with_name(f"{module_name(kernel)}_{_host()}{extension_suffix()}")


def failed(kernel: Path) -> Path:
    """The marker of a build of ``kernel`` that failed here (so that it is not tried again)."""
    return path(kernel).with_suffix(".failed")


def load(kernel: Path) -> ModuleType | None:
    """The built module of ``kernel``, or None (not built, disabled, or it does not load)."""
    return load_extension(path(kernel), module_name(kernel), EXPORTS)


def build(kernel: Path, jit: ModuleType) -> Path | None:
    """Build the module of ``kernel`` from its loaded JIT kernel module ``jit`` (atomically, into the
    cache); its path, or None where it cannot be built."""
    if not buildable():
        return None
    rhs, first_step, run = jit.rhs, jit.first_step, jit.dop853_run
    cc = new_module(module_name(kernel))

    @cc.export("rhs", f"void(f8, {_VEC}, {_VEC}, {_VEC})")
    def _rhs(t, y, p, dy):  # type: ignore[no-untyped-def]
        rhs(t, y, p, dy)

    @cc.export("first_step", f"f8(f8, {_VEC}, {_VEC}, f8, f8, f8, f8, {_VEC}, i8)")
    def _first_step(t0, y0, f0, t_bound, max_step, rtol, atol, p, order):  # type: ignore[no-untyped-def]
        return first_step(t0, y0, f0, t_bound, max_step, rtol, atol, p, order)

    signature = f"i8({_VEC}, {_VEC}, {_VEC}, {_MAT}, {_VEC}, f8, {_VEC}, {_VEC}, {_MAT}, f8, f8, f8, f8, {_VEC}, i8)"

    @cc.export("dop853_run", signature)
    def _run(st, y, f, F, y_old, t_bound, grid, out_t, out_y, rtol, atol, max_step, blowup, p, budget):  # type: ignore[no-untyped-def]
        code, written = run(st, y, f, F, y_old, t_bound, grid, out_t, out_y, rtol, atol, max_step, blowup, p, budget)
        return code * _SHIFT + written

    if getattr(jit, "jac", None) is not None:
        _export_variational(cc, jit)
    return compile_module(cc, path(kernel), failed(kernel))


def _export_variational(cc: Any, jit: ModuleType) -> None:
    """Add :data:`VARIATIONAL` to the module ``cc`` builds (arrays C-contiguous, as their callers
    pass them)."""
    jac, dop853, rk4 = jit.jac, jit.variational_dop853, jit.variational_rk4

    @cc.export("jac", f"void(f8, {_VEC}, {_VEC}, {_MAT})")
    def _jac(t, y, p, J):  # type: ignore[no-untyped-def]
        jac(t, y, p, J)

    @cc.export("variational_dop853", f"b1(f8, {_VEC}, {_MAT}, f8, i8, {_VEC})")
    def _dop853(t, y, Q, dt, steps, p):  # type: ignore[no-untyped-def]
        return dop853(t, y, Q, dt, steps, p)

    @cc.export("variational_rk4", f"b1(f8, {_VEC}, {_MAT}, f8, i8, {_VEC})")
    def _rk4(t, y, Q, dt, steps, p):  # type: ignore[no-untyped-def]
        return rk4(t, y, Q, dt, steps, p)

    correct = jit.shoot_correct
    vectors = ", ".join([_VEC] * 8)

    @cc.export("shoot_correct", f"i8({vectors}, i8, i8, {_MAT}, {_MAT})")
    def _correct(Z, Z0, d, w, p_a, dp, ddp, law, steps, iterations, J, M):  # type: ignore[no-untyped-def]
        return correct(Z, Z0, d, w, p_a, dp, ddp, law, steps, iterations, J, M)


class Kernels:
    """A kernel module whose DOP853 run (and, where built, the variational integrators) comes from
    the built module and everything else from the JIT kernel module, loaded (numba imported) only
    when something else is asked for."""

    def __init__(self, fast: ModuleType, parameter_terms: Any, jit: Any):
        self._fast, self._jit_loader, self._jit = fast, jit, None
        self.rhs = fast.rhs
        self.first_step = fast.first_step
        self.parameter_terms = parameter_terms
        for name in VARIATIONAL:
            if hasattr(fast, name):
                setattr(self, name, getattr(fast, name))

    def dop853_run(self, st: np.ndarray, y: np.ndarray, *args: Any) -> tuple[int, int]:
        packed = int(self._fast.dop853_run(st, y, *args))
        return packed // _SHIFT, packed % _SHIFT

    def __getattr__(self, name: str) -> Any:
        if self._jit is None:
            self._jit = self._jit_loader()
        return getattr(self._jit, name)
