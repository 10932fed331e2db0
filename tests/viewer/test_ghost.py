"""The asymptotic ghost in the viewer: translucent bodies at the multiple-scales approximation,
in-process (poses against the API) and in a real headless Chromium (drawn and hidden)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import pendviz
from pendviz.asymptotics import asymptotic
from pendviz.scene import build_scene, compute_frames
from tests.viewer.test_viewer import Server, _open, _shot, browser  # noqa: F401  (fixture)


def _wait_done(viewer, timeout: float = 120.0) -> None:  # type: ignore[no-untyped-def]
    deadline = time.time() + timeout
    while not viewer.timeline.done:
        assert time.time() < deadline, "the viewer's run did not finish"
        time.sleep(0.05)


def test_ghost_sits_at_the_approximate_solution() -> None:
    """With asymptotic=True the ghost bodies are where approximate() puts them, sample by sample;
    the viewer says once when the run is complete."""
    from pendviz.viewer import Viewer

    model = pendviz.load_model("elastic-pendulum")
    lines: list[str] = []
    viewer = Viewer(model, port=0, t_end=8.0, asymptotic=True, log=lines.append)
    try:
        viewer.playing = False
        _wait_done(viewer)
        deadline = time.time() + 10
        while not any("complete" in line for line in lines) and time.time() < deadline:
            time.sleep(0.05)
        assert [line for line in lines if "complete" in line] == ["run 1 complete: reached t_end = 8"], lines
        t = np.concatenate(viewer.timeline.t)
        approx = asymptotic(model).approximate(t, model.default_initial_state())
        spec = build_scene(model, t_end=8.0)
        frames = compute_frames(model, spec, t, approx.y)
        for k in (0, 31, 100, len(t) - 1):
            assert viewer.render(float(t[k])) == t[k]
            for j, handle in enumerate(viewer._nodes.ghosts):
                assert handle.visible
                np.testing.assert_allclose(handle.position, frames.body_pos[j, k], atol=1e-9)
        viewer.show_ghost.value = False
        viewer._apply_toggles()
        viewer.render(float(t[5]))
        assert not any(h.visible for h in viewer._nodes.ghosts)
    finally:
        viewer.stop()


def test_replay_ghost_is_the_recorded_overlay(tmp_path: Path) -> None:
    from pendviz.record import record
    from pendviz.viewer import Viewer

    model = pendviz.load_model("elastic-pendulum")
    record(model, t_end=4.0, out=tmp_path / "ep", overlay=True)
    run = pendviz.replay.load(tmp_path / "ep.rrd")
    viewer = Viewer(model, port=0, replay=run, asymptotic=True, log=lambda _: None)
    try:
        viewer.playing = False
        spec = build_scene(model, t_end=4.0)
        q = run.extra["overlay"]["q"]
        frames = compute_frames(model, spec, run.t, np.hstack([q, np.zeros_like(q)]))
        for k in (0, 50, len(run) - 1):
            viewer.render(float(run.t[k]))
            for j, handle in enumerate(viewer._nodes.ghosts):
                np.testing.assert_allclose(handle.position, frames.body_pos[j, k], atol=1e-12)
    finally:
        viewer.stop()


def test_refused_model_keeps_animating_and_says_why() -> None:
    """At ω = 6 rad/s the rotating spring pendulum's relative equilibrium has a zero frequency, which
    the engine refuses: the viewer animates on, without a ghost, and reports the one-line reason."""
    from pendviz.viewer import Viewer

    lines: list[str] = []
    viewer = Viewer(
        pendviz.load_model("rotating-spring-pendulum", omega=6.0), port=0, t_end=1.0, asymptotic=True, log=lines.append
    )
    try:
        _wait_done(viewer)
        deadline = time.time() + 10
        while not any("not stable" in x for x in lines) and time.time() < deadline:
            time.sleep(0.05)
        assert any("refused: " in x and "not stable" in x for x in lines), lines
        assert viewer.render(0.5) is not None
        assert not any(h.visible for h in viewer._nodes.ghosts)
    finally:
        viewer.stop()


def test_ghost_is_drawn_in_chromium_and_hides_with_its_checkbox(browser) -> None:  # type: ignore[no-untyped-def]  # noqa: F811
    """Paused late in the run (at t = 0 the ghost sits exactly on the bodies and is hidden by them),
    unticking "Asymptotic ghost" changes the picture (the translucent copy goes) and ticking it again
    redraws it at once, still paused."""
    server = Server("elastic-pendulum", "--asymptotic", "--ic", "theta=0.3", "--t-end", "8")
    try:
        page = _open(browser, server.url)
        page.get_by_role("button", name="Pause").click()
        page.get_by_role("button", name="Play").wait_for(timeout=30000)
        server.wait_for(r"run 1 complete")  # framed on the whole run: the camera moves no more
        before = _shot(page)
        field = page.locator("xpath=//label[normalize-space()='Time']/following::input[@type='text'][1]")
        field.fill("7.5")
        field.press("Enter")
        box = page.get_by_text("Asymptotic ghost")
        with_ghost = _settled(page, before)
        box.click()
        without = _settled(page, with_ghost)
        assert _changed(with_ghost, without) > 0, "the ghost is not drawn"
        box.click()
        again = _settled(page, without)  # paused: only the toggle itself can redraw it
        assert _changed(again, without) > 0, "ticking the ghost back does not redraw it"
    finally:
        server.close()


def _changed(a: np.ndarray, b: np.ndarray) -> int:
    """How many pixels differ clearly between two shots."""
    return int((np.abs(a - b).sum(axis=-1) > 40).sum())


def _settled(page, before: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    """The scene once it differs from ``before`` (at most 20 s) and two shots 0.5 s apart agree."""
    deadline = time.monotonic() + 20
    last = _shot(page)
    while np.array_equal(last, before) and time.monotonic() < deadline:
        time.sleep(0.5)
        last = _shot(page)
    for _ in range(20):
        time.sleep(0.5)
        shot = _shot(page)
        if np.array_equal(shot, last):
            break
        last = shot
    return last


def test_live_plot_carries_the_overlay_series() -> None:
    """With the ghost on, the coordinates plot has a dashed asymptotic series per coordinate whose
    values are the overlay's."""
    from pendviz.viewer import Viewer

    model = pendviz.load_model("elastic-pendulum")
    viewer = Viewer(model, port=0, t_end=6.0, asymptotic=True, log=lambda _: None)
    try:
        viewer.playing = False
        _wait_done(viewer)
        labels = [s["label"] for s in viewer.plot.series]
        assert labels == ["t", "u", "theta", "u (asymptotic)", "theta (asymptotic)"]
        viewer._update_plot(5.0)
        data = viewer.plot.data
        t = np.asarray(data[0])
        approx = asymptotic(model).approximate(np.concatenate(viewer.timeline.t), model.default_initial_state())
        expected = np.interp(t, approx.t, approx.q[:, 1])
        np.testing.assert_allclose(np.asarray(data[4]), expected, atol=1e-9)
    finally:
        viewer.stop()
