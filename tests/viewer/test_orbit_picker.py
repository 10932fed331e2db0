"""``pendviz serve --periodic FILE.json`` in a real headless Chromium: the page offers the curve's
orbits; picking one and pressing "Animate this orbit" re-runs the model at that orbit's parameter
value from its state, with the exact orbit as the ghost. A file that is no periodic curve is one
line and exit 2."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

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
    finally:
        server.close()


def test_a_file_that_is_no_periodic_curve_is_one_line_and_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"model": "duffing"}')
    done = subprocess.run(
        [sys.executable, "-m", "pendviz", "serve", "--periodic", str(bad), "--port", "0"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "--periodic" in done.stderr
