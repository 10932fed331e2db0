"""The first derivation of a model in a process of its own (what `pendviz record` starts on an
empty cache before its imports): the command then loads what that process derived, the same
equations as deriving here; a command that fails before it needs the model leaves no such
process running; a cached model, a file model, an unknown id or PENDVIZ_NO_BACKGROUND=derive start none."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from pendviz.startup._derivation import DERIVER


def _python(code: str, cache: Path, **env: str) -> subprocess.CompletedProcess[str]:
    environment = {**os.environ, "PENDVIZ_NO_BACKGROUND": "handover"}  # derivations may start
    environment.update({"PENDVIZ_CACHE_DIR": str(cache), **env})
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], env=environment, capture_output=True, text=True, timeout=300
    )


def test_a_prestarted_derivation_is_what_load_model_gets(tmp_path: Path) -> None:
    """On an empty cache the derivation starts elsewhere, load_model waits for its cache entry
    (deriving nothing here) and the equations are those derived in this process."""
    out = _python(
        """
        import sys, json
        import numpy as np
        from pendviz.models import prestart_derivation, load_model
        from pendviz.startup._derivation import _PENDING
        started = prestart_derivation("duffing")
        pid = _PENDING["duffing"].pid
        m = load_model("duffing")
        again = prestart_derivation("duffing")
        y = np.array([0.3, -0.2])
        print(json.dumps({"started": started, "again": again, "pending": len(_PENDING),
                          "derived_here": "pendviz.mechanics._derive" in sys.modules,
                          "rhs": m.rhs(0.7, y).tolist()}))
        """,
        tmp_path / "cache",
    )
    assert out.returncode == 0, out.stderr
    import json

    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["started"] and not got["again"] and got["pending"] == 0
    assert not got["derived_here"], "load_model derived the model again instead of loading the other process's"
    here = _python(
        """
        import json, numpy as np
        from pendviz.models import load_model
        print(json.dumps(load_model("duffing").rhs(0.7, np.array([0.3, -0.2])).tolist()))
        """,
        tmp_path / "other-cache",
        PENDVIZ_NO_BACKGROUND="handover,derive",
    )
    assert here.returncode == 0, here.stderr
    np.testing.assert_array_equal(got["rhs"], json.loads(here.stdout.strip().splitlines()[-1]))


def test_no_prestart_for_a_cached_file_or_unknown_model_or_when_disabled(tmp_path: Path) -> None:
    """None where the command would derive nothing or derive it anyway: a cached model, a file
    model (its code runs once, in the command), an unknown id, PENDVIZ_NO_BACKGROUND=derive, and a
    cache folder that cannot be made (the other process's entry would never be found)."""
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    out = _python("from pendviz.models import prestart_derivation; print(prestart_derivation('duffing'))",
                  blocker / "cache")  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False"]
    model_file = tmp_path / "mine.py"
    model_file.write_text("raise RuntimeError('the file model must not be imported by the prestart')\n")
    out = _python(
        f"""
        import os
        from pendviz.models import prestart_derivation, load_model
        load_model("duffing")
        print(prestart_derivation("duffing"), prestart_derivation({str(model_file)!r}),
              prestart_derivation("no-such-model"))
        os.environ["PENDVIZ_NO_BACKGROUND"] = "derive"
        print(prestart_derivation("elastic-pendulum"))
        """,
        tmp_path / "cache",
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False"] * 4


def _derivers(cache: Path) -> list[int]:
    """Processes deriving for ``cache`` (by their command line and environment)."""
    found = []
    for proc in Path("/proc").iterdir():
        try:
            cmdline = (proc / "cmdline").read_bytes()
            environ = (proc / "environ").read_bytes()
        except OSError:
            continue
        if DERIVER.encode() in cmdline and f"PENDVIZ_CACHE_DIR={cache}".encode() in environ:
            found.append(int(proc.name))
    return found


@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="needs Linux /proc to see the processes")
def test_a_command_failing_on_bad_input_leaves_no_derivation_running(tmp_path: Path) -> None:
    """`pendviz record duffing --t-end abc` on an empty cache: exit 2 before the command needs
    the model, and the derivation it started is stopped with it (a cold cache costs no more
    than the command did)."""
    cache = tmp_path / "cache"
    env = {**os.environ, "PENDVIZ_CACHE_DIR": str(cache)}
    env["PENDVIZ_NO_BACKGROUND"] = "handover"  # derivations may start
    out = subprocess.run(
        [sys.executable, "-m", "pendviz", "record", "duffing", "--t-end", "abc", "--out", str(tmp_path / "r")],
        env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert out.returncode == 2, out.stderr
    assert "'abc' is not a valid float" in out.stderr
    deadline = time.monotonic() + 5
    while _derivers(cache) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _derivers(cache) == []
