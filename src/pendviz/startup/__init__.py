"""Start-up: the work pendviz does before and beside a command's own, so that a command's first
result comes sooner, and the one switch that turns it off (``PENDVIZ_NO_BACKGROUND``, see
:mod:`pendviz.startup._switches`). Every process pendviz starts besides a command's own, and every
way out of one that skips the interpreter's teardown, is here:

- a model's first derivation in a process of its own, started before the command's imports
  (:func:`spawn_derivation`);
- the writer process, an object fed pickled calls through a pipe (:class:`WriterProcess`, and
  :func:`serve_calls` on its side): the Rerun sink's (:func:`pendviz.sinks.prestart_rerun`);
- ahead-of-time builds of compiled kernels into extension modules (:func:`compile_module` and
  the helpers beside it; :class:`CachedModule` for a module built in the background by its
  first use): the solver's integrators and the slow flow's kernels declare what they export;
- background processes detached from the command (:func:`detached`: the solver's compile
  handover of a cold run, the builds), and the exits (:func:`leave`, :func:`exit_at_once`);
- the switches every background part asks (:func:`background_allowed`).

This package imports no other part of pendviz: everything may use it, from the first line of the
command line on. Each name is imported on first use: the switches cost the command line nothing.
"""

from ..lazy import lazy_names as _lazy_names

TYPE_CHECKING = False  # not typing's: the command line asks the switches before anything is imported
if TYPE_CHECKING:
    from ._builder import CachedModule as CachedModule
    from ._builder import buildable as buildable
    from ._builder import compile_module as compile_module
    from ._builder import cpu_flags as cpu_flags
    from ._builder import extension_suffix as extension_suffix
    from ._builder import host_digest as host_digest
    from ._builder import load_extension as load_extension
    from ._builder import new_module as new_module
    from ._builder import take_lock as take_lock
    from ._derivation import await_derivation as await_derivation
    from ._derivation import cancel_derivations as cancel_derivations
    from ._derivation import spawn_derivation as spawn_derivation
    from ._processes import detached as detached
    from ._processes import exit_at_once as exit_at_once
    from ._processes import leave as leave
    from ._processes import python_module as python_module
    from ._switches import PARTS as PARTS
    from ._switches import SWITCH as SWITCH
    from ._switches import background_allowed as background_allowed
    from ._switches import libmvec_allowed as libmvec_allowed
    from ._switches import numba_allowed as numba_allowed
    from ._writer import WriterProcess as WriterProcess
    from ._writer import reply_channel as reply_channel
    from ._writer import serve_calls as serve_calls

_BUILDER = ("CachedModule", "buildable", "compile_module", "cpu_flags", "extension_suffix", "host_digest",
            "load_extension", "new_module", "take_lock")  # fmt: skip
_LAZY: dict[str, str | None] = {
    **dict.fromkeys(_BUILDER, "_builder"),
    **dict.fromkeys(("await_derivation", "cancel_derivations", "spawn_derivation"), "_derivation"),
    **dict.fromkeys(("PARTS", "SWITCH", "background_allowed", "libmvec_allowed", "numba_allowed"), "_switches"),
    **dict.fromkeys(("detached", "exit_at_once", "leave", "python_module"), "_processes"),
    **dict.fromkeys(("WriterProcess", "reply_channel", "serve_calls"), "_writer"),
}
__getattr__, __dir__ = _lazy_names(__name__, _LAZY, globals())

__all__ = [
    "CachedModule",
    "PARTS",
    "SWITCH",
    "WriterProcess",
    "await_derivation",
    "background_allowed",
    "buildable",
    "cancel_derivations",
    "compile_module",
    "cpu_flags",
    "detached",
    "exit_at_once",
    "extension_suffix",
    "host_digest",
    "leave",
    "libmvec_allowed",
    "load_extension",
    "new_module",
    "numba_allowed",
    "python_module",
    "reply_channel",
    "serve_calls",
    "spawn_derivation",
    "take_lock",
]
