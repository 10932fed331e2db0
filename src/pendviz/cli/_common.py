"""What every CLI verb shares: one-line errors with exit code 2, and parsing --set/--ic."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

import typer

from ..errors import InputError, unknown
from ..files import check_folder
from ..files import write_atomic as _write_atomic

if TYPE_CHECKING:
    import numpy as np

    from ..models import Model

EXIT_BAD_INPUT = 2
MODEL_HELP = "A model id (see `pendviz models`), or your own model file: PATH.py or PATH.py:NAME."
SET_OPTION = typer.Option(None, "--set", help="Parameter override name=value (repeatable).")
TRUNCATE_OPTION = typer.Option(
    None,
    "--truncate",
    help="Integrate the equations Taylor-expanded to this order "
    "about the equilibrium (3: the papers' cubic 'numerical solution').",
)
MAX_SAMPLES_OPTION = typer.Option(
    20_000_000, "--max-samples", help="Budget of samples (t_end/dt), checked before any work; raise it knowingly."
)
MAX_STEPS_OPTION = typer.Option(
    50_000_000,
    "--max-steps",
    help="Budget of solver steps; a run that needs more stops there as failed, with what it computed.",
)
ORBIT_OPTION = typer.Option(
    None,
    "--orbit",
    help="FILE.json:BRANCH:INDEX of `pendviz periodic --json`: run at that orbit's parameters with the orbit "
    "(stable or not) as the ghost beside the simulated motion.",
)
RESONANCE_OPTION = typer.Option(
    None,
    "--resonance",
    "-r",
    help="With --asymptotic: declare a resonance (see `pendviz asymptotic --help`); default: the near-resonances "
    "within 5 %.",
)
ORDER_OPTION = typer.Option(3, "--order", help="With --asymptotic: the expansion order (2 to 5).")
IC_OPTION = typer.Option(None, "--ic", help="Initial state override name=value (repeatable).")
METHOD_OPTION = typer.Option(
    "DOP853", "--method", help="DOP853, RK45 (compiled), Radau, LSODA (scipy) or rk4 (needs --dt)."
)
RTOL_OPTION = typer.Option(1e-9, "--rtol", help="Relative tolerance (adaptive methods).")
ATOL_OPTION = typer.Option(1e-12, "--atol", help="Absolute tolerance (adaptive methods).")
EXIT_RUN_FAILED = 1


def fail(message: str, code: int = EXIT_BAD_INPUT) -> NoReturn:
    """Print one line to stderr and exit with ``code``."""
    typer.echo(f"pendviz: error: {message}", err=True)
    raise typer.Exit(code)


@contextlib.contextmanager
def user_errors() -> Iterator[None]:
    """Turn :class:`InputError` into one line on stderr and exit code 2."""
    try:
        yield
    except InputError as e:
        fail(str(e))


def parse_assignments(items: list[str] | None, option: str) -> dict[str, Any]:
    """``["a=1", "b=2"]`` → ``{"a": "1", "b": "2"}``; raises :class:`InputError` on a bad item."""
    out: dict[str, Any] = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise InputError(f"{option} {item!r} is not of the form name=value")
        out[name.strip()] = value.strip()
    return out


def initial_state(model: Model, assignments: dict[str, Any]) -> np.ndarray:
    """The model's default initial state with the ``--ic`` assignments applied."""
    import math

    y = model.default_initial_state().copy()
    for name, value in assignments.items():
        if name not in model.state_names:
            raise unknown(f"state variable of {model.id}", name, model.state_names)
        try:
            x = float(value)
        except ValueError:
            raise InputError(f"--ic {name}={value!r} is not a number; allowed: any finite number") from None
        if not math.isfinite(x):
            raise InputError(f"--ic {name}={value!r} is not finite; allowed: any finite number")
        y[model.state_names.index(name)] = x
    return y


def check_output(path: Path, suffixes: tuple[str, ...]) -> Path:
    """Check, before any work, that ``path`` can be written with one of ``suffixes``."""
    if path.suffix.lower() not in suffixes:
        raise InputError(f"output {str(path)!r} has an unknown format; allowed: {', '.join(suffixes)}")
    if path.is_dir():
        raise InputError(f"output {str(path)!r} is a directory; allowed: a file path ending in {'/'.join(suffixes)}")
    check_folder(path.parent if str(path.parent) else Path("."))
    return path


def stderr_is_terminal() -> bool:
    return sys.stderr.isatty()


def declared_resonances(items: list[str] | None) -> str | list[str]:
    """``--resonance`` values as the ``resonances`` argument: ``"auto"`` when none are given,
    ``"none"`` for the non-resonant case."""
    if not items:
        return "auto"
    return "none" if [r.strip().lower() for r in items] == ["none"] else list(items)


def write_atomic(path: Path, write: Callable[[Path], object]) -> None:
    """Write an output file whole or not at all (:func:`pendviz.files.write_atomic`) and say so:
    every file a command writes is named on stdout."""
    _write_atomic(path, write)
    typer.echo(f"wrote {path}")


@contextlib.contextmanager
def terminate_as_interrupt() -> Iterator[list[int]]:
    """Inside, SIGTERM raises KeyboardInterrupt as Ctrl-C does (so a killed run still writes what it
    computed); yields the list of signals received, for the exit code (130 or 143)."""
    import signal

    received: list[int] = []
    old = signal.getsignal(signal.SIGTERM)

    def handler(signum: int, frame: Any) -> None:
        received.append(signum)
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, handler)
    try:
        yield received
    finally:
        signal.signal(signal.SIGTERM, old)


def exit_if_interrupted(warnings: Iterator[str] | list[str]) -> None:
    """After a sweep's outputs are written: exit 130 if Ctrl-C stopped it (its warnings say so)."""
    if any("interrupted (Ctrl-C)" in w for w in warnings):
        fail("interrupted (Ctrl-C); wrote what was computed", 130)


def progress_bar(*columns: Any, **options: Any) -> Any:
    """A rich progress bar on standard error, removed when done, and none where standard error is
    not a terminal as rich sees it (``TTY_INTERACTIVE=1`` forces one): a pipe or a file gets no
    control codes, and standard output only the results."""
    from rich.console import Console
    from rich.progress import Progress

    options.setdefault("transient", True)
    console = Console(stderr=True)
    return Progress(*columns, console=console, disable=not console.is_terminal, **options)
