"""One spelling of each term in the book's prose (issue 23, item 7).

The book spells a term one way: ``un-ionised`` ammonia (not "unionized", "unionised" or
"un-ionized"), ``MPC¹`` and ``MPC²`` (not "MPC1", "MPC2", "MPC-1", "MPC_1", "MPC$^1$" or
"MPC<sup>1</sup>"). :data:`TERMS` lists each term's spelling and the variants refused; this
tool lists every variant found, as ``file: cell N: 'variant' -> spelling (context)``.

What is read (the rule):

* the markdown cells of ``book/*.ipynb`` and the ``book/*.md`` files: the prose a reader
  sees, headings, lists, tables, admonitions and exercises included; code cells are not read
  (their inputs are code, their outputs computed);
* inside them, everything but what names code or a target. Not read: fenced code blocks
  (```` ``` ```` or ``~~~`` with a language, or a code-like directive, :data:`CODE_DIRECTIVES`:
  ``{code-cell}``, ``{code-block}``, ``{math}``, ...), inline code spans, roles with their
  targets (``{ref}`sec-mpc1` ``, ``{doc}`mpc1` ``, ``{glue:text}`mpc1_food` ``), MyST targets
  (``(sec-mpc1)=``), link targets, URLs, HTML tags (but ``<sup>``) and comments. Any other
  MyST directive, fenced by backticks or colons (an admonition, an exercise, a solution, a
  figure's caption), is prose: its body and its ``:alt:`` text are read; its other options
  (``:label: ex-mpc1``) are not, nor its argument unless it is a title
  (:data:`TITLE_DIRECTIVES`: an admonition's, an exercise's, an index entry; not a figure's path, a glued
  figure's key or a solution's label).

So an identifier is written as code (`` `MPC1()` ``, `` `UIA` ``) and a term in prose is
spelled the book's way. Figure captions and table headers that code draws are not read
(they are computed output; ``fishlib.plots`` and ``fishlib.style`` spell their labels).

Exit status: 1 if any variant is found, 0 otherwise; ``--report`` always exits 0. A
per-file count is printed either way.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: (the book's spelling, a pattern matching the variants it refuses), matched case-sensitively
#: for MPC (an acronym) and in any case for the word.
TERMS: tuple[tuple[str, re.Pattern], ...] = (
    ("un-ionised", re.compile(r"\b(?!un-ionised\b)un-?ioni[sz]ed\b", re.I)),
    ("MPC¹", re.compile(r"\bMPC(?:[-_]?1\b|\$\^\{?1\}?\$|<sup>1</sup>)")),
    ("MPC²", re.compile(r"\bMPC(?:[-_]?2\b|\$\^\{?2\}?\$|<sup>2</sup>)")),
)

# Fenced blocks: the fence, its info string, the body, the closing fence (same characters).
_FENCE = re.compile(r"^(?P<fence>`{3,}|~{3,}|:{3,})(?P<info>[^\n]*)\n(?P<body>.*?)^(?P=fence)[ \t]*$",
                    re.S | re.M)
#: directives whose body is code or computed output, not prose
CODE_DIRECTIVES = {"code", "code-block", "code-cell", "sourcecode", "literalinclude", "math",
                   "glue:any", "glue", "nb-exec-table", "raw", "eval-rst", "mermaid", "graphviz"}
#: directives whose argument is prose (a title; the index's entries); any other's is a name, a path or a label
TITLE_DIRECTIVES = {"admonition", "exercise", "dropdown", "topic", "sidebar", "card", "tab-item", "index"}
# an option line (:label: ex-mpc1, :class: tip) but :alt:, which is text a reader hears
_OPTION = re.compile(r"^[ \t]*:(?!alt:)[\w-]+:.*$", re.M)
_TARGET = re.compile(r"^\([\w.:-]+\)=[ \t]*$", re.M)  # (sec-mpc1)=
_COMMENT = re.compile(r"<!--.*?-->", re.S)
_ROLE = re.compile(r"\{[\w:.-]+\}`[^`]*`")
_CODE = re.compile(r"(`+)(?:(?!\1).)+?\1", re.S)  # `x`, ``x``: a span closes with its own ticks
_LINK_TARGET = re.compile(r"\]\([^)]*\)")
_URL = re.compile(r"https?://\S+")
_TAG = re.compile(r"</?(?!sup>)[A-Za-z][^>]*>")  # <sup> stays: MPC<sup>1</sup> is a variant


def _blank(m: re.Match) -> str:
    """The match replaced by spaces, its newlines kept (so positions and lines stay)."""
    return re.sub(r"[^\n]", " ", m.group(0))


def _fence(m: re.Match) -> str:
    fence, info = m.group("fence"), m.group("info")
    directive = re.match(r"[ \t]*\{([\w:.-]+)\}", info)
    if directive is None or directive.group(1) in CODE_DIRECTIVES:
        return _blank(m)  # code (```python, ```bash, ```) or a code-like directive
    # a prose directive: its body and :alt: are read, its other options not; its argument
    # only where it is a title (an admonition's, an exercise's)
    argument = info[directive.end():] if directive.group(1) in TITLE_DIRECTIVES else ""
    title = " " * (len(fence) + directive.end()) + argument.ljust(len(info) - directive.end())
    body = _OPTION.sub(_blank, strip_unread(m.group("body")))
    return title + "\n" + body + " " * len(fence)


def strip_unread(text: str) -> str:
    """The markdown with every part the check does not read (see the module doc) blanked."""
    text = _COMMENT.sub(_blank, text)
    text = _FENCE.sub(_fence, text)
    for pattern in (_TARGET, _ROLE, _CODE, _LINK_TARGET, _URL, _TAG):
        text = pattern.sub(_blank, text)
    return text


@dataclass(frozen=True)
class Finding:
    path: str
    cell: int
    variant: str
    spelling: str
    context: str

    def __str__(self) -> str:
        return f"{self.path}: cell {self.cell}: {self.variant!r} -> {self.spelling}   ({self.context})"


def markdown_cells(path: Path) -> list[tuple[int, str]]:
    """(cell number, 1-based over all cells, markdown text) of a notebook; (1, text) of a .md file."""
    if path.suffix == ".md":
        return [(1, path.read_text())]
    nb = json.loads(path.read_text())
    return [(i, "".join(c["source"]) if isinstance(c["source"], list) else c["source"])
            for i, c in enumerate(nb["cells"], start=1) if c["cell_type"] == "markdown"]


def find_variants(text: str) -> list[tuple[str, str, int, int]]:
    """(variant, spelling, start, end) of every refused variant in ``text`` (already stripped)."""
    found = [(m.group(0), spelling, m.start(), m.end())
             for spelling, pattern in TERMS for m in pattern.finditer(text)]
    return sorted(found, key=lambda f: f[2])


def check_file(path: Path, label: str | None = None) -> list[Finding]:
    findings = []
    for cell, text in markdown_cells(path):
        clean = strip_unread(text)
        for variant, spelling, a, b in find_variants(clean):
            ctx = " ".join(clean[max(0, a - 40):b + 20].split())
            findings.append(Finding(label or str(path), cell, variant, spelling, ctx))
    return findings


def default_paths() -> list[Path]:
    return sorted((ROOT / "book").glob("*.ipynb")) + sorted((ROOT / "book").glob("*.md"))


def check(paths) -> dict[str, list[Finding]]:
    """Findings per file for the given notebooks / markdown files."""
    out = {}
    for p in map(Path, paths):
        try:
            label = str(p.resolve().relative_to(ROOT))
        except ValueError:
            label = str(p)
        out[label] = check_file(p, label)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("paths", nargs="*", help="notebooks / .md files (default: book/*.ipynb book/*.md)")
    ap.add_argument("--report", action="store_true", help="list and count, but exit 0")
    ap.add_argument("--quiet", action="store_true", help="print the per-file counts only")
    args = ap.parse_args(argv)
    results = check(args.paths or default_paths())
    total = 0
    for findings in results.values():
        total += len(findings)
        if not args.quiet:
            for f in findings:
                print(f)
    print("\nterms not spelled the book's way, per file:")
    for label, findings in results.items():
        print(f"  {len(findings):4d}  {label}")
    print(f"  {total:4d}  total")
    if total and not args.report:
        print("FAIL: spell each term the book's way (tools/check_terms.py TERMS), or write an "
              "identifier as code (`MPC1()`)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
