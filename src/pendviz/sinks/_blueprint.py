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


PHASE_RECENT_SECONDS = 3.0
"""The phase planes' bright stretch: the last this many model time units (over the faint whole)."""


def blueprint(spec: SceneSpec, info: RunInfo, camera: Camera | None = None):  # type: ignore[no-untyped-def]
    """The recording's layout: the 3D view (its eye at ``camera``, else framing the machine's
    reach at rest), the time series, the phase planes."""
    import rerun.blueprint as rrb

    camera = camera or framing(initial_extent(spec))

    series = [rrb.TimeSeriesView(origin=f"/plots/{c}", name=series_names(info, c)[0]) for c in info.coordinates]
    extra = [rrb.TimeSeriesView(origin="/plots/energy", name="energy")]
    if info.extra.get("asymptotic"):
        extra.append(rrb.TimeSeriesView(origin="/plots/amplitudes", name="modal amplitudes (asymptotic)"))
    if info.excitations:
        extra.append(rrb.TimeSeriesView(origin="/plots/excitations", name="excitations"))
    phases = [
        rrb.Spatial2DView(
            origin=f"/phase/{c}",
            name=f"{series_names(info, c)[0]} phase plane",
            time_ranges=rrb.VisibleTimeRange(
                "time", start=rrb.TimeRangeBoundary.infinite(), end=rrb.TimeRangeBoundary.cursor_relative()
            ),
            overrides={f"/phase/{c}": _last_seconds(PHASE_RECENT_SECONDS)},  # bright; /history: all, faint
        )
        for c in info.coordinates
    ]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(
                origin="/world",
                name="3D",
                eye_controls=rrb.EyeControls3D(position=camera.position, look_target=camera.look_at, eye_up=camera.up),
                overrides={f"/world/plane/trails/{spec.trail_body}": _last_seconds(TRAIL_SECONDS)},
            ),
            rrb.Vertical(*series, *extra),
            rrb.Vertical(*phases),
            column_shares=[3, 2, 2],
        ),
        rrb.TimePanel(state="collapsed"),
        rrb.BlueprintPanel(state="collapsed"),  # the views get the window's whole width
        rrb.SelectionPanel(state="collapsed"),
    )


def _last_seconds(seconds: float):  # type: ignore[no-untyped-def]
    """An entity's visible time range in a view: the last ``seconds`` of model time up to the cursor."""
    import rerun.blueprint as rrb

    return rrb.VisibleTimeRanges(
        rrb.VisibleTimeRange(
            "time",
            start=rrb.TimeRangeBoundary.cursor_relative(seconds=-seconds),
            end=rrb.TimeRangeBoundary.cursor_relative(),
        )
    )


def series_names(info: RunInfo, coordinate: str) -> tuple[str, str]:
    """The legend of a coordinate's series and of its rate's, with their units (e.g. "phi (rad)",
    "phi_dot (rad/s)"; bare names for a dimensionless one)."""
    unit = info.extra.get("units", {}).get(coordinate, "")
    time_unit = "" if info.time_unit in ("", "dimensionless") else info.time_unit
    if unit in ("", "dimensionless"):
        return coordinate, f"{coordinate}_dot" + (f" (1/{time_unit})" if time_unit else "")
    return f"{coordinate} ({unit})", f"{coordinate}_dot ({unit}/{time_unit})" if time_unit else f"{coordinate}_dot"
