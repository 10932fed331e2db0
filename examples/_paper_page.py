"""A seed paper's claims side by side with pendviz: the page ``docs/papers/seed-00N.md`` an example
writes (``--pages DIR`` elsewhere), one row per claim with one of four verdicts, and its figures.

Verdicts: ``agrees``; ``differs`` (with the reason: an erratum, a text-extraction loss, what the
printed parameters do); ``uncertain`` (an apparent erratum that the text extraction may have made:
why); ``not reproducible`` (why). tests/examples/test_paper_pages.py runs the
examples with ``--smoke`` and checks that each page is current (same claims, same verdicts).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

VERDICTS = ("agrees", "differs", "uncertain", "not reproducible")


@dataclass(frozen=True)
class Row:
    claim: str
    paper: str
    """Where the paper makes it: figure, table, equation, section."""
    pendviz: str
    verdict: str
    reason: str = ""


@dataclass
class Page:
    seed: str
    title: str
    reference: str
    intro: str
    command: str
    rows: list[Row] = field(default_factory=list)
    figures: list[tuple[str, str]] = field(default_factory=list)

    def row(self, claim: str, paper: str, pendviz: str, verdict: str, reason: str = "") -> None:
        if verdict not in VERDICTS:
            raise ValueError(f"verdict {verdict!r}; allowed: {', '.join(VERDICTS)}")
        if verdict != "agrees" and not reason:
            raise ValueError(f"a verdict {verdict!r} needs its reason: {claim}")
        self.rows.append(Row(claim, paper, pendviz, verdict, reason))

    def errata(self, errata: list[str], skip: tuple[str, ...] = ()) -> None:
        """One row per erratum of MODELS.md (the model's ``errata``) not containing any of ``skip``."""
        for e in errata:
            if any(s in e for s in skip):
                continue
            found = re.match(r"eqs? \([^)]*\)(?:-\([^)]*\))?", e)
            head = found.group(0) if found else ""
            verb = "are" if head.startswith("eqs") else "is"
            claim, where = (f"{head} {verb} right as printed", head) if head else (
                "as printed: " + e.split(";")[0].split(": ")[0], "text")  # fmt: skip
            lost = any(w in e for w in ("garbled", "not printed", "never printed", "no equation survives"))
            reason = ("a text-extraction loss (MODELS.md): pendviz's value is read or assumed as stated" if lost
                      else "an erratum (MODELS.md); pendviz derives the equations from the energies")  # fmt: skip
            if "possibly lost in the text extraction" in e:  # the paper may be right: not its error
                self.row(claim, where, e, "uncertain", "the difference may be the text extraction's, not the "
                         "paper's (MODELS.md); pendviz derives the equations from the energies either way")  # fmt: skip
            else:
                self.row(claim, where, e, "differs", reason)

    def figure(self, png: Path, caption: str) -> None:
        self.figures.append((png.name, caption))

    def text(self) -> str:
        def cell(s: str) -> str:
            return s.replace("|", "\\|").replace("\n", " ")

        lines = [
            f"<!-- written by `{self.command}`; tests/examples/test_paper_pages.py checks it is current -->",
            "",
            f"# Seed {self.seed}: {self.title}",
            "",
            f"Reference: {self.reference}",
            "",
            self.intro,
            "",
            "| claim | paper | pendviz | verdict |",
            "|---|---|---|---|",
        ]
        for r in self.rows:
            verdict = r.verdict + (f": {r.reason}" if r.reason else "")
            lines.append(f"| {cell(r.claim)} | {cell(r.paper)} | {cell(r.pendviz)} | {cell(verdict)} |")
        counts = {v: sum(r.verdict == v for r in self.rows) for v in VERDICTS}
        lines += ["", "Verdicts: " + ", ".join(f"{n} {v}" for v, n in counts.items()) + ".", ""]
        if self.figures:
            lines += ["## Figures", "", f"Made by `{self.command}`.", ""]
            for name, caption in self.figures:
                lines += [f"![{cell(caption)}]({name})", "", f"*{caption}*", ""]
        return "\n".join(lines).rstrip() + "\n"

    def write(self, folder: Path) -> Path:
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"seed-{self.seed}.md"
        path.write_text(self.text())
        return path


def parse_rows(text: str) -> list[tuple[str, str, str]]:
    """(claim, paper, verdict word) of each table row of a page."""
    rows = []
    for line in text.splitlines():
        if not line.startswith("| ") or line.startswith("| claim |"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
        verdict = next(v for v in sorted(VERDICTS, key=len, reverse=True) if cells[-1].startswith(v))
        rows.append((cells[0], cells[1], verdict))
    return rows


def subplots(*args: Any, **kwargs: Any) -> tuple[Any, Any]:
    """A page's figure and axes (matplotlib, off-screen): ``plt.subplots``'s arguments."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(*args, **kwargs)


def save(fig: Any, png: Path, title: str) -> None:
    """Title, lay out, write ``png`` (110 dpi) and close a page's figure."""
    import matplotlib.pyplot as plt

    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
