"""Every example runs with --smoke and writes what it promises: its recordings and PNGs, every saved
figure with labelled axes with units and no empty panel, and for the five papers' examples the
page of docs/papers it writes, with the committed page's claims, sources and verdicts."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pendviz
from tests.examples.figure_audit import AUDIT, check_figures, parse
from tests.examples.test_paper_pages import PAGES, ROOT, parse_rows

EXAMPLES = sorted((Path(__file__).parents[2] / "examples").glob("[0-9][0-9]_*.py"))
WRITES = {
    "00_quickstart.py": ["trbp.rrd", "trbp.mcap"],
    "01_custom_model.py": ["double-lissajous.rrd", "double-lissajous.mcap"],
    "10_trbp.py": [
        "trbp-asymptotic.rrd",
        "trbp_compare_modal.png",
        "trbp_compare_paper.png",
        "trbp_modulation.png",
        "trbp_response.png",
    ],
    "11_triple_pendulum.py": [
        "triple-pendulum-chaotic.rrd",
        "triple_pendulum_chaotic.png",
        "triple_pendulum_poincare.png",
        "triple_pendulum_compare.png",
        "triple_pendulum_modulation.png",
        "triple_pendulum_response.png",
    ],
    "12_series_springs.py": [
        "series-springs-asymptotic.rrd",
        "series_springs_compare.png",
        "series_springs_response.png",
    ],
    "13_spring_pendulum.py": [
        "spring-pendulum-asymptotic.rrd",
        "spring_pendulum_compare.png",
        "spring_pendulum_modulation.png",
        "spring_pendulum_response.png",
    ],
    "15_periodic.py": ["duffing_periodic.png", "trbp_periodic.png", "duffing_periodic.json"],
    "14_rotating_spring_pendulum.py": [
        "rotating-spring-pendulum-asymptotic.rrd",
        "rotating_spring_pendulum_compare.png",
    ]
    + [f"rotating_spring_pendulum_h{h}_{k}.png" for h in ("0", "2.5", "4.5") for k in ("time", "phase", "3d")],
}


def _check_png(path: Path) -> None:
    """A real PNG of plausible size with content: many distinct colours, not one flat field."""
    from PIL import Image

    image = Image.open(path)
    image.verify()
    image = Image.open(path).convert("RGB")
    w, h = image.size
    assert 300 <= w <= 4000 and 200 <= h <= 4000, (path.name, image.size)
    pixels = np.asarray(image, dtype=float)
    assert pixels.std() > 10, f"{path.name} looks blank"
    assert (pixels.min(axis=2) < 200).mean() > 0.01, f"{path.name} has almost nothing drawn"


@pytest.mark.parametrize("example", EXAMPLES, ids=[e.name for e in EXAMPLES])
def test_example_runs_in_smoke_mode(example: Path, tmp_path: Path) -> None:
    doc = example.read_text().split('"""')[1].strip().splitlines()[0]
    assert doc and not doc.endswith(":"), "the module docstring's first line is the title"
    out = subprocess.run(  # under the figure audit: each saved figure's axes are checked below
        [sys.executable, "-c", AUDIT, str(example), "--smoke"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "RERUN_ANALYTICS": "0"},
    )
    assert out.returncode == 0, out.stderr
    for name in WRITES.get(example.name, []):
        path = tmp_path / "recordings" / name
        assert path.stat().st_size > 0, name
        if name.endswith(".png"):
            _check_png(path)
        if name.endswith(".rrd"):
            assert len(pendviz.replay.load(path)) > 10
    made = {p.name for p in (tmp_path / "recordings").iterdir()}
    assert set(WRITES.get(example.name, [])) <= made
    if any(name.endswith(".png") for name in WRITES.get(example.name, [])):
        check_figures(parse(out.stdout))
    seed = next((s for s, name in PAGES.items() if name == example.name), None)
    if seed is not None:  # the paper's page: its smoke rows are the committed page's
        committed = ROOT / "docs" / "papers" / f"seed-{seed}.md"
        written = tmp_path / "docs" / "papers" / f"seed-{seed}.md"
        assert committed.exists(), f"run `python examples/{example.name}` to write {committed}"
        assert parse_rows(written.read_text()) == parse_rows(committed.read_text()), (
            f"docs/papers/seed-{seed}.md is stale: run `python examples/{example.name}`"
        )
