"""Reading recordings back: ``load(path)`` gives the same :class:`~pendviz.Trajectory` as
``simulate``, from .rrd or .mcap, recovering what a truncated file holds (with a warning);
``contents(path)`` counts what a recording holds per entity or topic."""

from ._common import ReplayError as ReplayError
from ._load import contents as contents
from ._load import load as load
