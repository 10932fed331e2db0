"""The model pages in docs/models are generated from the models (not retyped) and current."""

from __future__ import annotations

from pathlib import Path

import pytest

import pendviz
from pendviz._docs import model_page

DOCS = Path(__file__).parents[1] / "docs"


def test_every_model_has_a_page_naming_its_parameters_and_coordinates() -> None:
    for mid in pendviz.model_ids():
        text = (DOCS / "models" / f"{mid}.md").read_text()
        model = pendviz.load_model(mid)
        assert all(f"| `{p}` |" in text for p in model.parameters)
        assert all(f"| `{c}` |" in text for c in model.coordinates)
        assert text.count("$$f_{") == model.n


@pytest.mark.parametrize("mid", ["duffing", "elastic-pendulum"])
def test_pages_are_what_the_generator_writes(mid: str) -> None:
    assert (DOCS / "models" / f"{mid}.md").read_text() == model_page(mid)


def test_docs_the_readme_links_exist() -> None:
    for name in ("conventions.md", "architecture.md", "asymptotics.md", "steady_states.md", "your_machine.md"):
        assert (DOCS / name).exists(), name


def test_the_tutorial_runs_as_written() -> None:
    """docs/your_machine.md: its Python block runs, and each command it shows names a verb and
    options that exist (their --help succeeds with every option it uses)."""
    import os
    import re
    import subprocess
    import sys

    text = (DOCS / "your_machine.md").read_text()
    root = DOCS.parent
    block = re.search(r"## From Python\n\n```python\n(.*?)```", text, re.S).group(1)
    subprocess.run([sys.executable, "-c", block], cwd=root, check=True, timeout=300)
    commands = re.findall(r"^pendviz (\S+) (.*?)(?:\s+#.*)?$", text, re.M)
    assert len(commands) >= 8
    for verb, rest in commands:
        help_text = subprocess.run(
            [sys.executable, "-m", "pendviz", verb, "--help"],
            capture_output=True,
            text=True,
            cwd=root,
            env={**os.environ, "COLUMNS": "200"},
        ).stdout
        for option in re.findall(r"(--[a-z-]+|-r)\b", rest):
            assert option in help_text, (verb, option)


def test_the_architecture_page_names_every_package() -> None:
    """docs/architecture.md (the docs site's architecture page) has an entry for every package
    under src/pendviz, so the structure it shows is the tree's."""
    root = Path(__file__).parents[1]
    text = (root / "docs" / "architecture.md").read_text()
    packages = sorted(p.parent.name for p in (root / "src" / "pendviz").glob("*/__init__.py"))
    missing = [p for p in packages if f"`{p}/`" not in text]
    assert not missing, missing
