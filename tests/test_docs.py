"""The model pages in docs/models are generated from the models (not retyped) and current."""

from __future__ import annotations

from pathlib import Path

import pytest

import pendviz
from pendviz._docs import model_page

DOCS = Path(__file__).parents[1] / "docs"


def test_every_model_has_a_page_naming_its_parameters_and_coordinates() -> None:
    for mid in pendviz.models():
        text = (DOCS / "models" / f"{mid}.md").read_text()
        model = pendviz.load_model(mid)
        assert all(f"| `{p}` |" in text for p in model.parameters)
        assert all(f"| `{c}` |" in text for c in model.coordinates)
        assert text.count("$$f_{") == model.n


@pytest.mark.parametrize("mid", ["duffing", "elastic-pendulum"])
def test_pages_are_what_the_generator_writes(mid: str) -> None:
    assert (DOCS / "models" / f"{mid}.md").read_text() == model_page(mid)


def test_docs_the_readme_links_exist() -> None:
    for name in ("conventions.md", "architecture.md", "asymptotics.md", "steady_states.md"):
        assert (DOCS / name).exists(), name
