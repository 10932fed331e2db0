"""Ahead-of-time builds: numba's ``pycc`` compiles numba kernels into CPython extension modules
for this host's CPU, atomically (a temporary file moved into place), under a lock file, with a
marker where a build failed so that it is not tried again; the modules load in milliseconds and
need no numba. The solver's integrators (:mod:`pendviz.solve`) and the slow flow's kernels
(:mod:`pendviz.steady`) are built with these helpers. ``PENDVIZ_NO_BACKGROUND=aot`` (or ``1``):
nothing is built or loaded."""

from __future__ import annotations

import functools
import hashlib
import importlib.machinery
import importlib.util
import os
import platform
import shutil
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

from ._switches import background_allowed


@functools.lru_cache(maxsize=1)
def cpu_flags() -> tuple[str, ...]:
    """The CPU's feature flags as Linux lists them (``flags``, or ``Features`` on ARM).

    Returns
    -------
    tuple of str
        The flags; empty where there is no ``/proc/cpuinfo``.
    """
    try:
        with open("/proc/cpuinfo") as f:
            line = next((line for line in f if line.startswith(("flags", "Features"))), "")
    except OSError:
        return ()
    return tuple(line.split(":", 1)[-1].split())


@functools.lru_cache(maxsize=8)
def host_digest(contents: str) -> str:
    """8 hex digits of this machine's architecture, its CPU flags and ``contents`` (what a module
    holds): the name of an ahead-of-time module built here from those contents."""
    flags = " ".join(cpu_flags()) or platform.processor()
    return hashlib.sha256(f"{platform.machine()} {flags} {contents}".encode()).hexdigest()[:8]


def extension_suffix() -> str:
    """The file name ending of this interpreter's extension modules (``.cpython-311-….so``)."""
    return importlib.machinery.EXTENSION_SUFFIXES[0]


def enabled() -> bool:
    """Whether ahead-of-time modules may be built and loaded (``PENDVIZ_NO_BACKGROUND=aot``: not).

    Returns
    -------
    bool
        True unless the switch leaves them out.
    """
    return background_allowed("aot")


def buildable() -> bool:
    """Whether this machine can build the module: numba's ``pycc``, the setuptools it compiles
    with, and a C compiler (looked up, not imported)."""
    if not enabled() or importlib.util.find_spec("numba") is None or importlib.util.find_spec("setuptools") is None:
        return False
    if not any(shutil.which(c) for c in (os.environ.get("CC", "cc"), "cc", "gcc", "clang")):
        return False
    return importlib.util.find_spec("numba.pycc") is not None  # imports numba itself: last


def take_lock(lock: Path, stale: float) -> bool | None:
    """Create the file ``lock`` (True: this process now holds it), or find it held by a live
    process (False; one older than ``stale`` seconds is taken to be left by a process that died,
    and taken over), or None where its folder is not writable.

    Parameters
    ----------
    lock : Path
        The lock file.
    stale : float
        Seconds after which a lock is taken to be abandoned.

    Returns
    -------
    bool or None
        True (held now), False (held by another), None (not writable).
    """
    try:
        os.close(os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644))
        return True
    except FileExistsError:
        try:
            fresh = time.time() - lock.stat().st_mtime < stale
        except OSError:
            fresh = False
        if fresh:
            return False
        lock.unlink(missing_ok=True)
        return take_lock(lock, stale)
    except OSError:
        return None


def load_extension(file: Path, name: str, exports: tuple[str, ...]) -> ModuleType | None:
    """The extension module ``name`` in ``file`` if it loads and holds ``exports``, else None
    (also where ahead-of-time modules are switched off, ``PENDVIZ_NO_BACKGROUND=aot``).

    Parameters
    ----------
    file : Path
        The extension module's file.
    name : str
        Its module name.
    exports : tuple of str
        Names it must hold.

    Returns
    -------
    module or None
        The loaded module, or None.
    """
    if not enabled() or not file.exists():
        return None
    try:
        loader = importlib.machinery.ExtensionFileLoader(name, str(file))
        spec = importlib.util.spec_from_loader(name, loader)
        module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
        loader.exec_module(module)
    except (ImportError, OSError):
        return None
    return module if all(hasattr(module, e) for e in exports) else None


