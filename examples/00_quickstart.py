"""Quick start: record the triple rigid-body pendulum and say how to look at it.

Writes recordings/trbp.rrd (Rerun) and recordings/trbp.mcap (Foxglove), prints the model's linear
frequencies and what the files hold, and the commands that open them.

    python examples/00_quickstart.py [--smoke]
"""

from __future__ import annotations

import argparse

import pendviz
from pendviz.record import record


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a short run (seconds)")
    args = parser.parse_args()
    model = pendviz.load_model("trbp", f3=0.05)
    print(f"{model.title}: linear frequencies {model.natural_frequencies().round(4)} (per unit τ)")
    result = record(model, t_end=20.0 if args.smoke else 300.0)  # recordings/trbp.{rrd,mcap}
    print(f"{result.message}: {result.samples} samples")
    for path in result.paths:
        back = pendviz.replay.load(path)
        print(f"  {path} ({path.stat().st_size / 1e6:.1f} MB): {len(back)} samples of {', '.join(back.names)}")
    print("open with:  rerun recordings/trbp.rrd")
    print("            Foxglove: File > Open local file > recordings/trbp.mcap")
    print("            pendviz view recordings/trbp.rrd   (in the browser)")


if __name__ == "__main__":
    main()
