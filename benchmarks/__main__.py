"""Run every benchmark: ``python -m benchmarks [--quick] [NAME ...]`` (``--help`` lists them)."""

from __future__ import annotations

import sys

from . import (
    bench_basins,
    bench_bifurcation_set,
    bench_periodic,
    bench_record,
    bench_replay,
    bench_solve,
    bench_startup,
    bench_steady,
    bench_stream,
    bench_viewer,
)

BENCHMARKS = {
    "startup": bench_startup,
    "solve": bench_solve,
    "record": bench_record,
    "replay": bench_replay,
    "stream": bench_stream,
    "viewer": bench_viewer,
    "steady": bench_steady,
    "periodic": bench_periodic,
    "basins": bench_basins,
    "bifurcation-set": bench_bifurcation_set,
}


def main() -> None:
    args = sys.argv[1:]
    if {"--help", "-h"} & set(args):
        print("python -m benchmarks [--quick] [NAME ...]: run the benchmarks named (default: all)")
        print("  --quick  shorter runs")
        for name, module in BENCHMARKS.items():
            print(f"  {name:<9} {(module.__doc__ or '').strip().splitlines()[0]}")
        return
    names = [a for a in args if not a.startswith("-")]
    unknown = [n for n in names if n not in BENCHMARKS]
    if unknown:
        sys.exit(f"unknown benchmark {unknown[0]!r}; allowed: {', '.join(BENCHMARKS)}")
    for name in names or BENCHMARKS:
        BENCHMARKS[name].main(quick="--quick" in args)


if __name__ == "__main__":
    main()
