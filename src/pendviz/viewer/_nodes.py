"""The viewer's scene nodes: one viser node per thing the scene draws (plane, pivot and its path,
bodies and their ghosts, springs, dampers, trail, loads), built from a :class:`SceneSpec` in the
shared :data:`pendviz.scene.STYLE`, and posed from one frame of a piece."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..scene import (
    DASHPOT_SEGMENTS,
    GHOST_ALPHA,
    STYLE,
    Frames,
    SceneSpec,
    Shape,
    ghost_color,
    ghost_path,
    plane_rectangle,
)


def wxyz(xyzw: np.ndarray) -> tuple[float, float, float, float]:
    """Rerun/scene quaternion (x, y, z, w) → viser's (w, x, y, z)."""
    x, y, z, w = (float(v) for v in xyzw)
    return (w, x, y, z)


def rgb(color: tuple[int, ...]) -> tuple[int, int, int]:
    """The RGB bytes of an RGBA colour."""
    return (int(color[0]), int(color[1]), int(color[2]))


@dataclass
class Nodes:
    """Handles of the viser nodes of one scene (``plane`` is the root: removing it removes all)."""

    plane: Any
    pivot: Any
    bodies: list[Any]
    springs: list[Any]
    trail: Any
    loads: Any
    path: Any
    dampers: list[Any]
    ghosts: list[Any]
    clock: Any
    """The time readout beside the scale bar."""


def add_shapes(scene: Any, path: str, shapes: tuple[Shape, ...], *, ghost: bool = False) -> Any:
    """A frame at ``path`` holding a body's shapes (boxes and spheres in the body frame); with
    ``ghost``, in the translucent ghost colours and hidden until a ghost pose arrives."""
    frame = scene.add_frame(path, show_axes=False, visible=not ghost)
    extra = {"opacity": GHOST_ALPHA / 255} if ghost else {}
    for i, s in enumerate(shapes):
        color = rgb(ghost_color(s.color) if ghost else s.color)
        if s.kind == "box":
            dimensions = tuple(2 * h for h in s.half_sizes)
            scene.add_box(f"{path}/shape{i}", color=color, position=s.center, dimensions=dimensions, **extra)
        elif s.kind == "capsule":  # viser's cylinder runs along z about its centre, as the capsule
            height = 2 * s.half_sizes[2]
            scene.add_cylinder(
                f"{path}/shape{i}", radius=s.radius, height=height, color=color, position=s.center, **extra
            )
            for j, end in enumerate(s.ends):
                scene.add_icosphere(f"{path}/shape{i}/cap{j}", radius=s.radius, color=color, position=end, **extra)
        else:
            scene.add_icosphere(f"{path}/shape{i}", radius=s.radius, color=color, position=s.center, **extra)
    return frame


def build_nodes(scene: Any, spec: SceneSpec) -> Nodes:
    """Every node of ``spec``, at rest (the first render poses them)."""
    L = spec.length
    plane = scene.add_frame("/world/plane", show_axes=False)
    if spec.rotating:
        rect = plane_rectangle(spec)
        scene.add_box(
            "/world/plane/surface",
            color=rgb(STYLE.plane_color),
            opacity=STYLE.plane_opacity,
            position=tuple(rect[:4].mean(axis=0)),
            dimensions=(2 * spec.plane_half_size[0], STYLE.plane_thickness * L, float(rect[0, 2] - rect[2, 2])),
        )
    path = scene.add_spline_catmull_rom(
        "/world/plane/paths/pivot",
        points=spec.pivot_path if len(spec.pivot_path) > 1 else np.repeat(spec.pivot_path, 2, axis=0),
        thickness=STYLE.pivot_path.thickness(L),
        color=rgb(STYLE.pivot_path.color),
    )
    for name, segments, style in (("support", spec.support, STYLE.support), ("scale", spec.scale_bar, STYLE.scale_bar)):
        if len(segments):
            scene.add_line_segments(
                f"/world/plane/{name}", points=segments, colors=rgb(style.color), thickness=style.thickness(L)
            )
    if len(spec.scale_bar):
        below = spec.scale_bar[0].mean(axis=0) - [0.0, 0.0, 0.08 * L]
        scene.add_label("/world/plane/scale/label", spec.scale_label, position=tuple(float(v) for v in below))
        cell = float(spec.scale_bar[0, 1, 0] - spec.scale_bar[0, 0, 0])  # the bar's length: one grid cell
        size = 6 * max(spec.plane_half_size)
        scene.add_grid(
            "/world/plane/grid", size, size, plane="xz", cell_size=cell, section_size=5 * cell,
            cell_color=(225, 225, 228), section_color=(190, 190, 196), position=(0.0, 0.02 * L, 0.0),
        )  # fmt: skip
    corner = spec.scale_bar[0, 0] - [0.0, 0.0, 0.2 * L] if len(spec.scale_bar) else np.zeros(3)  # under its label
    clock = scene.add_label("/world/plane/clock", "t = 0", position=tuple(float(v) for v in corner))
    pivot = scene.add_frame("/world/plane/pivot", show_axes=False)
    scene.add_icosphere(
        "/world/plane/pivot/marker", radius=STYLE.pivot_marker_radius * L, color=rgb(STYLE.pivot_marker_color)
    )
    bodies = [add_shapes(scene, body.path, body.shapes) for body in spec.bodies]
    springs = [
        scene.add_spline_catmull_rom(
            s.path,
            points=np.zeros((2, 3)) + [[0, 0, 0], [0, 0, -1e-3]],
            thickness=STYLE.spring.thickness(L),
            color=rgb(STYLE.spring.color),
        )
        for s in spec.springs
    ]
    trail = scene.add_line_segments(
        f"/world/plane/trails/{spec.trail_body}",
        points=np.zeros((1, 2, 3)),
        colors=rgb(STYLE.trail.color),
        thickness=STYLE.trail.thickness(L),
    )
    loads = scene.add_line_segments(
        "/world/plane/loads",
        points=np.zeros((max(1, len(spec.loads)), 2, 3)),
        colors=rgb(STYLE.load.color),
        thickness=STYLE.load.thickness(L),
    )
    dampers = [
        scene.add_line_segments(
            d.path,
            points=np.zeros((DASHPOT_SEGMENTS, 2, 3)),
            colors=rgb(STYLE.damper.color),
            thickness=STYLE.damper.thickness(L),
        )
        for d in spec.dampers
    ]
    ghosts = [add_shapes(scene, ghost_path(body.path), body.shapes, ghost=True) for body in spec.bodies]
    return Nodes(plane, pivot, bodies, springs, trail, loads, path, dampers, ghosts, clock)


def pose_bodies(nodes: Nodes, frames: Frames, k: int) -> None:
    """Plane, pivot and bodies at sample ``k`` of ``frames``."""
    nodes.plane.wxyz = wxyz(frames.plane_quat[k])
    pivot = frames.points["pivot"] if "pivot" in frames.points else frames.points["origin"]
    nodes.pivot.position = tuple(pivot[k])
    for j, h in enumerate(nodes.bodies):
        h.position = tuple(frames.body_pos[j, k])
        h.wxyz = wxyz(frames.body_quat[j, k])


def pose_ghosts(nodes: Nodes, ghost: tuple[np.ndarray, np.ndarray] | None) -> None:
    """The ghost bodies at positions (B, 3) and quaternions (B, 4), or hidden (None)."""
    for j, h in enumerate(nodes.ghosts):
        h.visible = ghost is not None
        if ghost is not None:
            h.position = tuple(ghost[0][j])
            h.wxyz = wxyz(ghost[1][j])
