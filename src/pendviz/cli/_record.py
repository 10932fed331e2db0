"""``pendviz record`` and ``pendviz replay``."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer
from rich.progress import BarColumn, TextColumn, TimeRemainingColumn

from ..files import json_text
from ..models import load_model
from ..replay import contents
from ..solve import FAILED, INTERRUPTED

if TYPE_CHECKING:
    from ..models import Model
    from ..record import RecordResult

from ._common import (
    ATOL_OPTION,
    EXIT_RUN_FAILED,
    IC_OPTION,
    MAX_SAMPLES_OPTION,
    MAX_STEPS_OPTION,
    METHOD_OPTION,
    MODEL_HELP,
    ORBIT_OPTION,
    ORDER_OPTION,
    RESONANCE_OPTION,
    RTOL_OPTION,
    SET_OPTION,
    TRUNCATE_OPTION,
    declared_resonances,
    fail,
    initial_state,
    parse_assignments,
    progress_bar,
    user_errors,
)

OUT_OPTION = typer.Option(
    None,
    "--out",
    help="Output stem: writes STEM.rrd and STEM.mcap; a folder (DIR/ or an existing one) gets DIR/MODEL.rrd and "
    "DIR/MODEL.mcap. Default recordings/MODEL.",
)


def record_command(
    ctx: typer.Context,
    model: str = typer.Argument(..., help=MODEL_HELP),
    t_end: float = typer.Option(
        None, "--t-end", help="Final time (s, or τ). Default: ten periods of the slowest mode."
    ),
    dt: float = typer.Option(None, "--dt", help="Sample interval (default 1/fps); the fixed step for --method rk4."),
    set_: list[str] = SET_OPTION,
    truncate: int = TRUNCATE_OPTION,
    ic: list[str] = IC_OPTION,
    method: str = METHOD_OPTION,
    rtol: float = RTOL_OPTION,
    max_samples: int = MAX_SAMPLES_OPTION,
    max_steps: int = MAX_STEPS_OPTION,
    atol: float = ATOL_OPTION,
    out: str = OUT_OPTION,
    rrd: bool = typer.Option(True, "--rrd/--no-rrd", help="Write the Rerun recording."),
    mcap: bool = typer.Option(True, "--mcap/--no-mcap", help="Write the MCAP log."),
    fps: float = typer.Option(
        30.0, "--fps", help="Display rate for springs, trails and arrows (frames per model second)."
    ),
    asymptotic: bool = typer.Option(
        False,
        "--asymptotic",
        help="Add the multiple-scales approximate solution as an "
        "overlay (series, modal amplitudes, ghost bodies) and print its accuracy.",
    ),
    resonance: list[str] = RESONANCE_OPTION,
    order: int = ORDER_OPTION,
    orbit: str = ORBIT_OPTION,
) -> None:
    """Simulate MODEL and record it as a Rerun recording (.rrd) and an MCAP log (.mcap).

    Open the files with `rerun recordings/trbp.rrd` or in Foxglove (File > Open). Ctrl-C stops the
    run and keeps valid files with everything computed so far.

    Examples:
      pendviz record trbp
      pendviz record triple-pendulum --t-end 30 --set a=0.05 --set Omega=2
      pendviz record elastic-pendulum --asymptotic --t-end 60
      pendviz record duffing --orbit periodic.json:0:120
    """
    with user_errors():
        if not (rrd or mcap):
            fail("nothing to write: --no-rrd and --no-mcap together")
        m, ghost = model_and_ghost(model, orbit, set_, asymptotic, truncate)
        y0 = initial_state(m, parse_assignments(ic, "--ic"))
        if t_end is not None and (not math.isfinite(t_end) or t_end <= 0):
            fail(f"--t-end {t_end!r} is out of range; allowed: finite and > 0")
        overlay = run_overlay(m, ghost, asymptotic, resonance, order)
        options: dict[str, Any] = dict(
            out=out,
            rrd=rrd,
            mcap=mcap,
            dt=dt,
            fps=fps,
            y0=y0,
            method=method,
            rtol=rtol,
            atol=atol,
            max_samples=max_samples,
            max_steps=max_steps,
            writer=ctx.obj,  # the Rerun writer process main() started (or None)
        )
        result = _record_with_progress(m, t_end, overlay, options)
    _report(result, order)


def run_overlay(m: Model, ghost: Any, asymptotic: bool, resonance: list[str] | None, order: int) -> Any:
    """The run's overlay from the command's options: the orbit's ghost (``--orbit``), the
    multiple-scales analysis (``--asymptotic``, its warnings printed), or None."""
    if not asymptotic:
        if resonance:
            fail("--resonance needs --asymptotic")
        return ghost
    from ..asymptotics import asymptotic as analyse

    analysis = analyse(m, resonances=declared_resonances(resonance), order=order)
    for w in analysis.warnings:
        typer.echo(f"warning: {w}", err=True)
    return analysis


def model_and_ghost(
    model: str, orbit: str | None, set_: list[str] | None, asymptotic: bool, truncate: int | None
) -> tuple[Model, Any]:
    if orbit is None:
        return load_model(model, truncate=truncate, **parse_assignments(set_, "--set")), None
    if set_ or asymptotic:
        fail("--orbit sets the parameters and the overlay; allowed without --set and --asymptotic")
    return orbit_ghost(model, orbit, truncate)


def orbit_ghost(model: str, orbit: str, truncate: int | None) -> tuple[Model, Any]:
    """The model at the orbit's parameters and the orbit as a ghost, from FILE.json:BRANCH:INDEX."""
    from ..periodic import OrbitOverlay, orbit_from_json

    path, _, rest = orbit.rpartition(":")
    path, _, branch = path.rpartition(":")
    try:
        b, k = int(branch), int(rest)
    except ValueError:
        fail(f"--orbit {orbit!r} is not FILE.json:BRANCH:INDEX; allowed: e.g. periodic.json:0:120")
    try:
        doc = json.loads(Path(path).read_text())
    except (OSError, ValueError) as e:
        fail(f"--orbit: cannot read {path!r} as JSON ({type(e).__name__})")
    if doc.get("model") != model:
        fail(f"--orbit: {path} holds orbits of {doc.get('model')!r}, not {model!r}")
    parameters, state, period, label = orbit_from_json(doc, b, k)
    m = load_model(model, truncate=truncate, **parameters)
    return m, OrbitOverlay(m, state, period, label)


