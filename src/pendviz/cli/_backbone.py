"""``pendviz backbone``: the exact backbones (nonlinear normal modes) beside the multiple-scales ones."""

from __future__ import annotations

from pathlib import Path

import typer

from ..models import load_model
from ._common import (
    MODEL_HELP,
    ORDER_OPTION,
    SET_OPTION,
    check_output,
    fail,
    parse_assignments,
    progress_bar,
    user_errors,
    write_atomic,
)
from ._steady import parse_range


def backbone_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    set_: list[str] = SET_OPTION,
    mode: list[str] = typer.Option(
        None, "--mode", help="A mode, named by its dominant coordinate (repeatable; default: every mode)."
    ),
    range_: str = typer.Option(
        "0:0.5:40",
        "--range",
        help="A0:A1:N: the mode coordinate's amplitude range (its unit) and about N orbits over it.",
    ),
    source: str = typer.Option("both", "--source", help="exact, asymptotic or both."),
    order: int = ORDER_OPTION,
    no_switch: bool = typer.Option(
        False, "--no-switch", help="Do not follow the branches leaving period doublings and branch points."
    ),
    json_out: Path = typer.Option(None, "--json", help="Write the backbones as JSON (or CSV by the .csv suffix)."),
    png_out: Path = typer.Option(None, "--png", help="Draw amplitude against frequency, and energy against frequency."),
    rrd_out: Path = typer.Option(
        None,
        "--rrd",
        help="Write a Rerun recording: the curves, and each exact orbit's motion in 3D on the 'orbit' timeline.",
    ),
) -> None:
    """Backbone curves of MODEL with its damping, forcing and pivot motion removed: for each mode,
    the exact conservative periodic orbits of the full equations (nonlinear normal modes), continued
    in amplitude from the linear mode by shooting on the orbit's turning points, with their Floquet
    stability; beside them the multiple-scales backbone. Where a mode's orbit period-doubles (an
    internal resonance with another mode: a 2:1 swing-spring exchange), the branch that leaves it is
    followed too. Amplitude is half the peak-to-peak excursion of the mode's coordinate, frequency
    2π/T in rad per model time unit, energy T + V. The budget is 4,000 orbits per mode, N at most
    2,000. Ctrl-C stops with exit 130 and writes nothing.

    Example, the elastic pendulum's bouncing mode and the 2:1 branch leaving it:

      pendviz backbone elastic-pendulum --set k=32.37 --mode u --range 0:0.3:60 --png elastic.png
    """
    from ..periodic import backbones

    with user_errors():
        m = load_model(model, **parse_assignments(set_, "--set"))
        outputs = {".json": json_out, ".png": png_out, ".rrd": rrd_out}
        for suffix, path in outputs.items():
            if path is not None:
                check_output(path, (".json", ".csv") if suffix == ".json" else (suffix,))
        values = parse_range(range_)
        lo, hi = float(values.min()), float(values.max())
        if lo < 0:
            fail(f"--range {range_!r}: A0 = {lo:g} is negative; allowed: 0 <= A0 < A1 (an amplitude)")
        if source not in ("exact", "asymptotic", "both"):
            fail(f"--source {source!r} is unknown; allowed: exact, asymptotic, both")
        if len(set(mode or [])) != len(mode or []):
            fail("--mode names the same mode twice; allowed: each mode once")
        from rich.progress import SpinnerColumn, TextColumn

        with progress_bar(SpinnerColumn(), TextColumn("[bold]backbone[/] {task.description}")) as bar:
            task = bar.add_task("tracing", total=None)
            result = backbones(
                m, list(mode) if mode else None, (lo, hi), values.size, exact=source != "asymptotic",
                asymptotic=source != "exact", order=order, switch=not no_switch,
                progress=lambda text: bar.update(task, description=text),
            )  # fmt: skip
    for w in result.warnings:
        typer.echo(f"warning: {w}", err=True)
    _summary(result, m.time_unit)
    if json_out is not None:
        typer.echo(f"wrote {result.save(json_out)}")
    if png_out is not None:
        from ..plots import backbone_png

        units = {c.name: c.unit for c in m.coordinate_info} | {"time": m.time_unit}
        title = f"{m.id}: backbones (damping and forcing off), " + ", ".join(
            f"{k}={v:g}"
            for k, v in m.parameters.items()
            if m.parameter_info[k].role not in ("damping", "forcing", "frequency")
        )
        write_atomic(png_out, lambda tmp: backbone_png(tmp, result, title, units))
    if rrd_out is not None:
        from ..record import backbone_atlas
        from ..sinks import write_backbone_rrd

        atlas = backbone_atlas(m, result) if any(c.source == "exact" for c in result.curves) else None
        for note in atlas.notes() if atlas is not None else []:
            typer.echo(f"note: {note}", err=True)
        write_atomic(rrd_out, lambda tmp: write_backbone_rrd(tmp, result.to_dict(), atlas))


def _summary(result, time_unit: str) -> None:  # type: ignore[no-untyped-def]
    per = f"rad/{time_unit}" if time_unit not in ("", "dimensionless") else "rad per time unit"
    lo, hi = result.range
    typer.echo(f"{result.model_id}: backbones over amplitude [{lo:g}, {hi:g}] (frequencies in {per})")
    for c in result.curves:
        if c.amplitude.size == 0:
            typer.echo(f"  {c.mode} ({c.source}): no orbit in the range")
            continue
        where = f"{c.source}" + (f", {c.origin}" if c.source == "exact" and c.origin != "linear mode" else "")
        line = (
            f"  {c.mode} ({where}): {c.amplitude.size} points, amplitude {c.amplitude.min():.4g} to "
            f"{c.amplitude.max():.4g}, frequency {c.frequency[0]:.6g} to {c.frequency[-1]:.6g}"
        )
        if c.stable is not None:
            line += f", {int((~c.stable).sum())} unstable"
        typer.echo(line)
    for e in result.events:
        if e["kind"] == "turn":
            continue
        ratios = ", ".join(f"ω[{k}]/ω = {v:.4g}" for k, v in e["ratios"].items())
        typer.echo(
            f"  {e['kind']} on {e['mode']}'s backbone at amplitude {e['amplitude']:.6g}, "
            f"frequency {e['frequency']:.6g}" + (f" ({ratios})" if ratios else "")
        )
    if not result.curves:
        fail("no backbone computed; see the warnings above", 1)
