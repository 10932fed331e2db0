"""Scene geometry: one description of what every output draws (see docs/conventions.md)."""

from ._geometry import GHOST_ALPHA as GHOST_ALPHA
from ._geometry import PLANE as PLANE
from ._geometry import Body as Body
from ._geometry import Coils as Coils
from ._geometry import Damper as Damper
from ._geometry import Frames as Frames
from ._geometry import Load as Load
from ._geometry import SceneSpec as SceneSpec
from ._geometry import Shape as Shape
from ._geometry import Spring as Spring
from ._geometry import build_scene as build_scene
from ._geometry import coils as coils
from ._geometry import compute_frames as compute_frames
from ._geometry import damper_segments as damper_segments
from ._geometry import ghost_color as ghost_color
from ._geometry import ghost_path as ghost_path
from ._geometry import helix as helix
from ._geometry import plane_rectangle as plane_rectangle
from ._geometry import plane_to_3d as plane_to_3d
from ._geometry import spring_coils_many as spring_coils_many
from ._geometry import spring_strips as spring_strips
from ._geometry import spring_strips_many as spring_strips_many
from ._style import STYLE as STYLE
from ._style import LineStyle as LineStyle
from ._style import SceneStyle as SceneStyle
