"""Exact backbones (nonlinear normal modes): checked against closed forms (the conservative
Duffing's elliptic-integral frequency, the linear spring's bouncing), an independent Floquet
analysis of the elastic pendulum's bouncing with scipy, and independent integrations of the orbits
found."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.special import ellipk

import pendviz
from pendviz.errors import InputError
from pendviz.periodic import Backbones, backbones
from tests.components import rerun_cli

K_DETUNED = 3 * 9.81 * 1.1
"""The elastic pendulum's spring stiffness 10 % above the 2:1 tuning (ω_u / ω_θ = 2.074)."""


def _duffing_frequency(alpha: float, A: float) -> float:
    """x'' + x + αx³ = 0 from x(0) = A, x'(0) = 0: ω = π √(1 + αA²) / (2 K(m)), m = αA² / (2(1 + αA²))."""
    return float(np.pi * np.sqrt(1 + alpha * A**2) / (2 * ellipk(alpha * A**2 / (2 * (1 + alpha * A**2)))))


@pytest.fixture(scope="module")
def elastic() -> tuple[pendviz.Model, Backbones]:
    model = pendviz.load_model("elastic-pendulum", k=K_DETUNED)
    return model, backbones(model, "u", (0.0, 0.3), 60, asymptotic=False)


@pytest.mark.parametrize("alpha", [0.1, 1.0, -0.3])
def test_duffing_backbone_is_the_elliptic_integral_frequency(alpha: float) -> None:
    """Hardening and softening: every exact orbit's frequency is the closed form's at its amplitude
    to 1e-9, and its energy the potential at the turning point, A²/2 + αA⁴/4 (damping and forcing
    of the model are switched off, whatever they are set to)."""
    model = pendviz.load_model("duffing", alpha=alpha, mu=0.3, F=2.0)
    top = 1.0 if alpha > 0 else 1.2
    result = backbones(model, "x", (0.0, top), 30, asymptotic=False)
    (exact,) = result.curves
    assert exact.source == "exact" and exact.amplitude.size >= 25 and exact.amplitude.max() >= top
    expected = np.array([_duffing_frequency(alpha, a) for a in exact.amplitude])
    assert np.max(np.abs(exact.frequency / expected - 1)) < 1e-9
    assert np.allclose(exact.energy, exact.amplitude**2 / 2 + alpha * exact.amplitude**4 / 4, rtol=1e-9, atol=1e-15)
    assert exact.stable is not None and exact.stable.all()  # the multipliers of a 1-DOF orbit: both at 1


def test_multiple_scales_backbone_meets_the_exact_one_to_its_order() -> None:
    """The third-order multiple-scales backbone ω = 1 + 3αa²/8 differs from the exact one by
    O(a⁴): halving the amplitude divides the difference by about 16."""
    result = backbones(pendviz.load_model("duffing", alpha=0.1), "x", (0.0, 1.0), 40)
    exact = next(c for c in result.curves if c.source == "exact")
    ms = next(c for c in result.curves if c.source == "asymptotic")
    gap = lambda a: abs(float(np.interp(a, ms.amplitude, ms.frequency)) - _duffing_frequency(0.1, a))  # noqa: E731
    assert np.allclose(ms.frequency, 1 + 3 * 0.1 * ms.amplitude**2 / 8, rtol=1e-12)
    assert 10 < gap(0.8) / gap(0.4) < 22
    assert np.max(np.abs(np.interp(exact.amplitude, ms.amplitude, ms.frequency) - exact.frequency)) < 2e-3


def _bouncing_doubling_amplitude(model: pendviz.Model) -> float:
    """Where the swing about the bouncing orbit u = mg/k + U cos ω_u t first has a multiplier −1,
    from the swing's variational equation written out here, (L + u)θ'' + 2u'θ' + gθ = 0, integrated
    over one bouncing period with scipy (independent of pendviz's derivation and shooting)."""
    p = model.parameters
    w = np.sqrt(p["k"] / p["m"])
    u_eq = p["m"] * p["g"] / p["k"]

    def trace(U: float) -> float:
        def rhs(t: float, z: np.ndarray) -> np.ndarray:
            u, ud = u_eq + U * np.cos(w * t), -U * w * np.sin(w * t)
            out = np.empty(4)
            out[0:2] = z[2:4]
            out[2:4] = -(2 * ud * z[2:4] + p["g"] * z[0:2]) / (p["L"] + u)
            return out

        run = solve_ivp(rhs, (0, 2 * np.pi / w), [1.0, 0.0, 0.0, 1.0], rtol=1e-12, atol=1e-14, method="DOP853")
        return float(run.y[0, -1] + run.y[3, -1])  # the trace of the 2 × 2 monodromy

    return brentq(lambda U: trace(U) + 2.0, 1e-3, 0.2, xtol=1e-12)


