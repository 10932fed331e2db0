"""The Foxglove layout written beside each ``.mcap`` (``STEM.layout.json``; Foxglove: Layouts ›
Import from file): the 3D panel on the machine over the whole run, one plot per coordinate, the
energy and the excitations, built with the Foxglove SDK's layout types."""

from __future__ import annotations

import math

from ..scene import FIELD_OF_VIEW, Camera
from ._protocol import RunInfo


def foxglove_layout(info: RunInfo, camera: Camera) -> str:
    """The layout's JSON for a run described by ``info``, its 3D camera at ``camera`` (the MCAP's
    ``world`` frame is Rerun's: Z up, the plane of motion Y = 0)."""
    import foxglove.layouts as fl

    offset = [p - q for p, q in zip(camera.position, camera.look_at)]
    distance = math.sqrt(sum(v * v for v in offset))
    # Foxglove's orbit camera sits at distance·(sinφ·sin(−θ), −sinφ·cosθ, cosφ) from its target
    phi = math.degrees(math.acos(max(-1.0, min(1.0, offset[2] / distance)))) if distance else 90.0
    theta = math.degrees(math.atan2(-offset[0], -offset[1]))
    camera_state = fl.ThreeDeeCameraState(
        distance=distance, phi=phi, theta_offset=theta, target_offset=camera.look_at, perspective=True,
        fovy=FIELD_OF_VIEW, near=distance * 1e-3, far=distance * 100,
    )  # fmt: skip
    scene = fl.ThreeDeePanel(
        title="3D", config=fl.ThreeDeeConfig(camera_state=camera_state, follow_tf="world", follow_mode="follow-none")
    )

    def plot(title: str, series: list[tuple[str, str]]) -> fl.SplitItem:
        paths = [fl.PlotSeries(value=value, label=label, enabled=True) for value, label in series]
        return fl.SplitItem(proportion=1, content=fl.PlotPanel(title=title, config=fl.PlotConfig(paths=paths)))

    plots = [plot(c, [(f"/state.q[{i}]", c)]) for i, c in enumerate(info.coordinates)]
    plots.append(plot("energy", [("/state.energy", "energy")]))
    if info.excitations:
        plots.append(plot("excitations", [(f"/state.excitation[{j}]", e) for j, e in enumerate(info.excitations)]))
    layout = fl.Layout(
        content=fl.SplitContainer(
            direction="row",
            items=[
                fl.SplitItem(proportion=3, content=scene),
                fl.SplitItem(proportion=2, content=fl.SplitContainer(direction="column", items=plots)),
            ],
        )
    )
    return layout.to_json()
