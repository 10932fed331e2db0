"""``pendviz resonances``: the near-resonances of a model."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from ..files import json_text
from ..models import load_model
from ._common import MODEL_HELP, SET_OPTION, check_output, fail, parse_assignments, user_errors, write_atomic


def resonances_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    set_: list[str] = SET_OPTION,
    within: float = typer.Option(0.1, "--within", help="Largest relative detuning listed (of the largest frequency)."),
    json_out: Path = typer.Option(None, "--json", help="Also write the table as JSON to this file."),
) -> None:
    """List the near-resonances of MODEL up to third order: primary, super/subharmonic, principal
    parametric, internal (1:1, 2:1, 3:1) and combination relations between its linear natural
    frequencies and its excitation frequencies, with their detunings, closest first.

    Example: pendviz resonances spring-pendulum --set w2=0.5 --within 0.05
    """
    from ..asymptotics import excitation_frequencies, mode_names, resonances

    with user_errors():
        m = load_model(model, **parse_assignments(set_, "--set"))
        if not (0 < within <= 1):
            fail(f"--within {within!r} is out of range; allowed: in (0, 1]")
        if json_out is not None:
            check_output(json_out, (".json",))
        found = resonances(m, within=within)
        names = mode_names(m)
    freqs = m.natural_frequencies()
    console = Console()
    console.print(
        f"[bold]{m.id}[/bold] natural frequencies: "
        + escape(", ".join(f"ω[{n}] = {w:.6g}" for n, w in zip(names, freqs)))
    )
    console.print(
        "excitation frequencies: "
        + (", ".join(f"{k} = {v:g}" for k, v in excitation_frequencies(m).items()) or "none"),
        markup=False,
    )
    table = Table(title=f"near-resonances (relative detuning ≤ {within:g})")
    for col in ("kind", "relation", "detuning σ", "relative"):
        table.add_column(col, overflow="fold")  # wrapped, never cut with …
    for r in found:
        table.add_row(r.kind, escape(r.relation), f"{r.detuning:+.4g}", f"{r.relative:.3g}")
    console.print(table)
    if json_out is not None:
        data = {
            "model": m.id,
            "parameters": m.parameters,
            "frequencies": [{"mode": n, "omega": float(w)} for n, w in zip(names, freqs)],
            "resonances": [
                {
                    "kind": r.kind,
                    "relation": r.relation,
                    "modes": r.modes,
                    "excitations": r.excitations,
                    "detuning": r.detuning,
                    "relative": r.relative,
                }
                for r in found
            ],
        }
        write_atomic(json_out, lambda tmp: tmp.write_text(json_text(data)))
