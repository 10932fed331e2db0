"""Errors pendviz raises for bad input; the CLI turns them into one line and exit code 2."""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = ["InputError", "unknown"]


class InputError(ValueError):
    """A value given by the user is not allowed. The command line prints its message as one line
    and exits with code 2.

    Parameters
    ----------
    message : str
        One line naming the bad value and what is allowed.
    """


def unknown(kind: str, name: str, allowed: Iterable[str]) -> InputError:
    """An :class:`InputError` for an unknown name, listing close matches (or all names).

    Parameters
    ----------
    kind : str
        What the name names (``"model"``, ``"parameter"``...).
    name : str
        The name given.
    allowed : iterable of str
        The names there are.

    Returns
    -------
    InputError
        The error, to raise.
    """
    allowed = sorted(allowed)
    close = difflib.get_close_matches(name, allowed, n=3, cutoff=0.5)
    if close:
        hint = "did you mean " + ", ".join(repr(c) for c in close) + "?"
    else:
        hint = "allowed: " + ", ".join(allowed)
    return InputError(f"unknown {kind} {name!r}; {hint}")