def test_elastic_pendulum_bouncing_mode_and_its_2_to_1_branch(elastic: tuple[pendviz.Model, Backbones]) -> None:
    """The bouncing (θ ≡ 0) of a linear spring keeps its frequency √(k/m) at every amplitude; it
    period-doubles where the swing's independent Floquet analysis says (the 2:1 internal
    resonance), and the branch that leaves there has twice the period, swings (θ grows from 0) and
    each of its orbits closes on itself in an independent scipy integration, conserving energy."""
    model, result = elastic
    bouncing, branch = result.curves
    p = model.parameters
    assert bouncing.origin == "linear mode" and np.allclose(bouncing.frequency, np.sqrt(p["k"] / p["m"]), rtol=1e-9)
    assert np.max(np.abs(bouncing.amplitudes["theta"])) < 1e-9
    (pd,) = [e for e in result.events if e["kind"] == "period-doubling"]
    expected = _bouncing_doubling_amplitude(model)
    assert abs(pd["amplitude"] / expected - 1) < 2e-3, (pd["amplitude"], expected)
    assert abs(pd["ratios"]["theta"] - 0.4823) < 1e-3  # ω_θ / ω_u: the swing is near half the bouncing
    assert branch.origin.startswith("period-doubling") and branch.amplitude.size > 20
    assert abs(branch.frequency[0] / (bouncing.frequency[0] / 2) - 1) < 5e-3
    assert branch.amplitudes["theta"][0] < 0.02 and branch.amplitudes["theta"].max() > 0.2
    free = model.undamped().unforced()
    for k in (len(branch.period) // 3, -1):
        y0, T = branch.states[k], branch.period[k]
        run = solve_ivp(lambda t, y: free.rhs(t, y), (0, T), y0, rtol=1e-12, atol=1e-13, method="DOP853")
        assert np.max(np.abs(run.y[:, -1] - y0)) < 1e-7, (k, run.y[:, -1] - y0)
        assert abs(free.energy(T, run.y[:, -1]) - branch.energy[k]) < 1e-8


def test_every_seed_model_orbit_is_periodic_with_its_rates_zero_at_both_turning_points() -> None:
    """trbp's three modes: each backbone's largest orbit, integrated independently, has every rate
    zero again at half its period and returns to its start after a whole one."""
    model = pendviz.load_model("trbp")
    result = backbones(model, None, (0.0, 0.4), 12, asymptotic=False, switch=False)
    assert sorted(c.mode for c in result.curves) == ["psi1", "psi2", "psi3"]
    free = model.undamped().unforced()
    for c in result.curves:
        y0, T = c.states[-1], c.period[-1]
        assert np.all(y0[model.n :] == 0.0)
        run = solve_ivp(
            lambda t, y: free.rhs(t, y), (0, T), y0, t_eval=[T / 2, T], rtol=1e-12, atol=1e-13, method="DOP853"
        )
        assert np.max(np.abs(run.y[model.n :, 0])) < 1e-7 and np.max(np.abs(run.y[:, 1] - y0)) < 1e-7


def test_the_document_round_trips_and_holds_the_issue_keys(
    elastic: tuple[pendviz.Model, Backbones], tmp_path: Path
) -> None:
    _, result = elastic
    doc = json.loads(result.save(tmp_path / "b.json").read_text())
    assert doc["schema"] == "pendviz.backbones/1"
    assert {"mode", "source", "amplitude", "frequency", "energy"} <= set(doc["backbones"][0])
    back = Backbones.load(tmp_path / "b.json")
    for a, b in zip(result.curves, back.curves):
        assert a.origin == b.origin and np.array_equal(a.frequency, b.frequency) and np.array_equal(a.stable, b.stable)
        assert all(np.allclose(x, y) for x, y in zip(a.multipliers, b.multipliers))
    assert result.save(tmp_path / "b.csv").read_text().startswith("curve,mode,source,amplitude,frequency,energy,stable")


def test_bad_arguments_are_refused_by_name() -> None:
    model = pendviz.load_model("duffing")
    with pytest.raises(InputError, match="mode='y' is not a mode of duffing; allowed: x"):
        backbones(model, "y")
    with pytest.raises(InputError, match="amplitude range 1:1"):
        backbones(model, "x", (1.0, 1.0))
    with pytest.raises(InputError, match="count=5000 is out of range"):
        backbones(model, "x", (0.0, 1.0), 5000)


def test_a_massless_junction_says_why_it_has_no_exact_backbone() -> None:
    """series-springs: the asymptotic backbones, and one warning per mode instead of exact ones."""
    result = backbones(pendviz.load_model("series-springs"), None, (0.0, 0.01), 10)
    assert {c.source for c in result.curves} == {"asymptotic"}
    assert len(result.warnings) == 2 and all("massless junction" in w for w in result.warnings)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--mode", "nosuch"], "mode='nosuch' is not a mode of duffing; allowed: x"),
        (["--range", "0.4:0.4:10"], "START = STOP"),
        (["--range", "-1:1:10"], "A0 = -1 is negative"),
        (["--range", "0:1:3000"], "count=3000 is out of range"),
        (["--source", "paper"], "--source 'paper' is unknown"),
    ],
)
def test_bad_input_on_the_command_line_is_one_line_and_exit_2(args: list[str], message: str, tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "pendviz", "backbone", "duffing", *args, "--json", str(tmp_path / "b.json")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert out.returncode == 2, out.stderr
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr
    assert not (tmp_path / "b.json").exists()


def test_the_verb_writes_json_png_and_a_verified_rrd_with_the_3d_walk(tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "pendviz", "backbone", "elastic-pendulum", f"--set=k={K_DETUNED}", "--mode", "u",
         "--range", "0:0.2:30", "--json", str(tmp_path / "b.json"), "--png", str(tmp_path / "b.png"),
         "--rrd", str(tmp_path / "b.rrd")],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert "period-doubling on u's backbone at amplitude 0.0614" in out.stdout, out.stdout
    assert len(json.loads((tmp_path / "b.json").read_text())["backbones"]) == 3
    assert (tmp_path / "b.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    verify = subprocess.run([rerun_cli(), "rrd", "verify", str(tmp_path / "b.rrd")], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    from rerun.chunk import RrdReader

    entities = {ch.entity_path for ch in RrdReader(str(tmp_path / "b.rrd")).stream()}
    assert {
        "/periodic/backbone0/unstable",
        "/periodic/asymptotic2",
        "/periodic/cursor",
        "/world/plane/orbits",
    } <= entities, entities


def test_a_model_files_pendulum_swings_at_the_elliptic_integrals_frequency(tmp_path: Path) -> None:
    """A researcher's own rod pendulum (a model file): its exact backbone is the pendulum's closed
    form ω = π ω₀ / (2 K(sin²(A/2))) to 1e-9, up to A = 2.5 rad (the multiple-scales backbone
    ω₀(1 − A²/16) happens to cross it there: 0.1 %; at A = 1.5 it is 0.16 % low)."""
    from tests.cli.test_own_model import MODEL

    (tmp_path / "rod.py").write_text(MODEL)
    model = pendviz.load_model(f"{tmp_path / 'rod.py'}:ROD")
    result = backbones(model, "theta", (0.0, 2.5), 25)
    exact = next(c for c in result.curves if c.source == "exact")
    w0 = float(model.natural_frequencies()[0])
    closed = np.pi * w0 / (2 * ellipk(np.sin(exact.amplitude / 2) ** 2))
    assert exact.amplitude.max() >= 2.5 and np.max(np.abs(exact.frequency / closed - 1)) < 1e-9
    ms = next(c for c in result.curves if c.source == "asymptotic")
    assert np.allclose(ms.frequency, w0 * (1 - ms.amplitude**2 / 16), rtol=1e-9)
    at = np.interp(1.5, ms.amplitude, ms.frequency) / (np.pi * w0 / (2 * ellipk(np.sin(0.75) ** 2))) - 1
    assert 1e-3 < abs(at) < 1e-2, at
