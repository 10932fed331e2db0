"""``pendviz frequency-response``: steady-state curves of the slow flow and sweeps of the full
equations."""

from __future__ import annotations

import math
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import typer
from rich.progress import BarColumn, SpinnerColumn, TextColumn

from ..models import Model, load_model

if TYPE_CHECKING:  # imported when used: the asymptotics engine and steady states take 0.5 s to import
    from ..asymptotics import Asymptotic
    from ..steady import ResponseCurve, Sweep

from ._common import (
    MODEL_HELP,
    SET_OPTION,
    TRUNCATE_OPTION,
    check_output,
    declared_resonances,
    exit_if_interrupted,
    fail,
    parse_assignments,
    progress_bar,
    user_errors,
    write_atomic,
)
from ._settling import settling_lines

MAX_RANGE_POINTS = 100_000
"""Budget of N in START:STOP:N (values of a sweep, points of a curve), checked before allocating."""


def parse_range(text: str, name: str = "--range") -> np.ndarray:
    """N values from START to STOP. The order does not matter: a curve is continued across the
    interval, and the numerical sweeps run it both up and down (the jumps of a hysteresis in
    both directions). N may be written 200 or 2e2; over :data:`MAX_RANGE_POINTS` it is refused
    by the budget."""
    parts = text.split(":")
    try:
        start, stop, count = float(parts[0]), float(parts[1]), float(parts[2])
    except (IndexError, ValueError):
        fail(f"{name} {text!r} is not START:STOP:N; allowed: e.g. 0.9:1.1:200")
    if not (math.isfinite(count) and count == int(count)):
        fail(f"{name} {text!r}: N = {parts[2]} is not a whole number; allowed: 2 <= N <= {MAX_RANGE_POINTS:,}")
    n = int(count)
    if len(parts) != 3 or not (math.isfinite(start) and math.isfinite(stop)):
        fail(f"{name} {text!r} is not START:STOP:N with finite numbers")
    if n < 2:
        fail(f"{name} {text!r}: N = {n} is out of range; allowed: N >= 2")
    if n > MAX_RANGE_POINTS:
        fail(
            f"{name} {text!r}: N = {n} is over the budget of {MAX_RANGE_POINTS:,} values; allowed: 2 <= N <= {MAX_RANGE_POINTS:,}"
        )
    if start == stop:
        fail(f"{name} {text!r}: START = STOP; allowed: two different values")
    return np.linspace(start, stop, n)


def frequency_response_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    vary: str = typer.Option(
        ...,
        "--vary",
        help="Varied parameter: an excitation frequency (e.g. Omega), a detuning "
        "or a small parameter (forcing amplitude: a force-response curve).",
    ),
    range_: str = typer.Option(
        ..., "--range", help="START:STOP:N values of the varied parameter (either order: the interval between them)."
    ),
    set_: list[str] = SET_OPTION,
    resonance: list[str] = typer.Option(
        None, "--resonance", "-r", help="Declared resonance (see `pendviz asymptotic`)."
    ),
    order: int = typer.Option(3, "--order", help="Expansion order of the slow flow (2 to 5)."),
    ordering: str = typer.Option("modal", "--ordering", help="modal or paper (see `pendviz asymptotic`)."),
    all_solutions: bool = typer.Option(
        True,
        "--all-solutions/--from-start",
        help="Seed the continuation from every steady state at 9 values over the range, which finds detached "
        "branches and isolas (see docs/steady_states.md); --from-start seeds it only from the start of the range "
        "and from branch points.",
    ),
    numerical: bool = typer.Option(False, "--numerical", help="Also sweep the full equations up and down."),
    transient: float = typer.Option(100.0, "--transient", help="Numerical sweep: periods discarded at each value."),
    measure: float = typer.Option(20.0, "--measure", help="Numerical sweep: periods measured at each value."),
    workers: int = typer.Option(None, "--workers", help="Local worker processes for the sweep (default: all cores)."),
    scheduler: str = typer.Option(None, "--scheduler", help="Run the sweep on this Dask scheduler (tcp://HOST:PORT)."),
    truncate: int = TRUNCATE_OPTION,
    json_out: Path = typer.Option(None, "--json", help="Write the curves as JSON."),
    png_out: Path = typer.Option(None, "--png", help="Write a plot."),
    csv_out: Path = typer.Option(
        None, "--csv", help="Write the branch points as CSV (branch, value, stable, amplitudes)."
    ),
    rrd_out: Path = typer.Option(None, "--rrd", help="Write the curves as a Rerun recording (2D views)."),
) -> None:
    """Frequency- (or force-) response curves of MODEL: every branch of steady states of the
    multiple-scales slow flow with its stability (eigenvalues and Routh–Hurwitz, which must agree),
    folds, Hopf and branch points; with --numerical also up- and down-sweeps of the full equations
    (each value started from the previous steady state with the forcing phase continuous; the first
    --transient periods discarded, then the first-harmonic amplitude over --measure periods), so
    hysteresis and jumps show next to the predicted folds. Each coordinate's harmonic is measured at
    the response frequency of the mode it stands for (Ω/3 for a 1/3 subharmonic, Ω/2 for the swing
    of a 2:1 pendulum forced at its spring), as the declared relations set it.

    Examples:

      pendviz frequency-response duffing --set alpha=0.1 --set mu=0.01 --set F=0.02 -r 'Omega ≈ ω[x]' --vary Omega --range 0.95:1.08:400 --numerical --png duffing.png

      pendviz frequency-response trbp --ordering paper --set f1=0 --set f2=0 --set f3=0.001 --set mu2=0.004 -r 'P3 ≈ ω[psi3]' --vary sigma3 --range -0.03:0.01:300 --json trbp.json
    """
    with user_errors():
        values = parse_range(range_)
        m = load_model(model, truncate=truncate, **parse_assignments(set_, "--set"))
        outputs: dict[str, Path | None] = {".json": json_out, ".png": png_out, ".csv": csv_out, ".rrd": rrd_out}
        _check_outputs(outputs)
        if ordering not in ("modal", "paper"):
            fail(f"--ordering {ordering!r} is unknown; allowed: modal, paper")
        res, curve = _curve(m, vary, values, resonance, order, ordering, all_solutions)
        sweeps = None
        if numerical:
            sweeps = _sweeps(m, vary, values, transient, measure, workers, scheduler, _ratios(m, vary, res))
    _summary(m.id, vary, values, res, curve)
    _write_outputs(outputs, curve.document(sweeps), m.id, vary, res, curve, sweeps)
    exit_if_interrupted([w for s in sweeps or () for w in s.warnings])


