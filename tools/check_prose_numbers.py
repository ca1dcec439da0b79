"""List computed-looking numbers typed in the book's prose (issue 8, section 6).

Every number a computation produces and a chapter states should be glued (myst-nb
``glue`` + ``{glue:text}``), so prose and tables cannot drift apart. This tool reads the
markdown cells of ``book/*.ipynb`` (and ``book/*.md``) and lists each *result-like* number
that is neither glued nor allowlisted, as ``file: cell N: number (context)``.

What counts as a result-like number (the rule):

* any number with a decimal point: ``14.11``, ``0.628``;
* any number with a thousands group: ``3,953`` or ``22 250`` (a thin or plain space);
* any number followed by a percent sign or a unit of the model's results (``%``, ``g``,
  ``kg``, ``mg/L``, ``°C``/``degC``, ``×`` for ratios): ``3953 g``, ``65 %``, ``4×``;
  the first number of a range takes the unit of the second (``9–11 %``: both).

Integers without one of those units pass: day counts ("day 135", "336 days"), fish
counts, years, citation and equation numbers. Not scanned: glue roles and directives
(``{glue:text}`name:fmt` ``, ``{glue}`name` ``, ``{glue:figure}``), inline code and fenced
code blocks, other roles' targets (``{ref}`...` ``, ``{cite}`...` ``), link targets and
HTML comments. Math is scanned: a result typed into ``$...$`` is still typed.

Allowed without glue (the paper's constants and published values):

* every value of ``data/paper_tables.csv`` (the paper's Tables 1-3) and of the published
  data the book uses (``data/tilapia_growth_dampin2012.csv``,
  ``data/tilapia_pond_conditions_dampin2012.csv``, ``data/bioenergetic_parameters_tilapia.csv``);
* every numeric field of ``fishlib.Params()`` and ``Params.for_cases()`` (the paper's
  parameters);
* the numbers in ``tools/prose_numbers_allowlist.txt`` (one per line, ``#`` comments),
  for other constants the paper prints (e.g. its PID gains) or that the book chose.

A typed number matches an allowed value when both are equal, or when the number has at
least three significant digits and equals the allowed value rounded to the number's
decimals (``2488 g`` for the paper's 2487.9 g).

Exit status: 1 if any number is listed, 0 otherwise; ``--report`` always exits 0 (the
``make prose`` target uses it until the chapters are glued). A per-file count is printed
either way.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ALLOWLIST = Path(__file__).with_name("prose_numbers_allowlist.txt")
PAPER_TABLES = ROOT / "data" / "paper_tables.csv"
#: Published data whose values the prose may quote (with provenance in data/README.md).
DATA_TABLES = tuple(ROOT / "data" / f for f in ("paper_tables.csv", "tilapia_growth_dampin2012.csv",
                                               "tilapia_pond_conditions_dampin2012.csv",
                                               "bioenergetic_parameters_tilapia.csv"))

# --- what is removed before scanning ------------------------------------------------------
_FENCE = re.compile(r"^(```|~~~).*?^\1[ \t]*$", re.S | re.M)
_COMMENT = re.compile(r"<!--.*?-->", re.S)
_ROLE = re.compile(r"\{[\w:.-]+\}`[^`]*`")  # {glue:text}`x:.2f`, {ref}`...`, {cite}`...`
_CODE = re.compile(r"``[^`]*``|`[^`]*`")
_LINK_TARGET = re.compile(r"\]\([^)]*\)")
_URL = re.compile(r"https?://\S+")

# --- what is a result-like number -----------------------------------------------------------
_UNIT = r"(?:%|kg\b|g\b|mg/L|°C|degC\b|×)"
# the first number of a range "9–11 %" carries the unit of the second
_RANGE_END = r"\d[\d.,]*[ \u2009\u202f]?" + _UNIT
_NUMBER = re.compile(
    r"(?<![\w.,])"  # not inside a longer token (e.g. x1.2, v1.0, 3.14.15)
    r"(?P<num>[-−]?(?:\d{1,3}(?:(?:,|\u2009|\u202f| )\d{3})+|\d+)(?:\.\d+)?)"
    r"(?P<unit>[ \u2009\u202f]?" + _UNIT + r"|(?=[–-]" + _RANGE_END + r"))?"
)


@dataclass(frozen=True)
class Finding:
    path: str
    cell: int
    number: str
    context: str

    def __str__(self) -> str:
        return f"{self.path}: cell {self.cell}: {self.number}   ({self.context})"


def strip_unscanned(text: str) -> str:
    """The markdown with glue, code, role targets, links and comments blanked out."""
    for pattern in (_FENCE, _COMMENT, _ROLE, _CODE, _LINK_TARGET, _URL):
        text = pattern.sub(" ", text)
    return text


def _value(num: str) -> float:
    return float(re.sub(r"[,\u2009\u202f ]", "", num).replace("−", "-"))


def _decimals(num: str) -> int:
    return len(num.split(".")[1]) if "." in num else 0


def _sig_digits(num: str) -> int:
    digits = re.sub(r"\D", "", num).lstrip("0")
    return len(digits)


def result_numbers(text: str) -> list[tuple[str, int, int]]:
    """Result-like numbers in ``text`` (already stripped): (token, start, end)."""
    out = []
    for m in _NUMBER.finditer(text):
        num, unit = m.group("num"), m.group("unit")
        grouped = bool(re.search(r"\d[, \u2009\u202f]\d{3}", num))
        if "." in num or grouped or unit is not None:
            out.append((m.group(0).strip(), m.start(), m.end()))
    return out


def is_allowed(token: str, allowed: set[float]) -> bool:
    num = _NUMBER.match(token).group("num")
    value = abs(_value(num))
    if value in allowed:
        return True
    if _sig_digits(num) >= 3:
        d = _decimals(num)
        return any(math.isclose(round(a, d), value, rel_tol=0, abs_tol=0.5 * 10 ** -(d + 3)) for a in allowed)
    return False


def allowed_values(allowlist: Path = ALLOWLIST, data_tables=DATA_TABLES, params: bool = True) -> set[float]:
    """The allowed values: the published data, the Params defaults and the allowlist file."""
    values: set[float] = set()
    for table in data_tables:
        with Path(table).open() as fh:
            for row in csv.DictReader(fh):
                for key, v in row.items():
                    if key in ("table", "n_fish", "deaths", "week", "day"):  # counts and indices, not values
                        continue
                    try:
                        values.add(abs(float(v)))
                    except (TypeError, ValueError):
                        pass
    if params:
        sys.path.insert(0, str(ROOT))
        from fishlib.params import Params

        for p in (Params(), Params.for_cases()):
            for k, v in vars(p).items():
                if isinstance(v, (int, float)) and not isinstance(v, bool):
                    values.add(abs(float(v)))
    if allowlist.exists():
        for line in allowlist.read_text().splitlines():
            line = line.split("#", 1)[0].strip()
            if line:
                values.add(abs(_value(line)))
    return values


def markdown_cells(path: Path) -> list[tuple[int, str]]:
    """(cell number, 1-based over all cells, markdown text) of a notebook or a .md file."""
    if path.suffix == ".md":
        return [(1, path.read_text())]
    nb = json.loads(path.read_text())
    return [(i, "".join(c["source"]) if isinstance(c["source"], list) else c["source"])
            for i, c in enumerate(nb["cells"], start=1) if c["cell_type"] == "markdown"]


def check_file(path: Path, allowed: set[float], label: str | None = None) -> list[Finding]:
    findings = []
    for cell, text in markdown_cells(path):
        clean = strip_unscanned(text)
        for token, a, b in result_numbers(clean):
            if not is_allowed(token, allowed):
                ctx = " ".join(clean[max(0, a - 40):b + 20].split())
                findings.append(Finding(label or str(path), cell, token, ctx))
    return findings


def check(paths, allowed: set[float] | None = None) -> dict[str, list[Finding]]:
    """Findings per file for the given notebooks / markdown files."""
    allowed = allowed_values() if allowed is None else allowed
    out = {}
    for p in paths:
        p = Path(p)
        try:
            label = str(p.resolve().relative_to(ROOT))
        except ValueError:
            label = str(p)
        out[label] = check_file(p, allowed, label)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("paths", nargs="*", help="notebooks / .md files (default: book/*.ipynb book/*.md)")
    ap.add_argument("--report", action="store_true", help="list and count, but exit 0")
    ap.add_argument("--quiet", action="store_true", help="print the per-file counts only")
    args = ap.parse_args(argv)
    paths = args.paths or sorted((ROOT / "book").glob("*.ipynb")) + sorted((ROOT / "book").glob("*.md"))
    results = check(paths)
    total = 0
    for label, findings in results.items():
        total += len(findings)
        if not args.quiet:
            for f in findings:
                print(f)
    print("\nunglued result-like numbers per file:")
    for label, findings in results.items():
        print(f"  {len(findings):4d}  {label}")
    print(f"  {total:4d}  total")
    if total and not args.report:
        print("FAIL: glue these numbers ({glue:text}) or, if they are the paper's constants, "
              "add them to tools/prose_numbers_allowlist.txt", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
