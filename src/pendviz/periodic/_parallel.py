"""Branches traced in parallel: each group of guesses (one orbit's phases) corrected and continued
both ways in its own task, on local processes or a Dask cluster (``solve.run_tasks``), then merged
in the order of the guesses with the same rule as the serial path (a seed on a branch already kept
is dropped)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..errors import InputError
from ..models import load_model, model_ids
from ..solve import Interrupted, interrupted, run_tasks
from ._branch import OrbitPoint, Tracer

Guess = tuple[np.ndarray, float, str, int]


def _trace_task(spec: dict[str, Any], guesses: list[tuple[list[float], float]]) -> dict[str, Any] | None:
    """In a worker: the first guess of the group that converges, continued both ways, as plain data."""
    model = load_model(spec["model"], truncate=spec["truncate"], **spec["parameters"])
    tracer = Tracer(model, **spec["tracer"])
    for y0, value in guesses:
        seed = tracer.start(np.asarray(y0, dtype=float), value)
        if seed is None:
            continue
        points = tracer.both_ways(seed)
        index = next(
            i
            for i, p in enumerate(points)
            if p is seed or p.value == seed.value and np.array_equal(p.state, seed.state)
        )
        return {
            "seed": index,
            "points": [
                (p.value, p.state.tolist(), p.period, p.multipliers.tolist(), p.tangent.tolist(), _nodes(p))
                for p in points
            ],
            "warnings": list(tracer.warnings),
        }
    return None


def _nodes(p: OrbitPoint) -> list[float] | None:
    return None if p.nodes is None else p.nodes.tolist()


def _array(nodes: list[float] | None) -> np.ndarray | None:
    return None if nodes is None else np.array(nodes)


def trace_groups(
    tracer: Tracer,
    guesses: list[Guess],
    *,
    workers: int | None,
    scheduler: str | None,
    progress: Callable[[str], None] | None,
) -> list[tuple[str, OrbitPoint, list[OrbitPoint]]]:
    """(origin, seed, branch) for every group of guesses that converged, in the guesses' order."""
    model = tracer.model
    if model.id not in model_ids():
        raise InputError(
            f"workers and schedulers rebuild the model by id; {model.id!r} is not built in; allowed: workers=1"
        )
    spec = {
        "model": model.id,
        "truncate": model.metadata.get("truncate"),
        "parameters": dict(model.parameters),
        "tracer": {
            "vary": tracer.vary,
            "lo": tracer.lo,
            "hi": tracer.hi,
            "multiple": tracer.multiple,
            "steps": tracer.steps,
            "y_scale": tracer.y_scale,
            "step": tracer.step,
            "max_step": tracer.max_step,
            "max_points": tracer.max_points,
            "segments": tracer.segments,
        },
    }
    groups: dict[int, tuple[str, list[tuple[list[float], float]]]] = {}
    for y0, value, origin, group in guesses:
        if tracer.lo <= value <= tracer.hi:
            groups.setdefault(group, (origin, []))[1].append((y0.tolist(), value))
    order = list(groups)
    done = [0]

    def tick(finished: int, total: int) -> None:
        if progress and finished != done[0]:
            done[0] = finished
            progress(f"{finished}/{total} seeds traced")

    results = run_tasks(
        _trace_task, [(spec, groups[g][1]) for g in order], workers=workers, scheduler=scheduler, progress=tick
    )
    out = []
    if interrupted(results):
        tracer.warnings.append(
            f"interrupted (Ctrl-C): {sum(not isinstance(r, Exception) for r in results)} of {len(results)} seeds traced"
        )
    for g, result in zip(order, results):
        if isinstance(result, Interrupted):
            continue
        if isinstance(result, Exception):
            tracer.warnings.append(
                f"a seed's task failed: {str(result).splitlines()[0] if str(result) else type(result).__name__}"
            )
            continue
        if result is None:
            continue
        tracer.warnings += [w for w in result["warnings"] if w not in tracer.warnings]
        points = [
            OrbitPoint(value, np.array(state), period, np.array(mult, dtype=complex), np.array(tangent), _array(nodes))
            for value, state, period, mult, tangent, nodes in result["points"]
        ]
        out.append((groups[g][0], points[result["seed"]], points))
    return out
