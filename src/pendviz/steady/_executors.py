"""Executors for sweeps: independent tasks on a local process pool (default) or an existing Dask
cluster. Tasks are plain functions of plain data, deterministic, so the results do not depend on
where they ran; a failed task comes back as its exception, the others are kept."""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any

from ..errors import InputError


def default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def run_tasks(
    fn: Callable[..., Any],
    tasks: Sequence[tuple[Any, ...]],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[Any]:
    """``[fn(*t) for t in tasks]`` (in order), in parallel; an exception raised by a task is
    returned in its place. ``scheduler`` (``tcp://HOST:PORT``) runs them on that Dask cluster,
    else ``workers`` processes (default: all cores; 1 runs in this process)."""
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise InputError(f"workers={workers!r} is out of range; allowed: an integer >= 1")
    results: list[Any] = [None] * len(tasks)
    done = 0
    if scheduler is not None:
        return _dask(fn, tasks, scheduler, progress)
    n = workers or default_workers()
    if n == 1 or len(tasks) <= 1:
        for i, t in enumerate(tasks):
            try:
                results[i] = fn(*t)
            except Exception as e:  # reported with its task, the sweep goes on
                results[i] = e
            done += 1
            if progress:
                progress(done, len(tasks))
        return results
    # fork: spawn would re-run a user's script without a __main__ guard; the sweep tasks use the
    # serial compiled integrators, which are safe in forked children
    context = multiprocessing.get_context("fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")
    with ProcessPoolExecutor(max_workers=min(n, len(tasks)), mp_context=context) as pool:
        futures = {pool.submit(fn, *t): i for i, t in enumerate(tasks)}
        for f in as_completed(futures):
            i = futures[f]
            try:
                results[i] = f.result()
            except Exception as e:
                results[i] = e
            done += 1
            if progress:
                progress(done, len(tasks))
    return results


def _dask(
    fn: Callable[..., Any],
    tasks: Sequence[tuple[Any, ...]],
    scheduler: str,
    progress: Callable[[int, int], None] | None,
) -> list[Any]:
    try:
        from distributed import Client
    except ImportError:
        raise InputError("a Dask scheduler needs dask.distributed; allowed: install pendviz[cluster]") from None
    try:
        client = Client(scheduler, timeout="3s", set_as_default=False)
    except (OSError, TimeoutError) as e:
        raise InputError(
            f"scheduler {scheduler!r} is unreachable ({type(e).__name__}); allowed: the address of a "
            "running Dask scheduler, e.g. tcp://127.0.0.1:8786"
        ) from None
    results: list[Any] = [None] * len(tasks)
    try:
        futures = [client.submit(fn, *t, pure=False) for t in tasks]
        for done, (i, f) in enumerate(enumerate(futures), start=1):
            try:
                results[i] = client.gather(f)
            except Exception as e:  # the task's own exception, re-raised by gather
                results[i] = e
            if progress:
                progress(done, len(tasks))
    finally:
        client.close()
    return results
