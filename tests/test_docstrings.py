"""The public face documents itself: every function exported by ``pendviz`` and by its
``continuation``, ``record``, ``replay``, ``periodic``, ``steady``, ``chaos``, ``startup``,
``files``, ``notebook``, ``plots``, ``sinks``, ``viewer``, ``errors``, ``models``,
``mechanics``, ``solve``, ``asymptotics`` and ``scene`` packages and ``lazy`` (every one but
``cli``, whose functions' docstrings are the verbs' --help) has a numpydoc docstring with a
Parameters section and a Returns (or Yields) section, as the docs site's API reference renders
them; every result class those functions return names each of its fields in an Attributes
section; and every exported class says how it is made or what it holds (a Parameters, Attributes
or, for a protocol, Methods section), a dataclass with each of its public fields."""

from __future__ import annotations

import inspect

import pytest

import pendviz
import pendviz.asymptotics
import pendviz.chaos
import pendviz.continuation
import pendviz.errors
import pendviz.files
import pendviz.lazy
import pendviz.mechanics
import pendviz.models
import pendviz.notebook
import pendviz.periodic
import pendviz.plots
import pendviz.record
import pendviz.replay
import pendviz.scene
import pendviz.sinks
import pendviz.solve
import pendviz.startup
import pendviz.steady
import pendviz.viewer

DOCUMENTED = (
    pendviz, pendviz.continuation, pendviz.record, pendviz.replay, pendviz.periodic, pendviz.steady,
    pendviz.chaos, pendviz.startup, pendviz.files, pendviz.notebook, pendviz.plots, pendviz.sinks, pendviz.viewer,
    pendviz.errors, pendviz.models, pendviz.mechanics, pendviz.solve, pendviz.asymptotics, pendviz.scene,
    pendviz.lazy,
)  # fmt: skip


def _functions(module: object) -> list[tuple[str, object]]:
    names = getattr(module, "__all__", None) or [n for n in dir(module) if not n.startswith("_")]
    out = []
    for name in names:
        value = getattr(module, name)
        if inspect.isfunction(value) and inspect.signature(value).parameters:
            out.append((f"{module.__name__}.{name}", value))  # type: ignore[attr-defined]
    return out


@pytest.mark.parametrize(
    ("name", "function"),
    [f for module in DOCUMENTED for f in _functions(module)],
    ids=lambda v: v if isinstance(v, str) else "",
)
def test_a_public_function_says_its_parameters_and_what_it_returns(name: str, function: object) -> None:
    doc = inspect.getdoc(function) or ""
    assert "Parameters\n----------" in doc, f"{name}: no Parameters section"
    assert "Returns\n-------" in doc or "Yields\n------" in doc, f"{name}: no Returns section"


RESULTS = (
    pendviz.Trajectory, pendviz.Linearization, pendviz.periodic.PeriodicCurve, pendviz.periodic.PeriodicBranch,
    pendviz.periodic.OrbitPoint, pendviz.periodic.Bifurcation, pendviz.periodic.Comparison, pendviz.periodic.Backbone,
    pendviz.periodic.Backbones, pendviz.steady.ResponseCurve, pendviz.steady.Branch, pendviz.steady.Point,
    pendviz.steady.FixedPoint, pendviz.steady.Stability, pendviz.steady.Sweep, pendviz.steady.BifurcationSet,
    pendviz.steady.SetCurve, pendviz.chaos.Basins, pendviz.chaos.Attractor, pendviz.chaos.Bifurcation,
    pendviz.chaos.Lyapunov, pendviz.record.RecordResult, pendviz.record.StreamResult, pendviz.record.Atlas,
    pendviz.record.AtlasOrbit,
)  # fmt: skip
"""The classes the public functions return: what a user reads their answers from."""


@pytest.mark.parametrize("cls", RESULTS, ids=lambda c: c.__name__)
def test_a_result_class_names_every_field_in_an_attributes_section(cls: type) -> None:
    """Its numpydoc Attributes section names each of its fields (the docs site renders it as a table)."""
    import dataclasses

    doc = inspect.getdoc(cls) or ""
    assert "Attributes\n----------" in doc, f"{cls.__name__}: no Attributes section"
    section = doc.split("Attributes\n----------", 1)[1]
    named = {
        n.strip()
        for line in section.splitlines()
        if line and not line.startswith(" ")
        for n in line.split(":")[0].split(",")
    }
    missing = [f.name for f in dataclasses.fields(cls) if f.name not in named]  # type: ignore[arg-type]
    assert not missing, f"{cls.__name__}: fields not in its Attributes section: {missing}"


def _classes() -> list[tuple[str, type]]:
    seen: dict[type, str] = {}
    for module in DOCUMENTED:
        for name in getattr(module, "__all__", None) or [n for n in dir(module) if not n.startswith("_")]:
            value = getattr(module, name)
            if inspect.isclass(value) and value.__module__.startswith("pendviz") and value not in seen:
                seen[value] = f"{module.__name__}.{name}"
    return [(name, cls) for cls, name in seen.items()]


def _named(section: str) -> set[str]:
    return {
        n.strip()
        for line in section.splitlines()
        if line and not line.startswith(" ")
        for n in line.split(":")[0].split("(")[0].split(",")
    }


@pytest.mark.parametrize(("name", "cls"), _classes(), ids=lambda v: v if isinstance(v, str) else "")
def test_an_exported_class_documents_how_it_is_made_or_what_it_holds(name: str, cls: type) -> None:
    """A Parameters, Attributes or Methods section (the docs site renders each as a table); a
    dataclass's Parameters or Attributes name each of its public fields."""
    import dataclasses

    doc = inspect.getdoc(cls) or ""
    sections = [s for s in ("Parameters", "Attributes", "Methods") if f"{s}\n{'-' * len(s)}" in doc]
    assert sections, f"{name}: no Parameters, Attributes or Methods section"
    if dataclasses.is_dataclass(cls) and {"Parameters", "Attributes"} & set(sections):
        named = set().union(*(_named(doc.split(f"{s}\n{'-' * len(s)}", 1)[1]) for s in sections))
        fields = [f.name for f in dataclasses.fields(cls) if not f.name.startswith("_")]
        missing = [f for f in fields if f not in named]
        assert not missing, f"{name}: fields not in its Parameters or Attributes section: {missing}"
