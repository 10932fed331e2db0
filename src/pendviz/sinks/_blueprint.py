"""A Rerun recording's identity (application and recording ids fixed by the run's inputs) and
its default blueprint: the 3D view framed on the machine, the time series and the phase planes."""

from __future__ import annotations

import json
import uuid

from ..scene import Camera, SceneSpec, framing, initial_extent
from ._protocol import TRAIL_SECONDS, RunInfo

APP_ID = "pendviz"


def recording_id(info: RunInfo) -> uuid.UUID:
    """A recording id fixed by the run's inputs (same inputs → same id)."""
    key = json.dumps([info.model_id, info.parameters, info.initial_state, info.solver], sort_keys=True)
    return uuid.uuid5(uuid.NAMESPACE_URL, "pendviz:" + key)


def blueprint(spec: SceneSpec, info: RunInfo, camera: Camera | None = None):  # type: ignore[no-untyped-def]
    """The recording's layout: the 3D view (its eye at ``camera``, else framing the machine's
    reach at rest), the time series, the phase planes."""
    import rerun.blueprint as rrb

    camera = camera or framing(initial_extent(spec))

    series = [rrb.TimeSeriesView(origin=f"/plots/{c}", name=c) for c in info.coordinates]
    extra = [rrb.TimeSeriesView(origin="/plots/energy", name="energy")]
    if info.extra.get("asymptotic"):
        extra.append(rrb.TimeSeriesView(origin="/plots/amplitudes", name="modal amplitudes (asymptotic)"))
    if info.excitations:
        extra.append(rrb.TimeSeriesView(origin="/plots/excitations", name="excitations"))
    phases = [
        rrb.Spatial2DView(
            origin=f"/phase/{c}",
            name=f"{c} phase plane",
            time_ranges=rrb.VisibleTimeRange(
                "time", start=rrb.TimeRangeBoundary.infinite(), end=rrb.TimeRangeBoundary.cursor_relative()
            ),
        )
        for c in info.coordinates
    ]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(
                origin="/world",
                name="3D",
                eye_controls=rrb.EyeControls3D(position=camera.position, look_target=camera.look_at, eye_up=camera.up),
                overrides={
                    f"/world/plane/trails/{spec.trail_body}": rrb.VisibleTimeRanges(
                        rrb.VisibleTimeRange(
                            "time",
                            start=rrb.TimeRangeBoundary.cursor_relative(seconds=-TRAIL_SECONDS),
                            end=rrb.TimeRangeBoundary.cursor_relative(),
                        )
                    )
                },
            ),
            rrb.Vertical(*series, *extra),
            rrb.Vertical(*phases),
            column_shares=[3, 2, 2],
        ),
        rrb.TimePanel(state="collapsed"),
    )
