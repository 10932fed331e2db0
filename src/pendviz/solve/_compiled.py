"""Running a model's compiled integrators (numba): DOP853 with dense output, fixed-step RK4 and
batches over cores. The kernels are the model's generated ``rhs_into`` plus
``_kernel_template.py``, ``_kernel_template_rk45.py`` and ``_kernel_template_shooting.py``, assembled into one file in
the derivation cache so that numba caches the machine code per model."""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import math
import sys
import weakref
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from ..files import write_text_atomic
from ..models import Model
from ..startup import numba_allowed
from . import _aot
from ._limits import BLOWUP, MAX_STEPS, STEPS_PER_CALL, out_of_steps
from ._tableaus import inline
from ._trajectory import FAILED, INTERRUPTED, SUCCESS, Chunk

_TEMPLATES = ("_kernel_template.py", "_kernel_template_rk45.py", "_kernel_template_shooting.py")
"""The integrators' source, appended in this order to each model's generated kernels."""
_HERE = Path(__file__).parent
_MODULES: dict[str, Any] = {}
_PARAMETERS: weakref.WeakKeyDictionary[Model, np.ndarray] = weakref.WeakKeyDictionary()
_BY_KERNEL: dict[tuple[Path, bool, bool], Any] = {}
"""Each kernel module by what selects it (kernel source, massless junction, algebraic junction): a
new binding of a model (a continuation's every parameter value) finds it without a path built."""


@functools.cache
def available() -> bool:
    """Whether numba can be used (``PENDVIZ_NO_NUMBA=1`` forces the Python path). Looked up, not
    imported: importing numba takes 0.2 s, which a run that starts on scipy (:mod:`._warmup`)
    does not need."""
    if not numba_allowed():
        return False
    return "numba" in sys.modules or importlib.util.find_spec("numba") is not None


def supports(model: Model) -> bool:
    """Every model: (q, q') states, and the massless-junction form (q, u) of series-springs."""
    return True


def kernel_file(model: Model, algebraic: bool | None = None) -> tuple[Path, Path, str]:
    """The assembled kernel file of ``model`` in the derivation cache (named by the model's key and
    the templates' digest), the generated code it starts with, and its variant: a massless-junction
    model gets the damped-only right-hand side (``"_damped"``) unless its junction is algebraic
    (``algebraic`` overrides the model's own: a batch over parameters that undamp it)."""
    base = model.kernel_path
    variant = ""
    if model.massless_junction:
        base = base.with_name(base.stem + "_junction.py")
        if not (model.algebraic_junction if algebraic is None else algebraic):
            variant = "_damped"
    return base.with_name(f"{base.stem}{variant}_{_template_digest()}.py"), base, variant


_MARKERS: dict[tuple[Path, bool, bool, str], Path] = {}
"""Each ready marker by what names it (every short run of a sweep or a continuation asks)."""


def ready_marker(model: Model, method: str) -> Path:
    """The file that says ``method``'s integrator (DOP853 or RK45) of ``model`` is in numba's disk
    cache: written after its first compiled call returns, in whichever process made it."""
    key = (model.kernel_path, model.massless_junction, model.algebraic_junction, method)
    if key not in _MARKERS:
        _MARKERS[key] = marker_path(kernel_file(model)[0], method)
    return _MARKERS[key]


def marker_path(kernel: Path, method: str) -> Path:
    """:func:`ready_marker` of the kernel file ``kernel``."""
    return kernel.with_suffix(".dop853.ready" if method == "DOP853" else ".rk45.ready")


def kernels(model: Model, algebraic: bool | None = None) -> Any:
    """The compiled kernel module of ``model`` (compiled on first use, cached on disk); see
    :func:`kernel_file`. Where the DOP853 run's ahead-of-time module is built (:mod:`._aot`), its
    kernels come from it and numba is imported only for the others."""
    selector = (model.kernel_path, model.massless_junction, model.massless_junction and model.algebraic_junction)
    if algebraic is None and (known := _BY_KERNEL.get(selector)) is not None:
        return known
    path, base, variant = kernel_file(model, algebraic)
    key = str(path)
    if key not in _MODULES:
        fast = None if variant or model.massless_junction else _aot.load(path)
        if fast is not None:
            terms = model.python_kernels()["parameter_terms"]
            _MODULES[key] = _aot.Kernels(fast, terms, lambda: _jit(path, base, variant))
        else:
            _MODULES[key] = _jit(path, base, variant)
    if algebraic is None:
        _BY_KERNEL[selector] = _MODULES[key]
    return _MODULES[key]


