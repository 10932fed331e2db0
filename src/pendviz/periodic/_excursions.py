"""The excursions of periodic orbits: half the peak-to-peak swing of each coordinate over one
period, from one compiled DOP853 run per orbit with dense output, each extremum refined by the
parabola through it and its two neighbouring samples."""

from __future__ import annotations

import numpy as np

from ..solve import dense_states, simulate
from ._branch import OrbitPoint, Tracer

SAMPLES = 128
"""Samples per orbit (DOP853's dense output) for its excursions: with the parabolic refinement,
Duffing's and trbp's 200-point curves within 2.0e-7 and 1.4e-7 (relative to the largest) of 4096
samples; the plain maximum of 512 samples was 1.9e-5 off, and the dense output cost 45 µs of a
trbp orbit's 92."""


def excursions(tracer: Tracer, points: list[OrbitPoint]) -> dict[str, np.ndarray]:
    """Half the peak-to-peak excursion of each coordinate over each orbit."""
    model = tracer.model
    samples = np.empty((len(points), model.n, SAMPLES + 1))
    unit = np.linspace(0.0, 1.0, SAMPLES + 1)
    for i, p in enumerate(points):
        law = tracer.kernel_parameters(p.value)  # the compiled corrector's, which found the orbit
        if law is not None:
            y = dense_states(model, p.state, p.period * unit, 1e-10, 1e-12, law)
        else:
            y = dense_states(tracer.flow(p.value).model, p.state, p.period * unit, 1e-10, 1e-12)
        if y is None:  # no compiled run (a massless junction's states are projected by simulate)
            m = tracer.flow(p.value).model
            run = simulate(m, t_end=p.period, y0=p.state, t_eval=p.period * unit, rtol=1e-10, atol=1e-12)
            y = run.y if len(run) else p.state[None, :]
            if len(y) < SAMPLES + 1:  # a run that stopped early: its excursions so far, as before
                y = np.vstack([y, np.repeat(y[-1:], SAMPLES + 1 - len(y), axis=0)])
        samples[i] = y[:, : model.n].T
    out = half_swings(samples[..., :-1].reshape(-1, SAMPLES)).reshape(len(points), model.n)
    return {c: out[:, j] for j, c in enumerate(model.coordinates)}


def half_swings(q: np.ndarray) -> np.ndarray:
    """Half of (largest − smallest) of each row of ``q`` (rows × samples, one period sampled at
    equal steps, its end left out): each extremum is the vertex of the parabola through the
    extreme sample and its neighbours (the period wraps round)."""
    rows, count = np.arange(len(q)), q.shape[1]

    def vertex(k: np.ndarray) -> np.ndarray:
        a, b, c = q[rows, (k - 1) % count], q[rows, k], q[rows, (k + 1) % count]
        d = a - 2 * b + c
        return b - np.where(d != 0, (c - a) ** 2 / (8 * np.where(d != 0, d, 1.0)), 0.0)

    return (vertex(q.argmax(axis=1)) - vertex(q.argmin(axis=1))) / 2
