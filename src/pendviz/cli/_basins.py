"""``pendviz basins``: which initial states reach which attractor."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import typer
from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeRemainingColumn

from ..models import load_model
from ._common import (
    MODEL_HELP,
    SET_OPTION,
    check_output,
    fail,
    parse_assignments,
    progress_bar,
    user_errors,
    write_atomic,
)


def basins_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    set_: list[str] = SET_OPTION,
    grid: list[str] = typer.Option(
        None,
        "--grid",
        help="COORD=LO:HI:N, twice: the two state components varied (a coordinate or its rate, e.g. x and x_dot); "
        "default: the first coordinate and its rate over ±2 × their initial size (at least ±1), 41 × 41.",
    ),
    periods: int = typer.Option(200, "--periods", help="Forcing periods each cell is integrated (the transient)."),
    tolerance: float = typer.Option(
        1e-4, "--tolerance", help="Settled: the stroboscopic states repeat to this × (1 + |state|)."
    ),
    scheduler: str = typer.Option(
        None, "--scheduler", help="A Dask scheduler (tcp://HOST:PORT): the batches of cells run on its workers."
    ),
    json_out: Path = typer.Option(None, "--json", help="Write axes, attractors and labels as JSON."),
    png_out: Path = typer.Option(None, "--png", help="Draw the basins, the orbits' states marked."),
    rrd_out: Path = typer.Option(None, "--rrd", help="Write the basins as a Rerun recording (a 2D view of the cells)."),
) -> None:
    """Basins of attraction of MODEL: every initial state of a grid in two state components (the
    others at the model's initial state, forcing phase 0) is integrated for --periods forcing
    periods, all cores at once, and labelled by where its stroboscopic states settle: a periodic
    orbit of 1-4 forcing periods (told apart by the states it visits), unbounded (it blew up), or
    unclassified (not settled: raise --periods, or the motion is not periodic). The grid's budget
    is 250,000 cells, --periods at most 20,000. Ctrl-C keeps the cells computed so far (their
    labels are written, the rest null) and exits 130.

    Example, the two coexisting orbits of Duffing's hysteresis window:

      pendviz basins duffing --set mu=0.01 --set alpha=0.1 --set F=0.03 --set Omega=1.05 --grid x=-3:3:61 --grid x_dot=-3:3:61 --png basins.png
    """
    from ..chaos import basins, parse_axis

    with user_errors():
        m = load_model(model, **parse_assignments(set_, "--set"))
        for path, suffix in ((json_out, ".json"), (png_out, ".png"), (rrd_out, ".rrd")):
            if path is not None:
                check_output(path, (suffix,))
        if grid and len(grid) != 2:
            fail(f"--grid given {len(grid)} times; allowed: exactly twice (two state components)")
        axes = dict(parse_axis(g, m.state_names) for g in grid) if grid else _default_grid(m)
        if len(axes) != 2:
            fail("--grid names the same state component twice; allowed: two different ones")
        columns = (TextColumn("[bold]basins"), BarColumn(), MofNCompleteColumn(), TextColumn("cells"))
        with progress_bar(*columns, TimeRemainingColumn()) as bar:
            task = bar.add_task("cells", total=None)
            result = basins(
                m, axes, periods=periods, tolerance=tolerance, scheduler=scheduler,
                progress=lambda done, total: bar.update(task, completed=done, total=total),
            )  # fmt: skip
    for k, (att, share) in enumerate(zip(result.attractors, result.fractions()), start=1):
        where = (
            f"{att.periods} forcing period(s) (T = {att.period:.6g}), state at phase 0 "
            + ", ".join(f"{n} = {v:.6g}" for n, v in zip(m.state_names, att.state))
            if att.kind == "periodic" and att.state is not None
            else att.kind
        )
        typer.echo(f"  {k}. {where}: {att.cells} cells ({share:.1%})")
    a, b = result.axes
    typer.echo(
        f"{m.id}: {result.labels.size} cells over {a} × {b}, {periods} forcing periods each: "
        f"{sum(att.kind == 'periodic' for att in result.attractors)} periodic attractor(s)"
        + (f"; {result.message}" if result.message else "")
    )
    if json_out is not None:
        write_atomic(json_out, lambda tmp: result.save(tmp))
    if png_out is not None:
        from ..plots import basins_png

        params = ", ".join(f"{k}={v:g}" for k, v in m.parameters.items())
        write_atomic(png_out, lambda tmp: basins_png(tmp, result, f"{m.id}: basins of attraction ({params}), "
                                                                    f"{periods} forcing periods per cell"))  # fmt: skip
    if rrd_out is not None:
        from ..sinks import write_basins_rrd

        write_atomic(rrd_out, lambda tmp: write_basins_rrd(tmp, result.to_dict()))
    if not result.complete:
        fail("interrupted (Ctrl-C); wrote what was computed", 130)


def _default_grid(m) -> dict[str, np.ndarray]:  # type: ignore[no-untyped-def]
    """The first coordinate and its rate, each over ±2 × its initial size (at least ±1), 41 values."""
    y0 = m.default_initial_state()
    out = {}
    for k in (0, m.n):
        reach = max(1.0, 2 * abs(float(y0[k])))
        out[m.state_names[k]] = np.linspace(-reach, reach, 41)
    return out
