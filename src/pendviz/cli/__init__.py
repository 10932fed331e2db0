"""The ``pendviz`` command line (typer)."""

from __future__ import annotations

import typer

from ._models import list_models, show
from ._simulate import simulate_command

app = typer.Typer(
    name="pendviz",
    help="Equations of motion, simulations and recordings of pendulum-like machines.\n\n"
    "Start with `pendviz models`, then `pendviz show MODEL` and `pendviz simulate MODEL --t-end T --out run.csv`.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
app.command("models")(list_models)
app.command("show")(show)
app.command("simulate")(simulate_command)


def main() -> None:
    """Console-script entry point."""
    app()
