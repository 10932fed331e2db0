"""Starting and ending pendviz's own processes: a background process detached from the command
(its own session, so that the terminal's Ctrl-C reaches the command only), and the two ways out
that skip the interpreter's teardown (it only frees memory: 0.13 s after a ``record``, 0.3-0.5 s
of numba's and LLVM's in a process that compiled)."""

from __future__ import annotations

import os
import sys

TYPE_CHECKING = False  # not typing's, nor subprocess: the command line's exit path imports this module
if TYPE_CHECKING:
    import subprocess
    from collections.abc import Mapping, Sequence


def detached(
    argv: Sequence[str], *, session: bool = True, env: Mapping[str, str] | None = None
) -> subprocess.Popen[bytes] | None:
    """Start ``argv`` with no standard streams, in a session of its own unless ``session`` is False.

    Parameters
    ----------
    argv : sequence of str
        The command (``[sys.executable, "-m", module, ...]``).
    session : bool
        True: a new session, so that a Ctrl-C of the command does not stop it (a cache being
        filled); False: it shares the command's, and is stopped with it.
    env : mapping of str to str, optional
        Its environment (default: this process's).

    Returns
    -------
    subprocess.Popen or None
        The process, or None where none can be started (the caller does the work itself).
    """
    import subprocess

    try:
        return subprocess.Popen(
            list(argv), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            start_new_session=session, env=None if env is None else dict(env),
        )  # fmt: skip
    except OSError:
        return None


def python_module(module: str, *args: str) -> list[str]:
    """The command that runs ``python -m module args`` with this interpreter.

    Parameters
    ----------
    module : str
        A module with a ``__main__`` block.
    *args : str
        Its arguments.

    Returns
    -------
    list of str
        The command.
    """
    return [sys.executable, "-m", module, *args]


def exit_at_once(code: int) -> None:
    """End a background process now: its standard streams flushed, no ``atexit`` handler, no
    teardown (its files are written and closed by then).

    Parameters
    ----------
    code : int
        The exit status.

    Returns
    -------
    None
        It does not return.
    """
    _flush()
    os._exit(code)


def leave(code: object) -> None:
    """End the command with exit status ``code`` (a ``SystemExit`` code) once the ``atexit``
    handlers have run and stdout and stderr are flushed, skipping the interpreter's teardown.
    With a non-daemon thread still running, the normal exit (which joins it) instead.

    Parameters
    ----------
    code : object
        ``None`` (0), an int, or a message (written to stderr, status 1), as ``SystemExit`` takes.

    Returns
    -------
    None
        It does not return (``SystemExit`` where a thread must be joined).
    """
    import threading

    if isinstance(code, str):
        sys.stderr.write(code + "\n")
        code = 1
    status = code if isinstance(code, int) else 0 if code is None else 1
    others = [t for t in threading.enumerate() if t is not threading.main_thread() and not t.daemon]
    if others:
        raise SystemExit(status)
    import atexit

    atexit._run_exitfuncs()  # tempfile's and logging's clean-ups, as at a normal exit
    _flush()
    os._exit(status)


def _flush() -> None:
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe (`pendviz models | head`) or stream
            pass
