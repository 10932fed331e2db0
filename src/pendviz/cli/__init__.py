"""The ``pendviz`` command line (typer). :func:`main` is the console script; the application and
its verbs (``app``, ``COMMANDS``) are imported on first use."""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ._app import COMMANDS as COMMANDS
    from ._app import app as app


def _writes_rrd(argv: list[str]) -> bool:
    """Whether ``argv`` (without the program) asks ``record`` for a run with its .rrd: the verb
    first, no --help, no --no-rrd."""
    return bool(argv) and argv[0] == "record" and not {"--help", "-h", "--no-rrd"} & set(argv)


def main() -> None:
    """Console-script entry point. For ``pendviz record``, the Rerun writer's process starts first,
    so that its imports (0.5–1 s) overlap those of this one and the run."""
    if _writes_rrd(sys.argv[1:]):
        from ..sinks import prestart_rerun

        prestart_rerun()
    from ._app import app

    app()


def __getattr__(name: str):  # type: ignore[no-untyped-def]
    if name in ("app", "COMMANDS"):
        from . import _app

        return getattr(_app, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
