"""The ``pendviz`` command line's typer application: every verb with its one-sentence summary."""

from __future__ import annotations

import copy
import functools
import inspect
from collections.abc import Callable
from typing import Any

import typer
from rich.markup import escape
from typer.models import ParameterInfo

from ._asymptotic import asymptotic_command
from ._backbone import backbone_command
from ._basins import basins_command
from ._bifurcation_set import bifurcation_set_command
from ._chaos import bifurcation_command, lyapunov_command, poincare_command
from ._common import fail
from ._models import list_models, show
from ._periodic import periodic_command
from ._record import record_command, replay_command
from ._resonances import resonances_command
from ._serve import serve_command, view_command
from ._simulate import simulate_command
from ._steady import frequency_response_command
from ._stream import stream_command

app = typer.Typer(
    name="pendviz",
    help="Equations of motion, simulations and recordings of pendulum-like machines.\n\n"
    "Start with `pendviz models`, `pendviz show trbp`, then `pendviz record trbp` (writes recordings/trbp.rrd "
    "and .mcap) and `rerun recordings/trbp.rrd`.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        from ..version import __version__

        typer.echo(f"pendviz {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print pendviz's version and exit."
    ),
) -> None:
    """Equations of motion, simulations and recordings of pendulum-like machines."""


def _ctrl_c(command: Callable[..., Any]) -> Callable[..., Any]:
    """``command`` with Ctrl-C as one line and exit 130 (commands that run something write what
    they computed first, and say so; click would print 'Aborted!' and exit 1)."""

    @functools.wraps(command)
    def run(*args: Any, **kwargs: Any) -> Any:
        try:
            return command(*args, **kwargs)
        except KeyboardInterrupt:
            fail("interrupted (Ctrl-C)", 130)

    return run


COMMANDS: tuple[tuple[str, Callable[..., Any], str], ...] = (
    ("models", list_models, "List the built-in models and those installed packages add."),
    ("show", show, "Describe a model: parameters, coordinates, frequencies, equations and errata."),
    ("simulate", simulate_command, "Integrate a model and write its samples to a file."),
    ("record", record_command, "Simulate a model and record it for Rerun (.rrd) and Foxglove (.mcap)."),
    ("stream", stream_command, "Stream a run live to a Rerun viewer and/or Foxglove, paced to the clock."),
    ("replay", replay_command, "Summarize what a recording holds."),
    ("resonances", resonances_command, "List a model's near-resonances with their detunings."),
    ("asymptotic", asymptotic_command, "Solve a model by multiple scales: modes, ordering, slow flow."),
    ("frequency-response", frequency_response_command, "Draw response curves of the slow flow, with stability."),
    ("periodic", periodic_command, "Continue exact periodic orbits of the full equations, with Floquet stability."),
    ("lyapunov", lyapunov_command, "Estimate the Lyapunov exponents of a model's motion."),
    ("poincare", poincare_command, "Compute a Poincaré map of a model's motion after a transient."),
    ("bifurcation", bifurcation_command, "Draw Poincaré points of a model against a varied parameter."),
    (
        "backbone",
        backbone_command,
        "Continue each mode's exact conservative orbits beside its multiple-scales backbone.",
    ),
    (
        "bifurcation-set",
        bifurcation_set_command,
        "Continue folds and Hopf points in two parameters, with cusps and shaded regions.",
    ),
    ("basins", basins_command, "Label a grid of initial states by the attractor each reaches."),
    ("serve", serve_command, "Animate a model in the browser, where you can re-run and record it."),
    ("view", view_command, "Play a recording back in the browser."),
)
"""Each verb, its function (whose docstring is its full --help) and its one-sentence summary in
``pendviz --help``."""


def _help(text: str) -> str:
    """A docstring as --help shows it whole: each prose paragraph on one line (the terminal wraps
    it; typer keeps a later paragraph's line ends), indented lines (examples) as written, and no
    text read as Rich markup (``ω[x]`` showed as ``ω``)."""
    paragraphs = []
    for paragraph in inspect.cleandoc(text).split("\n\n"):
        lines = paragraph.splitlines()
        prose = not any(line.startswith(" ") for line in lines)
        paragraphs.append(escape(" ".join(lines) if prose else paragraph))
    return "\n\n".join(paragraphs)


def _escaped(command: Callable[..., Any]) -> Callable[..., Any]:
    """``command`` (with Ctrl-C as one line) whose options' and arguments' help typer shows as
    written: copies escaped from Rich markup in the signature typer reads, the function's own
    untouched."""
    run = _ctrl_c(command)
    signature = inspect.signature(command, eval_str=True)
    parameters = []
    for parameter in signature.parameters.values():
        info = parameter.default
        if isinstance(info, ParameterInfo) and info.help and (helped := escape(info.help)) != info.help:
            info = copy.copy(info)
            info.help = helped
            parameter = parameter.replace(default=info)
        parameters.append(parameter)
    run.__signature__ = signature.replace(parameters=parameters)  # type: ignore[attr-defined]
    return run


for _name, _command, _summary in COMMANDS:
    app.command(_name, short_help=escape(_summary), help=_help(_command.__doc__ or ""))(_escaped(_command))
