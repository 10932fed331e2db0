"""The one switch for background work, ``PENDVIZ_NO_BACKGROUND``, and the two diagnostic
switches of the compiled code paths; every other module asks here.

``PENDVIZ_NO_BACKGROUND=1`` (or ``all``): pendviz starts no process beside a command's work; or a
comma-separated list of the parts to leave out:

========== ==========================================================================
part       what it stops
========== ==========================================================================
derive     a model's first derivation started before the command's own imports
writer     the Rerun writer process started before the command's own imports
handover   a cold run starting on scipy while a background process compiles its kernel
           (the run compiles first; the test suite sets this, so that two runs agree to
           rounding whichever ran first)
aot        ahead-of-time extension modules: neither built (in the background) nor loaded
========== ==========================================================================

``PENDVIZ_NO_NUMBA=1`` forces the pure-Python integrators, ``PENDVIZ_NO_LIBMVEC=1`` the scalar
sine and cosine in compiled kernels (both for comparison and diagnosis).
"""

from __future__ import annotations

import os
import sys

SWITCH = "PENDVIZ_NO_BACKGROUND"
PARTS = ("derive", "writer", "handover", "aot")
"""The parts of the background work :data:`SWITCH` can leave out one by one."""
_WARNED: set[str] = set()


def background_allowed(part: str) -> bool:
    """Whether the background work ``part`` (one of :data:`PARTS`) may run.

    Parameters
    ----------
    part : str
        ``"derive"``, ``"writer"``, ``"handover"`` or ``"aot"``.

    Returns
    -------
    bool
        False where ``PENDVIZ_NO_BACKGROUND`` is ``1``, ``all`` or names ``part``. An unknown
        name in it is reported once on stderr (one line naming it and what is allowed) and
        otherwise ignored: a start-up switch never stops a command.
    """
    if part not in PARTS:
        raise ValueError(f"background part {part!r}; allowed: {', '.join(PARTS)}")
    value = os.environ.get(SWITCH, "").strip()
    if not value:
        return True
    named = {v.strip().lower() for v in value.split(",") if v.strip()}
    unknown = sorted(named - {"1", "all", *PARTS})
    if unknown and value not in _WARNED:
        _WARNED.add(value)
        print(f"pendviz: {SWITCH}={value}: unknown part {', '.join(unknown)}; allowed: 1, all, "
              f"{', '.join(PARTS)}", file=sys.stderr)  # fmt: skip
    return not (named & {"1", "all", part})


def numba_allowed() -> bool:
    """Whether numba may be used (``PENDVIZ_NO_NUMBA=1`` forces the Python path).

    Returns
    -------
    bool
        False where the variable is set to anything non-empty.
    """
    return not os.environ.get("PENDVIZ_NO_NUMBA")


def libmvec_allowed() -> bool:
    """Whether compiled kernels may call glibc's vector sine and cosine (``PENDVIZ_NO_LIBMVEC=1``:
    never).

    Returns
    -------
    bool
        False where the variable is set to anything non-empty.
    """
    return not os.environ.get("PENDVIZ_NO_LIBMVEC")