def _check_outputs(outputs: dict[str, Path | None]) -> None:
    for suffix, path in outputs.items():
        if path is not None:
            check_output(path, (suffix,))
    if outputs[".png"] is not None:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            fail("--png needs matplotlib; allowed: install pendviz[plots]")


def _curve(
    m: Model, vary: str, values: np.ndarray, resonance: list[str] | None, order: int, ordering: str, seeded: bool
) -> tuple[Asymptotic, ResponseCurve]:
    from ..asymptotics import asymptotic
    from ..steady import analysed_in_range, frequency_response

    with progress_bar(SpinnerColumn(), TextColumn("[bold]frequency-response[/] {task.description}")) as bar:
        task = bar.add_task("multiple scales", total=None)
        analysed = analysed_in_range(m, vary, values)
        if analysed is not m:
            typer.echo(
                f"note: multiple scales at {vary} = {analysed.parameters[vary]:g}, the range's middle "
                f"({m.id}'s {vary} = {m.parameters[vary]:g} lies outside it)",
                err=True,
            )
        res = asymptotic(
            analysed,
            resonances=declared_resonances(resonance),
            order=order,
            ordering=ordering,
            over=(vary, values.tolist()),
        )
        bar.update(task, description=f"steady states and branches over {len(values)} values of {vary}")
        curve = frequency_response(res, vary, values, points=len(values), all_solutions=seeded)
    for w in res.warnings:
        typer.echo(f"warning: {w}", err=True)
    for w in curve.warnings:
        typer.echo(f"warning: {w}", err=True)
    return res, curve


def _ratios(m: Model, vary: str, res: Asymptotic) -> dict[str, Fraction]:
    """The response frequency (× the measured excitation's) of each mode's dominant coordinate,
    where it is not the excitation's own (said on stderr): the sweeps measure it there."""
    from ..steady import measured_frequency

    frequency = measured_frequency(m, vary)
    ratios: dict[str, Fraction] = {}
    for j, k in res.response_ratios(frequency).items():
        ratios.setdefault(res.mode_names[j], k)
    shown = {c: k for c, k in ratios.items() if k != 1}
    if shown:
        typer.echo(
            "note: the sweeps measure "
            + ", ".join(f"{c} at {frequency}·{k}" for c, k in shown.items())
            + " (the response frequency of its mode), the other coordinates at "
            + frequency,
            err=True,
        )
    return ratios


def _sweeps(
    m: Model,
    vary: str,
    values: np.ndarray,
    transient: float,
    measure: float,
    workers: int | None,
    scheduler: str | None,
    ratios: dict[str, Fraction],
) -> tuple[Sweep, Sweep]:
    from ..steady import numerical_sweeps

    with progress_bar(
        TextColumn("[bold]sweeps"), BarColumn(), TextColumn("{task.completed}/{task.total}"), transient=True
    ) as progress:
        task = progress.add_task("sweep", total=2)
        sweeps = numerical_sweeps(
            m,
            vary,
            values,
            transient=transient,
            measure=measure,
            workers=workers,
            scheduler=scheduler,
            progress=lambda done, total: progress.update(task, completed=done),
            ratios=ratios,
        )
    for s in sweeps:
        for w in s.warnings:
            typer.echo(f"warning: {s.direction}-sweep: {w}", err=True)
    return sweeps


