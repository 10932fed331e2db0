"""Where the 3D views start: on the whole machine over the run. Every point the machine reaches
lies inside the assumed field of view, seen from outside the machine (before, Rerun's camera
started inside trbp's links)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import pendviz
from pendviz.scene import FIELD_OF_VIEW, VIEWS, build_scene, compute_frames, frames_extent, framing, initial_extent


def _world_points(spec, frames) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Every named point at every sample, turned from the plane frame into the world."""
    rot = Rotation.from_quat(frames.plane_quat)
    return np.concatenate([rot.apply(p) for p in frames.points.values()])


def _inside_cone(camera, points: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    axis = np.subtract(camera.look_at, camera.position)
    axis /= np.linalg.norm(axis)
    rays = points - np.asarray(camera.position)
    cos = rays @ axis / np.linalg.norm(rays, axis=1)
    return np.degrees(np.arccos(np.clip(cos, -1, 1))) <= FIELD_OF_VIEW / 2


@pytest.mark.parametrize("view", sorted(VIEWS))
def test_the_camera_holds_every_point_of_the_run(model_id: str, view: str) -> None:
    """Each model's default run (first 40 time units): every point inside the camera's cone, the
    camera farther from the centre than any point."""
    m = pendviz.load_model(model_id)
    t_end = 40.0
    spec = build_scene(m, t_end=t_end)
    run = pendviz.simulate(m, t_end=t_end, dt=0.05)
    frames = compute_frames(m, spec, run.t, run.y)
    camera = framing(frames_extent(spec, frames), view)
    points = _world_points(spec, frames)
    assert _inside_cone(camera, points).all()
    centre = np.asarray(camera.look_at)
    assert np.linalg.norm(np.subtract(camera.position, centre)) > np.linalg.norm(points - centre, axis=1).max()


def test_the_framing_follows_the_motion_not_a_fixed_size() -> None:
    """A small swing is framed closer than a large one; both are centred on what moves."""
    m = pendviz.load_model("duffing")
    spec = build_scene(m, t_end=20.0)
    near = []
    for x0 in (0.1, 2.0):
        run = pendviz.simulate(m, t_end=20.0, dt=0.05, y0=[x0, 0.0])
        camera = framing(frames_extent(spec, compute_frames(m, spec, run.t, run.y)))
        near.append(np.linalg.norm(np.subtract(camera.position, camera.look_at)))
    assert near[0] < near[1]


def test_before_a_run_the_reach_at_rest_is_framed() -> None:
    """The page's first camera (no samples yet) holds the machine's reach about the pivot."""
    m = pendviz.load_model("trbp")
    spec = build_scene(m, t_end=10.0)
    extent = initial_extent(spec)
    assert np.all(extent.hi[[0, 2]] >= spec.length) and np.all(extent.lo[[0, 2]] <= -spec.length)


@pytest.mark.parametrize("fov, aspect", [(45.0, 1.0), (75.0, 1400 / 900), (50.0, 0.5)])
def test_the_machine_fills_the_asked_share_of_the_view(fov: float, aspect: float) -> None:
    """With the view's own field of view and aspect, the extent's box projects onto FILL of the
    view's height, or of its width where the machine is the wider (a portrait view): the issue
    measured trbp at 0.15 of the canvas with the bounding sphere in an assumed 45° cone."""
    from pendviz.scene import FILL, Extent

    extent = Extent(np.array([-1.0, -0.1, -3.0]), np.array([1.0, 0.1, 0.0]))  # 2 wide, 3 tall, thin
    camera = framing(extent, "front", fov=fov, aspect=aspect)
    corners = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-0.1, 0.1) for z in (-3.0, 0.0)])
    depth = corners[:, 1] - camera.position[1]  # the camera looks along +y from y < 0
    t = np.tan(np.radians(fov) / 2)
    up = np.abs(corners[:, 2] - camera.look_at[2]) / (depth * t)  # share of the half height
    side = np.abs(corners[:, 0] - camera.look_at[0]) / (depth * t * aspect)
    assert max(up.max(), side.max()) == pytest.approx(FILL, rel=1e-9)
    assert up.max() <= FILL + 1e-12 and side.max() <= FILL + 1e-12
