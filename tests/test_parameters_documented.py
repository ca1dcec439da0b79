"""Every public parameter of fishlib is documented in a numpydoc ``Parameters`` section.

Issue 19 item 7, after python-control's ``docstrings_test.py``: for every public function, every
public class (its constructor's parameters) and every public method a class defines, each
parameter of the signature must appear in the docstring's ``Parameters`` (or ``Other
Parameters``) section, and every name documented there must be a parameter: a misspelled or
stale name fails as an undocumented one does. ``self``/``cls`` are not parameters; ``*args`` and
``**kwargs`` are documented under their names (with or without the stars), and a function that
takes ``**kwargs`` may document the keywords it passes on by their own names.

Public is :func:`tests.test_docstrings.public_names`' meaning (defined in a fishlib module whose
path has no leading underscore, not re-exported), plus the methods those classes define
themselves (no leading underscore; properties take no parameters). A class's parameters are
those of its constructor, documented in the class docstring (numpydoc's convention); a
dataclass or NamedTuple may document its fields under ``Attributes`` instead.

The objects that do not pass yet are listed, one qualified name a line, in
``tests/parameters_undocumented.txt``. The list may only shrink: a listed object that now
passes fails the test until its line is removed, and an object that fails and is not listed
fails the test. The count of the list is what remains of item 7.
"""
from __future__ import annotations

import dataclasses
import inspect
import re
from pathlib import Path

import pytest
from test_docstrings import public_names

ALLOW_FILE = Path(__file__).with_name("parameters_undocumented.txt")

_HEADER = re.compile(r"^([A-Z][A-Za-z ]+)\n-{3,}\s*$", re.M)
_ENTRY = re.compile(r"^(\*{0,2}[A-Za-z_]\w*(?:\s*,\s*\*{0,2}[A-Za-z_]\w*)*)\s*(?::.*)?$")


def sections(doc: str | None) -> dict[str, str]:
    """The numpydoc sections of a docstring: header -> body (text up to the next header)."""
    doc = inspect.cleandoc(doc or "")
    heads = list(_HEADER.finditer(doc))
    return {m.group(1).strip(): doc[m.end():heads[k + 1].start() if k + 1 < len(heads) else len(doc)]
            for k, m in enumerate(heads)}


def documented(doc: str | None, names=("Parameters", "Other Parameters")) -> list[str]:
    """The parameter names a docstring's sections ``names`` document (``a, b : int`` gives a and b)."""
    out = []
    for head, body in sections(doc).items():
        if head not in names:
            continue
        for line in body.splitlines():
            if not line.strip() or line[:1].isspace():   # descriptions are indented under the entry
                continue
            m = _ENTRY.match(line.rstrip())
            if m:
                out += [n.strip().lstrip("*") for n in m.group(1).split(",")]
    return out


def signature_parameters(obj) -> tuple[list[str], bool]:
    """(the parameters a caller passes, whether ``**kwargs`` is among them)."""
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return [], False
    in_class = "." in getattr(obj, "__qualname__", "") and not inspect.isclass(obj)
    names, var_kw = [], False
    for k, p in enumerate(sig.parameters.values()):
        if in_class and k == 0 and p.name in ("self", "cls"):   # a method's instance or class
            continue
        var_kw |= p.kind is p.VAR_KEYWORD
        names.append(p.name)
    return names, var_kw


def problems(obj, doc: str | None = None, record: bool = False) -> list[str]:
    """What the docstring of ``obj`` fails: parameters not documented, documented names not parameters."""
    doc = obj.__doc__ if doc is None else doc
    params, var_kw = signature_parameters(obj)
    heads = ("Parameters", "Other Parameters") + (("Attributes",) if record else ())
    docs = documented(doc, heads)
    out = [f"parameter {p!r} is not documented" for p in params if p not in docs]
    if not var_kw:
        out += [f"documented {d!r} is not a parameter" for d in docs if d not in params]
    return out


def _is_record(cls) -> bool:
    return dataclasses.is_dataclass(cls) or (issubclass(cls, tuple) and hasattr(cls, "_fields"))


def _inherited_doc(cls, name: str) -> str | None:
    """The docstring ``help()`` shows for ``cls.name``: its own, else the nearest base's (inspect.getdoc's rule)."""
    for base in cls.__mro__:
        member = vars(base).get(name)
        doc = getattr(getattr(member, "__func__", member), "__doc__", None)
        if doc:
            return doc
    return None