def _period_at(m: Model, vary: str) -> Callable[[float], float | None]:
    """The forcing period of ``m`` at a value of ``vary`` (a detuning or other analysis parameter:
    the model's own), None where it is unforced."""
    from ..errors import InputError
    from ..periodic import forcing_period

    def at(value: float) -> float | None:
        try:
            return forcing_period(m.with_parameters(**{vary: value}) if vary in m.parameters else m)
        except InputError:
            return None

    return at


def _summary(model_id: str, vary: str, values: np.ndarray, res: Asymptotic, curve: ResponseCurve) -> None:
    typer.echo(
        f"{model_id}: {len(curve.branches)} branch(es) of steady states for {vary} in "
        f"[{values.min():g}, {values.max():g}] ({', '.join(r.relation for r in res.used) or 'non-resonant'})"
    )
    kinds = {k: sum(b.kind == k for b in curve.branches) for k in dict.fromkeys(b.kind for b in curve.branches)}
    typer.echo("  branches: " + ", ".join(f"{n} {k}" for k, n in kinds.items()))
    for p in curve.points:
        amps = ", ".join(f"{k} = {v:.4g}" for k, v in p.amplitudes.items())
        typer.echo(f"  {p.kind} at {vary} = {p.value:.6g}: {amps}")
    unstable = sum(int((~b.stable).sum()) for b in curve.branches)
    agree = all(bool(np.array_equal(b.stable, b.stable_rh)) for b in curve.branches)
    typer.echo(
        f"  {unstable} unstable point(s); eigenvalue and Routh–Hurwitz verdicts "
        + ("agree everywhere" if agree else "DISAGREE somewhere")
    )
    join = lambda get: np.concatenate([get(b) for b in curve.branches]) if curve.branches else np.zeros(0)  # noqa: E731
    for line in settling_lines(
        vary, join(lambda b: b.values), join(lambda b: b.decay_rate), join(lambda b: b.stable),
        join(lambda b: b.neutral), _period_at(res.model, vary), res.model.time_unit,
    ):  # fmt: skip
        typer.echo(line)


def _walk(res: Asymptotic, vary: str, curve: ResponseCurve):  # type: ignore[no-untyped-def]
    """The .rrd's 3D walk along the curve (each steady state's multiple-scales motion), or None
    where ``vary`` is not a model parameter (a detuning of the analysis) or there is no state, said."""
    from ..asymptotics import asymptotic
    from ..record import response_atlas

    model = res.model
    if vary not in model.parameters or not curve.branches or model.massless_junction:
        why = "a massless junction" if model.massless_junction else f"{vary} is not a parameter of {model.id}"
        typer.echo(f"note: the .rrd holds the curves without the 3D walk ({why})", err=True)
        return None
    largest = max(
        range(len(curve.amplitude_names)),
        key=lambda j: max(float(np.nanmax(b.amplitudes[curve.amplitude_names[j]])) for b in curve.branches),
    )
    atlas = response_atlas(
        model, curve,
        lambda v: asymptotic(model.with_parameters(**{vary: v}), resonances=res.used, order=res.order, ordering=res.ordering),
        curve.amplitude_names[largest],
    )  # fmt: skip
    for note in atlas.notes():
        typer.echo(f"note: {note}", err=True)
    return atlas if atlas.orbits else None


def _write_outputs(
    outputs: dict[str, Path | None],
    doc: dict,  # type: ignore[type-arg]
    model_id: str,
    vary: str,
    res: Asymptotic,
    curve: ResponseCurve,
    sweeps: tuple[Sweep, Sweep] | None,
) -> None:
    json_out, png_out, csv_out, rrd_out = (outputs[k] for k in (".json", ".png", ".csv", ".rrd"))
    for out in (json_out, csv_out):
        if out is not None:
            typer.echo(f"wrote {curve.save(out, numerical=sweeps)}")
    if rrd_out is not None:
        from ..sinks import write_response_rrd

        atlas = _walk(res, vary, curve)
        write_atomic(rrd_out, lambda tmp: write_response_rrd(tmp, curve, res.mode_names, sweeps, doc, atlas))
    if png_out is not None:
        from ..plots import response_png

        title = f"{model_id}: response to {vary}"
        write_atomic(png_out, lambda tmp: response_png(tmp, curve, res.mode_names, sweeps, title))
