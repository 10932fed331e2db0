"""``pendviz asymptotic``: the multiple-scales analysis of a model."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import typer

from ..errors import InputError
from ..files import json_text
from ..models import load_model

if TYPE_CHECKING:
    from ..asymptotics import Asymptotic
    from ..steady import FixedPoint
from ._common import (
    MODEL_HELP,
    SET_OPTION,
    check_output,
    declared_resonances,
    fail,
    parse_assignments,
    user_errors,
    write_atomic,
)


def asymptotic_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    set_: list[str] = SET_OPTION,
    resonance: list[str] = typer.Option(
        None,
        "--resonance",
        "-r",
        help="Declare a resonance relation, e.g. 'Omega ≈ ω[x]' or 'ω[u] = 2·ω[theta]' (repeatable); "
        "'none' for the non-resonant case. Default: the near-resonances within 5 % (see `pendviz resonances`).",
    ),
    order: int = typer.Option(3, "--order", help="Expansion order, 2 to 5 (3: three time scales, cubic terms)."),
    ordering: str = typer.Option(
        "modal",
        "--ordering",
        help="'modal' (exact linear modes) or 'paper' (the seed "
        "paper's ordering and resonances, where one is printed: trbp).",
    ),
    weight: list[str] = typer.Option(
        None, "--weight", help="Override a small parameter's ordering weight name=w (it enters at ε^w; repeatable)."
    ),
    json_out: Path = typer.Option(None, "--json", help="Write the analysis (modes, resonances, slow flow) as JSON."),
    latex_out: Path = typer.Option(None, "--latex", help="Write the modulation equations as LaTeX."),
) -> None:
    """Solve MODEL by the method of multiple scales about its equilibrium and print its linear
    modes, the resonances used, the ordering of the small terms and the modulation equations
    (polar: amplitudes a_j and modified phases γ_k; Cartesian where one exists).

    The slow flow is in physical time and modal amplitudes (each mode scaled to a unit dominant
    coordinate). Undeclared near-resonances met during the expansion are printed as warnings.

    Examples:

      pendviz asymptotic duffing --set Omega=1.05 -r 'Omega ≈ ω[x]'

      pendviz asymptotic elastic-pendulum --json recordings/elastic.json --latex recordings/elastic.tex

      pendviz asymptotic trbp --ordering paper
    """
    from ..asymptotics import asymptotic

    with user_errors():
        m = load_model(model, **parse_assignments(set_, "--set"))
        weights = {}
        for k, v in parse_assignments(weight, "--weight").items():
            try:
                weights[k] = int(v)
            except ValueError:
                fail(f"--weight {k}={v!r} is not an integer; allowed: an integer weight in [1, {order}]")
        for path, suffix in ((json_out, ".json"), (latex_out, ".tex")):
            if path is not None:
                check_output(path, (suffix,))
        if ordering not in ("modal", "paper"):
            fail(f"--ordering {ordering!r} is unknown; allowed: modal, paper")
        result = asymptotic(
            m, resonances=declared_resonances(resonance), order=order, ordering=ordering, weights=weights or None
        )
        text = result.text()
        points, note = _steady_states(result)
        text += "\n" + _steady_text(points, note)
        doc = json_text(
            {**result.to_dict(), "steady_states": [p.to_dict() for p in points], "steady_states_note": note},
            ensure_ascii=False,
        )
        tex = result.latex() if latex_out is not None else None
    typer.echo(text)
    if json_out is not None:
        write_atomic(json_out, lambda tmp: tmp.write_text(doc))
    if tex is not None:
        write_atomic(latex_out, lambda tmp: tmp.write_text(tex))


def _steady_states(result: Asymptotic) -> tuple[list[FixedPoint], str]:
    """Every steady state of the slow flow at the analysed values, or why they are not listed."""
    from ..steady import fixed_points

    if not result.used:
        return [], "not listed: no declared resonance (the free oscillations decay to a = 0 or, undamped, persist)"
    if result.cartesian() is None:
        return [], "not listed: the declared relations have dependent mode parts (no Cartesian slow flow)"
    try:
        return fixed_points(result), ""
    except InputError as e:  # a system over the homotopy's budget: the analysis still stands
        return [], f"not listed: {e}"


def _steady_text(points: list[FixedPoint], note: str) -> str:
    from ..asymptotics import VALIDITY_LIMIT

    if note:
        return f"steady states: {note}"
    lines = [f"steady states (every real fixed point of the Cartesian slow flow, by homotopy): {len(points)}"]
    for k, p in enumerate(points, 1):
        amps = ", ".join(f"{n} = {v:.6g}" for n, v in p.amplitudes.items())
        beyond = "  BEYOND VALIDITY" if p.validity >= VALIDITY_LIMIT else ""
        lines.append(f"  {k}. {amps}  {'stable' if p.stable else 'unstable'}  (ρ = {p.validity:.3g}){beyond}")
    return "\n".join(lines)
