"""The README's promises: its test command is exactly what CI runs, its quick-start command
records the demo, and every command and file it names exists."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[1]
README = (ROOT / "README.md").read_text()


def _blocks() -> list[str]:
    return re.findall(r"```\n(.*?)```", README, flags=re.S)


def test_ci_runs_exactly_the_readme_test_command() -> None:
    test_command = next(b.strip() for b in _blocks() if "pytest" in b)
    assert test_command in (ROOT / ".ci" / "run").read_text().splitlines()


def test_quick_start_records_the_demo(tmp_path: Path) -> None:
    """The quick start's last step, `pendviz record trbp`, writes recordings/trbp.rrd and .mcap."""
    quick = next(b.strip() for b in _blocks() if "pendviz record trbp" in b)
    assert quick.startswith("python3 -m venv .venv && .venv/bin/pip install -e . && ")
    out = subprocess.run(
        [sys.executable, "-m", "pendviz", "record", "trbp"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env={**os.environ, "RERUN_ANALYTICS": "0"},
        timeout=600,
    )
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "recordings" / "trbp.rrd").stat().st_size > 0
    assert (tmp_path / "recordings" / "trbp.mcap").stat().st_size > 0


def test_named_files_and_verbs_exist() -> None:
    """Every file the README links exists, and every `pendviz VERB` it and docs/cli.md show is a
    verb of `pendviz --help` (the whole name: "frequency" is not "frequency-response")."""
    for path in re.findall(r"\]\(([^)#]+)\)", README):
        assert (ROOT / path).exists(), path
    help_text = subprocess.run([sys.executable, "-m", "pendviz", "--help"], capture_output=True, text=True).stdout
    verbs = set(re.findall(r"^│ ([a-z][a-z-]*) ", help_text, flags=re.M))
    assert {"record", "stream", "frequency-response", "periodic"} <= verbs, verbs
    for text in (README, (ROOT / "docs" / "cli.md").read_text()):
        for verb in set(re.findall(r"^pendviz ([a-z][a-z-]*)", text, flags=re.M)):
            assert verb in verbs, verb