def new_module(name: str) -> Any:
    """numba's ``pycc`` builder of the extension module ``name``, for this host's CPU (call only
    where :func:`buildable`).

    Parameters
    ----------
    name : str
        The extension module's name.

    Returns
    -------
    numba.pycc.CC
        The builder (``target_cpu`` ``"host"``).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pycc is pending deprecation
        from numba.pycc.cc import CC
    cc = CC(name)
    cc.target_cpu = "host"
    cc.verbose = False
    return cc


def compile_module(cc: Any, target: Path, failed: Path) -> Path | None:
    """Compile ``cc`` into ``target`` atomically (a temporary file moved into place): ``target``,
    or None after a compiler or linker failure, which ``failed`` then marks (so that it is not
    tried again).

    Parameters
    ----------
    cc : numba.pycc.CC
        The module's builder, its exports declared (:func:`new_module`).
    target : Path
        The extension module's file.
    failed : Path
        The marker written after a failed build.

    Returns
    -------
    Path or None
        ``target``, or None after a failure.
    """
    with tempfile.TemporaryDirectory(dir=target.parent, prefix=".aot-") as tmp:
        cc.output_dir = tmp
        cc.output_file = target.name
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                cc.compile()
        except Exception:  # a compiler or linker failure: the fallback serves, and no run tries again
            failed.touch()
            return None
        os.chmod(Path(tmp) / target.name, 0o755)
        os.replace(Path(tmp) / target.name, target)
    return target


class CachedModule:
    """One ahead-of-time extension module in the cache, built in a background process by the first
    run that could use it (that run, and any before the build ends, takes the caller's fallback);
    loaded once per process, looked for again at most every ``look_again`` seconds while missing.

    Parameters
    ----------
    name : str
        The extension module's name.
    exports : tuple of str
        Names it must hold.
    path : callable
        ``path()``: its file on this host (a digest of the host and the kernels' source in the name).
    builder : str
        The module whose ``__main__`` builds it (``python -m builder``, through :meth:`build_here`).
    stale : float
        Seconds after which a build's lock is taken to be left by a process that died.
    look_again : float
        Seconds between looks for a module that was not built (a background build may end
        meanwhile; hot callers should not look at the disk on every call).
    """

    def __init__(
        self, name: str, exports: tuple[str, ...], path: Callable[[], Path], builder: str,
        *, stale: float = 600.0, look_again: float = 1.0,
    ) -> None:  # fmt: skip
        self.name, self.exports, self.path, self.builder = name, exports, path, builder
        self.stale, self.look_again = stale, look_again
        self._loaded: list[ModuleType | None] = []
        self._looked = 0.0

    def failed(self) -> Path:
        """The marker of a build that failed here (it is not tried again)."""
        return self.path().with_suffix(".failed")

    def lock(self) -> Path:
        """The file a build holds while it runs."""
        return self.path().with_suffix(".building")

    def load(self) -> ModuleType | None:
        """The built module, or None: then a background build is started where one can be (not
        built, not failed before, none running) and the caller uses its fallback."""
        if self._loaded and self._loaded[0] is not None:
            return self._loaded[0]
        now = time.monotonic()
        if self._loaded and now - self._looked < self.look_again:
            return None
        self._looked = now
        module = load_extension(self.path(), self.name, self.exports)
        if module is not None:
            self._loaded[:] = [module]
            return module
        if not self._loaded:  # once per process: look for a way to build it
            self._loaded.append(None)
            self._start_build()
        return None

    def _start_build(self) -> None:
        from ._processes import detached, python_module

        if self.failed().exists() or not buildable() or not self._take():
            return
        if detached(python_module(self.builder)) is None:  # own session: a Ctrl-C of the run does not stop it
            self.lock().unlink(missing_ok=True)

    def _take(self) -> bool | None:
        """Take the build's lock: True, False where another live build holds it, None where the
        cache is not writable."""
        try:
            self.lock().parent.mkdir(parents=True, exist_ok=True)
        except OSError:
            return None
        return take_lock(self.lock(), self.stale)

    def ensure(self, build: Callable[[], object], timeout: float = 300.0) -> ModuleType | None:
        """The built module, built here first with ``build()`` if missing (or waited for while
        another process builds it, up to ``timeout`` s): for the test suite and the benchmarks,
        which measure the compiled code. None where it cannot be built."""
        deadline = time.monotonic() + timeout
        while True:
            module = load_extension(self.path(), self.name, self.exports)
            if module is not None or not buildable() or self.failed().exists():
                self._loaded[:] = [module]
                return module
            taken = self._take()
            if taken:
                self.build_here(build)
            elif taken is None or time.monotonic() > deadline:  # a read-only cache: nothing to wait for
                return None
            else:
                time.sleep(0.5)

    def build_here(self, build: Callable[[], object]) -> None:
        """Run ``build()`` in this process, then release the build's lock (the background
        process's ``__main__``)."""
        try:
            build()
        finally:
            self.lock().unlink(missing_ok=True)
