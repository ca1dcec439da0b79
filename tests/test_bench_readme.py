"""tools/bench_readme.py: the README's benchmark section is the summary, the rest untouched."""
import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("bench_readme", ROOT / "tools" / "bench_readme.py")
br = importlib.util.module_from_spec(_spec)
sys.modules["bench_readme"] = br
_spec.loader.exec_module(br)


def test_the_section_is_replaced_and_nothing_else(tmp_path):
    readme, summary = tmp_path / "README.md", tmp_path / "summary.md"
    readme.write_text(f"# t\n\n## Benchmarks\n\nmethod\n\n{br.BEGIN}\nold 1.0x\n{br.END}\n\n## Licence\nMIT\n")
    summary.write_text("| peer | ratio |\n| --- | --- |\n| a | 2.5 [2.1-3.0] |\n")
    assert br.main(["--summary", str(summary), "--readme", str(readme), "--check"]) == 1   # differs: not changed
    assert "old 1.0x" in readme.read_text()
    assert br.main(["--summary", str(summary), "--readme", str(readme)]) == 0
    text = readme.read_text()
    assert text == (f"# t\n\n## Benchmarks\n\nmethod\n\n{br.BEGIN}\n| peer | ratio |\n| --- | --- |\n"
                    f"| a | 2.5 [2.1-3.0] |\n{br.END}\n\n## Licence\nMIT\n")
    assert br.main(["--summary", str(summary), "--readme", str(readme), "--check"]) == 0
    assert br.main(["--summary", str(summary), "--readme", str(readme)]) == 0 and readme.read_text() == text


def test_markers_missing_or_doubled_refused(tmp_path):
    with pytest.raises(ValueError, match="exactly once"):
        br.replace("no markers here\n", "x\n")
    with pytest.raises(ValueError, match="found 2"):
        br.replace(f"{br.BEGIN}\na\n{br.END}\n{br.BEGIN}\nb\n{br.END}\n", "x\n")
    readme = tmp_path / "README.md"
    readme.write_text("no markers\n")
    assert br.main(["--summary", str(readme), "--readme", str(readme)]) == 1
    assert br.main(["--summary", str(tmp_path / "missing.md"), "--readme", str(readme)]) == 1


def test_the_readme_has_one_generated_section():
    text = (ROOT / "README.md").read_text()
    assert text.count(br.BEGIN) == 1 and text.count(br.END) == 1
    head, section = text.split("## Benchmarks\n", 1)
    assert br.BEGIN in section.split("\n## ", 1)[0]   # inside the benchmark section
