"""The Foxglove layout beside each MCAP: a layout Foxglove imports (the SDK's own types, version
1), whose plots name fields the MCAP's /state messages have and whose 3D camera, placed the way
Foxglove places its orbit camera, holds every point of the run."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz.record import record
from pendviz.replay import load
from pendviz.scene import build_scene, compute_frames


def _panels(node: dict) -> list[dict]:  # type: ignore[type-arg]
    if node.get("type") == "panel":
        return [node]
    return [p for item in node.get("items", []) for p in _panels(item["content"])]


def _foxglove_camera_position(state: dict) -> np.ndarray:  # type: ignore[type-arg]
    """Foxglove's ThreeDee renderer: three.js Spherical(distance, phi, -thetaOffset) turned +90°
    about X, plus the target offset."""
    r, phi, theta = state["distance"], math.radians(state["phi"]), -math.radians(state["thetaOffset"])
    x, y, z = r * math.sin(phi) * math.sin(theta), r * math.cos(phi), r * math.sin(phi) * math.cos(theta)
    return np.array([x, -z, y]) + np.asarray(state["targetOffset"])


@pytest.mark.parametrize("model_id", ["trbp", "rotating-spring-pendulum"])
def test_the_layout_plots_the_state_and_frames_the_run(tmp_path: Path, model_id: str) -> None:
    m = pendviz.load_model(model_id)
    result = record(m, t_end=20.0, out=tmp_path / "run")
    assert result.layout == tmp_path / "run.layout.json"
    layout = json.loads(result.layout.read_text())
    assert layout["version"] == 1
    panels = _panels(layout["content"])
    assert [p["panelType"] for p in panels].count("ThreeDee") == 1
    plots = [p for p in panels if p["panelType"] == "Plot"]
    values = [s["value"] for p in plots for s in p["config"]["paths"]]
    n, e = m.n, len(m.excitations)
    assert values == [f"/state.q[{i}]" for i in range(n)] + ["/state.energy"] + [
        f"/state.excitation[{j}]" for j in range(e)
    ]
    run = load(tmp_path / "run.mcap")
    assert run.q.shape[1] == n, "the plots' indices are the recorded coordinates'"
    state = next(p for p in panels if p["panelType"] == "ThreeDee")["config"]["cameraState"]
    position, target = _foxglove_camera_position(state), np.asarray(state["targetOffset"])
    spec = build_scene(m, t_end=20.0)
    frames = compute_frames(m, spec, run.t, run.y)
    from scipy.spatial.transform import Rotation

    rot = Rotation.from_quat(frames.plane_quat)
    points = np.concatenate([rot.apply(p) for p in frames.points.values()])
    rays = points - position
    axis = (target - position) / np.linalg.norm(target - position)
    angles = np.degrees(np.arccos(np.clip(rays @ axis / np.linalg.norm(rays, axis=1), -1, 1)))
    assert angles.max() <= state["fovy"] / 2
