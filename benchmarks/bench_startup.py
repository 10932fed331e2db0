"""Start-up: `import pendviz`, `pendviz --help` and loading a model from the derivation cache,
against the bare interpreter start measured in the same run (python -c pass)."""

from __future__ import annotations

import statistics
import subprocess
import sys
import time


def _time(cmd: list[str], repeat: int) -> float:
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples)


def main(quick: bool = False) -> None:
    repeat = 3 if quick else 7
    py = sys.executable
    subprocess.run([py, "-c", "import pendviz; [pendviz.load_model(m) for m in pendviz.models()]"], check=True)
    base = _time([py, "-c", "pass"], repeat)
    rows = [
        ("python -c pass (baseline)", base),
        ("import pendviz", _time([py, "-c", "import pendviz"], repeat)),
        ("pendviz --help", _time([py, "-m", "pendviz", "--help"], repeat)),
    ]
    for model in ("trbp", "triple-pendulum", "series-springs"):
        rows.append(
            (
                f"import + load_model('{model}') (cached)",
                _time([py, "-c", f"import pendviz; pendviz.load_model('{model}')"], repeat),
            )
        )
    print(f"{'start-up (median of ' + str(repeat) + ')':<48} {'s':>8} {'x baseline':>11}")
    for name, seconds in rows:
        print(f"{name:<48} {seconds:8.3f} {seconds / base:11.1f}")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
