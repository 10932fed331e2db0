"""The ``pendviz`` command line (typer). :func:`main` is the console script; the application and
its verbs (``app``, ``COMMANDS``) are imported on first use."""

from __future__ import annotations

import sys

from ..lazy import lazy_names as _lazy_names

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
    one (each command says what it wrote). The process then ends without the interpreter's
    teardown (:func:`pendviz.startup.leave`)."""
    code: object = 0
    writer = None
    import _signal  # pyright: ignore[reportMissingImports]  (the C module: signal.py imports enum, 9 ms)

    _signal.signal(_signal.SIGINT, _interrupt)
    try:
        if _writes_rrd(sys.argv[1:]):
            from ..sinks import prestart_rerun

            writer = prestart_rerun()
        if (model := _model_argument(sys.argv[1:])) is not None:
            from ..models import prestart_derivation

            if prestart_derivation(model) and sys.argv[1] in ("record", "simulate"):
                import scipy.integrate  # noqa: F401  (a cold run starts on scipy while its kernel compiles: imported meanwhile)
        from ._app import app

        app(obj=writer)  # the record verb's .rrd sink takes the writer (typer.Context.obj)
    except KeyboardInterrupt:
        sys.stderr.write("pendviz: error: interrupted (Ctrl-C) before the command started; nothing written\n")
        code = 130
    except SystemExit as e:
        code = e.code
    except Exception as e:
        if not _interrupted(e):
            raise
        sys.stderr.write("pendviz: error: interrupted (Ctrl-C) before the command started; nothing written\n")
        code = 130
    finally:
        if "pendviz.models" in sys.modules:
            from ..startup import cancel_derivations

            cancel_derivations()
    from ..startup import leave

    leave(code)


def _interrupted(error: BaseException) -> bool:
    """Whether ``error`` wraps a Ctrl-C: Python turns a KeyboardInterrupt raised in some hooks into
    another error caused by it (e.g. "Error calling __set_name__ on 'cached_property' instance",
    a class being built while a module imports)."""
    seen: set[int] = set()
    cause: BaseException | None = error
    while cause is not None and id(cause) not in seen:
        if isinstance(cause, KeyboardInterrupt):
            return True
        seen.add(id(cause))
        cause = cause.__cause__ or cause.__context__
    return False


def _interrupt(signum: int, frame: object) -> None:
    """SIGINT's handler while the command line starts: KeyboardInterrupt, as Python's own, except
    inside importlib's module-lock callback, a weakref callback whose exceptions the interpreter
    reports as "Exception ignored" and drops (the Ctrl-C would be lost and the command run on).
    There the interrupt comes again 1 ms later (an alarm: re-raising SIGINT at once would run this
    handler again inside itself), once the callback has returned."""
    import _signal  # pyright: ignore[reportMissingImports]

    while frame is not None:
        code = frame.f_code  # type: ignore[attr-defined]
        if code.co_name == "cb" and code.co_filename.startswith("<frozen importlib"):
            _signal.signal(_signal.SIGALRM, _interrupt)
            _signal.setitimer(_signal.ITIMER_REAL, 0.001)
            return
        frame = frame.f_back  # type: ignore[attr-defined]
    if signum != _signal.SIGINT:  # the deferred one: the alarm back to its default
        _signal.signal(signum, _signal.SIG_DFL)
    raise KeyboardInterrupt


MODEL_VERBS = frozenset(
    {"show", "simulate", "record", "resonances", "asymptotic", "frequency-response", "periodic", "lyapunov",
     "poincare", "bifurcation", "backbone", "basins", "bifurcation-set", "serve", "stream"}
)  # fmt: skip
"""The verbs whose first argument is a model."""


def _model_argument(argv: list[str]) -> str | None:
    """The model ``argv`` (without the program) names for a verb that loads one (the word after
    the verb), or None (no such verb, an option there, or --help)."""
    if len(argv) < 2 or argv[0] not in MODEL_VERBS or argv[1].startswith("-") or {"--help", "-h"} & set(argv):
        return None
    return argv[1]


__getattr__, __dir__ = _lazy_names(__name__, {"app": "_app", "COMMANDS": "_app"}, globals())
