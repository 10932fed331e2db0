"""Start-up: `import pendviz`, `pendviz --help`, loading a model from the derivation cache, and the
first picture: `pendviz record trbp` and `pendviz models` on an empty cache directory
(PENDVIZ_CACHE_DIR, cold) and again once the cache is filled (warm), against the bare
interpreter start measured in the same run (python -c pass).

Bytecode is written as on a user's machine (PYTHONDONTWRITEBYTECODE is removed from the
children's environment); each cold run gets a new empty cache folder and the background
compilation it starts is waited for before the warm runs.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _env(cache: Path | None = None) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONDONTWRITEBYTECODE", "PENDVIZ_NO_BACKGROUND")}
    env["RERUN_ANALYTICS"] = "0"
    if cache is not None:
        env["PENDVIZ_CACHE_DIR"] = str(cache)
    return env


def _once(cmd: list[str], env: dict[str, str], cwd: Path | None = None) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=env, cwd=cwd)
    return time.perf_counter() - t0


def _time(cmd: list[str], repeat: int, env: dict[str, str] | None = None) -> float:
    return statistics.median(_once(cmd, env or _env()) for _ in range(repeat))


def _settled(cache: Path, timeout: float = 300.0) -> None:
    """Wait until no background compilation holds a lock in ``cache``."""
    deadline = time.monotonic() + timeout
    while any(cache.glob("*.warming")) and time.monotonic() < deadline:
        time.sleep(0.2)


def _first_picture(repeat: int) -> list[tuple[str, float]]:
    py = sys.executable
    record = [py, "-m", "pendviz", "record", "trbp"]
    listing = [py, "-m", "pendviz", "models"]
    cold, warm, models_cold = [], [], []
    with tempfile.TemporaryDirectory(prefix="pendviz-bench-") as tmp:
        for i in range(repeat):
            cache, work = Path(tmp) / f"cache{i}", Path(tmp) / f"work{i}"
            work.mkdir()
            models_cold.append(_once(listing, _env(cache), work))
            cold.append(_once(record, _env(cache), work))
            _settled(cache)
            warm.extend(_once(record, _env(cache), work) for _ in range(2))
    return [
        ("pendviz models (empty cache)", statistics.median(models_cold)),
        ("pendviz record trbp (empty cache)", statistics.median(cold)),
        ("pendviz record trbp (warm cache)", statistics.median(warm)),
    ]


def main(quick: bool = False) -> None:
    repeat = 3 if quick else 7
    py = sys.executable
    subprocess.run([py, "-c", "import pendviz; [pendviz.load_model(m) for m in pendviz.model_ids()]"], check=True,
                   env=_env())  # fmt: skip
    base = _time([py, "-c", "pass"], repeat)
    rows = [
        ("python -c pass (baseline)", base),
        ("import pendviz", _time([py, "-c", "import pendviz"], repeat)),
        ("pendviz --help", _time([py, "-m", "pendviz", "--help"], repeat)),
        ("import rerun (the .rrd writer's floor)", _time([py, "-c", "import rerun"], repeat)),
    ]
    for model in ("trbp", "triple-pendulum", "series-springs"):
        rows.append(
            (
                f"import + load_model('{model}') (cached)",
                _time([py, "-c", f"import pendviz; pendviz.load_model('{model}')"], repeat),
            )
        )
    rows += _first_picture(3 if quick else 5)
    print(f"{'start-up (median of ' + str(repeat) + ')':<48} {'s':>8} {'x baseline':>11}")
    for name, seconds in rows:
        print(f"{name:<48} {seconds:8.3f} {seconds / base:11.1f}")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
