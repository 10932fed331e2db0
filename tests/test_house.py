"""The house rules of ``src/pendviz``, kept by a test: data flows one way (no import cycle between
modules, function-local imports included), packages talk through their public faces (no import of
another package's underscore module or name), and rooms stay small (no file over 450 lines, no
function over 80, the numba step loops of the kernel templates excepted: see their comment)."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).parents[1] / "src" / "pendviz"
MAX_FILE_LINES = 450
MAX_FUNCTION_LINES = 80
KERNEL_STEP_LOOPS = {
    ("pendviz.solve._kernel_template", "dop853_run"),
    ("pendviz.solve._kernel_template_rk45", "rk45_run"),
    ("pendviz.solve._kernel_template_rk45", "dop853_section"),
}


def _modules() -> dict[str, Path]:
    out = {}
    for path in SRC.rglob("*.py"):
        parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _is_package(path: Path) -> bool:
    return path.name == "__init__.py"


def _target(module: str, path: Path, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = module.split(".")
    if not _is_package(path):
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(modules: dict[str, Path]) -> list[tuple[str, str, list[str]]]:
    """(importing module, imported module, imported names) for every import, at any depth."""
    out = []
    for module, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                out.append((module, _target(module, path, node), [a.name for a in node.names]))
            elif isinstance(node, ast.Import):
                out.extend((module, a.name, []) for a in node.names)
    return out


def _package(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 2 or (len(parts) == 2 and not parts[1].startswith("_")) else ""


def _edges(modules: dict[str, Path]) -> dict[str, set[str]]:
    """Module → the modules it needs (``from . import x`` needs x, not the package)."""
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for a, b, names in _imports(modules):
        if not b.startswith("pendviz"):
            continue
        subs = [f"{b}.{n}" for n in names if f"{b}.{n}" in modules]
        targets = subs + ([b] if not names or len(subs) < len(names) else [])
        graph[a].update(t for t in targets if t in modules and t != a)
    return graph


def test_one_lazy_import_mechanism() -> None:
    """Every package that imports its public names on first use does it with pendviz.lazy: no
    hand-written module ``__getattr__``."""
    hand_written = [str(f.relative_to(SRC)) for f in SRC.rglob("*.py") if "\ndef __getattr__(" in f.read_text()]
    assert not hand_written


PROCESS_MACHINERY = ("subprocess.Popen(", "os._exit(", "atexit.register(", "start_new_session")
"""What starts a process beside a command's own or ends one without the interpreter's teardown."""


def _process_machinery(root: Path) -> list[str]:
    """(file: call) for each use of :data:`PROCESS_MACHINERY` under ``root`` outside its ``startup``."""
    return [
        f"{f.relative_to(root)}: {call}"
        for f in sorted(root.rglob("*.py"))
        if "startup" not in f.relative_to(root).parts
        for call in PROCESS_MACHINERY
        if call in f.read_text()
    ]


def test_start_up_machinery_lives_in_one_package(tmp_path: Path) -> None:
    """Background processes, the writer process and the fast exits are pendviz.startup's: no other
    package starts a process or skips the teardown itself (and the check sees one that does)."""
    assert not _process_machinery(SRC)
    (tmp_path / "startup").mkdir()
    (tmp_path / "solve").mkdir()
    (tmp_path / "startup" / "_processes.py").write_text("import os\nos._exit(0)\n")
    (tmp_path / "solve" / "_warmup.py").write_text("import os, subprocess\nsubprocess.Popen(['x'])\nos._exit(0)\n")
    assert _process_machinery(tmp_path) == ["solve/_warmup.py: subprocess.Popen(", "solve/_warmup.py: os._exit("]


def test_no_import_cycle() -> None:
    """No module imports (directly or through others) a module that imports it back."""
    graph = _edges(_modules())
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(v: str, stack: list[str]) -> None:
        state[v] = 1
        stack.append(v)
        for w in sorted(graph[v]):
            if state.get(w) == 1:
                cycles.append(stack[stack.index(w) :] + [w])
            elif w not in state:
                visit(w, stack)
        stack.pop()
        state[v] = 2

    for v in sorted(graph):
        if v not in state:
            visit(v, [])
    assert not cycles, cycles


def _private_imports(modules: dict[str, Path]) -> list[tuple[str, str]]:
    bad = []
    for a, b, names in _imports(modules):
        if not b.startswith("pendviz"):
            continue
        for t in [b] + [f"{b}.{n}" for n in names if f"{b}.{n}" in modules]:
            private = any(p.startswith("_") and not p.startswith("__") for p in t.split(".")[1:])
            if private and _package(t) != _package(a):
                bad.append((a, t))
        if _package(b) != _package(a):
            bad += [(a, f"{b}:{n}") for n in names if n.startswith("_") and not n.startswith("__")]
    return bad


def test_no_cross_package_import_of_a_private_module_or_name() -> None:
    """A package takes from another only what that package exports: no ``other._module`` and no
    ``_name`` from another package (the root's public modules errors, files, version are shared)."""
    bad = _private_imports(_modules())
    assert not bad, bad


def test_rooms_hold_one_idea() -> None:
    """No source file over 450 lines and no function over 80 lines but the kernel step loops,
    docstrings not counted (the numpydoc sections every public function carries are not code)."""
    long_files = {m: n for m, p in _modules().items() if (n := _code_lines(p.read_text())) > MAX_FILE_LINES}
    assert not long_files, long_files
    long_functions = []
    for module, path in _modules().items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = (node.end_lineno or node.lineno) - node.lineno + 1
                doc = node.body[0] if node.body else None
                if (
                    isinstance(doc, ast.Expr)
                    and isinstance(doc.value, ast.Constant)
                    and isinstance(doc.value.value, str)
                ):
                    lines -= (doc.end_lineno or doc.lineno) - doc.lineno + 1
                if lines > MAX_FUNCTION_LINES and (module, node.name) not in KERNEL_STEP_LOOPS:
                    long_functions.append((module, node.name, lines))
    assert not long_functions, long_functions


def _code_lines(text: str) -> int:
    """The file's lines less those of its docstrings (module, classes, functions)."""
    lines = len(text.splitlines())
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body:
            doc = node.body[0]
            if isinstance(doc, ast.Expr) and isinstance(doc.value, ast.Constant) and isinstance(doc.value.value, str):
                lines -= (doc.end_lineno or doc.lineno) - doc.lineno + 1
    return lines


def test_the_file_size_counts_code_not_docstrings() -> None:
    text = '"""Module.\n\nMore."""\n\n\ndef f():\n    """One.\n\n    Two.\n    """\n    return 1\n'
    assert len(text.splitlines()) == 11 and _code_lines(text) == 4  # 3 + 4 docstring lines less


def test_the_checks_see_a_violation(tmp_path: Path) -> None:
    """The cycle and privacy checks are not vacuous: they find what they look for in a sample."""
    sample = {"pendviz.a._x": tmp_path / "x.py", "pendviz.b._y": tmp_path / "y.py"}
    sample["pendviz.a._x"].write_text("from ..b._y import f\n")
    sample["pendviz.b._y"].write_text("def f():\n    from ..a._x import _g\n")
    graph = _edges(sample)
    assert graph["pendviz.a._x"] == {"pendviz.b._y"} and graph["pendviz.b._y"] == {"pendviz.a._x"}
    assert set(_private_imports(sample)) == {
        ("pendviz.a._x", "pendviz.b._y"),
        ("pendviz.b._y", "pendviz.a._x"),
        ("pendviz.b._y", "pendviz.a._x:_g"),
    }


ANALYSIS = {"mechanics", "models", "solve", "asymptotics", "steady", "periodic", "chaos", "continuation"}
"""Packages that compute: they never import an output."""
OUTPUT = {"record", "sinks", "viewer", "cli", "plots", "notebook"}
"""Packages that show or write what was computed."""
BASE = {"startup", "lazy"}
"""Packages every other may use: they import no other (the command line asks them first)."""
SINK_MAY_USE = {"models", "solve"}
"""The analyses a sink may import (curves reach it as data or through a protocol)."""


def _layer_violations(imports: list[tuple[str, str, list[str]]]) -> list[tuple[str, str]]:
    """(importer, imported) for every import, at any depth and type-checking ones included, of an
    output package by an analysis package, or of an analysis beyond models and solve by a sink."""
    bad = []
    for a, b, _ in imports:
        if not b.startswith("pendviz."):
            continue
        pa, pb = _package(a), _package(b)
        if pa in ANALYSIS and pb in OUTPUT:
            bad.append((a, b))
        elif pa == "sinks" and pb in ANALYSIS - SINK_MAY_USE:
            bad.append((a, b))
        elif pa in BASE and pb not in BASE | {""}:
            bad.append((a, b))
    return bad


def test_analyses_never_import_outputs_and_sinks_only_models_and_solve() -> None:
    """Data flows one way between the layers: model → solver → analyses → outputs."""
    bad = _layer_violations(_imports(_modules()))
    assert not bad, bad


def test_the_layer_contract_catches_a_violation() -> None:
    """The check itself: an analysis importing a sink, a sink importing steady, are caught; an
    output importing an analysis and a sink importing solve are not; the base (startup) importing
    the solver is caught, the solver importing the base is not."""
    imports = [
        ("pendviz.steady._response", "pendviz.sinks", ["RunInfo"]),
        ("pendviz.sinks._curves", "pendviz.steady", ["ResponseCurve"]),
        ("pendviz.cli._steady", "pendviz.steady", ["frequency_response"]),
        ("pendviz.sinks._rerun", "pendviz.solve", ["Chunk"]),
        ("pendviz.startup._builder", "pendviz.solve", ["cpu_flags"]),
        ("pendviz.solve._aot", "pendviz.startup", ["buildable"]),
    ]
    assert _layer_violations(imports) == [
        ("pendviz.steady._response", "pendviz.sinks"),
        ("pendviz.sinks._curves", "pendviz.steady"),
        ("pendviz.startup._builder", "pendviz.solve"),
    ]


MAX_PRIVATE_NAMES_WITHIN = 15
"""Private names a module may take from a sibling module of its package: more is one idea split
across two rooms (merge them, or make the names the package's inner face)."""


def _private_names_within(modules: dict[str, Path]) -> list[tuple[str, str, str]]:
    """(importer, sibling module, name) for every underscore name taken from a sibling module."""
    out = []
    for a, b, names in _imports(modules):
        if not b.startswith("pendviz") or a == b or _package(a) != _package(b):
            continue
        out += [(a, b, n) for n in names if n.startswith("_") and not n.startswith("__") and f"{b}.{n}" not in modules]
    return out


def test_modules_trade_few_private_names_within_a_package() -> None:
    """At most 15 underscore names cross between the modules of one package."""
    found = _private_names_within(_modules())
    assert len(found) <= MAX_PRIVATE_NAMES_WITHIN, found


def test_the_private_name_count_sees_a_sibling_s_private_name(tmp_path: Path) -> None:
    sample = {"pendviz.a._x": tmp_path / "x.py", "pendviz.a._y": tmp_path / "y.py"}
    sample["pendviz.a._x"].write_text("from ._y import _f, g\n")
    sample["pendviz.a._y"].write_text("def _f(): ...\ndef g(): ...\n")
    assert _private_names_within(sample) == [("pendviz.a._x", "pendviz.a._y", "_f")]
