"""Sinks: where recorded runs go. A sink never computes physics or geometry; it writes what the
scene module gives it. Each name is imported on first use (PEP 562): the command line starts the
Rerun writer's process (:func:`prestart_rerun`) before the sinks' libraries load."""

from ..lazy import lazy_names

TYPE_CHECKING = False  # not typing's: the command line starts the writer before typing loads

if TYPE_CHECKING:  # for type checkers; at run time imported on first use by __getattr__
    from ._curves import write_backbone_rrd as write_backbone_rrd
    from ._curves import write_basins_rrd as write_basins_rrd
    from ._curves import write_bifurcation_set_rrd as write_bifurcation_set_rrd
    from ._curves import write_periodic_rrd as write_periodic_rrd
    from ._curves import write_response_rrd as write_response_rrd
    from ._file import WriteFailed as WriteFailed
    from ._live import FoxgloveServer as FoxgloveServer
    from ._live import RerunWatch as RerunWatch
    from ._live import ViewerGone as ViewerGone
    from ._live import check_rerun as check_rerun
    from ._mcap import EPOCH_NS as EPOCH_NS
    from ._mcap import McapSink as McapSink
    from ._mcap import state_message_class as state_message_class
    from ._process import ProcessSink as ProcessSink
    from ._process import prestart_rerun as prestart_rerun
    from ._process import rerun_sink as rerun_sink
    from ._protocol import OverlayPiece as OverlayPiece
    from ._protocol import Piece as Piece
    from ._protocol import RunInfo as RunInfo
    from ._protocol import Sink as Sink
    from ._protocol import merge_pieces as merge_pieces
    from ._protocol import time_ns as time_ns
    from ._rerun import RerunSink as RerunSink

_LAZY = {
    "write_backbone_rrd": "_curves",
    "write_basins_rrd": "_curves",
    "write_bifurcation_set_rrd": "_curves",
    "write_periodic_rrd": "_curves",
    "write_response_rrd": "_curves",
    "WriteFailed": "_file",
    "FoxgloveServer": "_live",
    "RerunWatch": "_live",
    "ViewerGone": "_live",
    "check_rerun": "_live",
    "EPOCH_NS": "_mcap",
    "McapSink": "_mcap",
    "state_message_class": "_mcap",
    "ProcessSink": "_process",
    "prestart_rerun": "_process",
    "rerun_sink": "_process",
    "OverlayPiece": "_protocol",
    "Piece": "_protocol",
    "RunInfo": "_protocol",
    "Sink": "_protocol",
    "merge_pieces": "_protocol",
    "time_ns": "_protocol",
    "RerunSink": "_rerun",
}


__getattr__, __dir__ = lazy_names(__name__, _LAZY, globals())

__all__ = [
    "EPOCH_NS",
    "FoxgloveServer",
    "RerunWatch",
    "ViewerGone",
    "check_rerun",
    "McapSink",
    "OverlayPiece",
    "Piece",
    "ProcessSink",
    "RerunSink",
    "RunInfo",
    "Sink",
    "WriteFailed",
    "prestart_rerun",
    "rerun_sink",
    "state_message_class",
    "merge_pieces",
    "time_ns",
    "write_backbone_rrd",
    "write_basins_rrd",
    "write_bifurcation_set_rrd",
    "write_periodic_rrd",
    "write_response_rrd",
]
