"""``record``: a run to Rerun and MCAP files."""

from ._record import RecordResult as RecordResult
from ._record import default_t_end as default_t_end
from ._record import output_paths as output_paths
from ._record import record as record
