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
import subprocess
import sys
import time
from pathlib import Path
from types import ModuleType

NAME = "pendviz_steady_native"
EXPORTS = ("track_paths", "newton_paths", "continue_path", "null_vector")
STALE = 600.0
"""Seconds after which a build's lock is taken to be left by a process that died."""

LOOK_AGAIN = 1.0
"""Seconds between looks for a module that was not built (a background build may end meanwhile;
the hot callers, a continuation's tangents say, should not look at the disk on every call)."""

_LOADED: list[ModuleType | None] = []
_LOOKED = [0.0]


@functools.cache
def path() -> Path:
    """The module's file on this host for this kernel source."""
    from ..mechanics import cache_dir
    from ..startup import extension_suffix, host_digest

    here = Path(__file__).parent
    source = "".join((here / f"{name}.py").read_text() for name in ("_native_kernels", "_native_continuation"))
    return cache_dir() / "native" / f"{NAME}_{host_digest(source + ','.join(EXPORTS))}{extension_suffix()}"


def _failed() -> Path:
    return path().with_suffix(".failed")


def _lock() -> Path:
    return path().with_suffix(".building")


def kernels() -> ModuleType | None:
    """The built module (loaded once per process), or None: then a background build is started
    where one can be (not built, not failed before, none running) and the caller uses numpy."""
    if _LOADED and _LOADED[0] is not None:
        return _LOADED[0]
    now = time.monotonic()
    if _LOADED and now - _LOOKED[0] < LOOK_AGAIN:
        return None
    _LOOKED[0] = now
    from ..startup import load_extension

    module = load_extension(path(), NAME, EXPORTS)
    if module is not None:
        _LOADED[:] = [module]
        return module
    if not _LOADED:  # once per process: look for a way to build it
        _LOADED.append(None)
        _start_build()
    return None


def _start_build() -> None:
    from ..startup import buildable

    if _failed().exists() or not buildable():
        return
    if not _take():
        return
    try:
        subprocess.Popen(
            [sys.executable, "-m", "pendviz.steady._native"], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, start_new_session=True,  # a Ctrl-C of the run does not stop the build
        )  # fmt: skip
    except OSError:
        _lock().unlink(missing_ok=True)


def _take() -> bool | None:
    """Take the build's lock: True, False where another live build holds it, None where the
    cache is not writable."""
    from ..startup import take_lock

    try:
        _lock().parent.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return take_lock(_lock(), STALE)


def ensure(timeout: float = 300.0) -> ModuleType | None:
    """The built module, built here first if missing (or waited for while another process builds
    it, up to ``timeout`` s): for the test suite and the benchmarks, which measure the compiled
    code. None where it cannot be built."""
    from ..startup import buildable, load_extension

    deadline = time.monotonic() + timeout
    while True:
        module = load_extension(path(), NAME, EXPORTS)
        if module is not None or not buildable() or _failed().exists():
            _LOADED[:] = [module]
            return module
        taken = _take()
        if taken:
            try:
                build()
            finally:
                _lock().unlink(missing_ok=True)
        elif taken is None or time.monotonic() > deadline:  # a read-only cache: nothing to wait for
            return None
        else:
            time.sleep(0.5)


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
    return compile_module(cc, path(), _failed())


if __name__ == "__main__":
    try:
        build()
    finally:
        _lock().unlink(missing_ok=True)
