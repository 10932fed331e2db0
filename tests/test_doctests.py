"""The examples in the top entry points' docstrings run as written (in a folder of their own)."""

from __future__ import annotations

import doctest
import importlib
from pathlib import Path

import pytest

ENTRY_POINTS = [
    ("pendviz.models._registry", "load_model"),
    ("pendviz.solve._simulate", "simulate"),
    ("pendviz.solve._save", "save_trajectory"),
    ("pendviz.record._record", "record"),
    ("pendviz.record._stream", "stream"),
    ("pendviz.steady._response", "frequency_response"),
    ("pendviz.periodic._api", "periodic"),
    ("pendviz.periodic._backbones", "backbones"),
]


@pytest.mark.parametrize("module, name", ENTRY_POINTS, ids=[n for _, n in ENTRY_POINTS])
def test_the_docstring_examples_run(module: str, name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    mod = importlib.import_module(module)
    obj = getattr(mod, name)
    tests = doctest.DocTestFinder().find(obj, name, globs=dict(vars(mod)))
    examples = sum(len(t.examples) for t in tests)
    assert examples >= 2, f"{module}.{name} has no examples"
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for t in tests:
        runner.run(t)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {name} failed"


def test_there_are_at_least_thirty_example_lines() -> None:
    """The entry points carry 30 example lines or more between them."""
    lines = 0
    for module, name in ENTRY_POINTS:
        doc = getattr(importlib.import_module(module), name).__doc__ or ""
        lines += sum(1 for line in doc.splitlines() if line.strip().startswith((">>>", "...")))
    assert lines >= 30, lines
