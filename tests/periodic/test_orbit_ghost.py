"""An exact periodic orbit as the ghost beside the simulated motion: recorded into both files (read
back equal) and shown by the viewer, at the orbit's states (checked against scipy's integration of
the orbit), for an unstable orbit too; bad --orbit arguments are one line and exit code 2."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import pendviz
from pendviz.periodic import OrbitOverlay, periodic
from pendviz.record import record
from pendviz.scene import build_scene, compute_frames

DUFFING = {"mu": 0.01, "alpha": 0.1, "F": 0.03}


@pytest.fixture(scope="module")
def unstable_orbit(tmp_path_factory: pytest.TempPathFactory):
    """The middle (unstable) orbit of Duffing's hysteresis at Ω ≈ 1.055, and the JSON it came from."""
    model = pendviz.load_model("duffing", **DUFFING)
    curve = periodic(model, "Omega", np.linspace(1.0, 1.1, 60), resonances=["Omega ≈ ω[x]"])
    doc = {**curve.to_dict(), "parameters": model.parameters}
    path = tmp_path_factory.mktemp("orbit") / "p.json"
    path.write_text(json.dumps(doc))
    (branch,) = curve.branches
    k = int(np.flatnonzero(~branch.stable)[len(np.flatnonzero(~branch.stable)) // 2])
    return model.with_parameters(Omega=branch.points[k].value), branch.points[k], path, k


def _orbit_at(model: pendviz.Model, state: np.ndarray, period: float, t: np.ndarray) -> np.ndarray:
    tau = np.mod(t, period)
    order = np.argsort(tau)
    sol = solve_ivp(model.rhs, (0.0, period), state, t_eval=tau[order], method="DOP853", rtol=1e-11, atol=1e-12)
    out = np.empty((t.size, state.size))
    out[order] = sol.y.T
    return out


def test_record_draws_the_orbit_as_the_ghost(unstable_orbit, tmp_path: Path) -> None:
    """record(..., overlay=OrbitOverlay(...)) writes the orbit's states as the overlay of both
    files (equal when read back), within 1e-5 of scipy's integration of the orbit at t mod T."""
    model, point, _, _ = unstable_orbit
    assert not point.stable
    source = OrbitOverlay(model, point.state, point.period, "unstable orbit")
    result = record(model, t_end=30.0, out=tmp_path / "g", overlay=source)
    assert result.status == pendviz.solve.SUCCESS
    mcap, rrd = pendviz.replay.load(tmp_path / "g.mcap"), pendviz.replay.load(tmp_path / "g.rrd")
    np.testing.assert_array_equal(mcap.extra["overlay"]["q"], rrd.extra["overlay"]["q"])
    assert mcap.extra["overlay"]["info"]["kind"] == "periodic orbit"
    expected = _orbit_at(model, point.state, point.period, mcap.t)
    assert np.max(np.abs(mcap.extra["overlay"]["q"][:, 0] - expected[:, 0])) < 1e-5


def test_viewer_shows_the_orbit_as_the_ghost(unstable_orbit) -> None:
    """The viewer's ghost bodies sit at the orbit's positions while the run has its parameters."""
    from pendviz.viewer import Viewer

    model, point, _, _ = unstable_orbit
    source = OrbitOverlay(model, point.state, point.period)
    viewer = Viewer(model, port=0, t_end=12.0, orbit=source, log=lambda _: None)
    try:
        viewer.playing = False
        deadline = time.time() + 120
        while not viewer.timeline.done:
            assert time.time() < deadline
            time.sleep(0.05)
        t = np.concatenate(viewer.timeline.t)
        spec = build_scene(model, t_end=12.0)
        frames = compute_frames(model, spec, t, _orbit_at(model, point.state, point.period, t))
        for k in (0, 50, len(t) - 1):
            viewer.render(float(t[k]))
            ghost = viewer._nodes.ghosts[0]
            assert ghost.visible
            assert np.max(np.abs(np.array(ghost.position) - frames.body_pos[0, k])) < 1e-4
    finally:
        viewer.stop()


@pytest.mark.parametrize(
    "suffix, extra, message",
    [
        (":0:100000", [], "is not in the document"),
        (":x:1", [], "is not FILE.json:BRANCH:INDEX"),
        (":0:1", ["--set", "F=1"], "without --set"),
    ],
)
def test_bad_orbit_arguments(unstable_orbit, tmp_path: Path, suffix: str, extra: list[str], message: str) -> None:
    _, _, path, _ = unstable_orbit
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "pendviz",
            "record",
            "duffing",
            "--orbit",
            f"{path}{suffix}",
            *extra,
            "--out",
            str(tmp_path / "x"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 2 and message in done.stderr and len(done.stderr.strip().splitlines()) == 1
    assert not list(tmp_path.iterdir())
