"""A model's first derivation in a process of its own (:data:`DERIVER`), started by the command
line before its own imports: sympy's import and the derivation (2–3 s for trbp) then overlap
those imports (0.5–1 s, scipy's too for a run) and the Rerun writer's, and the command's
:func:`~pendviz.models.load_model` waits for the cache entry instead of deriving it again.

Only for built-in and package ids whose cache entry is missing (a file model runs the user's
code, once). If that process fails, the command derives the model itself, with its own errors."""

from __future__ import annotations

import subprocess
import sys

from ._processes import detached
from ._switches import background_allowed

_PENDING: dict[str, subprocess.Popen[bytes]] = {}

DERIVER = "import sys\nfrom pendviz.models._registry import definition\nfrom pendviz.mechanics import build\nbuild(definition(sys.argv[1]))\n"
"""What the other process runs (``python -c DERIVER ID``): the derivation, into the cache."""


def spawn_derivation(model_id: str) -> bool:
    """Start deriving ``model_id`` in another process (``PENDVIZ_NO_BACKGROUND=derive``: never).

    Parameters
    ----------
    model_id : str
        A built-in or package model id (the other process loads it by name).

    Returns
    -------
    bool
        Whether a process started (not when one is already deriving it).
    """
    if not background_allowed("derive") or model_id in _PENDING:
        return False
    process = detached([sys.executable, "-c", DERIVER, model_id], session=False)  # Ctrl-C stops it with the command
    if process is None:  # no process to be had: the command derives it itself
        return False
    _PENDING[model_id] = process
    return True


def await_derivation(model_id: str) -> None:
    """Wait for the derivation of ``model_id`` started by :func:`spawn_derivation`, if any
    (Ctrl-C stops it too).

    Parameters
    ----------
    model_id : str
        The model's id.

    Returns
    -------
    None
    """
    process = _PENDING.pop(model_id, None)
    if process is None:
        return
    try:
        process.wait()
    except BaseException:
        process.kill()
        process.wait()
        raise


def cancel_derivations() -> None:
    """Stop every derivation started here that no command waited for (the command failed before
    it needed the model): a cold cache costs no more work than the command did."""
    while _PENDING:
        _, process = _PENDING.popitem()
        process.kill()
        process.wait()