def jit_kernels(model: Model, algebraic: bool | None = None) -> ModuleType:
    """The kernel module of ``model`` compiled by numba (on first use; cached on disk)."""
    return _jit(*kernel_file(model, algebraic))


def _jit(path: Path, base: Path, variant: str) -> ModuleType:
    key = f"jit:{path}"
    if key not in _MODULES:
        if not path.exists():
            template = inline("\n\n".join((_HERE / name).read_text() for name in _TEMPLATES))
            binding = "\n\nrhs_into = damped_rhs_into\n" if variant else ""
            write_text_atomic(path, base.read_text() + binding + "\n\n" + template)
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
        sys.modules[path.stem] = module  # numba's disk cache re-imports the module by name
        spec.loader.exec_module(module)  # type: ignore[union-attr]
        _MODULES[key] = module
    return _MODULES[key]


@functools.lru_cache(maxsize=1)
def _template_digest() -> str:
    """The hash of the integrator templates and of the compiled vector math they use, part of the
    kernel file's name (read once per process), and whether that vector math is SIMD here: numba's
    disk cache does not see which implementation an overload chose; and scipy's version, whose
    coefficients the kernel file holds as literals."""
    from importlib.metadata import version

    from ._vector_math import mode

    sources = (*_TEMPLATES, "_junction_template.py", "_vector_math.py", "_tableaus.py")
    text = "".join((_HERE / name).read_text() for name in sources) + mode() + version("scipy")
    return hashlib.sha256(text.encode()).hexdigest()[:10]


def parameters(model: Model) -> np.ndarray:
    """The kernels' parameter array: the model's parameters, then their parameter-only terms
    (evaluated once per model: ``jacobian`` is called at every point of a continuation).

    Parameters
    ----------
    model : Model
        The model.

    Returns
    -------
    (P,) ndarray
        The parameter array.
    """
    cached = _PARAMETERS.get(model)
    if cached is None:
        values = model.parameter_values
        cached = _PARAMETERS[model] = np.array(values + kernels(model).parameter_terms(values), dtype=float)
    return cached


kernel_parameters = parameters
"""The public name of :func:`parameters` (the periodic corrector fits its law of λ to them)."""


def rhs(model: Model, t: float, y: Sequence[float] | np.ndarray) -> np.ndarray:
    """The compiled right-hand side at one state (for tests and benchmarks)."""
    out = np.empty(model.state_size)
    kernels(model).rhs(float(t), np.asarray(y, dtype=float), parameters(model), out)
    return out


def kernel_jacobian(model: Model, t: float, y: Sequence[float] | np.ndarray) -> np.ndarray | None:
    """The compiled Jacobian ∂(dy/dt)/∂y at one state, or None where no kernel exists."""
    k = kernels(model)
    if k.jac is None:
        return None
    out = np.empty((model.state_size, model.state_size))
    k.jac(float(t), np.ascontiguousarray(y, dtype=float), parameters(model), out)
    return out


def jacobian(model: Model, t: float, y: Sequence[float] | np.ndarray) -> np.ndarray:
    """∂(dy/dt)/∂y at state ``y`` and time ``t``: the generated analytic Jacobian, compiled where
    numba is there (else :meth:`Model.jacobian`: the same kernel in Python, or central
    differences for a massless junction).

    Parameters
    ----------
    model : Model
        The model.
    t : float
        Time.
    y : (state_size,) array_like
        The state.

    Returns
    -------
    (state_size, state_size) ndarray
        The Jacobian.
    """
    if available():
        J = kernel_jacobian(model, t, y)
        if J is not None:
            return J
    return model.jacobian(t, y)


def variational_stepper(
    model: Model, method: str = "rk4"
) -> Callable[[float, np.ndarray, np.ndarray, float, int], bool] | None:
    """The compiled fixed-step integrator (``"rk4"`` or the order-8 ``"dop853"``) of the state and
    its variational equations, or None without numba or a kernel Jacobian: ``step(t, y, Phi, h,
    m)`` advances y (state size,) and Phi (state size × k, C order; k may be 0) in place by ``m``
    steps of size ``h`` and says whether every state stayed finite.

    Parameters
    ----------
    model : Model
        The model.
    method : str
        ``"rk4"`` or ``"dop853"``.

    Returns
    -------
    callable or None
        ``step(t, y, Phi, h, m) -> bool``.
    """
    if not available():
        return None
    k = kernels(model)
    if getattr(k, "jac", None) is None:
        return None
    p = parameters(model)
    kernel = {"rk4": k.variational_rk4, "dop853": k.variational_dop853}[method]

    def step(t: float, y: np.ndarray, Phi: np.ndarray, h: float, m: int) -> bool:
        return bool(kernel(t, y, Phi, h, m, p))

    return step