def checked_objects() -> dict[str, tuple[object, bool, str | None]]:
    """Qualified name -> (callable, documented-as-a-record, docstring) of every public callable checked.

    A method without a docstring of its own (an override of the contract's ``setup`` or
    ``make_step``) is documented by the base method it overrides, as ``help()`` shows it.
    """
    out = {}
    for qual, obj in public_names().items():
        if inspect.isclass(obj):
            out[qual] = (obj, _is_record(obj), obj.__doc__)
            for name, member in vars(obj).items():
                if name.startswith("_"):
                    continue
                if isinstance(member, (staticmethod, classmethod)):
                    member = getattr(obj, name)
                if inspect.isfunction(member) or inspect.ismethod(member):
                    out[f"{qual}.{name}"] = (member, False, _inherited_doc(obj, name))
        else:
            out[qual] = (obj, False, obj.__doc__)
    return out


def failures() -> dict[str, list[str]]:
    found = {}
    for qual, (obj, record, doc) in checked_objects().items():
        p = problems(obj, doc or "", record=record)
        if p:
            found[qual] = p
    return found


def allowed() -> list[str]:
    lines = [ln.strip() for ln in ALLOW_FILE.read_text().splitlines()]
    return [ln for ln in lines if ln and not ln.startswith("#")]


# --- the checker itself -------------------------------------------------------------------

def _f(alpha, beta_gamma, *args, flag=False, **kwargs):
    pass


def test_the_checker_reads_numpydoc_and_catches_both_faults():
    good = """Summary.

    Parameters
    ----------
    alpha : float
        First.
    beta_gamma, *args : int
        Second (two names on one line).
    flag : bool, optional
    **kwargs
        Passed on; may name keywords of their own:
    colour : str
        A keyword passed on through ``**kwargs``.

    Returns
    -------
    beta : float
        Not a parameter: the Returns section is not read.
    """
    assert documented(good) == ["alpha", "beta_gamma", "args", "flag", "kwargs", "colour"]
    assert problems(_f, good) == []
    missing = good.replace("    flag : bool, optional\n", "")
    assert problems(_f, missing) == ["parameter 'flag' is not documented"]
    assert problems(_f, "Summary.") == [f"parameter {p!r} is not documented"
                                        for p in ("alpha", "beta_gamma", "args", "flag", "kwargs")]

    def g(alpha):
        pass

    assert problems(g, good.replace("alpha", "alpah")) == ["parameter 'alpha' is not documented"] + [
        f"documented {d!r} is not a parameter" for d in ("alpah", "beta_gamma", "args", "flag", "kwargs", "colour")]


def test_the_checker_sees_classes_methods_and_records():
    objs = checked_objects()
    assert "fishlib.controllers.qlearning.agent.QLearning" in objs           # a class: its constructor
    assert "fishlib.controllers.qlearning.agent.QLearning.train" in objs     # a method it defines
    assert "fishlib.controllers.qlearning.agent.QLearning.load" in objs      # a classmethod
    assert objs["fishlib.params.Params"][1] is True                          # a dataclass: a record
    assert len(objs) > 400


# --- the rule ------------------------------------------------------------------------------

def test_allow_list_names_real_objects_once():
    names = allowed()
    assert len(names) == len(set(names)), "a name is listed twice"
    unknown = sorted(set(names) - set(checked_objects()))
    assert not unknown, f"listed but not a public callable (renamed or removed?): {unknown}"


def test_every_public_parameter_is_documented():
    found = failures()
    listed = set(allowed())
    new = {k: v for k, v in found.items() if k not in listed}
    fixed = sorted(listed - set(found))
    msg = "\n".join(f"{k}: {'; '.join(v)}" for k, v in sorted(new.items()))
    assert not new, f"{len(new)} public callables with undocumented or misspelled parameters:\n{msg}"
    assert not fixed, f"now documented, remove from {ALLOW_FILE.name}: {fixed}"


if __name__ == "__main__":   # python tests/test_parameters_documented.py: the current failures
    for k, v in sorted(failures().items()):
        print(f"{k}: {'; '.join(v)}")
    pytest.main([__file__, "-q"])
