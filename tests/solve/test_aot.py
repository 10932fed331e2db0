"""The ahead-of-time module is used only when it loads and is complete: anything else (a damaged
file, a build from another machine's CPU) leaves the run on numba's JIT cache; the packed return
of the exported DOP853 loop unpacks to the loop's (code, written), failure codes included."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np

from pendviz.solve import _aot
from tests.components import require


def test_a_damaged_module_is_not_loaded(tmp_path: Path) -> None:
    kernel = tmp_path / "pendviz_kernels_x_0123.py"
    kernel.write_text("")
    _aot.path(kernel).write_bytes(b"\x7fELF not really")
    assert _aot.load(kernel) is None


def test_the_module_is_named_for_this_hosts_cpu(tmp_path: Path) -> None:
    """Another host's build (another digest of the CPU's flags) is a different file: never loaded here."""
    kernel = tmp_path / "pendviz_kernels_x_0123.py"
    name = _aot.path(kernel).name
    assert name.startswith("pendviz_kernels_x_0123_aot_") and _aot._host() in name
    other = kernel.with_name(name.replace(_aot._host(), "00000000"))
    other.write_bytes(b"")
    assert _aot.load(kernel) is None


def test_the_packed_loop_result_unpacks_to_code_and_written() -> None:
    for code, written in ((0, 0), (1, 9000), (2, 4095), (-1, 17), (-2, 0)):
        fast = SimpleNamespace(rhs=None, first_step=None, dop853_run=lambda *a, c=code, w=written: c * 2**32 + w)
        k = _aot.Kernels(fast, None, lambda: None)  # type: ignore[arg-type]
        assert k.dop853_run(np.zeros(8), np.zeros(2)) == (code, written)


def test_anything_else_comes_from_the_jit_module_loaded_on_first_use() -> None:
    loaded = []
    fast = SimpleNamespace(rhs="aot rhs", first_step="aot first step", dop853_run=None)
    k = _aot.Kernels(fast, "terms", lambda: loaded.append(1) or SimpleNamespace(rk4_run="jit rk4", jac=None))  # type: ignore[arg-type]
    assert (k.rhs, k.first_step, k.parameter_terms) == ("aot rhs", "aot first step", "terms") and not loaded
    assert k.rk4_run == "jit rk4" and k.jac is None and loaded == [1]


def test_a_failed_build_is_marked_and_not_tried_again(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """A compiler or linker failure leaves no module, only the marker that keeps later warm runs from
    starting the same failing build in the background."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pycc is pending deprecation: without it nothing is built
        from numba.pycc.cc import CC

    def broken(self) -> None:  # type: ignore[no-untyped-def]
        raise RuntimeError("linker failed")

    require("numba.pycc and a C compiler", _aot.buildable())
    monkeypatch.setattr(CC, "compile", broken)
    kernel = tmp_path / "pendviz_kernels_x_0123.py"
    kernel.write_text("")
    jit = SimpleNamespace(rhs=lambda *a: None, first_step=lambda *a: 0.0, dop853_run=lambda *a: (0, 0))
    assert _aot.build(kernel, jit) is None  # type: ignore[arg-type]
    assert _aot.failed(kernel).exists() and not _aot.path(kernel).exists()
