"""The excursions of periodic orbits: half the peak-to-peak swing of each coordinate over one
period, from one compiled DOP853 run per orbit with dense output."""

from __future__ import annotations

import numpy as np

from ..solve import dense_states, simulate
from ._branch import OrbitPoint, Tracer

SAMPLES = 512
"""Samples per orbit (DOP853's dense output) for its excursions: a sinusoid's peak within 2e-5."""


def excursions(tracer: Tracer, points: list[OrbitPoint]) -> dict[str, np.ndarray]:
    """Half the peak-to-peak excursion of each coordinate over each orbit."""
    model = tracer.model
    out = np.zeros((len(points), model.n))
    unit = np.linspace(0.0, 1.0, SAMPLES + 1)
    for i, p in enumerate(points):
        law = tracer.kernel_parameters(p.value)  # the compiled corrector's, which found the orbit
        if law is not None:
            y = dense_states(model, p.state, p.period * unit, 1e-10, 1e-12, law)
        else:
            y = dense_states(tracer.flow(p.value).model, p.state, p.period * unit, 1e-10, 1e-12)
        if y is None:  # no compiled run (a massless junction's states are projected by simulate)
            m = tracer.flow(p.value).model
            run = simulate(m, t_end=p.period, y0=p.state, dt=p.period / SAMPLES, rtol=1e-10, atol=1e-12)
            y = run.y if len(run) else p.state[None, :]
        q = np.ascontiguousarray(y[:, : model.n].T)  # numpy reduces a tall array's columns 7x slower
        out[i] = (q.max(axis=1) - q.min(axis=1)) / 2
    return {c: out[:, j] for j, c in enumerate(model.coordinates)}
