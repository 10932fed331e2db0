"""The one switch for background work: PENDVIZ_NO_BACKGROUND turns all of it off (``1``/``all``)
or the parts it names, and a misspelt part is said once on stderr, never a failure."""

from __future__ import annotations

import pytest

from pendviz.startup import PARTS, _switches, background_allowed


@pytest.mark.parametrize("value", ["", "1", "all", "derive", "writer,aot", " handover , derive "])
def test_each_part_is_off_exactly_where_the_switch_names_it(monkeypatch: pytest.MonkeyPatch, value: str) -> None:
    monkeypatch.setenv("PENDVIZ_NO_BACKGROUND", value)
    named = {v.strip() for v in value.split(",")}
    for part in PARTS:
        assert background_allowed(part) == (not (named & {"1", "all", part})), (value, part)


def test_a_misspelt_part_is_said_once_and_stops_nothing(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(_switches, "_WARNED", set())
    monkeypatch.setenv("PENDVIZ_NO_BACKGROUND", "handover,prestart")
    assert background_allowed("derive") and not background_allowed("handover")
    assert background_allowed("writer")
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["pendviz: PENDVIZ_NO_BACKGROUND=handover,prestart: unknown part prestart; allowed: 1, all, derive, "
                   "writer, handover, aot"]  # fmt: skip


def test_an_unknown_part_asked_for_is_a_programming_error() -> None:
    with pytest.raises(ValueError, match="allowed: derive, writer, handover, aot"):
        background_allowed("prestart")
