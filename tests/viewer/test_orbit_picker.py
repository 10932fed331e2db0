"""``pendviz serve --periodic FILE.json`` in a real headless Chromium: the page offers the curve's
orbits; picking one and pressing "Animate this orbit" re-runs the model at that orbit's parameter
value from its state, with the exact orbit as the ghost. The "Compute periodic orbits" panel
computes a new curve from the page, which the picker then offers. A file that is no periodic curve
is one line and exit 2; a bad range typed in the panel is refused naming the field."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz.periodic import periodic
from tests.viewer.test_viewer import Server, browser  # noqa: F401  (the fixture)


def test_picking_an_orbit_animates_it(browser, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]  # noqa: F811
    model = pendviz.load_model("duffing", alpha=0.1, mu=0.01, F=0.03)
    path = periodic(model, "Omega", np.linspace(0.9, 1.15, 40)).save(tmp_path / "p.json")
    doc = json.loads(path.read_text())
    k = 12
    value = doc["branches"][0]["values"][k]
    server = Server("--periodic", str(path))
    try:
        server.wait_for(r"run 1: duffing .*mu=0.01")  # the document's parameters, without --set
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.goto(server.url)
        page.wait_for_selector("canvas", timeout=60000)
        time.sleep(4)
        field = page.locator("xpath=//label[normalize-space()='Orbit']/following::input[@type='text'][1]")
        field.fill(str(k))
        field.press("Enter")
        page.get_by_text(f"Omega = {value:.6g}").first.wait_for(timeout=30000)  # the orbit's card
        page.get_by_role("button", name="Animate this orbit").click()
        line = server.wait_for(r"animating periodic orbit")
        assert f"Omega = {value:.6g}" in line
        assert f"Omega={value:g}" in server.wait_for(r"run 2: duffing")
        page.get_by_text("Compute periodic orbits").first.click()  # the folder opens
        for label, text in (("From", "0.95"), ("To", "1.1")):
            box = page.locator(f"xpath=//label[normalize-space()='{label}']/following::input[1]")
            box.fill(text)
            box.press("Enter")
        page.get_by_role("button", name="Compute").click()
        line = server.wait_for(r"computed periodic orbits of duffing for Omega in \[0.95, 1.1\]", timeout=120)
        assert re.search(r"\d+ orbits on \d+ branch", line), line
        page.get_by_text(re.compile(r"\d+ orbits on \d+ branch")).first.wait_for(timeout=30000)  # the panel says it
        page.get_by_text("Omega = 0.95").first.wait_for(timeout=30000)  # the new curve's first orbit, in the picker
    finally:
        server.close()


def test_the_curve_panel_refuses_a_bad_range_and_replaces_the_picker() -> None:
    """In a running viewer (no browser): From >= To, an unknown parameter and a typo are refused
    naming the field; a computed curve of the model on screen replaces the picker's, its orbits on
    the asked range."""

    from pendviz.errors import InputError
    from pendviz.viewer import Viewer

    logs: list[str] = []
    v = Viewer(pendviz.load_model("duffing", alpha=0.1, mu=0.01, F=0.03), port=0, t_end=2.0, log=logs.append)
    try:
        panel = v.curve_panel
        assert panel.vary.value == "Omega" and float(panel.start.value) == pytest.approx(0.85)
        for field, text, match in (("stop", "0.5", "From < To"), ("start", "one", "From='one'")):
            old = getattr(panel, field).value
            getattr(panel, field).value = text
            with pytest.raises(InputError, match=match):
                panel.request()
            panel._clicked(None)
            assert any(match in line for line in logs)
            getattr(panel, field).value = old
        panel.start.value, panel.stop.value, panel.count.value = "0.95", "1.1", 30
        model, vary, values = panel.request()
        assert vary == "Omega" and values[0] == 0.95 and values[-1] == 1.1 and values.size == 30
        assert panel._busy.acquire(blocking=False)  # as a click does, before its thread runs _compute
        panel._compute(None, model, vary, values)
        assert v.picker is not None and v.picker.vary == "Omega"
        branch = v.picker.doc["branches"][0]
        assert min(branch["values"]) >= 0.95 - 1e-9 and max(branch["values"]) <= 1.1 + 1e-9
        assert any("computed periodic orbits of duffing" in line for line in logs)
    finally:
        v.stop()


def test_a_file_that_is_no_periodic_curve_is_one_line_and_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"model": "duffing"}')
    done = subprocess.run(
        [sys.executable, "-m", "pendviz", "serve", "--periodic", str(bad), "--port", "0"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "--periodic" in done.stderr
