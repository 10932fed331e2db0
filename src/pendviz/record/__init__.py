"""``record``: a run to Rerun and MCAP files."""

from ._pump import OverlaySource as OverlaySource
from ._pump import Pump as Pump
from ._pump import RecordedOverlay as RecordedOverlay
from ._pump import Samples as Samples
from ._record import RecordResult as RecordResult
from ._record import default_t_end as default_t_end
from ._record import output_paths as output_paths
from ._record import partial_path as partial_path
from ._record import record as record
