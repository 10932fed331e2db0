"""``pendviz lyapunov``, ``pendviz poincare`` and ``pendviz bifurcation``."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import typer
from rich.progress import BarColumn, TextColumn, TimeRemainingColumn

from ..errors import InputError
from ..files import json_text
from ..models import load_model

if TYPE_CHECKING:
    from ..models import Model
    from ..solve import Trajectory

from ._common import (
    MODEL_HELP,
    SET_OPTION,
    TRUNCATE_OPTION,
    check_output,
    exit_if_interrupted,
    fail,
    parse_assignments,
    progress_bar,
    user_errors,
    write_atomic,
)
from ._steady import parse_range


def _model(model: str, set_: list[str] | None, chaotic: bool, truncate: int | None):  # type: ignore[no-untyped-def]
    values = parse_assignments(set_, "--set")
    if chaotic:
        if model != "triple-pendulum":
            fail("--chaotic is the shipped chaotic set of triple-pendulum; allowed with: triple-pendulum")
        from ..models.triple_pendulum import CHAOTIC

        values = {**CHAOTIC, **values}
    return load_model(model, truncate=truncate, **values)


def lyapunov_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    set_: list[str] = SET_OPTION,
    chaotic: bool = typer.Option(False, "--chaotic", help="triple-pendulum: the shipped chaotic parameter set."),
    t_end: float = typer.Option(200.0, "--t-end", help="Averaging time (model time units)."),
    transient: float = typer.Option(20.0, "--transient", help="Time integrated before averaging."),
    count: int = typer.Option(1, "--count", help="How many exponents (up to the state size: the spectrum)."),
    steps: int = typer.Option(200, "--steps", help="RK4 steps per renormalization interval."),
    truncate: int = TRUNCATE_OPTION,
    json_out: Path = typer.Option(None, "--json", help="Write exponents and the running estimate as JSON."),
) -> None:
    """Lyapunov exponents of MODEL from its default initial state, by the variational equations
    with the generated Jacobian and QR renormalization. Prints the exponents and how much the
    largest moved over the second half of the averaging time (its convergence); rerun with a
    larger --steps to check the step size.

    Example: pendviz lyapunov triple-pendulum --chaotic --count 6
    """
    from ..chaos import lyapunov

    with user_errors():
        m = _model(model, set_, chaotic, truncate)
        if json_out is not None:
            check_output(json_out, (".json",))
        if steps < 1:
            fail(f"--steps {steps} is out of range; allowed: >= 1")
        columns = (TextColumn("[bold]lyapunov"), BarColumn(), TextColumn("{task.percentage:>3.0f} %"))
        with progress_bar(*columns, TimeRemainingColumn()) as bar:
            task = bar.add_task("averaging", total=1.0)
            L = lyapunov(
                m,
                t_end=t_end,
                t_transient=transient,
                count=count,
                steps=steps,
                progress=lambda done: bar.update(task, completed=done),
            )
    typer.echo(
        f"{m.id}: Lyapunov exponents over t = {transient:g} .. {transient + t_end:g} "
        f"({m.time_unit if m.time_unit != 'dimensionless' else 'per unit time'}):"
    )
    for k, v in enumerate(L.exponents, start=1):
        typer.echo(f"  λ{k} = {v:+.5g}")
    typer.echo(
        f"  convergence of λ1 over the second half: {L.convergence:.3g}; "
        + ("chaotic (λ1 > 0)" if L.largest > max(0.01, 3 * L.convergence) else "not chaotic at this resolution")
    )
    if json_out is not None:
        doc = {
            "model": m.id,
            "parameters": m.parameters,
            "exponents": L.exponents.tolist(),
            "convergence": L.convergence,
            "t_transient": transient,
            "t_average": t_end,
            "steps": steps,
            "history": {"t": L.history[0].tolist(), "largest": L.history[1][:, 0].tolist()},
        }
        write_atomic(json_out, lambda tmp: tmp.write_text(json_text(doc)))


def poincare_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    set_: list[str] = SET_OPTION,
    chaotic: bool = typer.Option(False, "--chaotic", help="triple-pendulum: the shipped chaotic parameter set."),
    frequency: str = typer.Option(
        None,
        "--frequency",
        help="Strobe at this excitation frequency's period; every other excitation must be a whole multiple of it "
        "(default: the common period of all excitations).",
    ),
    periods: int = typer.Option(500, "--periods", help="Poincaré points kept."),
    skip: int = typer.Option(100, "--skip", help="Periods discarded first (the transient)."),
    coordinate: str = typer.Option(None, "--coordinate", help="Coordinate of the plotted plane (default: the first)."),
    csv_out: Path = typer.Option(None, "--csv", help="Write the points (one state per row) as CSV."),
    png_out: Path = typer.Option(None, "--png", help="Plot coordinate vs its rate."),
    truncate: int = TRUNCATE_OPTION,
) -> None:
    """Poincaré map of MODEL after a transient. When the excitations share a period (commensurate
    frequencies), the stroboscopic map: the state once per common period — a periodic response
    gives one point per period of the response, chaos a cloud. When they do not, strobing at one of
    them is no Poincaré section (quasi-periodic motion would fill a cloud too): the map is then the
    state-space section where another coordinate's rate crosses 0 downwards (its maxima), and
    says so.

    Example: pendviz poincare triple-pendulum --chaotic --png poincare.png
    """
    with user_errors():
        m = _model(model, set_, chaotic, truncate)
        for path, suffix in ((csv_out, ".csv"), (png_out, ".png")):
            if path is not None:
                check_output(path, (suffix,))
        c = coordinate or m.coordinates[0]
        if c not in m.coordinates:
            fail(f"--coordinate {c!r} is unknown; allowed: {', '.join(m.coordinates)}")
        with progress_bar(
            TextColumn("[bold]poincare[/] t = {task.fields[t]:.5g}"), BarColumn(), TimeRemainingColumn()
        ) as bar:
            task = bar.add_task("run", total=None, t=0.0)

            def advance(t: float, total: float) -> None:
                bar.update(task, completed=t, total=total, t=t)

            run, label = _poincare_run(m, frequency, c, periods, skip, advance)
    y = run.y[-(periods + 1) :]  # as many as a stroboscopic map keeps (its first point included)
    i = m.coordinates.index(c)
    spread = float(np.ptp(y, axis=0).max()) if len(y) else float("nan")
    typer.echo(
        f"{m.id}: {len(y)} Poincaré points, {label}; spread of the states {spread:.3g}"
        + (f" ({run.message})" if not run.success else "")
    )
    if csv_out is not None:
        write_atomic(
            csv_out,
            lambda tmp: tmp.write_text(
                ",".join(m.state_names) + "\n" + "\n".join(",".join(repr(float(v)) for v in row) for row in y) + "\n"
            ),
        )
    if png_out is not None:
        from ..plots import poincare as poincare_png

        write_atomic(
            png_out,
            lambda tmp: poincare_png(tmp, y, i, m.n + i, (c, m.state_names[m.n + i]), f"{m.id}: Poincaré map, {label}"),
        )


def _poincare_run(
    m: Model, frequency: str | None, c: str, periods: int, skip: int, progress: Callable[[float, float], None]
) -> tuple[Trajectory, str]:
    """The Poincaré points and what they are: stroboscopic at a period every excitation shares, or
    a state-space section when the excitations are incommensurate (an error if --frequency asks for
    a strobe that is no section)."""
    from ..asymptotics import excitation_frequencies
    from ..chaos import off_strobe
    from ..periodic import base_frequency
    from ..solve import section, stroboscopic

    exc = excitation_frequencies(m)
    if not exc:
        fail(f"{m.id} has no active excitation: nothing to strobe at")
    if frequency is not None:
        if frequency not in exc:
            fail(f"--frequency {frequency!r} is not an active excitation frequency; allowed: {', '.join(exc)}")
        w = exc[frequency]
        if off := off_strobe(m, frequency):
            fail(
                f"--frequency {frequency}: strobing at its period is no Poincaré section, as {', '.join(off)} "
                f"is not a whole multiple of {frequency} = {w:g}; allowed: a frequency every other excitation is a multiple of"
            )
        period, label = 2 * math.pi / w, f"stroboscopic at the period of {frequency}"
    else:
        try:
            period = 2 * math.pi / base_frequency(m)
            label = "stroboscopic at the common period of " + ", ".join(exc)
        except InputError:
            other = next((x for x in m.coordinates if x != c), c)  # the plotted plane stays informative
            rate = m.state_names[m.n + m.coordinates.index(other)]
            slow = 2 * math.pi / min(min(exc.values()), float(m.natural_frequencies().min()))
            listed = ", ".join(f"{k} = {v:g}" for k, v in exc.items())
            label = f"section {rate} = 0 downwards (the excitations {listed} have no common period)"
            t_end = (periods + skip) * slow
            run = section(m, t_end=t_end, variable=rate, direction=-1, t_transient=skip * slow,
                          progress=lambda t: progress(t, t_end))  # fmt: skip
            return run, label
    t_end = (periods + skip) * period
    return stroboscopic(
        m, period=period, periods=periods + skip, skip=skip, progress=lambda t: progress(t, t_end)
    ), label


def bifurcation_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    vary: str = typer.Option(..., "--vary", help="Varied parameter."),
    range_: str = typer.Option(..., "--range", help="START:STOP:N values."),
    set_: list[str] = SET_OPTION,
    chaotic: bool = typer.Option(False, "--chaotic", help="triple-pendulum: start from the shipped chaotic set."),
    periods: int = typer.Option(60, "--periods", help="Poincaré points per value."),
    skip: int = typer.Option(200, "--skip", help="Periods discarded at each value."),
    coordinate: str = typer.Option(None, "--coordinate", help="Plotted coordinate (default: the first)."),
    workers: int = typer.Option(None, "--workers", help="Local worker processes (default: all cores)."),
    scheduler: str = typer.Option(None, "--scheduler", help="Run on this Dask scheduler (tcp://HOST:PORT)."),
    json_out: Path = typer.Option(None, "--json", help="Write the Poincaré points per value as JSON."),
    png_out: Path = typer.Option(None, "--png", help="Plot the diagram."),
    truncate: int = TRUNCATE_OPTION,
) -> None:
    """Bifurcation diagram of MODEL: stroboscopic Poincaré points of a coordinate against a varied
    parameter, each value an independent run from the default initial state (on --workers or a
    Dask --scheduler). A value whose run diverges is a warning naming it; the rest is kept.

    Example: pendviz bifurcation duffing --set omega0=0.001 --set alpha=1 --set mu=0.025 --vary F --range 4:9:60 --png bif.png
    """
    from ..chaos import bifurcation

    with user_errors():
        values = parse_range(range_)
        m = _model(model, set_, chaotic, truncate)
        for path, suffix in ((json_out, ".json"), (png_out, ".png")):
            if path is not None:
                check_output(path, (suffix,))
        c = coordinate or m.coordinates[0]
        if c not in m.coordinates:
            fail(f"--coordinate {c!r} is unknown; allowed: {', '.join(m.coordinates)}")
        with progress_bar(
            TextColumn("[bold]bifurcation"), BarColumn(), TextColumn("{task.completed}/{task.total}")
        ) as progress:
            task = progress.add_task("values", total=len(values))
            diagram = bifurcation(
                m,
                vary,
                values,
                periods=periods,
                skip=skip,
                workers=workers,
                scheduler=scheduler,
                progress=lambda done, total: progress.update(task, completed=done),
            )
    for w in diagram.warnings:
        typer.echo(f"warning: {w}", err=True)
    i = m.coordinates.index(c)
    distinct = [len(np.unique(np.round(p[:, i], 6))) if len(p) else 0 for p in diagram.points]
    typer.echo(
        f"{m.id}: {len(values)} values of {vary}; distinct Poincaré values of {c} per value: "
        f"min {min(distinct)}, max {max(distinct)}"
    )
    if json_out is not None:
        doc = {
            "model": m.id,
            "vary": vary,
            "values": diagram.values.tolist(),
            "state": list(m.state_names),
            "points": [p.tolist() for p in diagram.points],
            "warnings": diagram.warnings,
        }
        write_atomic(json_out, lambda tmp: tmp.write_text(json_text(doc, indent=None)))
    if png_out is not None:
        from ..plots import bifurcation as bifurcation_png

        unit = m.parameter_info[vary].unit if vary in m.parameter_info else ""
        labels = (f"{vary} ({unit})" if unit and unit != "dimensionless" else vary, c)
        write_atomic(
            png_out,
            lambda tmp: bifurcation_png(tmp, diagram.values, diagram.points, i, labels,
                                        f"{m.id}: bifurcation diagram of {c}", diagram.warnings),
        )  # fmt: skip
    exit_if_interrupted(diagram.warnings)
