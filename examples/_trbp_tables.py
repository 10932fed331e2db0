"""Seed 000's Tables 1 and 5, panel by panel: every critical fixed point the text keeps legibly
(the amplitude aⱼ at the swept detuning σₖ = −0.07, for each printed value of another detuning),
against pendviz's steady states there. Used by examples/10_trbp.py for docs/papers/seed-000.md."""

from __future__ import annotations

from functools import cache

import numpy as np

import pendviz
from _paper_page import Page
from pendviz.asymptotics import asymptotic
from pendviz.steady import SlowFlowSystem, frequency_response

RESONANT = ("P1 ≈ ω[psi1]", "P2 ≈ ω[psi2]", "P3 ≈ ω[psi3]")
"""The paper's case: the three moments each at primary resonance with its own link."""
DETUNINGS = {"sigma1": (-0.1, 0.0, 0.1), "sigma2": (-0.2, 0.0, 0.2), "sigma3": (-0.002, 0.0, 0.002)}
"""The values printed for the detuning held while another is swept (Figs 9, 10, 21, 22)."""
SMALL = {"sigma2": (-0.02, 0.0, 0.02), "sigma3": (-0.003, 0.0, 0.003)}
"""Figs 11 and 23 print smaller ranges for σ₂ and σ₃ (with σ₁ swept)."""
PANELS = (
    # table, figure, ω, swept detuning, amplitude, held detuning (None: the printed defaults), printed values
    ("Table 1", "Fig. 9a", 0.4062, "sigma3", "psi1", "sigma1", (0.00103442, 0.00173997, -0.00547301)),
    ("Table 1", "Fig. 9b", 0.4062, "sigma3", "psi2", "sigma2", (0.0496125, 0.00472759, 0.00225665)),
    ("Table 1", "Fig. 10a", 0.4062, "sigma2", "psi1", "sigma1", (0.000691537, 0.00173997, -0.00547301)),
    ("Table 1", "Fig. 10b", 0.4062, "sigma2", "psi2", None, (0.0336113,)),
    ("Table 1", "Fig. 10c", 0.4062, "sigma2", "psi3", "sigma3", (0.999864, 1.02406, 1.04689)),
    ("Table 1", "Fig. 11a", 0.4062, "sigma1", "psi1", None, (0.00117769,)),
    ("Table 1", "Fig. 11b", 0.4062, "sigma1", "psi2", "sigma2", (0.00472759, 0.00530889, 0.00426102)),
    ("Table 1", "Fig. 11c", 0.4062, "sigma1", "psi3", "sigma3", (1.02406, 1.0583, 0.98983)),
    ("Table 5", "Fig. 21a", 0.4690, "sigma3", "psi1", "sigma1", (0.00648693, 0.00648663, 0.00137394)),
    ("Table 5", "Fig. 21b", 0.4690, "sigma3", "psi2", "sigma2", (0.328121, 0.00301757, 0.00158162)),
    ("Table 5", "Fig. 21c", 0.4690, "sigma3", "psi3", None, (0.454955,)),
    ("Table 5", "Fig. 22a", 0.4690, "sigma2", "psi1", "sigma1", (0.00137394, 0.0034863, 0.00648693)),
    ("Table 5", "Fig. 22b", 0.4690, "sigma2", "psi2", None, (0.00228992,)),
    ("Table 5", "Fig. 22c", 0.4690, "sigma2", "psi3", "sigma3", (1.04756, 1.02335, 0.999136)),
    ("Table 5", "Fig. 23a", 0.4690, "sigma1", "psi1", None, (0.301986,)),
    ("Table 5", "Fig. 23b", 0.4690, "sigma1", "psi2", "sigma2", (0.00301757, 0.00331889, 0.00276641)),
    ("Table 5", "Fig. 23c", 0.4690, "sigma1", "psi3", "sigma3", (1.02335, 1.05966, 0.987042)),
)  # fmt: skip
"""As printed; Fig. 22c's last point is printed at σ₂ = +0.07 (read as −0.07, like its neighbours)."""
CRITICAL = -0.07
POINTS = 1000
"""Points of each mode's curve: fine enough that reading a state between two of them is good to 1e-4."""
SYMBOL = {"sigma1": "σ₁", "sigma2": "σ₂", "sigma3": "σ₃", "psi1": "a₁", "psi2": "a₂", "psi3": "a₃"}


