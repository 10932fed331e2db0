"""The papers side by side: each page in docs/papers is what its example writes (the smoke run
gives the same claims, sources and verdicts), has at least 8 rows with one of the three verdicts
and a named source, and every figure the example saves has labelled axes with units and no empty
panel (checked on the matplotlib figure objects, not the pixels)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[2]
sys.path.insert(0, str(ROOT / "examples"))
from _paper_page import VERDICTS, parse_rows  # noqa: E402
from tests.examples.figure_audit import AUDIT, check_figures, parse  # noqa: E402

PAGES = {
    "000": "10_trbp.py",
    "001": "11_triple_pendulum.py",
    "002": "12_series_springs.py",
    "003": "13_spring_pendulum.py",
    "004": "14_rotating_spring_pendulum.py",
}
"""Seed → the example that writes its page."""


@pytest.fixture(scope="module", params=sorted(PAGES))
def smoke(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> tuple[str, Path, list]:  # type: ignore[type-arg]
    seed = request.param
    folder = tmp_path_factory.mktemp(f"seed{seed}")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "examples"), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run(
        [sys.executable, "-c", AUDIT, str(ROOT / "examples" / PAGES[seed]), "--smoke", "--pages", str(folder / "pages")],
        capture_output=True, text=True, cwd=folder, env=env, timeout=900,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    audit = parse(done.stdout)
    return seed, folder / "pages" / f"seed-{seed}.md", audit


def test_the_page_is_current(smoke) -> None:  # type: ignore[no-untyped-def]
    seed, written, _ = smoke
    committed = ROOT / "docs" / "papers" / f"seed-{seed}.md"
    assert committed.exists(), f"run `python examples/{PAGES[seed]}` to write {committed}"
    assert parse_rows(written.read_text()) == parse_rows(committed.read_text()), (
        f"docs/papers/seed-{seed}.md is stale: run `python examples/{PAGES[seed]}`"
    )


def test_the_page_has_eight_sourced_rows_with_verdicts(smoke) -> None:  # type: ignore[no-untyped-def]
    seed, _, _ = smoke
    rows = parse_rows((ROOT / "docs" / "papers" / f"seed-{seed}.md").read_text())
    assert len(rows) >= 8
    for claim, paper, verdict in rows:
        assert claim and paper and verdict in VERDICTS
    text = (ROOT / "docs" / "papers" / f"seed-{seed}.md").read_text()
    for line in text.splitlines():
        if line.startswith("| ") and not line.startswith("| claim") and " differs" in line.rsplit(" | ", 1)[-1]:
            assert "differs: " in line, f"a 'differs' without its reason: {line}"


def test_every_figure_has_axes_with_units_and_no_empty_panel(smoke) -> None:  # type: ignore[no-untyped-def]
    _, _, audit = smoke
    check_figures(audit)
