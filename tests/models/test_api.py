"""The public model API: ids, metadata, parameter validation, and fast cached loading."""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz.errors import InputError

EXPECTED = {
    "trbp": (
        ("psi1", "psi2", "psi3"),
        "B1 B2 B3 N1 N2 N3 M1 M2 M3 S1 S2 w wt C1 C2 C3 mu1 mu2 f1 f2 f3 sigma1 sigma2 sigma3",
    ),
    "triple-pendulum": (("phi1", "phi2", "phi3"), "m1 m2 m3 l1 l2 l3 g a Omega M0 Omega1 F0 Omega2 c1 c2 c3"),
    "series-springs": (("x1", "x2", "phi"), "m l1 l2 k1 k2 kn1 kn2 c1 c2 a b omega g Fr Wr Ft Wt M0 WM m1"),
    "spring-pendulum": (("xi", "phi", "gamma"), "alpha w2 w3 s c1 c2 c3 f1 f2 f3 p1 p2 p3"),
    "rotating-spring-pendulum": (("rho", "phi1", "phi2"), "m g J1 J2 J3 ell k a omega h"),
    "duffing": (("x",), "mu omega0 alpha alpha2 F Omega"),
    "elastic-pendulum": (("u", "theta"), "m k L g cu ctheta F Omega"),
}


def test_model_ids() -> None:
    assert pendviz.model_ids() == list(EXPECTED)


def test_models_is_the_package_and_its_old_call_still_lists_with_a_warning() -> None:
    """``pendviz.models`` is the subpackage (no longer also a function); calling it, the old
    spelling, still answers ``model_ids()`` and says it is deprecated."""
    import types

    import pendviz.models

    assert isinstance(pendviz.models, types.ModuleType) and pendviz.models.load_model is pendviz.load_model
    with pytest.warns(DeprecationWarning, match="use pendviz.model_ids"):
        assert pendviz.models() == pendviz.model_ids()


def test_coordinates_parameters_and_metadata(model_id: str) -> None:
    """Each model has MODELS.md's coordinate order and parameter names, with full metadata."""
    m = pendviz.load_model(model_id)
    coords, params = EXPECTED[model_id]
    assert m.id == model_id and m.coordinates == coords
    assert set(params.split()) <= set(m.parameters)
    for name, info in m.parameter_info.items():
        assert info.unit and info.provenance in ("printed", "garbled", "assumed", "derived")
        assert m.parameters[name] == info.default
    assert m.description and m.reference and m.title
    y0 = m.default_initial_state()
    assert y0.shape == (m.state_size,) and np.all(np.isfinite(m.rhs(0.0, y0)))
    assert math.isfinite(m.energy(0.0, y0))


def test_default_initial_states_are_the_papers() -> None:
    np.testing.assert_array_equal(pendviz.load_model("trbp").default_initial_state(), [1e-4, 2e-4, 0.3, 0, 1e-5, 0])
    np.testing.assert_array_equal(
        pendviz.load_model("spring-pendulum").default_initial_state(), [0.04, 0.04, 0.004, 0, 0, 0]
    )
    y = pendviz.load_model("rotating-spring-pendulum").default_initial_state()
    np.testing.assert_allclose(y[:3], [3.001, 1.3948906 + 0.1, 1.3948906 + 0.01], atol=1e-6)
    assert pendviz.load_model("series-springs").state_names == ("x1", "x2", "phi", "s_dot", "phi_dot")


def test_provenance_follows_models_md() -> None:
    tp = pendviz.load_model("triple-pendulum").parameter_info
    assert tp["Omega"].provenance == "garbled" and tp["a"].provenance == "garbled"
    assert tp["Omega1"].provenance == "assumed" and tp["m1"].provenance == "printed"
    tr = pendviz.load_model("trbp").parameter_info
    assert tr["wt"].provenance == tr["S1"].provenance == tr["S2"].provenance == "assumed"
    assert all(p.provenance == "assumed" for p in pendviz.load_model("series-springs").parameter_info.values())


def test_trbp_frequency_aliases() -> None:
    """P1..P3 may be given instead of the detunings."""
    m = pendviz.load_model("trbp", P2=0.5)
    assert abs(m.parameters["sigma2"] - (0.5 - 0.4062)) < 1e-15
    assert abs(m.derived["P2"] - 0.5) < 1e-15


