"""The ``pendviz`` command line (typer)."""

from __future__ import annotations

import typer

from ._asymptotic import asymptotic_command
from ._chaos import bifurcation_command, lyapunov_command, poincare_command
from ._models import list_models, show
from ._periodic import periodic_command
from ._record import record_command, replay_command
from ._resonances import resonances_command
from ._serve import serve_command, view_command
from ._simulate import simulate_command
from ._steady import frequency_response_command

app = typer.Typer(
    name="pendviz",
    help="Equations of motion, simulations and recordings of pendulum-like machines.\n\n"
    "Start with `pendviz models`, `pendviz show trbp`, then `pendviz record trbp` (writes recordings/trbp.rrd "
    "and .mcap) and `rerun recordings/trbp.rrd`.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
app.command("models")(list_models)
app.command("show")(show)
app.command("simulate")(simulate_command)
app.command("record")(record_command)
app.command("replay")(replay_command)
app.command("resonances")(resonances_command)
app.command("asymptotic")(asymptotic_command)
app.command("frequency-response")(frequency_response_command)
app.command("periodic")(periodic_command)
app.command("lyapunov")(lyapunov_command)
app.command("poincare")(poincare_command)
app.command("bifurcation")(bifurcation_command)
app.command("serve")(serve_command)
app.command("view")(view_command)


def main() -> None:
    """Console-script entry point."""
    app()
