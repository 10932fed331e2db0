"""Run every benchmark: ``python -m benchmarks [--quick]``."""

from __future__ import annotations

import sys

from . import bench_periodic, bench_record, bench_solve, bench_startup, bench_steady, bench_viewer


def main() -> None:
    quick = "--quick" in sys.argv
    bench_startup.main(quick=quick)
    bench_solve.main(quick=quick)
    bench_record.main(quick=quick)
    bench_viewer.main(quick=quick)
    bench_steady.main(quick=quick)
    bench_periodic.main(quick=quick)


if __name__ == "__main__":
    main()
