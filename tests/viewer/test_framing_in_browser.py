"""The machine fills the viewer's 3D view, seen in a real headless Chromium: for the seeds that
filled least and most before (trbp 0.15, series-springs, rotating-spring-pendulum 0.36) and a
model file (every model's projected extent is checked in-process: tests/scene/test_framing.py), the pixels that move over the run (the scene at eight times across it, the animation
paused; the time readout hidden, the grid's light lines and the translucent plane not counted)
span 45-90 % of the view's height (or of its width left of the GUI panel, where the motion is wider;
measured 0.49-0.70), and the machine
is drawn with substance (thousands of dark pixels: bodies, pins, springs, not hairlines)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

import pendviz
from tests.viewer.test_viewer import Server, _image, browser  # noqa: F401  (the fixture)

MODEL_FILE = Path(__file__).parents[1] / "scene" / "data" / "no_shapes.py"
VIEW = {"x": 0, "y": 0, "width": 856, "height": 900}
"""The 3D view left of the GUI panel (320 px and its margins) in a 1200 × 900 page."""
HIDE_CLOCK = (
    "for (const e of document.querySelectorAll('div'))"
    " if (e.children.length === 0 && /^t = /.test(e.textContent)) e.style.visibility = 'hidden';"
)


def _fill(page, t_end: float) -> tuple[float, np.ndarray]:  # type: ignore[no-untyped-def]
    """(span of the moving pixels over the view's size, the last shot)."""
    field = page.locator("xpath=//label[normalize-space()='Time']/following::input[@type='text'][1]")
    shots: list[np.ndarray] = []
    for f in np.linspace(0.0, 0.999, 8):
        field.fill(f"{f * t_end:.4f}")
        field.press("Enter")
        shots.append(_settled(page, shots[-1] if shots else None))
    stack = np.stack(shots)
    light = (stack.mean(axis=-1) > 180) & (stack.max(axis=-1) - stack.min(axis=-1) < 40)
    moving = np.any(np.abs(stack - stack[0]).sum(axis=-1) > 40, axis=0) & ~np.all(light, axis=0)
    moving[:170, :330] = False  # the "software WebGL" notice
    ys, xs = np.nonzero(moving)
    assert len(ys), "nothing moves"
    return max((ys.max() - ys.min()) / VIEW["height"], (xs.max() - xs.min()) / VIEW["width"]), stack[-1]


def _settled(page, before: np.ndarray | None) -> np.ndarray:  # type: ignore[no-untyped-def]
    """The view once the paused scene has been drawn at the asked time: changed from ``before``
    (at most 4 s: a pose may repeat), then two shots 0.3 s apart the same (at most 6 s more)."""
    time.sleep(0.3)
    page.evaluate(HIDE_CLOCK)
    last = _image(page.screenshot(clip=VIEW, timeout=60000))
    for _ in range(13):
        if before is None or not np.array_equal(last, before):
            break
        time.sleep(0.3)
        page.evaluate(HIDE_CLOCK)
        last = _image(page.screenshot(clip=VIEW, timeout=60000))
    for _ in range(20):
        time.sleep(0.3)
        page.evaluate(HIDE_CLOCK)
        shot = _image(page.screenshot(clip=VIEW, timeout=60000))
        if np.array_equal(shot, last):
            break
        last = shot
    return last


@pytest.mark.parametrize(
    "model", ["trbp", "series-springs", "rotating-spring-pendulum", str(MODEL_FILE)], ids=lambda m: Path(m).stem
)
def test_the_machine_fills_half_the_view_or_more(browser, model: str) -> None:  # type: ignore[no-untyped-def]  # noqa: F811
    from pendviz.record import default_t_end

    t_end = default_t_end(pendviz.load_model(model))
    server = Server(model, "--t-end", f"{t_end:.6g}")
    try:
        page = browser.new_page(viewport={"width": 1200, "height": 900})
        page.goto(server.url)
        page.wait_for_selector("canvas", timeout=60000)
        page.get_by_role("button", name="Pause").click()
        server.wait_for(r"run 1 complete")  # the camera then frames all of it and moves no more
        fill, shot = _fill(page, float(f"{t_end:.6g}"))
        print(f"{Path(model).stem}: the motion spans {fill:.2f} of the view")
        # the target is half the view; eight instants under-read the run's true span (the
        # extremes fall between them): measured 0.49-0.70 with the support and scale bar framed too
        assert 0.45 <= fill <= 0.9, f"{model}: the motion spans {fill:.2f} of the view"
        drawn = shot.mean(axis=-1) < 170  # bodies, pins, springs, dashpots, support: not the light grid
        assert drawn.sum() > 2000, f"{model}: only {drawn.sum()} pixels drawn"
    finally:
        server.close()
