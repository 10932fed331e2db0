"""``pendviz models`` and ``pendviz show``."""

from __future__ import annotations

import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text

from ..mechanics import summary
from ..models import definition, load_model, model_ids
from ._common import MODEL_HELP, parse_assignments, user_errors


def list_models() -> None:
    """List the models: the built-in ones, then those installed packages add (entry points
    pendviz.models). Any verb also takes your own PATH.py[:NAME].

    Example: pendviz models
    """
    console = Console(markup=False)  # a model's texts as written: "[m]" is a unit, not a style
    table = Table(title="pendviz models")
    table.add_column("id", no_wrap=True, min_width=max(len(i) for i in model_ids()))  # ids are typed: never cut
    for col in ("coordinates", "time", "title"):
        table.add_column(col, overflow="fold")  # wrapped, never cut with …
    for model_id in model_ids():  # from the declarations: listing derives nothing
        s = summary(definition(model_id))
        table.add_row(s.id, ", ".join(s.coordinates), s.time_unit, s.title)
    console.print(table)


def show(
    model: str = typer.Argument(..., help=MODEL_HELP),
    set_: list[str] = typer.Option(None, "--set", help="Parameter override name=value (repeatable)."),
    equations: bool = typer.Option(True, "--equations/--no-equations", help="Print M and f as derived."),
) -> None:
    """Describe a model: parameters (default, range, provenance), coordinates, linear natural
    frequencies, the derived equations M q'' = f and the known errata of its paper.

    Example: pendviz show trbp --set w=0.3829
    """
    with user_errors():
        m = load_model(model, **parse_assignments(set_, "--set"))
        lin = m.linearization()
    console = Console(markup=False)  # a model's texts as written: "length [m]" is a unit, not a style
    console.print(Text(m.id, style="bold"), "—", m.title)
    console.print(m.description)
    console.print(f"reference: {m.reference or '(none given)'}")
    console.print(f"time unit: {m.time_unit}; state: {', '.join(m.state_names)}")
    # the descriptions go below the tables: in a column they fold into slivers at 80 columns
    table = Table(title="parameters", caption="unit – : dimensionless")
    for col in ("name", "symbol", "value", "default", "unit", "allowed", "provenance"):
        table.add_column(col, overflow="fold")  # wrapped, never cut with …
    for name, info in m.parameter_info.items():
        table.add_row(
            name,
            info.symbol,
            f"{m.parameters[name]:.6g}",
            f"{info.default:.6g}",
            _unit(info.unit),
            info.allowed(),
            info.provenance,
        )
    console.print(table)
    _descriptions(console, [(f"{n} ({i.symbol})", i.description) for n, i in m.parameter_info.items()])
    ctable = Table(title="coordinates")
    for col in ("name", "symbol", "unit", "equilibrium"):
        ctable.add_column(col, overflow="fold")
    for c, q0 in zip(m.coordinate_info, lin.q0):
        ctable.add_row(c.name, c.symbol, _unit(c.unit), f"{q0:.6g}")
    console.print(ctable)
    _descriptions(console, [(f"{c.name} ({c.symbol})", c.description) for c in m.coordinate_info])
    unit = "rad/s" if m.time_unit == "s" else "per unit τ"
    console.print("linear natural frequencies (" + unit + "): " + ", ".join(f"{w:.6g}" for w in lin.frequencies))
    for note in m.notes():
        console.print(f"note: {note}", markup=False)
    if equations:
        eq = m.equations_text
        console.print(Text("equations M q'' = f (as derived)", style="bold"))
        for i, row in enumerate(eq["mass"]):
            for j, e in enumerate(row):
                console.print(f"M[{m.coordinates[i]},{m.coordinates[j]}] = {e}", soft_wrap=True, markup=False)
        for i, e in enumerate(eq["forcing"]):
            console.print(f"f[{m.coordinates[i]}] = {e}", soft_wrap=True, markup=False)
    if m.errata:
        console.print(Text("errata of the paper", style="bold"))
        for e in m.errata:
            console.print(f"- {e}", soft_wrap=True, markup=False)


def _unit(unit: str) -> str:
    return "–" if unit in ("dimensionless", "", "1") else unit


def _descriptions(console: Console, items: list[tuple[str, str]]) -> None:
    """``name (symbol): description`` lines for the items that have one."""
    for label, text in items:
        if text:
            console.print(f"  {label}: {text}", markup=False)
