"""The CLI as a user meets it: tables, files, and one-line errors with exit code 2 for bad input
(nothing written), exit 1 with the partial run written when a run diverges."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

CLI = [sys.executable, "-m", "pendviz"]


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*CLI, *args], capture_output=True, text=True, cwd=cwd, timeout=300)


def test_models_lists_every_id() -> None:
    out = run("models")
    assert out.returncode == 0
    for model_id in ("trbp", "triple-pendulum", "series-springs", "spring-pendulum", "duffing"):
        assert model_id in out.stdout


def test_models_derives_nothing_and_show_compiles_nothing(tmp_path: Path) -> None:
    """On an empty cache, `models` lists from the declarations (no derivation written, 13.6 s
    before) and `show` derives one model but imports no numba and no scipy."""
    import os

    env = {**os.environ, "PENDVIZ_CACHE_DIR": str(tmp_path / "cache")}
    code = (
        "import sys; from pendviz.cli import app; sys.argv = ['pendviz', '{verb}'{args}]\n"
        "try:\n    app()\nexcept SystemExit:\n    pass\n"
        "print('MODULES', 'numba' in sys.modules, 'scipy' in sys.modules, 'pendviz.mechanics._derive' in sys.modules)"
    )
    listing = subprocess.run([sys.executable, "-c", code.format(verb="models", args="")], env=env,
                             capture_output=True, text=True, timeout=300)  # fmt: skip
    assert listing.returncode == 0, listing.stderr
    assert "rotating-spring-pendulum" in listing.stdout
    assert listing.stdout.split("MODULES")[1].split() == ["False", "False", "False"]
    assert not any((tmp_path / "cache").glob("*.json")), "listing derived a model"
    show = subprocess.run([sys.executable, "-c", code.format(verb="show", args=", 'duffing'")], env=env,
                          capture_output=True, text=True, timeout=300)  # fmt: skip
    assert show.returncode == 0, show.stderr
    assert show.stdout.split("MODULES")[1].split()[:2] == ["False", "False"]


def test_show_prints_parameters_frequencies_equations_and_errata() -> None:
    out = run("show", "trbp")
    assert out.returncode == 0, out.stderr
    text = out.stdout
    assert "0.413883" in text and "0.499451" in text and "0.946581" in text
    assert "assumed" in text and "M[psi1,psi1]" in text and "f[psi3]" in text
    assert "errata" in text and "S₂" in text


def test_simulate_writes_csv_with_header(tmp_path: Path) -> None:
    out_file = tmp_path / "run.csv"
    out = run(
        "simulate",
        "triple-pendulum",
        "--t-end",
        "1",
        "--dt",
        "0.1",
        "--set",
        "a=0.01",
        "--ic",
        "phi1=0.2",
        "--out",
        str(out_file),
    )
    assert out.returncode == 0, out.stderr
    header = out_file.read_text().splitlines()[0]
    assert header == "t,phi1,phi2,phi3,phi1_dot,phi2_dot,phi3_dot"
    data = np.loadtxt(out_file, delimiter=",", skiprows=1)
    assert data.shape == (11, 7) and data[0, 1] == 0.2


def test_simulate_writes_npz_matching_the_api(tmp_path: Path) -> None:
    import pendviz

    out_file = tmp_path / "run.npz"
    out = run("simulate", "duffing", "--t-end", "2", "--dt", "0.01", "--method", "rk4", "--out", str(out_file))
    assert out.returncode == 0, out.stderr
    data = np.load(out_file)
    ref = pendviz.simulate(pendviz.load_model("duffing"), t_end=2.0, dt=0.01, method="rk4")
    np.testing.assert_array_equal(data["y"], ref.y)
    assert list(data["names"]) == ["x", "x_dot"]


BAD = [
    (["simulate", "trbq", "--t-end", "1"], "unknown model 'trbq'; did you mean 'trbp'?"),
    (["simulate", "trbp", "--t-end", "1", "--set", "B9=1"], "unknown parameter of trbp 'B9'"),
    (["simulate", "trbp", "--t-end", "1", "--set", "B1=abc"], "B1='abc' is not a number"),
    (["simulate", "trbp", "--t-end", "1", "--set", "B1=inf"], "not finite"),
    (["simulate", "trbp", "--t-end", "1", "--set", "B1"], "not of the form name=value"),
    (["simulate", "triple-pendulum", "--t-end", "1", "--set", "m1=-2"], "m1=-2 is out of range; allowed: > 0"),
    (["simulate", "series-springs", "--t-end", "1", "--set", "k2=0"], "k2=0 is out of range"),
    (["simulate", "trbp", "--t-end", "1", "--ic", "psi9=1"], "unknown state variable of trbp 'psi9'"),
    (["simulate", "trbp", "--t-end", "1", "--ic", "psi1=x"], "is not a number"),
    (["simulate", "trbp", "--t-end", "-1"], "--t-end"),
    (["simulate", "trbp", "--t-end", "1", "--method", "euler"], "unknown method 'euler'"),
    (["simulate", "trbp", "--t-end", "1", "--method", "rk4"], "needs a step"),
    (["show", "spring-pendlum"], "did you mean 'spring-pendulum'"),
]


@pytest.mark.parametrize(("args", "message"), BAD, ids=[" ".join(a[1:]) for a, _ in BAD])
def test_bad_input_one_line_exit_2_nothing_written(tmp_path: Path, args: list[str], message: str) -> None:
    target = tmp_path / "out.csv"
    full = [*args, "--out", str(target)] if args[0] == "simulate" else args
    out = run(*full)
    assert out.returncode == 2, (out.stdout, out.stderr)
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert message in lines[0]
    assert "Traceback" not in out.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("out_name", "message"),
    [("run.txt", "unknown format"), ("missing/run.csv", "does not exist"), ("adir.csv", "is a directory")],
)
def test_bad_output_paths(tmp_path: Path, out_name: str, message: str) -> None:
    (tmp_path / "adir.csv").mkdir()
    out = run("simulate", "duffing", "--t-end", "1", "--out", str(tmp_path / out_name))
    assert out.returncode == 2 and message in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir.csv"]


def test_unwritable_folder() -> None:
    """A folder the user cannot write: one line, exit 2. As root (who may write anywhere) the
    command runs as the unprivileged user 'nobody' through setpriv."""
    import os
    import shutil
    import tempfile

    base = Path(tempfile.mkdtemp(prefix="pendviz-ro-"))
    try:
        base.chmod(0o755)
        folder = base / "ro"
        folder.mkdir(mode=0o555)
        cmd = [*CLI, "simulate", "duffing", "--t-end", "1", "--out", str(folder / "x.csv")]
        env = dict(os.environ)
        if os.geteuid() == 0:
            if not shutil.which("setpriv"):
                pytest.skip("root without setpriv cannot be refused a write")
            cmd = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", *cmd]
            env["PENDVIZ_CACHE_DIR"] = str(base / "cache")
            (base / "cache").mkdir(mode=0o777)
            (base / "cache").chmod(0o777)
            probe = subprocess.run([*cmd[:4], sys.executable, "-c", "import pendviz"], capture_output=True, env=env)
            if probe.returncode != 0:
                pytest.skip("user 'nobody' cannot read this checkout's Python environment")
        out = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
        assert out.returncode == 2, out.stderr
        assert "not writable" in out.stderr and len(out.stderr.strip().splitlines()) == 1
        assert list(folder.iterdir()) == []
    finally:
        shutil.rmtree(base, ignore_errors=True)


def test_diverging_run_writes_what_it_computed_and_exits_1(tmp_path: Path) -> None:
    out_file = tmp_path / "escape.csv"
    out = run(
        "simulate",
        "duffing",
        "--t-end",
        "100",
        "--dt",
        "0.01",
        "--set",
        "alpha=-1",
        "--set",
        "F=1",
        "--out",
        str(out_file),
    )
    assert out.returncode == 1
    assert "diverged" in out.stderr and "t = " in out.stderr and "Traceback" not in out.stderr
    data = np.loadtxt(out_file, delimiter=",", skiprows=1)
    assert 10 < data.shape[0] < 10001 and np.all(np.isfinite(data))


def test_help_teaches_with_examples() -> None:
    out = run("simulate", "--help")
    assert out.returncode == 0 and "pendviz simulate trbp" in out.stdout


def test_out_as_a_folder_writes_inside_it(tmp_path: Path) -> None:
    """`record --out DIR/` (a new folder) and `--out DIR` (an existing one) write DIR/MODEL.rrd and
    DIR/MODEL.mcap, not DIR.rrd beside the folder; a plain stem still names the files."""
    (tmp_path / "old").mkdir()
    for out, where in (("new/", tmp_path / "new"), ("old", tmp_path / "old"), ("stem", tmp_path)):
        done = run("record", "duffing", "--t-end", "1", "--out", out, cwd=tmp_path)
        assert done.returncode == 0, done.stderr
        names = ("duffing.rrd", "duffing.mcap") if where != tmp_path else ("stem.rrd", "stem.mcap")
        assert all((where / n).is_file() for n in names), sorted(p.name for p in where.iterdir())
    assert not (tmp_path / "new.rrd").exists() and not (tmp_path / "old.rrd").exists()


def test_every_written_file_is_named(tmp_path: Path) -> None:
    """Each output of a command is named on stdout ("wrote FILE"), PNG included."""
    files = {s: tmp_path / f"curve{s}" for s in (".json", ".csv", ".png")}
    done = run(
        "frequency-response", "duffing", "--vary", "Omega", "--range", "0.95:1.1:40",
        *[a for s, p in files.items() for a in (f"--{s[1:]}", str(p))],
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    for p in files.values():
        assert p.is_file() and f"wrote {p}" in done.stdout


def _at_80_columns(*args: str, columns: int = 80) -> str:
    import os

    out = subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=300,
                         env={**os.environ, "COLUMNS": str(columns)})  # fmt: skip
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_help_lists_every_verb_with_one_whole_sentence() -> None:
    """`pendviz --help` at 80 columns: each verb with a one-sentence summary (it showed the first
    paragraph of the docstring, broken at the docstring's own line ends); no line over 80."""
    from pendviz.cli import COMMANDS

    text = _at_80_columns("--help")
    flat = " ".join(line.strip(" │") for line in text.splitlines())
    for name, _, summary in COMMANDS:
        assert summary[0].isupper() and summary.endswith(".") and summary.count(". ") == 0, summary
        assert " ".join(summary.split()) in " ".join(flat.split()), name
    assert max(len(line) for line in text.splitlines()) <= 80


@pytest.mark.parametrize("args", [("models",), ("show", "trbp"), ("show", "series-springs"),
                                  ("resonances", "spring-pendulum")])  # fmt: skip
def test_tables_at_80_columns_cut_nothing(args: tuple[str, ...]) -> None:
    """Every cell whole in an 80-column terminal (ids, units and provenance were cut with …)."""
    text = _at_80_columns(*args)
    assert "…" not in text
    if args[0] == "show":
        assert "printed" in text and "per unit" in text or "rad/s" in text


def test_every_verbs_help_is_whole_at_80_columns() -> None:
    from pendviz.cli import COMMANDS

    for name, _, _ in COMMANDS:
        text = _at_80_columns(name, "--help")
        assert "…" not in text and f"pendviz {name} [OPTIONS]" in text, name


def test_every_verbs_help_shows_its_text_as_written() -> None:
    """In a wide terminal each prose paragraph of a verb's docstring is one line of its --help (a
    later paragraph broke at the docstring's line ends, mid-sentence), each example and option help
    as written: Rich markup ate ``[x]`` from ``-r 'Omega ≈ ω[x]'`` and from the -r help's
    ``'ω[u] = 2·ω[theta]'``."""
    import inspect

    from pendviz.cli import COMMANDS

    for name, command, _ in COMMANDS:
        text = _at_80_columns(name, "--help", columns=4000)
        lines = [line.strip(" │") for line in text.splitlines()]
        flat = " ".join(" ".join(lines).split())
        for paragraph in inspect.cleandoc(command.__doc__ or "").split("\n\n"):
            rows = paragraph.splitlines()
            if any(row.startswith(" ") for row in rows):
                assert all(row.strip() in lines for row in rows if row.strip()), (name, rows)
            else:
                assert " ".join(" ".join(rows).split()) in lines, (name, paragraph)
        for parameter in inspect.signature(command).parameters.values():
            helped = getattr(parameter.default, "help", None)
            if helped:
                assert " ".join(helped.split()) in flat, (name, helped)


def test_the_verbs_that_prestart_a_derivation_are_those_taking_a_model() -> None:
    """On an empty cache the command line starts deriving the model named after these verbs
    before its own imports: exactly the verbs whose first argument is a model, never for --help."""
    import inspect

    from pendviz.cli import COMMANDS, MODEL_VERBS, _model_argument

    def first(command) -> list[str]:  # type: ignore[no-untyped-def]  (typer's context parameter is not an argument)
        return [p for p in inspect.signature(command).parameters if p != "ctx"][:1]

    taking = {name for name, command, _ in COMMANDS if first(command) == ["model"]}
    assert MODEL_VERBS == taking
    assert _model_argument(["record", "trbp", "--t-end", "5"]) == "trbp"
    assert _model_argument(["show", "my.py:MINE"]) == "my.py:MINE"
    for argv in (["models"], ["record"], ["record", "--t-end", "5", "trbp"], ["show", "trbp", "--help"], ["view", "x"]):
        assert _model_argument(argv) is None, argv


def test_a_range_far_from_the_models_value_is_analysed_inside_it() -> None:
    """frequency-response of Duffing's 1/3 subharmonic over Ω in [2.95, 3.3] without --set Omega:
    the slow flow is derived at the range's middle and says so (at the model's Ω = 1 the primary
    resonance was exact: the command refused with an error about an undeclared resonance)."""
    done = run("frequency-response", "duffing", "--set", "mu=0.005", "--set", "alpha=0.2", "--set", "F=1.5",
               "-r", "Omega ≈ 3·ω[x]", "--vary", "Omega", "--range", "2.95:3.3:40")  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "multiple scales at Omega = 3.125, the range's middle" in done.stderr
    assert "fold at Omega = 3.043" in done.stdout


def test_the_sweeps_say_where_they_measure_each_coordinate(tmp_path: Path) -> None:
    """frequency-response --numerical of the 2:1 elastic pendulum measures the swing at Ω/2 (its
    mode's response), says so on stderr and in the JSON, and the swing's sweep amplitudes are
    those of a swinging pendulum (they read ≈ 0 at Ω)."""
    out = tmp_path / "ep.json"
    done = run("frequency-response", "elastic-pendulum", "--set", "F=0.1", "--set", "cu=0.1", "--set", "ctheta=0.02",
               "--set", "Omega=5.4249", "-r", "2·ω[theta] ≈ ω[u]", "-r", "Omega ≈ ω[u]", "--order", "2",
               "--vary", "Omega", "--range", "5.35:5.5:6", "--numerical", "--json", str(out))  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "the sweeps measure theta at Omega·1/2" in done.stderr
    doc = json.loads(out.read_text())
    up = doc["numerical"]["up"]
    assert up["measured_at"] == {"theta": "1/2", "u": "1"}
    assert min(up["amplitudes"]["theta"]) > 0.1
