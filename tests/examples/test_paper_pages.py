"""The papers side by side: each page in docs/papers has at least 8 rows with one of the three
verdicts and a named source, and every 'differs' its reason. That each page is what its example
writes (the smoke run gives the same claims, sources and verdicts) and that every figure it saves
has labelled axes with units and no empty panel is checked where the example runs once:
tests/examples/test_examples.py."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[2]
sys.path.insert(0, str(ROOT / "examples"))
from _paper_page import VERDICTS, parse_rows  # noqa: E402

PAGES = {
    "000": "10_trbp.py",
    "001": "11_triple_pendulum.py",
    "002": "12_series_springs.py",
    "003": "13_spring_pendulum.py",
    "004": "14_rotating_spring_pendulum.py",
}
"""Seed → the example that writes its page."""


@pytest.mark.parametrize("seed", sorted(PAGES))
def test_the_page_has_eight_sourced_rows_with_verdicts(seed: str) -> None:
    rows = parse_rows((ROOT / "docs" / "papers" / f"seed-{seed}.md").read_text())
    assert len(rows) >= 8
    for claim, paper, verdict in rows:
        assert claim and paper and verdict in VERDICTS
    text = (ROOT / "docs" / "papers" / f"seed-{seed}.md").read_text()
    for line in text.splitlines():
        if line.startswith("| ") and not line.startswith("| claim") and " differs" in line.rsplit(" | ", 1)[-1]:
            assert "differs: " in line, f"a 'differs' without its reason: {line}"