def shooting_corrector(model: Model) -> Callable[..., int] | None:
    """The compiled corrector of single shooting (``shoot_correct`` of
    ``_kernel_template_shooting.py``), or None without numba or a kernel Jacobian.

    Parameters
    ----------
    model : Model
        The model.

    Returns
    -------
    callable or None
        The corrector.
    """
    if not available():
        return None
    k = kernels(model)
    if getattr(k, "jac", None) is None:
        return None
    return k.shoot_correct  # type: ignore[no-any-return]


def _loop_state(
    k: Any,
    p: np.ndarray,
    y0: np.ndarray,
    t0: float,
    t_end: float,
    max_step: float,
    rtol: float,
    atol: float,
    order: int,
) -> tuple[np.ndarray, ...]:
    """(y, f, st, F, y_old): the arrays an adaptive loop of ``k`` (``dop853_run``, ``rk45_run``)
    starts from at (t0, y0) — the state, its derivative, the loop's state with the first step
    (see ``dop853_run``), the stages' and the last state's buffers."""
    n = len(y0)
    y = np.array(y0, dtype=float)
    f = np.empty(n)
    k.rhs(t0, y, p, f)
    st = np.array([t0, k.first_step(t0, y, f, t_end, max_step, rtol, atol, p, order), 0.0, 0.0, 0.0, 0.0, 2.0, 0.0])
    return y, f, st, np.zeros((7, n)), np.zeros(n)


def dense_states(
    model: Model, y0: np.ndarray, grid: np.ndarray, rtol: float, atol: float, p: np.ndarray | None = None
) -> np.ndarray | None:
    """The states at the times ``grid`` (increasing, from ``grid[0]``) of one compiled adaptive
    DOP853 run from ``y0`` — :func:`dop853_chunks` in one array, without its chunks (a short run
    per periodic orbit) — or None where the run fails, diverges or is not compiled (a massless
    junction: ``simulate`` projects its states). ``p``: the kernel parameters to run with instead
    of the model's (:func:`kernel_parameters` of a model of the same definition).

    Parameters
    ----------
    model : Model
        The model.
    y0 : (state_size,) ndarray
        The initial state.
    grid : (N,) ndarray
        Output times, increasing.
    rtol, atol : float
        Tolerances.
    p : ndarray, optional
        Kernel parameters.

    Returns
    -------
    (N, state_size) ndarray or None
        The states, or None.
    """
    if not available() or model.massless_junction:
        return None
    k = kernels(model)
    p = parameters(model) if p is None else np.ascontiguousarray(p, dtype=float)
    n = model.state_size
    g = np.ascontiguousarray(grid, dtype=float)
    t0, t_end = float(g[0]), float(g[-1])
    y, f, st, F, y_old = _loop_state(k, p, y0, t0, t_end, np.inf, rtol, atol, 7)
    st[2] = 1.0  # the grid's first time is t0: its state is the initial one, written below
    out_t, out = np.empty(g.size), np.empty((g.size, n))
    out[0] = y
    held = 1
    while st[7] < MAX_STEPS:
        code, written = k.dop853_run(
            st, y, f, F, y_old, t_end, g, out_t[held:], out[held:], rtol, atol, np.inf, BLOWUP, p, STEPS_PER_CALL
        )
        held += written
        if held == g.size:
            return out
        if code not in (0, 2):
            return None
    return None


