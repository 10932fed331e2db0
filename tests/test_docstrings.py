"""The top of the public face documents itself: every function exported by ``pendviz`` and by
``pendviz.continuation`` has a numpydoc docstring with a Parameters section and a Returns (or
Yields) section, as the docs site's API reference renders them."""

from __future__ import annotations

import inspect

import pytest

import pendviz
import pendviz.continuation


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
    _functions(pendviz) + _functions(pendviz.continuation),
    ids=lambda v: v if isinstance(v, str) else "",
)
def test_a_public_function_says_its_parameters_and_what_it_returns(name: str, function: object) -> None:
    doc = inspect.getdoc(function) or ""
    assert "Parameters\n----------" in doc, f"{name}: no Parameters section"
    assert "Returns\n-------" in doc or "Yields\n------" in doc, f"{name}: no Returns section"
