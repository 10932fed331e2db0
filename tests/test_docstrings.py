"""The public face documents itself: every function exported by ``pendviz`` and by its
``continuation``, ``record``, ``replay``, ``periodic``, ``steady``, ``chaos``, ``startup``,
``files``, ``notebook``, ``plots``, ``sinks``, ``viewer``, ``errors``, ``models``,
``mechanics``, ``solve``, ``asymptotics`` and ``scene`` packages and ``lazy`` (every one but
``cli``, whose functions' docstrings are the verbs' --help) has a numpydoc docstring with a
Parameters section and a Returns (or Yields) section, as the docs site's API reference renders
them."""

from __future__ import annotations

import inspect

import pytest

import pendviz
import pendviz.asymptotics
import pendviz.chaos
import pendviz.continuation
import pendviz.errors
import pendviz.files
import pendviz.lazy
import pendviz.mechanics
import pendviz.models
import pendviz.notebook
import pendviz.periodic
import pendviz.plots
import pendviz.record
import pendviz.replay
import pendviz.scene
import pendviz.sinks
import pendviz.solve
import pendviz.startup
import pendviz.steady
import pendviz.viewer

DOCUMENTED = (
    pendviz, pendviz.continuation, pendviz.record, pendviz.replay, pendviz.periodic, pendviz.steady,
    pendviz.chaos, pendviz.startup, pendviz.files, pendviz.notebook, pendviz.plots, pendviz.sinks, pendviz.viewer,
    pendviz.errors, pendviz.models, pendviz.mechanics, pendviz.solve, pendviz.asymptotics, pendviz.scene,
    pendviz.lazy,
)  # fmt: skip


def _functions(module: object) -> list[tuple[str, object]]:
    names = getattr(module, "__all__", None) or [n for n in dir(module) if not n.startswith("_")]
    out = []
    for name in names:
        value = getattr(module, name)
        if inspect.isfunction(value) and inspect.signature(value).parameters:
            out.append((f"{module.__name__}.{name}", value))  # type: ignore[attr-defined]
    return out


@pytest.mark.parametrize(
    ("name", "function"),
    [f for module in DOCUMENTED for f in _functions(module)],
    ids=lambda v: v if isinstance(v, str) else "",
)
def test_a_public_function_says_its_parameters_and_what_it_returns(name: str, function: object) -> None:
    doc = inspect.getdoc(function) or ""
    assert "Parameters\n----------" in doc, f"{name}: no Parameters section"
    assert "Returns\n-------" in doc or "Yields\n------" in doc, f"{name}: no Returns section"
