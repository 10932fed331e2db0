"""The steady-state search's machine code: the kernels of :mod:`._native_kernels` and
:mod:`._native_continuation` built ahead of time by numba's ``pycc`` into one extension module per
host and kernel source, in the derivation cache (``native/`` under
:func:`pendviz.mechanics.cache_dir`).

Why: the homotopy tracker and the slow-flow continuation loop over a handful of unknowns, so
numpy spends its time on per-call overhead (≈ 130 µs per tracker evaluation of a batch, 125 µs
per continuation point of Duffing's curve); compiled, a path or a point costs microseconds.
numba's JIT would add 0.3–0.5 s of import to every run, so the module is built once, in a
background process started by the first run that could use it (that run and any before the
build ends use numpy: the same algorithms, constants and results to rounding). Where ``pycc`` or
a C compiler is missing, or ``PENDVIZ_NO_BACKGROUND=aot``, everything runs on numpy.

Run as ``python -m pendviz.steady._native`` it builds the module (the background process).
"""

from __future__ import annotations

import functools
from pathlib import Path
from types import ModuleType

TYPE_CHECKING = False
if TYPE_CHECKING:
    from ..startup import CachedModule

NAME = "pendviz_steady_native"
EXPORTS = ("track_paths", "newton_paths", "continue_path", "null_vector")


@functools.cache
def path() -> Path:
    """The module's file on this host for this kernel source."""
    from ..mechanics import cache_dir
    from ..startup import extension_suffix, host_digest

    here = Path(__file__).parent
    source = "".join((here / f"{name}.py").read_text() for name in ("_native_kernels", "_native_continuation"))
    return cache_dir() / "native" / f"{NAME}_{host_digest(source + ','.join(EXPORTS))}{extension_suffix()}"


@functools.cache
def _module() -> CachedModule:
    from ..startup import CachedModule

    return CachedModule(NAME, EXPORTS, path, "pendviz.steady._native")


def kernels() -> ModuleType | None:
    """The built module (loaded once per process), or None: then a background build is started
    where one can be (not built, not failed before, none running) and the caller uses numpy."""
    return _module().load()


def ensure(timeout: float = 300.0) -> ModuleType | None:
    """The built module, built here first if missing (or waited for while another process builds
    it, up to ``timeout`` s): for the test suite and the benchmarks, which measure the compiled
    code. None where it cannot be built."""
    return _module().ensure(build, timeout)


def build() -> Path | None:
    """Compile the module into the cache (its path, or None after a compiler failure)."""
    from ..startup import compile_module, new_module
    from . import _native_continuation as c
    from . import _native_kernels as k

    cc = new_module(NAME)
    ints = "i8[::1]"
    cmat, cvec_b, real = "c16[:, ::1]", "b1[::1]", "f8[::1]"

    @cc.export("track_paths", f"i8(i8[:, ::1], {ints}, {ints}, {cmat}, {ints}, {cmat}, {real}, {cvec_b})")
    def track(exps, nz_u, nz_c, coefs, owner, Y, consts, ended):  # type: ignore[no-untyped-def]
        return k.track_paths(exps, nz_u, nz_c, coefs, owner, Y, consts, ended)

    @cc.export("newton_paths", f"void(i8[:, ::1], {ints}, {ints}, {cmat}, {ints}, {cmat}, {cvec_b})")
    def newton_refine(exps, nz_u, nz_c, coefs, owner, X, converged):  # type: ignore[no-untyped-def]
        k.newton_paths(exps, nz_u, nz_c, coefs, owner, X, converged)

    tensor, matrix = "f8[:, :, ::1]", "f8[:, ::1]"

    @cc.export("continue_path", f"i8(i8[:, ::1], {tensor}, {real}, {matrix}, {matrix}, {real}, {tensor})")
    def _continue(exps, coef, opts, first, current, scalars, buffer):  # type: ignore[no-untyped-def]
        return c.continue_path(exps, coef, opts, first, current, scalars, buffer)

    @cc.export("null_vector", f"void({matrix}, {real}, f8, {real})")
    def _null(A, previous, largest, out):  # type: ignore[no-untyped-def]
        c.null_vector(A, previous, largest, out)

    path().parent.mkdir(parents=True, exist_ok=True)
    return compile_module(cc, path(), _module().failed())


if __name__ == "__main__":
    _module().build_here(build)