def dop853_chunks(
    model: Model,
    y0: np.ndarray,
    t0: float,
    t_end: float,
    grid: np.ndarray | None,
    rtol: float,
    atol: float,
    max_step: float,
    blowup: float,
    chunk_size: int,
    method: str = "DOP853",
    max_steps: int = MAX_STEPS,
) -> Iterator[Any]:
    """Adaptive compiled integration (DOP853 or RK45) in chunks of at most ``chunk_size`` samples
    (shorter ones while steps are small: the loop returns every :data:`STEPS_PER_CALL` steps);
    a run past ``max_steps`` steps ends as failed."""
    k = kernels(model)
    run, order = (k.dop853_run, 7) if method == "DOP853" else (k.rk45_run, 4)
    p = parameters(model)
    n = model.state_size
    max_step = float(max_step) if math.isfinite(max_step) else np.inf
    y, f, st, F, y_old = _loop_state(k, p, y0, t0, t_end, max_step, rtol, atol, order)
    g = np.zeros(0) if grid is None else np.ascontiguousarray(grid, dtype=float)
    first_t, first_y = [], []
    if grid is None or (g.size and g[0] == t0):
        first_t, first_y = [t0], [y.copy()]
        if grid is not None:
            st[2] = 1.0
    out_t, out_y = np.empty(chunk_size), np.empty((chunk_size, n))
    status, message = SUCCESS, f"reached t_end = {t_end:g}"
    pending: tuple[list[float], list[np.ndarray]] = (first_t, first_y)
    last_t = t0
    marker = None if model.massless_junction else ready_marker(model, method)
    marker = None if marker in _MARKED else marker
    while True:
        try:
            budget = min(STEPS_PER_CALL, max(1, max_steps - int(st[7])))
            code, written = run(st, y, f, F, y_old, t_end, g, out_t, out_y, rtol, atol, max_step, blowup, p, budget)
            ts = np.concatenate([np.array(pending[0]), out_t[:written]])
            ys = np.concatenate([np.array(pending[1]).reshape(-1, n), out_y[:written]])
        except KeyboardInterrupt:
            status, message = INTERRUPTED, f"interrupted at t = {last_t:.9g}"
            break
        if marker is not None:
            _mark(marker)
            marker = None
        pending = ([], [])
        if ts.size:
            last_t = float(ts[-1])
        if code == 2 and st[7] >= max_steps:
            yield Chunk(ts, ys, int(st[6]), FAILED, out_of_steps(max_steps, st[0]))
            return
        if code in (0, 2):
            if ts.size:
                yield Chunk(ts, ys, int(st[6]))
            continue
        if code == -1:
            status, message = (
                FAILED,
                (f"solver failed at t = {st[0]:.9g}: Required step size is less than spacing between numbers."),
            )
        elif code == -2:
            status, message = FAILED, f"diverged (non-finite or > {blowup:g} state) at t = {st[0]:.9g}"
        yield Chunk(ts, ys, int(st[6]), status, message)
        return
    yield Chunk(np.array(pending[0]), np.array(pending[1]).reshape(-1, n), int(st[6]), status, message)


def rk4_chunks(
    model: Model, y0: np.ndarray, t0: float, t_end: float, dt: float, blowup: float, chunk_size: int
) -> Iterator[Any]:
    k = kernels(model)
    p = parameters(model)
    n = model.state_size
    y = np.array(y0, dtype=float)
    n_steps = int(math.floor((t_end - t0) / dt + 1e-9))
    last = t_end - (t0 + n_steps * dt)
    last = last if last > 1e-9 * dt else 0.0
    st = np.array([t0, 0.0, 0.0])
    first = True
    while True:
        # fresh buffers each chunk, handed on without a copy; the first starts with the initial state
        start = 1 if first else 0
        ts, ys = np.empty(chunk_size + start), np.empty((chunk_size + start, n))
        if first:
            ts[0], ys[0] = t0, y
        try:
            code, written = k.rk4_run(st, y, dt, n_steps, last, ts[start:], ys[start:], blowup, p)
        except KeyboardInterrupt:
            yield Chunk(ts[:start], ys[:start], int(st[2]), INTERRUPTED, f"interrupted at t = {t0 + st[1] * dt:.9g}")
            return
        ts, ys = ts[: start + written], ys[: start + written]
        first = False
        if code == 0:
            yield Chunk(ts, ys, int(st[2]))
            continue
        if code == 1:
            yield Chunk(ts, ys, int(st[2]), SUCCESS, f"reached t_end = {t_end:g}")
        else:
            t_bad = t0 + st[1] * dt if st[1] <= n_steps else t_end
            yield Chunk(ts, ys, int(st[2]), FAILED, f"diverged (non-finite or > {blowup:g} state) at t = {t_bad:.9g}")
        return


_MARKED: set[Path] = set()
"""Ready markers this process has written: a continuation's or a sweep's every short run would
otherwise touch its marker again."""


def _mark(marker: Path) -> None:
    """Write a ready marker (once its integrator's first compiled call returned)."""
    try:
        marker.touch()
    except OSError:  # a read-only cache: the next cold run compiles in its own process again
        pass
    _MARKED.add(marker)
