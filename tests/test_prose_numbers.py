"""tools/check_prose_numbers.py: passes clean prose, fails a typed computed number."""
import importlib.util
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("check_prose_numbers", ROOT / "tools" / "check_prose_numbers.py")
cpn = importlib.util.module_from_spec(_spec)
sys.modules["check_prose_numbers"] = cpn
_spec.loader.exec_module(cpn)


def _notebook(tmp_path, *markdown, name="chapter.ipynb"):
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell(m) for m in markdown]
    nb.cells.insert(1, nbformat.v4.new_code_cell("x = 3953.2  # code cells are not prose"))
    path = tmp_path / name
    nbformat.write(nb, path)
    return path


CLEAN = ("# PID\n\nWith anti-windup the PID eats {glue:text}`pid_aw_food:.0f` g, "
         "{glue:text}`pid_aw_dev:.1f` % from the paper's 3245.5 g, over 336 days with 10 fish "
         "(Table 2, Eq. 3, day 135). $K_p = 0.1$ as printed.")


def test_clean_notebook_passes(tmp_path):
    path = _notebook(tmp_path, CLEAN, "See `food_g = 3953.2` and ```{glue:figure} fig\n```")
    assert cpn.check_file(path, cpn.allowed_values()) == []
    assert cpn.main([str(path)]) == 0


def test_seeded_defect_fails(tmp_path, capsys):
    path = _notebook(tmp_path, CLEAN, "With anti-windup it eats 3953 g, within 4 % of the paper.")
    findings = cpn.check_file(path, cpn.allowed_values())
    assert [(f.cell, f.number) for f in findings] == [(3, "3953 g"), (3, "4 %")]
    assert cpn.main([str(path)]) == 1
    assert cpn.main([str(path), "--report"]) == 0
    out = capsys.readouterr().out
    assert "chapter.ipynb: cell 3: 3953 g" in out
    assert "   2  " in out  # the per-file count


@pytest.mark.parametrize("text, expected", [
    ("RMSE 8.7 % and 16.3 %", ["8.7 %", "16.3 %"]),
    ("a decimal 0.628 alone", ["0.628"]),
    ("about 22,250 g and 22 250 fish", ["22,250 g", "22 250"]),
    ("savings of 9–11 %", ["9", "11 %"]),
    ("4.1–5.2× more", ["4.1", "5.2×"]),
    ("day 135, 336 days, 10 fish, 2024, Eq. 12, Table 3", []),
    ("glued {glue:text}`a:.2f` % and {glue}`b` g and {glue:}`c`", []),
    ("[link](https://x.org/v1.2/3.5%) <!-- 7.7 % -->", []),
])
def test_what_counts_as_a_result(text, expected):
    found = [t for t, _, _ in cpn.result_numbers(cpn.strip_unscanned(text))]
    assert found == expected


def test_allowlist_and_paper_values(tmp_path):
    allow = tmp_path / "allow.txt"
    allow.write_text("# comment\n1.25  # a chosen constant\n")
    allowed = cpn.allowed_values(allowlist=allow, data_tables=(ROOT / "data" / "paper_tables.csv",), params=False)
    path = _notebook(tmp_path, "chosen 1.25, paper 27.72 % and 2488 g (2487.9 g); ours 27.7 % and 1.26")
    numbers = [f.number for f in cpn.check_file(path, allowed)]
    # 27.7 % has three significant digits and is the paper's 27.72 rounded: allowed;
    # 1.26 is not on any list
    assert numbers == ["1.26"]
    # without the allowlist file the chosen constant is listed too
    bare = cpn.allowed_values(allowlist=tmp_path / "none.txt", data_tables=(), params=False)
    assert "1.25" in [f.number for f in cpn.check_file(path, bare)]


def test_params_defaults_are_allowed(tmp_path):
    path = _notebook(tmp_path, "the paper's h = 0.8, k_min = 0.00133 and eta = 0.80 mg/L")
    assert cpn.check_file(path, cpn.allowed_values()) == []
    assert cpn.check_file(path, set()) != []


def test_markdown_files_are_read(tmp_path):
    md = tmp_path / "intro.md"
    md.write_text("The book measured 12.5 % here.\n")
    assert [f.number for f in cpn.check_file(md, set())] == ["12.5 %"]
