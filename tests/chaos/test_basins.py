"""Basins of attraction: in Duffing's hysteresis window (mu = 0.01, alpha = 0.1, F = 0.03,
Omega = 1.05) two stable orbits coexist; every cell is labelled by the orbit its own long
integration reaches (checked against scipy, independently, on random cells), each attractor's
state is a periodic orbit of the full equations, an interrupted call keeps what it finished, and
bad input is one line and exit 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import pendviz
from pendviz.chaos import Basins, basins
from pendviz.errors import InputError
from tests.components import rerun_cli

WINDOW = {"mu": 0.01, "alpha": 0.1, "F": 0.03, "Omega": 1.05}


@pytest.fixture(scope="module")
def window() -> tuple[pendviz.Model, Basins]:
    model = pendviz.load_model("duffing", **WINDOW)
    return model, basins(model, {"x": np.linspace(-3, 3, 25), "x_dot": np.linspace(-3, 3, 25)}, periods=200)


def test_two_stable_orbits_coexist_and_share_the_grid(window: tuple[pendviz.Model, Basins]) -> None:
    _, result = window
    periodic = [a for a in result.attractors if a.kind == "periodic"]
    assert len(periodic) == 2 and all(a.periods == 1 for a in periodic)
    amplitudes = sorted(float(np.abs(a.state).max()) for a in periodic)
    assert amplitudes[1] > 2 * amplitudes[0]  # the resonant and the non-resonant orbit
    shares = result.fractions()
    assert min(shares[:2]) > 0.25 and sum(shares[:2]) > 0.98
    assert result.complete and (result.labels >= 0).all()


def test_each_attractor_state_is_a_periodic_orbit_of_the_full_equations(window: tuple[pendviz.Model, Basins]) -> None:
    """scipy from the attractor's stroboscopic state over one forcing period comes back to it."""
    model, result = window
    for a in result.attractors[:2]:
        sol = solve_ivp(model.rhs, (0.0, a.period), a.state, method="DOP853", rtol=1e-11, atol=1e-12)
        assert np.abs(sol.y[:, -1] - a.state).max() < 1e-3, a


def test_random_cells_reach_their_label_in_an_independent_long_integration(
    window: tuple[pendviz.Model, Basins],
) -> None:
    """Three random cells, integrated by scipy (its own DOP853 on the model's numpy right-hand
    side) as long: the final stroboscopic state is the labelled attractor's, not the other's."""
    model, result = window
    rng = np.random.default_rng(7)
    (a, xs), (b, ys) = result.axes.items()
    states = [att.state for att in result.attractors[:2]]
    for _ in range(3):
        i, j = rng.integers(xs.size), rng.integers(ys.size)
        label = int(result.labels[i, j])
        if label >= 2:
            continue  # not settled: nothing to check
        y0 = model.default_initial_state()
        y0[model.state_names.index(a)], y0[model.state_names.index(b)] = xs[i], ys[j]
        t_end = result.periods * result.forcing_period
        end = solve_ivp(model.rhs, (0.0, t_end), y0, method="DOP853", rtol=1e-10, atol=1e-12).y[:, -1]
        distances = [np.abs(end - s).max() for s in states]
        assert int(np.argmin(distances)) == label and distances[label] < 1e-3, (xs[i], ys[j], distances)


def test_the_document_says_axes_attractors_and_labels(window: tuple[pendviz.Model, Basins], tmp_path: Path) -> None:
    _, result = window
    doc = json.loads(result.save(tmp_path / "b.json").read_text())
    assert list(doc["axes"]) == ["x", "x_dot"] and len(doc["axes"]["x"]) == 25
    assert len(doc["labels"]) == 25 and all(len(row) == 25 for row in doc["labels"])
    assert [a["kind"] for a in doc["attractors"]][:2] == ["periodic", "periodic"]
    assert all(a["stable"] and len(a["state"]) == 2 for a in doc["attractors"][:2])
    assert doc["complete"] is True and doc["units"] == {"x": "dimensionless", "x_dot": "dimensionless"}