@pytest.mark.parametrize(
    ("model_id", "overrides", "match"),
    [
        ("trbq", {}, "did you mean 'trbp'"),
        ("trbp", {"B9": 1.0}, "unknown parameter"),
        ("trbp", {"B1": "abc"}, "not a number"),
        ("trbp", {"B1": float("inf")}, "not finite"),
        ("triple-pendulum", {"m1": -1.0}, r"m1=-1 is out of range; allowed: > 0"),
        ("triple-pendulum", {"l2": 0.0}, "out of range"),
        ("series-springs", {"k1": 0.0}, "out of range"),
        ("trbp", {"N3": 0.01}, "inconsistent"),
        ("spring-pendulum", {"s": 5.0}, "radius of gyration"),
    ],
)
def test_bad_values_are_refused_with_a_clear_message(model_id: str, overrides: dict, match: str) -> None:
    with pytest.raises(pendviz.InputError, match=match):
        pendviz.load_model(model_id, **overrides)


def test_cached_load_does_not_import_sympy() -> None:
    """After the first derivation, import + load reads generated code only (no sympy import)."""
    pendviz.load_model("triple-pendulum")  # make sure the cache is filled
    code = (
        "import sys, pendviz; m = pendviz.load_model('triple-pendulum'); m.rhs(0.0, m.default_initial_state()); "
        "print('sympy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=os.environ)
    assert out.stdout.strip() == "False"


def test_damaged_cache_is_rederived(tmp_path, monkeypatch) -> None:
    """A truncated cache file is derived again instead of breaking the load."""
    monkeypatch.setenv("PENDVIZ_CACHE_DIR", str(tmp_path))
    from pendviz.mechanics import build
    from pendviz.models import definition

    build(definition("duffing"))
    for f in tmp_path.glob("duffing-*.py"):
        f.write_text("def mass(:\n")
    c = build(definition("duffing"))
    assert "def accel" in c.source


@pytest.mark.parametrize("mid", pendviz.model_ids())
def test_each_model_cites_its_paper_not_a_file(mid: str) -> None:
    """A citation a reader can use: a title or quoted abstract, never a path of pendviz's sources
    (the seed files are no user's), in `show`, the model page and the recordings' properties."""
    import re

    m = pendviz.load_model(mid)
    assert not re.search(r"seeds?/|\.txt|\.\./", m.reference), m.reference
    assert "'" in m.reference or "Nayfeh" in m.reference  # a title or the printed words, quoted
    page = (Path(__file__).parents[2] / "docs" / "models" / f"{mid}.md").read_text()
    assert f"Reference: {m.reference}" in page
    shown = subprocess.run([sys.executable, "-m", "pendviz", "show", mid], capture_output=True, text=True).stdout
    assert " ".join(m.reference.split()[:6]) in " ".join(shown.split())


def test_recordings_carry_the_citation(tmp_path: Path) -> None:
    """The citation travels with the data: it is in both files' run description."""
    from pendviz.record import record

    m = pendviz.load_model("trbp")
    record(m, t_end=1.0, out=tmp_path / "r")
    for suffix in (".rrd", ".mcap"):
        assert pendviz.replay.load(tmp_path / f"r{suffix}").extra["reference"] == m.reference


@pytest.mark.parametrize("model_id", pendviz.model_ids())
def test_with_parameter_binds_exactly_what_with_parameters_binds(model_id: str) -> None:
    """The continuation's fast rebinding of one parameter: the same values, derived values and
    kernel parameters as the general path (the same right-hand side to the last bit), the same
    error for a value out of range; truncated variants (derived equilibria) included."""
    variants = [pendviz.load_model(model_id)]
    if model_id == "duffing":
        variants.append(pendviz.load_model("trbp", truncate=3))
    for model in variants:
        for name, value in model.parameters.items():
            for v in (value * 1.01 + 1e-3, -1e9):
                try:
                    general = model.with_parameters(**{name: v})
                except InputError as e:
                    with pytest.raises(InputError, match=re.escape(str(e))):
                        model.with_parameter(name, v)
                    continue
                fast = model.with_parameter(name, v)
                assert fast.parameters == general.parameters and fast.derived == general.derived
                assert fast.parameter_values == general.parameter_values
                y = general.default_initial_state() + 0.05  # a junction's mass may switch its state form
                assert np.array_equal(fast.rhs(0.3, y), general.rhs(0.3, y), equal_nan=True)
