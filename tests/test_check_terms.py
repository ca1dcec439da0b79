"""tools/check_terms.py: a term spelled another way in prose fails; code and targets do not."""
import importlib.util
import sys
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("check_terms", ROOT / "tools" / "check_terms.py")
ct = importlib.util.module_from_spec(_spec)
sys.modules["check_terms"] = ct
_spec.loader.exec_module(ct)


def _notebook(tmp_path, *markdown, code="m = MPC1()  # unionized: code cells are not prose"):
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell(m) for m in markdown]
    nb.cells.insert(1, nbformat.v4.new_code_cell(code))
    path = tmp_path / "chapter.ipynb"
    nbformat.write(nb, path)
    return path


# Every place a variant may stand without being prose, and the book's spellings in prose.
CLEAN = """(sec-mpc1)=
# MPC¹ and the un-ionised ammonia

`MPC1(horizon=6)` and ``MPC2`` are code; `E.unionized_ammonia` too. See {doc}`mpc1`,
{ref}`the MPC2 section <sec-mpc2>`, {glue:text}`mpc1_food:.0f` g, [the chapter](mpc1.ipynb)
and https://example.org/MPC1. <a href="mpc2.html">MPC²</a> <!-- MPC1 in a comment -->

```python
MPC2(targets={"UIA": 0.02})  # unionized
```

:::{exercise} MPC¹ against MPC²
:label: ex-mpc1-unionized

Un-ionised ammonia in MPC²'s water.
:::

```{glue:figure} mpc1_fig
:name: fig-mpc1

MPC¹'s feeding.
```
"""


def test_clean_prose_passes(tmp_path):
    path = _notebook(tmp_path, CLEAN)
    assert ct.check_file(path) == []
    assert ct.main([str(path)]) == 0


def test_each_variant_is_found_where_prose_is(tmp_path, capsys):
    defects = ("MPC1 feeds less than MPC-2; MPC$^1$ and MPC<sup>2</sup> too.",
               "The unionized and Unionised and un-ionized ammonia.",
               ":::{admonition} MPC_1 in a title\nIn an MPC2 admonition.\n:::",
               "```{glue:figure} fig_key\n:name: fig-x\n:alt: MPC1's feeding\n\nThe unionised fraction.\n```",
               "```{index} receding horizon; MPC1\n```")
    path = _notebook(tmp_path, CLEAN, *defects)
    found = [(f.cell, f.variant, f.spelling) for f in ct.check_file(path)]
    # cells: 1 CLEAN, 2 the code cell, then the defects from 3 on
    assert found == [(3, "MPC1", "MPC¹"), (3, "MPC-2", "MPC²"), (3, "MPC$^1$", "MPC¹"),
                     (3, "MPC<sup>2</sup>", "MPC²"),
                     (4, "unionized", "un-ionised"), (4, "Unionised", "un-ionised"), (4, "un-ionized", "un-ionised"),
                     (5, "MPC_1", "MPC¹"), (5, "MPC2", "MPC²"),
                     (6, "MPC1", "MPC¹"), (6, "unionised", "un-ionised"),
                     (7, "MPC1", "MPC¹")]
    assert ct.main([str(path)]) == 1
    out = capsys.readouterr()
    assert "chapter.ipynb: cell 3: 'MPC1' -> MPC¹" in out.out and "FAIL" in out.err
    assert ct.main([str(path), "--report"]) == 0


def test_markdown_files_are_read_whole(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("# Intro\n\nThe unionized ammonia.\n\n```bash\nmake MPC1\n```\n")
    assert [(f.cell, f.variant) for f in ct.check_file(page)] == [(1, "unionized")]


def test_strip_keeps_positions():
    text = "A `MPC1` b\n```python\nx\n```\nMPC2 c"
    clean = ct.strip_unread(text)
    assert len(clean) == len(text) and clean.count("\n") == text.count("\n")
    assert clean.index("MPC2") == text.index("MPC2")
