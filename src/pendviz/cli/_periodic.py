"""``pendviz periodic``: exact periodic responses of the full equations, continued in a parameter,
with Floquet stability, bifurcations and the comparison with the multiple-scales curve."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import typer

from ..models import load_model
from ._common import (
    MODEL_HELP,
    SET_OPTION,
    TRUNCATE_OPTION,
    check_output,
    declared_resonances,
    fail,
    parse_assignments,
    progress_bar,
    user_errors,
    write_atomic,
)
from ._settling import settling_lines
from ._steady import parse_range

if TYPE_CHECKING:
    from ..models import Model
    from ..periodic import Comparison, PeriodicCurve


def periodic_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    vary: str = typer.Option(
        ..., "--vary", help="Varied parameter: an excitation frequency, an amplitude or any other."
    ),
    range_: str = typer.Option(..., "--range", help="START:STOP:N; N sets the step (about N orbits across the range)."),
    set_: list[str] = SET_OPTION,
    resonance: list[str] = typer.Option(
        None, "--resonance", "-r", help="Resonance of the asymptotic seeds and comparison (see `pendviz asymptotic`)."
    ),
    order: int = typer.Option(3, "--order", help="Expansion order of the asymptotic curve (2 to 5)."),
    multiple: int = typer.Option(
        1, "--multiple", help="Orbits of this many forcing periods (k for a 1/k subharmonic)."
    ),
    seeds: str = typer.Option("auto", "--seeds", help="auto, simulation or asymptotic: where branches start."),
    tolerance: float = typer.Option(
        0.05, "--tolerance", help="Relative amplitude error of the asymptotic curve accepted."
    ),
    segments: int = typer.Option(
        0, "--segments", help="Shooting segments per period: 1 single shooting, 2/4/8 multiple; 0 chooses."
    ),
    workers: int = typer.Option(1, "--workers", help="Local processes tracing the seeds' branches (0: all cores)."),
    scheduler: str = typer.Option(None, "--scheduler", help="Trace on this Dask scheduler (tcp://HOST:PORT)."),
    max_points: int = typer.Option(
        20000, "--max-points", help="Orbits per branch at most (a longer branch is cut, with a warning)."
    ),
    truncate: int = TRUNCATE_OPTION,
    json_out: Path = typer.Option(None, "--json", help="Write the branches and bifurcations as JSON."),
    png_out: Path = typer.Option(None, "--png", help="Plot exact against asymptotic."),
    csv_out: Path = typer.Option(
        None, "--csv", help="Write every orbit as CSV (branch, value, period, stable, amplitudes)."
    ),
    rrd_out: Path = typer.Option(
        None,
        "--rrd",
        help="Write the curves as a Rerun recording: the curve, and a walk along its branches (the `orbit` timeline) showing each orbit in 3D with a cursor on the curve, its stability and multipliers (at most 240 orbits: a longer curve is walked at every k-th).",
    ),
) -> None:
    """Periodic orbits of MODEL's full equations against a varied parameter: single shooting with
    the compiled variational equations (each Newton step one integration of the state and its
    monodromy matrix), pseudo-arclength continuation through folds, Floquet multipliers of every
    orbit, folds, period doublings (with the doubled branch), Neimark–Sacker and branch points;
    seeded from a simulated steady state at both ends and from the multiple-scales curve (its
    unstable branches too); with the asymptotic curve, the error of the asymptotic amplitudes
    along the branches and the amplitude up to which they stay within --tolerance.

    Each JSON "state" is y(0) at the excitation's phase 0: integrating the model for one "period"
    from it at its "values" returns to it.

    Examples:

      pendviz periodic duffing --set mu=0.01 --set alpha=0.1 --set F=0.03 -r 'Omega ≈ ω[x]' --vary Omega --range 0.95:1.12:200 --png duffing-periodic.png

      pendviz periodic duffing --set omega0=0.001 --set alpha=1 --set mu=0.025 --vary F --range 4:9:200 --seeds simulation --json ueda.json
    """
    with user_errors():
        values = parse_range(range_)
        m = load_model(model, truncate=truncate, **parse_assignments(set_, "--set"))
        outputs: dict[str, Path | None] = {".json": json_out, ".png": png_out, ".csv": csv_out, ".rrd": rrd_out}
        for suffix, path in outputs.items():
            if path is not None:
                check_output(path, (suffix,))
        if not 0 < tolerance < 1:
            fail(f"--tolerance {tolerance!r} is out of range; allowed: 0 < tolerance < 1")
        if vary not in m.parameters:
            fail(f"--vary {vary!r} is not a parameter of {m.id}; allowed: {', '.join(m.parameters)}")
        if workers < 0:
            fail(f"--workers {workers} is out of range; allowed: 0 (all cores) or more")
        if segments not in (0, 1, 2, 4, 8):
            fail(f"--segments {segments} is not allowed; allowed: 0 (automatic), 1, 2, 4, 8")
        parallel = {"workers": workers or None, "scheduler": scheduler, "segments": segments or None}
        curve = _compute(m, vary, values, resonance, order, multiple, seeds, max_points, parallel)
        comparison = _comparison(curve, tolerance)
    _summary(curve, comparison, m.time_unit)
    _write(outputs, m, curve, comparison)


def _compute(
    m: Model,
    vary: str,
    values: np.ndarray,
    resonance: list[str] | None,
    order: int,
    multiple: int,
    seeds: str,
    max_points: int,
    parallel: dict[str, Any],
) -> PeriodicCurve:
    from rich.progress import SpinnerColumn, TextColumn

    from ..periodic import periodic

    with progress_bar(SpinnerColumn(), TextColumn("[bold]periodic[/] {task.description}")) as progress:
        task = progress.add_task("seeding", total=None)
        curve = periodic(
            m,
            vary,
            values,
            multiple=multiple,
            seeds=seeds,
            resonances=declared_resonances(resonance),
            order=order,
            max_points=max_points,
            progress=lambda text: progress.update(task, description=text),
            **parallel,
        )
    for w in curve.warnings:
        typer.echo(f"warning: {w}", err=True)
    return curve


def _comparison(curve: PeriodicCurve, tolerance: float) -> Comparison | None:
    from ..periodic import compare

    if curve.reference is None or not curve.branches:
        return None
    result, asymptotic_curve = curve.reference
    return compare(curve, asymptotic_curve, result, tolerance=tolerance)


def _summary(curve: PeriodicCurve, comparison: Comparison | None, time_unit: str) -> None:
    typer.echo(
        f"{curve.model_id}: {len(curve.branches)} branch(es) of periodic orbits against {curve.vary} "
        f"({curve.steps} DOP853 steps per forcing period)"
    )
    for i, b in enumerate(curve.branches):
        unstable = int((~b.stable).sum())
        typer.echo(
            f"  branch {i} ({b.kind}, period {b.multiple}T): {len(b.points)} orbits, {curve.vary} in "
            f"[{b.values.min():.6g}, {b.values.max():.6g}], {unstable} unstable"
        )
    for p in curve.bifurcations:
        typer.echo(f"  {p.kind} at {curve.vary} = {p.value:.6g} (branch {p.branch})")
    orbits = [p for b in curve.branches for p in b.points]
    forcing = {p.value: p.period / b.multiple for b in curve.branches for p in b.points}  # one forcing period each
    for line in settling_lines(
        curve.vary, np.array([p.value for p in orbits]), np.array([p.decay_rate for p in orbits]),
        np.array([p.stable for p in orbits], dtype=bool), np.array([p.neutral for p in orbits], dtype=bool),
        forcing.get, time_unit,
    ):  # fmt: skip
        typer.echo(line)
    if comparison is not None:
        typer.echo(comparison.text())


def _write(outputs: dict[str, Path | None], m: Model, curve: PeriodicCurve, comparison: Comparison | None) -> None:
    if comparison is not None:
        curve.comparison = comparison.to_dict()
    doc = curve.to_dict()
    coordinate = comparison.coordinate if comparison is not None else _main_coordinate(curve)
    for suffix in (".json", ".csv"):
        if (path := outputs[suffix]) is not None:
            typer.echo(f"wrote {curve.save(path)}")
    if (path := outputs[".rrd"]) is not None:
        from ..record import periodic_atlas
        from ..sinks import write_periodic_rrd

        atlas = periodic_atlas(m, curve, coordinate)
        for note in atlas.notes():
            typer.echo(f"note: {note}", err=True)
        write_atomic(path, lambda tmp: write_periodic_rrd(tmp, curve, coordinate, doc, atlas))
    if (path := outputs[".png"]) is not None:
        from ..plots import periodic_png

        units = (m.parameter_info[curve.vary].unit, next(c.unit for c in m.coordinate_info if c.name == coordinate))
        title = f"{m.id}: periodic orbits against {curve.vary}, " + ", ".join(
            f"{k}={v:g}" for k, v in m.parameters.items() if k != curve.vary and v
        )
        write_atomic(
            path, lambda tmp: periodic_png(tmp, curve, coordinate, comparison=comparison, title=title, units=units)
        )


def _main_coordinate(curve: PeriodicCurve) -> str:
    names = list(curve.branches[0].amplitudes) if curve.branches else [""]
    return max(names, key=lambda c: max((float(np.max(b.amplitudes[c])) for b in curve.branches), default=0.0))
