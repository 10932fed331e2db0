"""The first adaptive run of a model on a cold cache. numba needs ≈ 8 s to compile a model's
DOP853 integrator (trbp); rather than wait, the run starts on scipy's solver over the generated
code while a background process compiles the integrator into numba's disk cache, and continues
on the compiled integrator from the solver's exact state as soon as the cache holds it.

A default ``pendviz record trbp`` (740 steps) then ends on scipy before the compilation does; a
long run switches over and is never much slower than compiling first. Results agree with a
compiled-only run to the tolerances (both are the same Dormand–Prince method; the step sequence
differs after the switch).

Only models a new process can load again by name take this path (built-in, package and
``PATH.py`` models; not massless-junction ones): the others compile in their own process as before.
``PENDVIZ_NO_BACKGROUND=handover`` makes every cold run compile first (the test suite sets it, so that two
runs agree to rounding whichever was first).
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..models import Model, model_ids, source_of
from ..startup import background_allowed, detached, exit_at_once, python_module
from . import _aot
from ._compiled import dop853_chunks, jit_kernels, kernel_file, marker_path, ready_marker
from ._limits import BLOWUP
from ._python import adaptive
from ._trajectory import INTERRUPTED, Chunk

STALE = 600.0
"""Seconds after which a warm-up lock is taken to be left by a process that died."""


@dataclass
class Handover:
    """Where the scipy part of a run stopped for the compiled integrator: filled by
    :func:`~pendviz.solve._python.adaptive` when :meth:`due` says so."""

    marker: Path
    lock: Path
    process: subprocess.Popen[bytes] | None
    t: float | None = None
    y: np.ndarray = field(default_factory=lambda: np.zeros(0))
    steps: int = 0
    nfev: int = 0

    def due(self) -> bool:
        """The integrator is in the cache, or its compilation ended without it (then this
        process compiles it, as it would have without a background process)."""
        if self.marker.exists():
            return True
        if self.process is not None:
            return self.process.poll() is not None
        return not self.lock.exists()


def _lock(marker: Path) -> Path:
    """The file a background compilation holds while it runs (beside its ready marker)."""
    return marker.with_suffix(".warming")


def _spec(model: Model) -> str | None:
    """How a new process loads ``model`` again, or None if it cannot."""
    source = source_of(model.id)
    if source is not None:
        return source
    return model.id if model.id in model_ids() else None


_SETTLED: set[Path] = set()
"""Ready markers of integrators found compiled, with nothing left to build in the background: a
later run of the same kernels in this process starts without looking at the cache."""


def start(model: Model, method: str) -> Handover | None:
    """A :class:`Handover` for a cold run of ``model`` with ``method`` (its background compilation
    started here unless another process already runs one), or None: the integrator is compiled
    already (then the DOP853 run's ahead-of-time module is built in the background if missing), or
    this model cannot take the scipy path first."""
    if model.massless_junction or method not in ("DOP853", "RK45") or not background_allowed("handover"):
        return None
    marker = ready_marker(model, method)
    if marker in _SETTLED:
        return None
    spec = _spec(model)
    if spec is None:
        return None
    if marker.exists():  # compiled: the ahead-of-time module is built in the background if missing
        kernel = kernel_file(model)[0]
        missing = not _aot.path(kernel).exists() and not _aot.failed(kernel).exists()
        if method == "DOP853" and missing and _aot.buildable() and _aot.take_lock(_lock(marker), STALE):
            _spawn(model, spec, method, _lock(marker))
        elif not missing or method != "DOP853" or not _aot.buildable():
            _SETTLED.add(marker)
        return None
    lock = _lock(marker)
    taken = _aot.take_lock(lock, STALE)
    if taken is None:  # no writable cache
        return None
    if not taken:
        return Handover(marker, lock, None)
    process = _spawn(model, spec, method, lock)
    return None if process is None else Handover(marker, lock, process)


def _spawn(model: Model, spec: str, method: str, lock: Path) -> subprocess.Popen[bytes] | None:
    """The background process of :func:`_main` (it releases ``lock``), or None if it cannot start."""
    truncate = model.metadata.get("truncate") or 0
    command = python_module("pendviz.solve._warmup", spec, method, str(truncate), str(kernel_file(model)[0]))
    process = detached(command)  # its own session: a Ctrl-C of the run does not stop the cache being filled
    if process is None:
        lock.unlink(missing_ok=True)
    return process


def warm_start(
    model: Model,
    y: np.ndarray,
    t0: float,
    t_end: float,
    grid: np.ndarray | None,
    method: str,
    rtol: float,
    atol: float,
    max_step: float,
    chunk_size: int,
    max_steps: int,
    handover: Handover,
) -> Iterator[Chunk]:
    """The run on scipy until ``handover`` is due, then on the compiled integrator from the scipy
    solver's last step; the chunks as :func:`~pendviz.solve.integrate` yields them."""
    yield from adaptive(model, y, t0, t_end, grid, method, rtol, atol, max_step, chunk_size, max_steps, handover)
    if handover.t is None:  # scipy finished the run (or it failed or was interrupted)
        return
    rest = None if grid is None else grid[grid > handover.t]
    first = grid is None  # a run sampled at its steps would repeat the state it continues from
    stream = dop853_chunks(
        model, handover.y, handover.t, t_end, rest, rtol, atol, max_step, BLOWUP, chunk_size, method,
        max(1, max_steps - handover.steps),
    )  # fmt: skip
    n = model.state_size
    try:
        for c in stream:
            t, ys = (c.t[1:], c.y[1:]) if first else (c.t, c.y)
            first = False
            yield Chunk(t, ys, c.nfev + handover.nfev, c.status, c.message)
    except KeyboardInterrupt:  # while the compiled kernels load (importing numba, reading the cache)
        yield Chunk(np.zeros(0), np.zeros((0, n)), handover.nfev, INTERRUPTED, f"interrupted at t = {handover.t:.9g}")


def _main(spec: str, method: str, truncate: str, expected: str) -> int:
    """Compile ``spec``'s integrator into the cache (the background process of :func:`start`)."""
    lock = _lock(marker_path(Path(expected), method))
    try:
        from ..models import load_model

        model = load_model(spec, truncate=int(truncate) or None)
        if str(kernel_file(model)[0]) != expected:  # the file changed since: not the run's kernels
            return 1
        y0 = model.default_initial_state()
        for _ in dop853_chunks(model, y0, 0.0, 1e-6, None, 1e-9, 1e-12, np.inf, BLOWUP, 16, method):
            pass
        if method == "DOP853" and _aot.load(Path(expected)) is None:
            _aot.build(Path(expected), jit_kernels(model))
        return 0
    finally:
        lock.unlink(missing_ok=True)


if __name__ == "__main__":
    # the cache is written and closed: no 0.3-0.5 s of numba's and LLVM's teardown taking the CPU
    # from the command the user runs next (the first warm run was that much slower)
    exit_at_once(_main(*sys.argv[1:5]))
