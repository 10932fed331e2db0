"""Compiled forms of :mod:`pendviz.mechanics._vector_math` for numba: on x86-64 Linux with
glibc's vector math library (libmvec) and AVX2, ``vsin4``/``vcos4`` are one call each to
libmvec's 4-lane ``_ZGVdN4v_sin``/``_ZGVdN4v_cos`` (≈ 6.5 ns for four values on the reference
machine, against ≈ 7–9 ns for one libm call; libmvec's error bound is 4 ulp); elsewhere four
``math`` calls. ``PENDVIZ_NO_LIBMVEC=1`` forces the scalar form."""

from __future__ import annotations

import ctypes
import functools
import platform
from typing import Any

from ..mechanics import TRIG_WIDTH as WIDTH
from ..mechanics import vcos4, vsin4
from ..startup import cpu_flags, libmvec_allowed

_SYMBOLS = {vsin4: "_ZGVdN4v_sin", vcos4: "_ZGVdN4v_cos"}
_LIBMVEC = "libmvec.so.1"
"""glibc's vector math library (its soname since glibc 2.22)."""


@functools.lru_cache(maxsize=1)
def mode() -> str:
    """``"libmvec"`` where the SIMD library is used, else ``"scalar"``."""
    if not libmvec_allowed() or platform.system() != "Linux" or platform.machine() != "x86_64":
        return "scalar"
    # the CPU's flags and libmvec's symbols looked up without llvmlite (80 ms of every start-up
    # that names a kernel file); numba's LLVM is given the library only in :func:`register`
    if "avx2" not in cpu_flags():
        return "scalar"
    try:
        library = ctypes.CDLL(_LIBMVEC)
    except OSError:
        return "scalar"
    if not all(hasattr(library, name) for name in _SYMBOLS.values()):
        return "scalar"
    return "libmvec"


@functools.lru_cache(maxsize=1)
def register() -> str:
    """Give numba its implementations of ``vsin4``/``vcos4`` (once per process); the mode used."""
    from numba.extending import overload

    used = mode()
    if used == "libmvec":
        import llvmlite.binding as llvm

        llvm.load_library_permanently(_LIBMVEC)
    for python_function, symbol in _SYMBOLS.items():
        if used == "libmvec":
            overload(python_function, inline="always")(_simd_overload(symbol))
        else:
            overload(python_function, inline="always")(_scalar_overload(python_function))
    return used


def _simd_overload(symbol: str) -> Any:
    from llvmlite import ir
    from numba import types
    from numba.extending import intrinsic

    @intrinsic
    def call(typingctx: Any, a: Any, b: Any, c: Any, d: Any) -> Any:
        signature = types.UniTuple(types.float64, WIDTH)(types.float64, types.float64, types.float64, types.float64)

        def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
            vector = ir.VectorType(ir.DoubleType(), WIDTH)
            function = builder.module.globals.get(symbol)
            if function is None:
                function = ir.Function(builder.module, ir.FunctionType(vector, [vector]), symbol)
                # a pure function: LLVM may merge equal calls (the junction kernels' slope and
                # accelerations take sines of the same angles) and move them
                function.attributes.add("nounwind")
                function.attributes.add("readnone")
            packed = ir.Constant(vector, ir.Undefined)
            for i, value in enumerate(args):
                packed = builder.insert_element(packed, value, ir.Constant(ir.IntType(32), i))
            result = builder.call(function, [packed])
            lanes = [builder.extract_element(result, ir.Constant(ir.IntType(32), i)) for i in range(WIDTH)]
            return context.make_tuple(builder, sig.return_type, lanes)

        return signature, codegen

    def typer(a, b, c, d):  # type: ignore[no-untyped-def]  (numba matches the signatures, annotations too)
        def implementation(a, b, c, d):  # type: ignore[no-untyped-def]
            return call(float(a), float(b), float(c), float(d))  # pyright: ignore[reportCallIssue]  (the intrinsic takes its typing context first)

        return implementation

    return typer


def _scalar_overload(python_function: Any) -> Any:
    import math

    scalar = math.sin if python_function is vsin4 else math.cos

    def typer(a, b, c, d):  # type: ignore[no-untyped-def]  (numba matches the signatures, annotations too)
        def implementation(a, b, c, d):  # type: ignore[no-untyped-def]
            return scalar(a), scalar(b), scalar(c), scalar(d)

        return implementation

    return typer
