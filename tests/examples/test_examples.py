"""Every example runs with --smoke and writes what it promises."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).parents[2] / "examples").glob("[0-9][0-9]_*.py"))
WRITES = {"00_quickstart.py": ["trbp.rrd", "trbp.mcap"], "01_custom_model.py": ["double-lissajous.rrd",
                                                                              "double-lissajous.mcap"]}


@pytest.mark.parametrize("example", EXAMPLES, ids=[e.name for e in EXAMPLES])
def test_example_runs_in_smoke_mode(example: Path, tmp_path: Path) -> None:
    doc = example.read_text().split('"""')[1].strip().splitlines()[0]
    assert doc and not doc.endswith(":"), "the module docstring's first line is the title"
    out = subprocess.run([sys.executable, str(example), "--smoke"], cwd=tmp_path, capture_output=True, text=True,
                         timeout=600, env={**os.environ, "RERUN_ANALYTICS": "0"})
    assert out.returncode == 0, out.stderr
    for name in WRITES.get(example.name, []):
        assert (tmp_path / "recordings" / name).stat().st_size > 0, name
