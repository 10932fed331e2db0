"""The bodies as Rerun draws them, static in each body's frame: boxes, spheres and capsules from the
scene's shapes (shared by the recording of a run and the atlas of a periodic curve)."""

from __future__ import annotations

from typing import Any

from ..scene import SceneSpec, ghost_color, ghost_path


def log_bodies(rec: Any, spec: SceneSpec, *, ghost: bool = False) -> None:
    """Each body's shapes in its frame, static: boxes under ``shape``, spheres under
    ``centre``, capsules under ``rod``; with ``ghost``, the translucent ghost of the overlay."""
    import rerun as rr

    for body in spec.bodies:
        boxes = [s for s in body.shapes if s.kind == "box"]
        spheres = [s for s in body.shapes if s.kind == "sphere"]
        capsules = [s for s in body.shapes if s.kind == "capsule"]
        path = ghost_path(body.path) if ghost else body.path
        color = ghost_color if ghost else (lambda c: c)
        if boxes:
            rec.log(
                f"{path}/shape",
                rr.Boxes3D(
                    centers=[b.center for b in boxes],
                    half_sizes=[b.half_sizes for b in boxes],
                    colors=[color(b.color) for b in boxes],
                    fill_mode="solid",
                ),
                static=True,
            )
        if capsules:  # Rerun's capsule runs from its translation along +z
            rec.log(
                f"{path}/rod",
                rr.Capsules3D(
                    lengths=[2 * c.half_sizes[2] for c in capsules],
                    radii=[c.radius for c in capsules],
                    translations=[c.ends[0] for c in capsules],
                    colors=[color(c.color) for c in capsules],
                ),
                static=True,
            )
        if spheres:
            rec.log(
                f"{path}/centre",
                rr.Ellipsoids3D(
                    centers=[s.center for s in spheres],
                    half_sizes=[[s.radius] * 3 for s in spheres],
                    colors=[color(s.color) for s in spheres],
                    fill_mode="solid",
                ),
                static=True,
            )
