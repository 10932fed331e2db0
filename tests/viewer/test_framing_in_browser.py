"""The machine fills the viewer's 3D view, seen in a real headless Chromium: for a model file and
the seeds that filled least and most before (trbp 0.15, series-springs, rotating-spring-pendulum
0.36), one page (the model file served, each seed then picked in the page's Model list; every
model's projected extent is checked in-process: tests/scene/test_framing.py), the pixels that move
over the run (the scene at eight times across it, the animation paused; the time readout hidden,
the grid's light lines and the translucent plane not counted) span 45-90 % of the view's height
(or of its width left of the GUI panel, where the motion is wider; measured 0.48-0.73), and the
machine is drawn with substance (thousands of dark pixels: bodies, pins, springs, not hairlines)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import pendviz
from pendviz.record import default_t_end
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
        field.fill(f"{f * t_end:.4f}", force=True)  # not waiting for two equal animation frames: software
        page.keyboard.press("Enter")  # WebGL draws a few a second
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


MODELS = (str(MODEL_FILE), "trbp", "series-springs", "rotating-spring-pendulum")
"""The model file first (the server's own model), then the seeds, picked in the page's Model list."""


def _pick(page, model: str) -> None:  # type: ignore[no-untyped-def]
    """Choose ``model`` in the GUI's Model list (a Mantine select), as a user does."""
    page.locator("xpath=//label[normalize-space()='Model']/following::input[1]").click()
    option = page.get_by_role("option", name=model, exact=True)
    option.wait_for(timeout=30000)
    option.click()


def test_the_machine_fills_half_the_view_or_more(browser) -> None:  # type: ignore[no-untyped-def]  # noqa: F811
    """Each model's run, paused (one page: the model file served, then each seed picked in its
    Model list, as a user switches machines), spans 45-90 % of the view and is drawn with substance."""
    # one length for every run, the model file's default (the seeds' are 19.9-22.4, trbp's 152)
    t_end = float(f"{default_t_end(pendviz.load_model(MODELS[0])):.6g}")
    server = Server(MODELS[0], "--t-end", f"{t_end:.6g}")
    try:
        page = browser.new_page(viewport={"width": 1200, "height": 900})
        page.goto(server.url)
        page.wait_for_selector("canvas", timeout=60000)
        page.get_by_role("button", name="Pause").click()
        for run, model in enumerate(MODELS, start=1):
            if run > 1:
                _pick(page, model)
            # the camera frames all of a complete run and moves no more
            server.wait_for(rf"run {run} complete: reached t_end = ")
            page.get_by_role("button", name="Play").wait_for(timeout=30000)  # a new run stays paused
            fill, shot = _fill(page, t_end)
            name = Path(model).stem
            print(f"{name}: the motion spans {fill:.2f} of the view")
            # the target is half the view; eight instants under-read the run's true span (the
            # extremes fall between them): measured 0.48-0.73 with the support and scale bar framed too
            assert 0.45 <= fill <= 0.9, f"{name}: the motion spans {fill:.2f} of the view"
            drawn = shot.mean(axis=-1) < 170  # bodies, pins, springs, dashpots, support: not the light grid
            assert drawn.sum() > 2000, f"{name}: only {drawn.sum()} pixels drawn"
    finally:
        server.close()
