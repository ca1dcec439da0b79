"""Every public function and class of fishlib has a numpydoc docstring with a runnable example.

Issue 12 §3, python-control's habit: the docstring opens with a one-line summary and carries an
``Examples`` section with at least one ``>>>`` line, and ``make doctest`` (``pytest
--doctest-modules fishlib``) runs those examples, so the documentation cannot drift from the code.

Public means: a function or class defined in a module under ``fishlib`` (not re-exported from
elsewhere) whose name has no leading underscore, in a module whose name has none either. Methods
are not counted: a class's example shows how it is built and used.
"""
from __future__ import annotations

import importlib
import inspect
import pkgutil
import re

import fishlib

# A name listed here may go without an example; each entry carries the reason. Keep it tiny:
# only whole studies that have no small form (no argument shrinks them to a doctest's budget,
# ``make doctest`` <= 10 s); the examples of the functions they call cover their parts.
NO_EXAMPLE: dict[str, str] = {
    "fishlib.assumptions.deaths_rule_tables": "Tables 1-3 twice (both deaths rules), MPC2 and Q-learning "
                                              "trainings included: minutes",
    "fishlib.estimation.write_calibration": "make calibrate: the full IPOPT fit on all 13 means, 2 x 21 profile "
                                            "refits and the hold-out, ~7 s even with refits=2 (calibrate and "
                                            "to_frame have examples)",
    "fishlib.results.book_tables": "every table of the book (eight Q-learning trainings, MPC2): minutes",
    "fishlib.results.calibrated_tables": "calibrates the water, then MPC1 and MPC2 (default horizon) on every run "
                                         "of Tables 2-3, with no argument to drop them",
    "fishlib.robustness.run_robustness": "the whole study: 32 s even at n_plants=1, mpc2_plants=0, episodes=2 "
                                         "(the nominal plant always meets MPC2)",
    "fishlib.robustness.main": "make study: runs run_robustness and writes data/robustness_study.parquet",
}

_EXAMPLES = re.compile(r"^Examples\n-{8}\n", re.M)


def public_names() -> dict[str, object]:
    """Every public function and class defined in fishlib, by its qualified name."""
    found = {}
    for info in pkgutil.walk_packages(fishlib.__path__, "fishlib."):
        if any(part.startswith("_") for part in info.name.split(".")):
            continue
        module = importlib.import_module(info.name)
        for name, obj in vars(module).items():
            if name.startswith("_") or not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            if obj.__module__ == module.__name__:
                found[f"{module.__name__}.{name}"] = obj
    return found


def docstring_problems(doc: str | None) -> list[str]:
    """What a docstring lacks: a one-line summary, an Examples section with a ``>>>`` line."""
    doc = inspect.cleandoc(doc or "")
    problems = []
    if not doc:
        return ["no docstring"]
    if "\n" in doc.split("\n\n")[0]:
        problems.append("summary is not one line")
    match = _EXAMPLES.search(doc)
    if match is None:
        problems.append("no Examples section")
    else:
        section = re.split(r"\n\S[^\n]*\n-{3,}\n", doc[match.end():])[0]
        if not re.search(r"^\s*>>> ", section, re.M):
            problems.append("Examples has no >>> line")
    return problems


def test_checker_reads_numpydoc():
    good = "Sum.\n\nMore.\n\nExamples\n--------\n>>> 1 + 1\n2\n"
    assert docstring_problems(good) == []
    assert docstring_problems(None) == ["no docstring"]
    assert docstring_problems("Two\nlines.\n\nExamples\n--------\n>>> 1\n1") == ["summary is not one line"]
    assert docstring_problems("Sum.\n\n>>> 1\n1") == ["no Examples section"]
    # a >>> line in a later section does not count for the Examples section
    late = "Sum.\n\nExamples\n--------\nprose only\n\nNotes\n-----\n>>> 1\n1"
    assert docstring_problems(late) == ["Examples has no >>> line"]


def test_walk_finds_the_api():
    names = public_names()
    assert "fishlib.model.tau" in names and "fishlib.explorer.grid.run_grid" in names
    assert "fishlib.controllers.mpc.MPC1" in names
    # re-exports are counted where they are defined, not where they are imported
    import fishlib.studies

    assert fishlib.studies.Sampling is names["fishlib.measurement.Sampling"]
    assert "fishlib.studies.Sampling" not in names
    assert not any(name.split(".")[-1].startswith("_") for name in names)


def test_every_public_name_has_an_example():
    missing = {}
    for name, obj in public_names().items():
        problems = docstring_problems(obj.__doc__)
        if name in NO_EXAMPLE:  # excused from the example only, not from the summary line
            problems = [p for p in problems if p != "no Examples section"]
        if problems:
            missing[name] = problems
    assert not missing, f"{len(missing)} public names lack a numpydoc example:\n" + "\n".join(
        f"  {name}: {', '.join(problems)}" for name, problems in sorted(missing.items()))


def test_allowlist_is_current():
    names = public_names()
    stale = [name for name in NO_EXAMPLE if name not in names or not docstring_problems(names[name].__doc__)]
    assert not stale, f"NO_EXAMPLE entries that are gone or now have an example: {stale}"
