"""``pendviz simulate``: integrate a model and write CSV or NPZ."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import typer
from rich.progress import BarColumn, TextColumn, TimeRemainingColumn

from ..models import load_model
from ..solve import FAILED, INTERRUPTED, SAVE_FORMATS, Chunk, integrate, save_trajectory, trajectory_from_chunks
from ._common import (
    ATOL_OPTION,
    EXIT_RUN_FAILED,
    IC_OPTION,
    MAX_SAMPLES_OPTION,
    MAX_STEPS_OPTION,
    METHOD_OPTION,
    MODEL_HELP,
    RTOL_OPTION,
    SET_OPTION,
    TRUNCATE_OPTION,
    check_output,
    fail,
    initial_state,
    parse_assignments,
    progress_bar,
    terminate_as_interrupt,
    user_errors,
)


def simulate_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    t_end: float = typer.Option(..., "--t-end", help="Final time (s, or τ for dimensionless models)."),
    out: Path = typer.Option(..., "--out", help="Output file: .csv (header t, state names) or .npz."),
    dt: float = typer.Option(None, "--dt", help="Output interval; the fixed step for --method rk4."),
    set_: list[str] = SET_OPTION,
    truncate: int = TRUNCATE_OPTION,
    ic: list[str] = IC_OPTION,
    method: str = METHOD_OPTION,
    rtol: float = RTOL_OPTION,
    max_samples: int = MAX_SAMPLES_OPTION,
    max_steps: int = MAX_STEPS_OPTION,
    atol: float = ATOL_OPTION,
) -> None:
    """Integrate MODEL from its default (or --ic) initial state and write the samples.

    A run that diverges writes what it computed and exits 1; bad input exits 2 and writes nothing.

    Examples:
      pendviz simulate trbp --t-end 200 --dt 0.1 --out trbp.csv
      pendviz simulate triple-pendulum --t-end 20 --set a=0.01 --ic phi1=0.2 --out run.npz
      pendviz simulate duffing --t-end 50 --dt 0.01 --method rk4 --out duffing.csv
    """
    with terminate_as_interrupt() as signals:
        try:
            with user_errors():
                if method == "rk4" and dt is None:
                    fail("--method rk4 needs a step: give --dt (e.g. --dt 0.01)")
                m = load_model(model, truncate=truncate, **parse_assignments(set_, "--set"))
                y0 = initial_state(m, parse_assignments(ic, "--ic"))
                check_output(out, SAVE_FORMATS)
                if not math.isfinite(t_end) or t_end <= 0:
                    fail(f"--t-end {t_end!r} is out of range; allowed: finite and > 0")
                chunks = []
                stream = integrate(
                    m,
                    t_end=t_end,
                    y0=y0,
                    dt=dt,
                    method=method,
                    rtol=rtol,
                    atol=atol,
                    chunk_size=256,
                    max_samples=max_samples,
                    max_steps=max_steps,
                )
                columns = (TextColumn("[bold]simulate"), BarColumn(), TextColumn("t = {task.fields[t]:.4g}"))
                with progress_bar(*columns, TimeRemainingColumn()) as progress:
                    task = progress.add_task("run", total=t_end, t=0.0)
                    first = next(stream)  # raises InputError before any work
                    chunks.append(first)
                    try:
                        for chunk in stream:
                            chunks.append(chunk)
                            if chunk.t.size:
                                progress.update(task, completed=float(chunk.t[-1]), t=float(chunk.t[-1]))
                            if signals and chunk.status is None:  # its KeyboardInterrupt was lost (raised in a __del__)
                                raise KeyboardInterrupt
                    except KeyboardInterrupt:  # between two chunks (inside one, integrate ends the run itself)
                        t_last = next((float(c.t[-1]) for c in reversed(chunks) if c.t.size), 0.0)
                        chunks.append(
                            Chunk(
                                np.zeros(0),
                                np.zeros((0, m.state_size)),
                                0,
                                INTERRUPTED,
                                f"interrupted at t = {t_last:.9g}",
                            )
                        )
        except KeyboardInterrupt:  # before the first sample: the model loading, the solver starting
            fail("interrupted before the first sample; nothing written", 143 if signals else 130)
    settings = {"t_end": t_end, "dt": dt, "rtol": rtol, "atol": atol, "method": method}
    run = trajectory_from_chunks(m, chunks, method=method, settings=settings)
    with user_errors(), progress_bar(TextColumn("[bold]writing"), BarColumn(), TimeRemainingColumn()) as bar:
        task = bar.add_task("write", total=len(run))
        saved = save_trajectory(run, out, progress=lambda rows: bar.update(task, completed=rows))
    if not saved.complete:
        t_cut = float(run.t[saved.rows - 1]) if saved.rows else float(run.t[0])
        kept = f", beside the older {out} (kept)" if saved.path != out else ""
        fail(
            f"interrupted while writing: {saved.path} holds the first {saved.rows:,} of {saved.total:,} rows "
            f"(t = {run.t[0]:g} .. {t_cut:g}){kept}",
            130,
        )
    typer.echo(f"wrote {out} ({len(run)} samples, t = {run.t[0]:g} .. {run.t[-1]:g})")
    if run.status == FAILED:
        fail(f"{run.message}; wrote what was computed", EXIT_RUN_FAILED)
    if run.status == INTERRUPTED:
        fail(f"{run.message}; wrote what was computed", 143 if signals else 130)
