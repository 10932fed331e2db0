"""``pendviz.files``: whole files or none, at the target unless the writer says elsewhere."""

from __future__ import annotations

from pathlib import Path

from pendviz.files import Elsewhere, write_atomic


def test_a_writer_s_return_value_does_not_move_the_file(tmp_path: Path) -> None:
    """matplotlib's savefig-style writers return the path they wrote (the temporary one): the file
    still goes to the target; only an Elsewhere sends it to another name."""
    target = tmp_path / "a.png"
    assert write_atomic(target, lambda tmp: (tmp.write_bytes(b"x"), tmp)[1]) == target
    assert target.read_bytes() == b"x" and sorted(p.name for p in tmp_path.iterdir()) == ["a.png"]
    other = tmp_path / "a.interrupted.png"
    assert write_atomic(target, lambda tmp: (tmp.write_bytes(b"y"), Elsewhere(other))[1]) == other
    assert other.read_bytes() == b"y" and target.read_bytes() == b"x"
