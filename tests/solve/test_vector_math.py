"""The sines and cosines four at a time that generated right-hand sides call: compiled (one
libmvec SIMD call where the machine has it) they agree with ``math`` to libmvec's error bound."""

from __future__ import annotations

import math
import os
import platform

import numpy as np
import pytest

from pendviz.mechanics._vector_math import vcos4, vsin4

numba = pytest.importorskip("numba")


def test_compiled_four_wide_trig_equals_math() -> None:
    """|error| ≤ 4 ulp of 1 (libmvec's bound) for arguments from 0 to 10⁵, both signs; the plain
    Python form is the math functions themselves."""
    from pendviz.solve._vector_math import register

    register()

    @numba.njit(cache=False)
    def both(a, b, c, d):  # type: ignore[no-untyped-def]
        return vsin4(a, b, c, d), vcos4(a, b, c, d)

    rng = np.random.default_rng(8)
    args = np.concatenate([rng.uniform(-7, 7, 4000), rng.uniform(-1e5, 1e5, 4000), [0.0, -0.0, math.pi, 1e-300]])
    for k in range(0, args.size - 3, 4):
        a = [float(x) for x in args[k : k + 4]]
        s, c = both(*a)
        assert np.max(np.abs(np.array(s) - np.sin(a))) <= 4 * 2.0**-52
        assert np.max(np.abs(np.array(c) - np.cos(a))) <= 4 * 2.0**-52
    assert vsin4(0.1, 0.2, 0.3, 0.4) == tuple(math.sin(x) for x in (0.1, 0.2, 0.3, 0.4))


def test_simd_form_is_used_where_libmvec_and_avx2_exist() -> None:
    """On x86-64 Linux with AVX2 and glibc's libmvec (the CI machine) the SIMD form is chosen;
    PENDVIZ_REQUIRE_COMPONENTS makes its absence there a failure instead of a skip."""
    import ctypes.util

    import llvmlite.binding as llvm

    from pendviz.solve._vector_math import mode

    eligible = (
        platform.system() == "Linux"
        and platform.machine() == "x86_64"
        and llvm.get_host_cpu_features().get("avx2", False)
        and ctypes.util.find_library("mvec") is not None
    )
    if not eligible or os.environ.get("PENDVIZ_NO_LIBMVEC"):
        if os.environ.get("PENDVIZ_REQUIRE_COMPONENTS"):
            pytest.fail("libmvec with AVX2 is required here (PENDVIZ_REQUIRE_COMPONENTS) but not available")
        pytest.skip("no libmvec/AVX2 on this machine: the scalar form is used")
    assert mode() == "libmvec"
