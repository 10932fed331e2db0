"""``pendviz bifurcation-set``: fold and Hopf curves in two parameters, their cusps, and the regions
shaded by the number of stable steady states."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.progress import SpinnerColumn, TextColumn

from ..models import load_model
from ._common import (
    MODEL_HELP,
    ORDER_OPTION,
    RESONANCE_OPTION,
    SET_OPTION,
    check_output,
    declared_resonances,
    fail,
    parse_assignments,
    progress_bar,
    user_errors,
    write_atomic,
)
from ._steady import parse_range


def bifurcation_set_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    vary: str = typer.Option(..., "--vary", help="The first parameter P (the one-parameter curves'), e.g. Omega."),
    range_: str = typer.Option(..., "--range", help="START:STOP:N for P; N sets the step along the curves."),
    vary2: str = typer.Option(..., "--vary2", help="The second parameter Q (a forcing amplitude, a damping, ...)."),
    range2: str = typer.Option(
        ...,
        "--range2",
        help="START:STOP or START:STOP:N2 for Q; N2 rows of the shaded regions (default 21, at most 41).",
    ),
    set_: list[str] = SET_OPTION,
    resonance: list[str] = RESONANCE_OPTION,
    order: int = ORDER_OPTION,
    exact: bool = typer.Option(
        False,
        "--exact",
        help="Also the folds, period doublings, Neimark-Sacker and branch points of the exact periodic orbits.",
    ),
    json_out: Path = typer.Option(None, "--json", help="Write the curves, cusps and regions as JSON."),
    png_out: Path = typer.Option(
        None, "--png", help="Draw the plane shaded by the number of stable states, with the curves."
    ),
    rrd_out: Path = typer.Option(None, "--rrd", help="Write the set as a Rerun recording (a 2D view)."),
) -> None:
    """The bifurcation set of MODEL in two parameters: the folds and Hopf points of the slow flow's
    steady states (multiple scales) continued in (P, Q) on their extended systems, their cusps,
    Bogdanov-Takens and fold-Hopf points, and the plane shaded by the number of stable steady
    states; with --exact, the folds, period doublings, Neimark-Sacker points and (for a model
    symmetric half a period later) branch points of the exact periodic orbits of the full equations
    too (minimally augmented shooting), the folds' cusps and the strong resonances (1:1 to 1:4) of
    the Neimark-Sacker curves. A curve holds at most 4,000 points; N and N2 at
    most 100,000 and 41 rows are shaded. Ctrl-C stops with exit 130 and writes nothing.

    Example, where Duffing's hysteresis opens (the cusp) as the forcing grows:

      pendviz bifurcation-set duffing --set mu=0.01 --set alpha=0.1 -r 'Omega ≈ ω[x]' --vary Omega --range 0.95:1.12:100 --vary2 F --range2 0.001:0.05:21 --exact --png set.png
    """
    from ..steady import bifurcation_set

    with user_errors():
        m = load_model(model, **parse_assignments(set_, "--set"))
        for path, suffix in ((json_out, ".json"), (png_out, ".png"), (rrd_out, ".rrd")):
            if path is not None:
                check_output(path, (suffix,))
        if vary2 == vary:
            fail(f"--vary2 {vary2!r} is --vary again; allowed: a second, different parameter")
        values = parse_range(range_)
        parts = range2.split(":")
        values2 = parse_range(range2 if len(parts) == 3 else f"{range2}:21", "--range2")
        columns = (TextColumn("[bold]bifurcation set[/] {task.description}"),)
        with progress_bar(SpinnerColumn(), *columns) as bar:
            task = bar.add_task("seeding", total=None)
            say = lambda text: bar.update(task, description=text)  # noqa: E731
            result = bifurcation_set(m, vary, values, vary2, values2, resonances=declared_resonances(resonance),
                                     order=order, progress=say)  # fmt: skip
            if exact:
                from ..periodic import exact_curves

                say("exact folds, period doublings, Neimark-Sacker and branch points")
                exact_curves(m, result, values, progress=say)
    for w in result.warnings:
        typer.echo(f"warning: {w}", err=True)
    typer.echo(
        f"{m.id}: bifurcation set in {vary} = [{values.min():g}, {values.max():g}] × {vary2} = [{values2.min():g}, {values2.max():g}]"
    )
    for c in result.curves:
        typer.echo(f"  {c.kind} curve ({c.source}): {c.values.size} points, {vary} in [{c.values.min():.6g}, {c.values.max():.6g}], "
                   f"{vary2} in [{c.values2.min():.6g}, {c.values2.max():.6g}]")  # fmt: skip
    for p in result.points:
        typer.echo(f"  {p['kind']} ({p['source']}) at {vary} = {p['value']:.6g}, {vary2} = {p['value2']:.6g}")
    if not result.curves:
        typer.echo("  no bifurcation curve in the box (a single stable state everywhere the slow flow was solved)")
    if json_out is not None:
        write_atomic(json_out, lambda tmp: result.save(tmp))
    if png_out is not None:
        from ..plots import bifurcation_set_png

        units = (m.parameter_info[vary].unit, m.parameter_info[vary2].unit)
        title = f"{m.id}: bifurcation set, " + ", ".join(
            f"{k}={v:g}" for k, v in m.parameters.items() if k not in (vary, vary2) and v
        )
        write_atomic(png_out, lambda tmp: bifurcation_set_png(tmp, result, title, units))
    if rrd_out is not None:
        from ..sinks import write_bifurcation_set_rrd

        write_atomic(rrd_out, lambda tmp: write_bifurcation_set_rrd(tmp, result.to_dict()))