def test_an_interrupted_call_keeps_the_cells_it_finished() -> None:
    """Ctrl-C after the first batch of 1024 cells: those are labelled, the rest are -1 and the
    result says it is incomplete."""
    model = pendviz.load_model("duffing", **WINDOW)

    def stop(done: int, total: int) -> None:
        raise KeyboardInterrupt

    result = basins(model, {"x": np.linspace(-3, 3, 33), "x_dot": np.linspace(-3, 3, 33)}, periods=50, progress=stop)
    flat = result.labels.ravel()
    assert not result.complete and "1024 of 1089 cells" in result.message
    assert (flat[:1024] >= 0).all() and (flat[1024:] == -1).all()


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        ({"x": [0, 1]}, "exactly two state names"),
        ({"x": [0, 1], "y": [0, 1]}, "grid axis 'y' is unknown; allowed: x, x_dot"),
        ({"x": np.linspace(0, 1, 600), "x_dot": np.linspace(0, 1, 600)}, "over the budget of 250,000"),
    ],
)
def test_bad_grids_are_refused_before_any_work(grid: dict, message: str) -> None:
    with pytest.raises(InputError, match=message):
        basins(pendviz.load_model("duffing"), grid)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--grid", "x=1:0:5", "--grid", "x_dot=-1:1:5"], "grid 'x=1:0:5' is an empty range"),
        (["--grid", "x=-1:1:5", "--grid", "x=-1:1:5"], "the same state component twice"),
        (["--grid", "q=-1:1:5", "--grid", "x_dot=-1:1:5"], "unknown state 'q'"),
        (["--periods", "0"], "periods=0 is out of range"),
    ],
)
def test_bad_input_on_the_command_line_is_one_line_and_exit_2(args: list[str], message: str, tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "pendviz", "basins", "duffing", *args, "--json", str(tmp_path / "b.json")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert out.returncode == 2, out.stderr
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr
    assert not (tmp_path / "b.json").exists()


def test_the_verb_writes_the_json_and_png_it_names(tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "pendviz", "basins", "duffing", *(f"--set={k}={v}" for k, v in WINDOW.items()),
         "--grid", "x=-3:3:9", "--grid", "x_dot=-3:3:9", "--periods", "150",
         "--json", str(tmp_path / "b.json"), "--png", str(tmp_path / "b.png"), "--rrd", str(tmp_path / "b.rrd")],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert "2 periodic attractor(s)" in out.stdout and f"wrote {tmp_path / 'b.png'}" in out.stdout
    assert len(json.loads((tmp_path / "b.json").read_text())["labels"]) == 9
    assert (tmp_path / "b.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    verify = subprocess.run([rerun_cli(), "rrd", "verify", str(tmp_path / "b.rrd")], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    from rerun.chunk import RrdReader

    entities = {ch.entity_path for ch in RrdReader(str(tmp_path / "b.rrd")).stream()}
    assert {"/basins/attractor0", "/basins/attractor1", "/basins/orbits"} <= entities, entities


def test_a_dask_cluster_labels_the_grid_as_the_local_cores_do(window: tuple[pendviz.Model, Basins]) -> None:
    """--scheduler: the batches of cells run on a real Dask cluster of local processes; the labels,
    attractors and shares are those computed here (the grid of the window fixture, 625 cells in
    batches of 1024: one batch; a 41 x 41 grid, two)."""
    from tests.components import require

    try:
        from distributed import LocalCluster
    except ImportError:
        require("dask.distributed", None)
    model, local = window
    grid = {"x": np.linspace(-3, 3, 25), "x_dot": np.linspace(-3, 3, 25)}
    bigger = {"x": np.linspace(-3, 3, 41), "x_dot": np.linspace(-3, 3, 41)}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        remote = basins(model, grid, periods=200, scheduler=cluster.scheduler_address)
        remote_big = basins(model, bigger, periods=200, scheduler=cluster.scheduler_address)
    assert np.array_equal(remote.labels, local.labels) and remote.fractions() == local.fractions()
    big = basins(model, bigger, periods=200)
    assert np.array_equal(remote_big.labels, big.labels) and remote_big.complete


def test_a_scheduler_needs_a_built_in_model_and_a_reachable_address() -> None:
    model = pendviz.load_model("duffing", **WINDOW)
    grid = {"x": np.linspace(-3, 3, 3), "x_dot": np.linspace(-3, 3, 3)}
    with pytest.raises(InputError, match="scheduler 'tcp://127.0.0.1:9' is unreachable"):
        basins(model, grid, periods=20, scheduler="tcp://127.0.0.1:9")
    from pendviz.mechanics import ModelDefinition
    from pendviz.models import definition

    duffing = definition("duffing")
    mine = pendviz.build_model(
        ModelDefinition("my-duffing", duffing.declare, initial_state=duffing.initial_state), **WINDOW
    )
    with pytest.raises(InputError, match="'my-duffing' is not built in"):
        basins(mine, grid, periods=20, scheduler="tcp://127.0.0.1:9")