def decoupled(w: float) -> float:
    """The largest coupling between the three modes in the Jacobian of the three-resonance slow flow
    (rows of one mode's p, q against another's), relative to the largest entry, at random states
    (the flow is polynomial: zero there means zero everywhere, almost surely)."""
    res = asymptotic(pendviz.load_model("trbp", w=w), ordering="paper", resonances=list(RESONANT))
    system = SlowFlowSystem(res, None)
    k = len(system.active)
    block = np.arange(2 * k) % k  # p1..pk, q1..qk: the mode of each variable
    cross = block[:, None] != block[None, :]
    worst = 0.0
    for x in np.random.default_rng(0).uniform(-1.0, 1.0, (3, 2 * k)):
        J = system.J(x, 0.0)
        worst = max(worst, float(np.abs(J[cross]).max() / np.abs(J).max()))
    return worst


@cache
def _mode_curve(w: float, coordinate: str, points: int):  # type: ignore[no-untyped-def]
    """Link j's mode alone at resonance (the modes decouple: see :func:`decoupled`): every branch of
    aⱼ against its own detuning σⱼ over [−0.25, 0.25], seeded from all steady states."""
    j = coordinate[-1]
    res = asymptotic(pendviz.load_model("trbp", w=w), ordering="paper", resonances=[f"P{j} ≈ ω[{coordinate}]"])
    curve = frequency_response(res, f"sigma{j}", (-0.25, 0.25), points=points)
    assert not any("not seeded" in x for x in curve.warnings), curve.warnings
    return curve, dict(zip(res.mode_names, curve.amplitude_names))[coordinate]


def states_at(w: float, coordinate: str, sigma: float, points: int = POINTS) -> list[float]:
    """aⱼ of every steady state of link j's mode where its detuning σⱼ = ``sigma``, at ω = ``w``."""
    curve, name = _mode_curve(w, coordinate, points)
    out: list[float] = []
    for b in curve.branches:
        s = b.values - sigma
        for k in np.flatnonzero(s[:-1] * s[1:] <= 0):
            u = float(s[k] / (s[k] - s[k + 1])) if s[k] != s[k + 1] else 0.0
            a = b.amplitudes[name]
            out.append(float(a[k] + u * (a[k + 1] - a[k])))
    return sorted(set(np.round(out, 10).tolist()))


def _held_values(figure: str, held: str) -> tuple[float, ...]:
    return SMALL[held] if figure.startswith(("Fig. 11", "Fig. 23")) and held in SMALL else DETUNINGS[held]


def critical_point_rows(page: Page, smoke: bool = False) -> None:
    """The decoupling of the modes (eq. (50)), then one row per panel of Tables 1 and 5: the printed
    aⱼ at σₖ = −0.07 against pendviz's."""
    coupling = max(decoupled(w) for w in (0.4062, 0.4690))
    page.row("each mode's frequency-response equation holds only its own amplitude and detuning", "eq. (50)",
             f"the three-resonance slow flow's Jacobian couples the modes by at most {coupling:.1e} of its largest "
             "entry (ω = 0.4062 and 0.4690, random states)",
             "agrees" if coupling < 1e-12 else "differs",
             "" if coupling < 1e-12 else "the slow flow couples the modes")  # fmt: skip
    assert coupling < 1e-12, "the rows below read each mode alone; they need the modes decoupled"
    for table, figure, w, swept, coordinate, held, printed in PANELS:
        own = f"sigma{coordinate[-1]}"
        if held is None:
            settings = [(swept, CRITICAL)] if swept == own else [(own, None)]
        else:
            settings = [(held, v) for v in _held_values(figure, held)]
        default = pendviz.load_model("trbp").parameters
        points = POINTS // 4 if smoke else POINTS  # the smoke run's values good to ~1e-3, the same verdicts
        got = [states_at(w, coordinate, CRITICAL if name == swept else (default[name] if v is None else v), points)
               if name == own else states_at(w, coordinate, default[own], points) for name, v in settings]  # fmt: skip
        near = all(any(abs(a - p) < 0.05 * abs(p) for a in found) for found, p in zip(got, printed))
        a, k = SYMBOL[coordinate], SYMBOL[swept]
        where = (
            "" if held is None else f" for {SYMBOL[held]} = " + ", ".join(f"{v:g}" for v in _held_values(figure, held))
        )
        shown = "; ".join(
            (f"{SYMBOL[held]} = {v:g}: " if held else "") + (", ".join(f"{x:.4g}" for x in found) or "none")
            for (_, v), found in zip(settings, got)
        )
        note = "" if swept == own else f" ({k} does not enter {a}'s equation)"
        page.row(f"at ω = {w:g} the critical {a} at {k} = −0.07{where} is " + ", ".join(f"{p:g}" for p in printed),
                 f"{table} ({figure})", f"{a} of every steady state{note}: {shown}",
                 "agrees" if near else "differs",
                 "" if near else "the printed forcing puts these steady states beyond validity; the printed values "
                 "are not reproduced" + ("" if min(printed) >= 0 else " (and a negative amplitude is printed)"))  # fmt: skip
