"""The Rerun writer process (``python -m pendviz.sinks._child``, started by
:func:`pendviz.sinks.prestart_rerun`): imports rerun at once, then applies the pickled sink calls
from its standard input to a :class:`~pendviz.sinks.RerunSink` (the loop and its answers:
:func:`pendviz.startup.serve_calls`)."""

from __future__ import annotations

import signal
import sys


def _reason(error: Exception) -> object:
    """What the command is told of a failed call: a write failure's own reason (the command's
    :class:`~pendviz.sinks.ProcessSink` names the file), else the error."""
    from ._file import WriteFailed

    return error.error if isinstance(error, WriteFailed) else error


if __name__ == "__main__":
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    from pathlib import Path

    import rerun  # noqa: F401  (the import this process exists to overlap with its parent's work)

    from ..startup import reply_channel, serve_calls
    from ._rerun import RerunSink  # before the first call too: the sink's imports overlap the run

    serve_calls(sys.stdin.buffer, reply_channel(), lambda path: RerunSink(Path(path)), _reason)
