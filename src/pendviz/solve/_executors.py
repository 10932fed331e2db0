"""Executors for sweeps: independent tasks on a local process pool (default) or an existing Dask
cluster. Tasks are plain functions of plain data, deterministic, so the results do not depend on
where they ran; a failed task comes back as its exception, the others are kept. Ctrl-C stops the
sweep: the task running returns what it computed as :class:`Interrupted`, the others are
cancelled (also :class:`Interrupted`), and the results so far are returned."""

from __future__ import annotations

import contextlib
import math
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from ..errors import InputError

GRACE_SECONDS = 0.5
"""After Ctrl-C, how long the running tasks have to hand back what they computed (from a terminal
they are interrupted too and answer within a few ms; else they are stopped)."""


class Interrupted(Exception):
    """A task stopped by Ctrl-C (or cancelled by it).

    Parameters
    ----------
    partial : object, optional
        What it computed before it stopped, if anything (also the attribute ``partial``).
    """

    def __init__(self, partial: Any = None) -> None:
        super().__init__("interrupted (Ctrl-C) before it finished")
        self.partial = partial

    def __reduce__(self) -> tuple[Any, ...]:  # through a process pool with its partial result
        return (Interrupted, (self.partial,))


def interrupted(results: Sequence[Any]) -> bool:
    """Whether Ctrl-C stopped the sweep that gave ``results``.

    Parameters
    ----------
    results : sequence
        What :func:`run_tasks` returned.

    Returns
    -------
    bool
        Whether an :class:`Interrupted` is among them.
    """
    return any(isinstance(r, Interrupted) for r in results)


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
    else ``workers`` processes (default: all cores; 1 runs in this process).

    Parameters
    ----------
    fn : callable
        A module-level function (pickled to the workers).
    tasks : sequence of tuple
        Each call's arguments.
    workers : int, optional
        Processes (None: all cores).
    scheduler : str, optional
        A Dask scheduler address.
    progress : callable, optional
        ``progress(done, total)`` as tasks finish.

    Returns
    -------
    list
        Each task's result or exception, in order (an :class:`Interrupted` for the tasks Ctrl-C
        stopped).
    """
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
            except KeyboardInterrupt:
                results[i] = Interrupted()
            except Exception as e:  # reported with its task, the sweep goes on (an Interrupted one too)
                results[i] = e
            if isinstance(results[i], Interrupted):
                return [r if k <= i else Interrupted() for k, r in enumerate(results)]
            done += 1
            if progress:
                progress(done, len(tasks))
        return results
    import multiprocessing  # here: importing the solvers should not pay for a process pool
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    # fork: spawn would re-run a user's script without a __main__ guard; the sweep tasks use the
    # serial compiled integrators, which are safe in forked children
    context = multiprocessing.get_context("fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")
    pool = ProcessPoolExecutor(max_workers=min(n, len(tasks)), mp_context=context, initializer=_one_interrupt)
    futures = {pool.submit(_task, fn, *t): i for i, t in enumerate(tasks)}
    pending = set(futures)
    with _ctrl_c_as_flag() as stop:
        # Ctrl-C only sets ``stop``: a KeyboardInterrupt inside wait() could leave a future's lock
        # held and hang the pool's thread, and the exit with it
        while pending and not stop.is_set():
            finished, pending = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
            for f in finished:
                results[futures[f]] = _outcome(f)
                done += 1
                if progress:
                    progress(done, len(tasks))
            if any(isinstance(results[futures[f]], Interrupted) for f in finished):
                stop.set()  # a worker was interrupted: the sweep stops
        if stop.is_set():  # the running tasks (interrupted too, from a terminal) hand back their work
            for f in pending:
                f.cancel()  # those not started
            for child in multiprocessing.active_children():  # as a terminal's Ctrl-C would (signal to one pid)
                with contextlib.suppress(OSError):
                    os.kill(child.pid, signal.SIGINT)  # type: ignore[arg-type]
            finished, pending = wait({f for f in pending if not f.cancelled()}, timeout=GRACE_SECONDS)
            for f in finished:
                results[futures[f]] = _outcome(f)
            results = [Interrupted() if r is None else r for r in results]  # cancelled or still running
            pool.shutdown(wait=False, cancel_futures=True)
            for child in multiprocessing.active_children():  # the pool's workers still running a task
                child.terminate()
            return results
    pool.shutdown()
    return results


@contextlib.contextmanager
def _ctrl_c_as_flag() -> Iterator[threading.Event]:
    """Within (in the main thread), Ctrl-C sets the event instead of raising KeyboardInterrupt."""
    stop = threading.Event()
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return
    previous = signal.signal(signal.SIGINT, lambda signum, frame: stop.set())
    try:
        yield stop
    finally:
        signal.signal(signal.SIGINT, previous)


_BUSY = [False]
"""In a pool worker: whether a task is running (Ctrl-C interrupts tasks, never the pool's own loop)."""


def _one_interrupt() -> None:
    """In a pool worker: Ctrl-C raises KeyboardInterrupt in a running task, once; the same Ctrl-C
    forwarded by the parent right after (a terminal sends it to both) is ignored, and so is one
    that finds the worker idle (its pool's queues would break), so the worker hands back its task."""
    last = [-math.inf]

    def handler(signum: int, frame: Any) -> None:
        now = time.monotonic()
        if _BUSY[0] and now - last[0] > 2 * GRACE_SECONDS:
            last[0] = now
            raise KeyboardInterrupt

    signal.signal(signal.SIGINT, handler)


def _task(fn: Callable[..., Any], *args: Any) -> Any:
    """``fn(*args)`` in a pool worker, interruptible while it runs."""
    _BUSY[0] = True
    try:
        return fn(*args)
    except KeyboardInterrupt:
        raise Interrupted() from None
    finally:
        _BUSY[0] = False


def _outcome(future: Any) -> Any:
    """A finished task's result, or its exception (a worker's KeyboardInterrupt as Interrupted)."""
    try:
        return future.result()
    except KeyboardInterrupt:
        return Interrupted()
    except Exception as e:
        return e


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
    futures = []
    try:
        futures = [client.submit(fn, *t, pure=False) for t in tasks]
        for done, (i, f) in enumerate(enumerate(futures), start=1):
            try:
                results[i] = client.gather(f)
            except Exception as e:  # the task's own exception, re-raised by gather
                results[i] = e
            if progress:
                progress(done, len(tasks))
            if isinstance(results[i], Interrupted):
                raise KeyboardInterrupt
    except KeyboardInterrupt:  # the cluster's tasks are cancelled; what came back is kept
        client.cancel(futures)
        results = [Interrupted() if r is None else r for r in results]
    finally:
        client.close()
    return results