def _record_with_progress(m: Model, t_end: float | None, overlay: Any, options: dict) -> RecordResult:  # type: ignore[type-arg]
    from ..record import default_t_end, record

    horizon = t_end if t_end is not None else default_t_end(m)
    with progress_bar(
        TextColumn(f"[bold]record {m.id}"), BarColumn(), TextColumn("t = {task.fields[t]:.4g}"), TimeRemainingColumn()
    ) as progress:
        task = progress.add_task("run", total=horizon, t=0.0)
        return record(
            m, t_end=horizon, overlay=overlay, progress=lambda t: progress.update(task, completed=t, t=t), **options
        )


def _report(result: RecordResult, order: int) -> None:
    """What was written, the overlay's accuracy, and the exit code of a failed or interrupted run."""
    if result.paths:
        typer.echo(
            f"wrote {', '.join(str(p) for p in result.paths)}: {result.samples} samples, "
            f"t = 0 .. {result.t_last:g} ({result.message})"
        )
    if result.layout is not None:
        typer.echo(f"wrote {result.layout} (Foxglove: Layouts > Import from file, then open the .mcap)")
    if result.accuracy:
        from ..asymptotics import OVERLAY_TOLERANCE, VALIDITY_LIMIT

        typer.echo(f"asymptotic overlay (order {order}) against the run, t = 0 .. {result.t_last:g}:")
        for c, v in result.accuracy.items():
            typer.echo(
                f"  {c}: rms error {v['rms']:.3g}, max error {v['max']:.3g} "
                f"({v['relative_max']:.1%} of the half-range {v['amplitude']:.3g})"
            )
        if result.validity is not None:
            typer.echo(
                f"  validity ρ up to {result.validity:.3g} (believable below {VALIDITY_LIMIT:g}: "
                "last order kept and nonlinear slow-flow rate against the first-order motion)"
            )
        worst = max(v["relative_max"] for v in result.accuracy.values())
        if worst > OVERLAY_TOLERANCE:
            typer.echo(
                f"warning: the overlay misses the run by {worst:.0%} of its amplitude (over {OVERLAY_TOLERANCE:.0%}): "
                "the motion is too large for the expansion, or a resonance is not declared (see `pendviz resonances`)",
                err=True,
            )
        if result.validity is not None and result.validity >= VALIDITY_LIMIT:
            typer.echo(
                f"warning: the overlay leaves the validity of its expansion (ρ up to {result.validity:.3g} ≥ "
                f"{VALIDITY_LIMIT:g}): do not trust it there",
                err=True,
            )
    beside = next((p for p in result.paths if p.stem.endswith((".failed", ".interrupted"))), None)
    kept = f", beside the older {beside.with_name(beside.stem.rsplit('.', 1)[0])}.* (kept)" if beside else ""
    if result.status == FAILED:
        where = f"; recorded up to there in {', '.join(str(p) for p in result.paths)}{kept}" if result.paths else ""
        fail(f"{result.message}{where}", EXIT_RUN_FAILED)
    if result.status == INTERRUPTED:
        code = 143 if "SIGTERM" in result.message else 130
        files = ", ".join(str(p) for p in result.paths)
        done = f"{files} hold everything computed so far{kept}" if result.paths else "no file written, older ones kept"
        fail(f"{result.message}; {done}", code)


def replay_command(
    file: Path = typer.Argument(..., help="A .rrd or .mcap written by `pendviz record`."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
) -> None:
    """Summarize a recording: model, parameters, duration, frames, entities or channels, and any
    recovery of a truncated file.

    Example: pendviz replay recordings/trbp.mcap
    """
    import warnings

    from ..replay import load

    with user_errors(), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = load(file)
        contents = _contents(file)
    summary = {
        "file": str(file),
        "model": run.model_id,
        "parameters": run.parameters,
        "samples": len(run),
        "t_start": float(run.t[0]) if len(run) else None,
        "t_end": float(run.t[-1]) if len(run) else None,
        "state": list(run.names),
        "method": run.method,
        "recovered": run.extra.get("recovered", False),
        "version": run.extra.get("version", ""),
        "contents": contents,
    }
    if as_json:
        typer.echo(json_text(summary))
        return
    typer.echo(
        f"{file}: model {run.model_id}, {len(run)} samples, t = {summary['t_start']:g} .. {summary['t_end']:g}"
        if len(run)
        else f"{file}: model {run.model_id}, no samples"
    )
    typer.echo("parameters: " + ", ".join(f"{k}={v:g}" for k, v in run.parameters.items()))
    typer.echo(f"state: {', '.join(run.names)}; method {run.method}; pendviz {summary['version']}")
    typer.echo(("channels" if file.suffix == ".mcap" else "entities") + ":")
    for name, count in contents.items():
        typer.echo(f"  {name}: {count}")
    if summary["recovered"]:
        typer.echo("recovered: the file had no footer (writer killed); this is what it held")


def _contents(file: Path) -> dict[str, int]:
    return dict(sorted(contents(file).items()))
