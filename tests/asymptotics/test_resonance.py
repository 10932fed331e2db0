"""Resonance classification: the cases seed 003 lists for the spring pendulum are recognised when
the parameters are set onto them; the Duffing oscillator's primary, super- and subharmonic cases."""

from __future__ import annotations

import pytest

import pendviz
from pendviz.asymptotics import mode_names, resonances

# (overrides, kind, modes {dominant coordinate: coefficient}, excitation {frequency param: coefficient});
# relations as m·ω + k·Ω ≈ 0 up to sign. The paper states the cases on the uncoupled frequencies
# 1, w2, w3; with its s = 0.03 the inertial coupling moves the true modes far from them (w3 = 0.5
# gives 0.3127 and 0.5315), and the static stretch stiffens the spring (w2 = 0.7, α = 0.25 gives
# ω_ξ = 1.078), so the internal cases are set up with weak coupling and a nearly linear static
# stretch (s = 0.002, α = 0.01), where the true frequencies are 1, w2, w3 to O(s, α).
WEAK = {"s": 0.002, "alpha": 0.01}
SEED_003_CASES = [
    ({"p1": 1.0039}, "primary", {"xi": -1}, {"p1": 1}),
    ({"p2": 0.32606}, "primary", {"phi": -1}, {"p2": 1}),
    ({"p3": 0.23755}, "primary", {"gamma": -1}, {"p3": 1}),
    ({**WEAK, "w2": 0.5}, "internal 2:1", {"xi": 1, "phi": -2}, {}),
    ({**WEAK, "w2": 0.3, "w3": 0.3}, "internal 1:1", {"phi": 1, "gamma": -1}, {}),
    ({**WEAK, "w3": 0.5, "w2": 0.7}, "internal 2:1", {"xi": 1, "gamma": -2}, {}),
    ({**WEAK, "w3": 1.0, "w2": 0.3}, "internal 1:1", {"xi": 1, "gamma": -1}, {}),
    ({**WEAK, "w2": 0.6, "w3": 0.2}, "internal 3:1", {"phi": 1, "gamma": -3}, {}),
    ({**WEAK, "w2": 0.2, "w3": 0.6}, "internal 3:1", {"gamma": 1, "phi": -3}, {}),
    ({**WEAK, "w2": 0.6, "w3": 0.4}, "combination", {"xi": 1, "phi": -1, "gamma": -1}, {}),
    ({**WEAK, "w2": 0.7, "w3": 0.3}, "combination", {"xi": 1, "phi": -1, "gamma": -1}, {}),
    ({**WEAK, "w2": 1.3, "w3": 0.3}, "combination", {"xi": 1, "phi": -1, "gamma": 1}, {}),
]


def _has(found: list, kind: str, modes: dict[str, int], excitations: dict[str, int]) -> bool:
    for r in found:
        if r.kind != kind:
            continue
        for sign in (1, -1):
            if {k: sign * v for k, v in r.modes.items()} == modes and {
                k: sign * v for k, v in r.excitations.items()
            } == excitations:
                return True
    return False


@pytest.mark.parametrize(
    ("overrides", "kind", "modes", "excitations"), SEED_003_CASES, ids=[f"{c[1]} {c[2]}" for c in SEED_003_CASES]
)
def test_spring_pendulum_cases_of_seed_003(overrides: dict, kind: str, modes: dict, excitations: dict) -> None:
    m = pendviz.load_model("spring-pendulum", **overrides)
    assert sorted(mode_names(m)) == ["gamma", "phi", "xi"]
    found = resonances(m, within=0.06)
    assert _has(found, kind, modes, excitations), [(r.kind, r.relation, round(r.relative, 4)) for r in found]


@pytest.mark.parametrize(
    ("Omega", "kind", "coefficient"),
    [(1.0, "primary", 1), (1 / 3, "superharmonic", 3), (3.0, "subharmonic", 1), (2.0, "principal parametric", 1)],
)
def test_duffing_external_cases(Omega: float, kind: str, coefficient: int) -> None:
    found = resonances(pendviz.load_model("duffing", Omega=Omega), within=1e-9)
    assert found and found[0].kind == kind and found[0].excitations == {"Omega": coefficient}
    assert abs(found[0].detuning) < 1e-12


def test_detuning_sign_and_order() -> None:
    """σ = left − right (Ω − ω for the primary case), closest first."""
    found = resonances(pendviz.load_model("duffing", Omega=1.05))
    assert found[0].kind == "primary" and abs(found[0].detuning - 0.05) < 1e-12
    assert [r.relative for r in found] == sorted(r.relative for r in found)


def test_cli_lists_and_writes_json(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import json
    import subprocess
    import sys

    out_file = tmp_path / "res.json"
    out = subprocess.run(
        [sys.executable, "-m", "pendviz", "resonances", "duffing", "--set", "Omega=1.02", "--json", str(out_file)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert "primary" in out.stdout and "Omega ≈ ω[x]" in out.stdout
    data = json.loads(out_file.read_text())
    assert data["resonances"][0]["kind"] == "primary" and abs(data["resonances"][0]["detuning"] - 0.02) < 1e-12
    bad = subprocess.run(
        [sys.executable, "-m", "pendviz", "resonances", "duffing", "--within", "5"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
