"""``record``: a run to Rerun and MCAP files, or streamed live to Rerun and Foxglove; the run
assembler every output starts from."""

from ._atlas import ATLAS_ORBITS as ATLAS_ORBITS
from ._atlas import Atlas as Atlas
from ._atlas import AtlasOrbit as AtlasOrbit
from ._atlas import backbone_atlas as backbone_atlas
from ._atlas import periodic_atlas as periodic_atlas
from ._atlas import response_atlas as response_atlas
from ._pump import ErrorCounter as ErrorCounter
from ._pump import Pump as Pump
from ._pump import RecordedOverlay as RecordedOverlay
from ._record import RecordResult as RecordResult
from ._record import output_paths as output_paths
from ._record import partial_path as partial_path
from ._record import record as record
from ._run import Run as Run
from ._run import assemble as assemble
from ._run import default_t_end as default_t_end
from ._run import resolve_overlay as resolve_overlay
from ._stream import StreamResult as StreamResult
from ._stream import stream as stream
