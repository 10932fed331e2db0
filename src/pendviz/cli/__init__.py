"""The ``pendviz`` command line (typer). :func:`main` is the console script; the application and
its verbs (``app``, ``COMMANDS``) are imported on first use."""

from __future__ import annotations

import sys

TYPE_CHECKING = False  # not typing's: the less this imports, the earlier main() catches Ctrl-C
if TYPE_CHECKING:
    from ._app import COMMANDS as COMMANDS
    from ._app import app as app


def _writes_rrd(argv: list[str]) -> bool:
    """Whether ``argv`` (without the program) asks ``record`` for a run with its .rrd: the verb
    first, no --help, no --no-rrd."""
    return bool(argv) and argv[0] == "record" and not {"--help", "-h", "--no-rrd"} & set(argv)


def main() -> None:
    """Console-script entry point. For ``pendviz record``, the Rerun writer's process starts first,
    so that its imports (0.5–1 s) overlap those of this one and the run. Ctrl-C before a command
    runs (the imports, typer building the command line) is one line and exit 130, like Ctrl-C in
    one (each command says what it wrote)."""
    try:
        if _writes_rrd(sys.argv[1:]):
            from ..sinks import prestart_rerun

            prestart_rerun()
        from ._app import app

        app()
    except KeyboardInterrupt:
        sys.stderr.write("pendviz: error: interrupted (Ctrl-C) before the command started; nothing written\n")
        raise SystemExit(130) from None


def __getattr__(name: str):  # type: ignore[no-untyped-def]
    if name in ("app", "COMMANDS"):
        from . import _app

        return getattr(_app, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
