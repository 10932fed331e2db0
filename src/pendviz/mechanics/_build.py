"""From a model definition to cached, loadable numeric code and metadata.

The first load of a model runs its declaration, derives the equations and generates code; the
code and the metadata are written to the cache directory (``$PENDVIZ_CACHE_DIR``, default
``~/.cache/pendviz``) under a key that hashes the declaration's source, pendviz's mechanics sources
and the sympy version. Later loads read those files without importing sympy.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import inspect
import json
import os
import tempfile
import traceback
from collections.abc import Callable, Iterator, Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..files import write_text_atomic
from ._info import BodyInfo, CoordinateInfo, ExcitationInfo, ParameterInfo, SpringInfo

FORMAT = 6


@dataclass(frozen=True)
class PaperOrdering:
    """A seed paper's own multiple-scales ordering: the weight (power of ε) of each small
    parameter, the resonances it treats, and where the paper states it.

    Attributes
    ----------
    weights : mapping of str to int
        Small parameter name → its weight (the power of ε it is taken to be of).
    resonances : tuple of str
        The resonance cases the paper treats, as pendviz names them.
    source : str
        Where the paper states the ordering (section, equation).
    """

    weights: Mapping[str, int]
    resonances: tuple[str, ...]
    source: str


@dataclass(frozen=True)
class ModelDefinition:
    """Everything needed to build a model.

    Attributes
    ----------
    id
        the model id.
    declare
        fills a :class:`PlanarSystem` (imports sympy; run on the first load only).
    derived
        numeric hook, parameters → values of the derived symbols (and may raise
        :class:`InputError` for inconsistent parameters).
    initial_state
        numeric hook, the bound :class:`Model` → default initial state.
    equilibrium
        numeric hook, (parameters, derived values) → equilibrium coordinates
        (default: all zero).
    aliases
        extra parameter names accepted by ``load_model`` and turned into parameters by
        ``resolve`` (e.g. trbp's ``P1`` → ``sigma1``).
    resolve
        numeric hook, (given overrides, current values) → parameter values.
    notes
        free text shown by ``pendviz show`` (e.g. what the printed parameters imply).
    paper_ordering
        the paper's ordering, for ``asymptotic(model, ordering="paper")``.
    no_paper_ordering
        why there is no paper ordering (e.g. the paper's smallness assumptions are lost in its text).
    truncate
        with an order: the equations are replaced by their polynomial truncation about the
        equilibrium (see :mod:`._truncate`); the declaration must then define the derived values
        ``q0_<coordinate>``.
    """

    id: str
    declare: Callable[[Any], None]
    derived: Callable[[Mapping[str, float]], dict[str, float]] | None = None
    initial_state: Callable[[Any], Any] | None = None
    equilibrium: Callable[[Mapping[str, float], Mapping[str, float]], Any] | None = None
    aliases: tuple[str, ...] = ()
    resolve: Callable[[dict[str, Any], dict[str, float]], dict[str, float]] | None = None
    notes: Callable[[Mapping[str, float], Mapping[str, float]], list[str]] | None = None
    paper_ordering: PaperOrdering | None = None
    no_paper_ordering: str = ""
    truncate: int | None = None


def cache_dir() -> Path:
    """The derivation cache directory."""
    env = os.environ.get("PENDVIZ_CACHE_DIR")
    return Path(env) if env else Path.home() / ".cache" / "pendviz"


def _key(definition: ModelDefinition) -> str:
    h = hashlib.sha256()
    h.update(f"format={FORMAT};id={definition.id};truncate={definition.truncate}".encode())
    declare = definition.declare
    while declare is not None:  # a wrapped declaration (a variant) hashes the original's module too
        try:
            h.update(inspect.getsource(inspect.getmodule(declare) or declare).encode())
        except (OSError, TypeError):
            h.update(repr(declare).encode())
        declare = getattr(declare, "__wrapped__", None)
    h.update(_code_version())
    return h.hexdigest()[:20]


@functools.cache
def _code_version() -> bytes:
    """What every cache key hashes after the declaration, read once per process (a command
    checks the cache before it loads the model): the source of this package, the junction
    template its kernels copy, and sympy's version."""
    here = Path(__file__).parent
    parts = [f.read_bytes() for f in sorted(here.glob("*.py"))]
    parts.append((here.parent / "solve" / "_junction_template.py").read_bytes())
    try:
        from importlib.metadata import version

        parts.append(version("sympy").encode())
    except Exception:  # pragma: no cover - sympy is a dependency
        pass
    return b"".join(parts)


@dataclass
class Compiled:
    """A derived model: metadata (plain data) and the namespace of its generated functions, plus
    the same functions over numpy arrays (``vectorized``) for geometry of many samples at once.

    Attributes
    ----------
    meta : dict
        The derivation's plain data (coordinates, parameters, points, bodies, energies as text).
    functions : dict of str to callable
        The generated functions (right-hand side, Jacobian, energies, point positions).
    source : str
        Their generated Python source.
    kernel_path : Path or None
        File of the array kernels (``rhs_into``) for compiled integrators, in the cache.
    """

    meta: dict[str, Any]
    functions: dict[str, Any]
    source: str
    kernel_path: Path | None = None
    _vectorized: dict[str, Any] | None = None
    _parameters: tuple[ParameterInfo, ...] | None = None
    _coordinates: tuple[CoordinateInfo, ...] | None = None
    _python_kernels: dict[str, Any] | None = None
    _excitations: tuple[ExcitationInfo, ...] | None = None

    @property
    def vectorized(self) -> dict[str, Any]:
        if self._vectorized is None:
            import numpy

            # `from numpy import *` without the submodules numpy loads lazily (f2py, linalg, …:
            # 0.25 s on a first geometry call), which generated code never names
            names = {n: numpy.__dict__[n] for n in numpy.__all__ if n in numpy.__dict__}
            src = self.source.replace("from math import *", "# numpy's names: given by pendviz.mechanics._build")
            self._vectorized = _compile(src, self.meta["id"] + " (numpy)", names)
        return self._vectorized

    @property
    def python_kernels(self) -> dict[str, Any]:
        """The kernel source (``rhs_into``, ``jac_into``, ``parameter_terms``) run as plain Python,
        once for every model bound to these values' derivation."""
        if self._python_kernels is None:
            if self.kernel_path is None:
                raise RuntimeError(f"model {self.meta['id']}: no kernel source was generated")
            namespace: dict[str, Any] = {}
            exec(compile(self.kernel_path.read_text(), str(self.kernel_path), "exec"), namespace)
            self._python_kernels = namespace
        return self._python_kernels

    @property
    def parameters(self) -> list[ParameterInfo]:
        if self._parameters is None:  # parsed once: a batch of 1000 parameter sets binds 1000 models
            self._parameters = tuple(ParameterInfo.from_json(p) for p in self.meta["parameters"])
        return list(self._parameters)

    @property
    def coordinates(self) -> list[CoordinateInfo]:
        if self._coordinates is None:  # parsed once: every bound model reads them
            self._coordinates = tuple(CoordinateInfo(**c) for c in self.meta["coordinates"])
        return list(self._coordinates)

    @property
    def excitations(self) -> list[ExcitationInfo]:
        if self._excitations is None:
            self._excitations = tuple(ExcitationInfo(**e) for e in self.meta["excitations"])
        return list(self._excitations)

    @property
    def bodies(self) -> list[BodyInfo]:
        return [BodyInfo(**b) for b in self.meta["bodies"]]

    @property
    def springs(self) -> list[SpringInfo]:
        return [SpringInfo(**s) for s in self.meta["springs"]]


def _compile(source: str, name: str, names: dict[str, Any] | None = None) -> dict[str, Any]:
    namespace: dict[str, Any] = dict(names or {})
    exec(compile(source, f"<pendviz generated: {name}>", "exec"), namespace)
    return namespace


def _metadata(system: Any, derivation: Any, definition: ModelDefinition) -> dict[str, Any]:
    import sympy as sp

    names = {s: sp.Symbol(s.name) for s in derivation.q + derivation.qd}
    text = sp.sstr
    junction = None
    if system.junction is not None:
        junction = {"direction": system.junction.direction, "rates": system.junction.rates}
    return {
        "format": FORMAT,
        "id": system.id,
        "title": system.title,
        "description": system.description,
        "reference": system.reference,
        "time_unit": system.time_unit,
        "length_unit": system.length_unit,
        "errata": list(system.errata),
        "energy_kind": system.energy_kind,
        "parameters": [p.to_json() for p in system.parameters.values()],
        "derived": list(system.derived_names),
        "coordinates": [asdict(c) for c in system.coordinates],
        "excitations": [asdict(e) for e in system.excitations],
        "bodies": [asdict(b.info) for b in system.bodies],
        "springs": [asdict(s) for s in system.springs],
        "dampers": [asdict(s) for s in system.dampers],
        "points": list(derivation.points),
        "load_anchors": [[g[0], bool(g[3])] for g in derivation.load_geometry],
        "angles": list(derivation.angles),
        "pivot": {
            "kind": system.pivot_path.kind,
            "parameters": system.pivot_parameters,
            "frequencies": [
                str(getattr(system.pivot_path, a))
                for a in ("rate", "frequency", "wx", "wy")
                if hasattr(system.pivot_path, a)
            ],
        },
        "frame_rate": None if system.frame_rate is None else str(system.frame_rate),
        "junction": junction,
        "junction_mass": system.junction_mass,
        "truncate": definition.truncate,
        "equations": {
            "mass": [[text(e.xreplace(names)) for e in row] for row in derivation.mass.tolist()],
            "forcing": [text(e.xreplace(names)) for e in derivation.forcing],
            "kinetic": text(derivation.kinetic),
            "potential": text(derivation.potential),
        },
        "srepr": {
            "mass": sp.srepr(derivation.mass),
            "forcing": sp.srepr(derivation.forcing),
            "energy": sp.srepr(derivation.energy),
        },
    }


def _cache_paths(definition: ModelDefinition) -> tuple[Path, Path, Path]:
    """(generated code, metadata, kernels) of ``definition``'s cache entry."""
    key = _key(definition)
    folder = cache_dir()
    kernels = folder / f"pendviz_kernels_{definition.id.replace('-', '_')}_{key}.py"
    return folder / f"{definition.id}-{key}.py", folder / f"{definition.id}-{key}.json", kernels


def cache_writable() -> bool:
    """Whether the cache directory can be written (it, or the folder it would be made in)."""
    folder = cache_dir()
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    return folder.is_dir() and os.access(folder, os.W_OK)


def is_cached(definition: ModelDefinition) -> bool:
    """Whether ``definition``'s derivation is in the cache (its files exist: :func:`build` then
    loads it instead of deriving, unless the entry turns out damaged).

    Parameters
    ----------
    definition : ModelDefinition
        The declaration.

    Returns
    -------
    bool
        Whether its cache files exist.
    """
    return all(p.exists() for p in _cache_paths(definition))


def build(definition: ModelDefinition, *, use_cache: bool = True) -> Compiled:
    """Load ``definition``'s derived model from the cache, or derive, generate and cache it.

    Parameters
    ----------
    definition : ModelDefinition
        The declaration.
    use_cache : bool
        Read and write the cache.

    Returns
    -------
    Compiled
        The metadata, the generated functions (scalar and over arrays), their source and the
        kernel file.
    """
    code_path, meta_path, kernel_path = _cache_paths(definition)
    if use_cache and code_path.exists() and meta_path.exists() and kernel_path.exists():
        try:
            source = code_path.read_text()
            meta = json.loads(meta_path.read_text())
            if meta.get("format") == FORMAT and (not meta.get("junction") or _junction_path(kernel_path).exists()):
                return Compiled(meta, _compile(source, definition.id), source, kernel_path)
        except (OSError, ValueError, SyntaxError):
            pass  # a damaged cache entry is re-derived below
    from ._codegen import generate_source, junction_kernel_source, kernel_source
    from ._derive import derive
    from ._system import PlanarSystem

    system = PlanarSystem(definition.id, title=definition.id, default_provenance=_provenance(definition))
    with declaration_errors(definition):
        definition.declare(system)
        derivation = derive(system)
    if definition.truncate is not None:
        from ._truncate import truncate_derivation

        derivation = truncate_derivation(derivation, definition.truncate)
    source = generate_source(derivation)
    kernels = kernel_source(derivation)
    junction_kernels = None
    if system.junction is not None:
        template = Path(__file__).parents[1] / "solve" / "_junction_template.py"
        junction_kernels = junction_kernel_source(derivation) + "\n\n" + template.read_text()
    meta = _metadata(system, derivation, definition)
    if use_cache:
        _write_atomic(code_path, source)
        _write_atomic(meta_path, json.dumps(meta, indent=1))
        _write_atomic(kernel_path, kernels)
        if junction_kernels is not None:
            _write_atomic(_junction_path(kernel_path), junction_kernels)
    if not kernel_path.exists():  # no writable cache: keep the kernels in a temporary file
        kernel_path = Path(tempfile.mkdtemp(prefix="pendviz-")) / kernel_path.name
        kernel_path.write_text(kernels)
        if junction_kernels is not None:
            _junction_path(kernel_path).write_text(junction_kernels)
    return Compiled(meta, _compile(source, definition.id), source, kernel_path)


@dataclass(frozen=True)
class Summary:
    """What a listing of models shows, known without deriving.

    Attributes
    ----------
    id, title : str
        The model's id and title.
    coordinates : tuple of str
        Its generalized coordinates' names.
    time_unit : str
        ``"s"`` or ``"dimensionless"``.
    """

    id: str
    title: str
    coordinates: tuple[str, ...]
    time_unit: str


def summary(definition: ModelDefinition) -> Summary:
    """``definition``'s :class:`Summary`: from the cached metadata if it was derived before, else
    from running its declaration alone (sympy, ≈ 0.1 s; deriving the equations takes seconds).

    Parameters
    ----------
    definition : ModelDefinition
        The declaration.

    Returns
    -------
    Summary
        Id, title, coordinate names and time unit.
    """
    meta_path = cache_dir() / f"{definition.id}-{_key(definition)}.json"
    try:
        meta = json.loads(meta_path.read_text())
        coordinates = tuple(c["name"] for c in meta["coordinates"])
        return Summary(meta["id"], meta["title"], coordinates, meta["time_unit"])
    except (OSError, ValueError, KeyError, TypeError):
        pass
    from ._system import PlanarSystem

    system = PlanarSystem(definition.id, title=definition.id)
    with declaration_errors(definition):
        definition.declare(system)
    return Summary(system.id, system.title, tuple(c.name for c in system.coordinates), system.time_unit)


def _provenance(definition: ModelDefinition) -> str:
    """ "printed" for the models pendviz ships (their defaults are the seed papers'), else
    "declared" (a model file's author gave them)."""
    declare = definition.declare
    while getattr(declare, "__wrapped__", None) is not None:  # a truncated variant: the original's
        declare = declare.__wrapped__  # type: ignore[union-attr]
    return "printed" if (getattr(declare, "__module__", "") or "").startswith("pendviz.models.") else "declared"


@contextlib.contextmanager
def declaration_errors(definition: ModelDefinition) -> Iterator[None]:
    """An error raised while a definition is declared or derived as one :class:`InputError`:
    the model, the place in the declaring file (its deepest frame outside pendviz and sympy) and
    the message. ``PENDVIZ_DEBUG=1`` lets the original exception through with its traceback."""
    try:
        yield
    except InputError:
        raise
    except Exception as e:
        if os.environ.get("PENDVIZ_DEBUG") == "1":
            raise
        frames = traceback.extract_tb(e.__traceback__)
        ours = Path(__file__).parents[1]
        own = [f for f in frames if not Path(f.filename).is_relative_to(ours) and "site-packages" not in f.filename]
        where = f" at {own[-1].filename}:{own[-1].lineno}" if own else ""
        detail = str(e).splitlines()[0] if str(e) else ""
        raise InputError(
            f"model {definition.id!r}: its declaration failed{where}: {type(e).__name__}"
            f"{': ' + detail if detail else ''} (PENDVIZ_DEBUG=1 shows the traceback)"
        ) from None


def _junction_path(kernel_path: Path) -> Path:
    return kernel_path.with_name(kernel_path.stem + "_junction.py")


def _write_atomic(path: Path, text: str) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(path, text)
    except (OSError, InputError):
        pass  # an unwritable cache only costs speed
