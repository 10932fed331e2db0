"""The viser web viewer (``pendviz serve``)."""

from ._app import Viewer as Viewer
from ._app import check_port as check_port
from ._app import warn_public as warn_public
