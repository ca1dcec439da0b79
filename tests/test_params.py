import math
from dataclasses import fields

import pytest

from fishlib import Params


def test_defaults_are_the_papers_readings():
    p = Params()
    assert (p.DO_min, p.DO_crit) == (0.3, 1.0)
    assert (p.T_min, p.T_opt, p.T_max) == (24.0, 33.0, 40.0)
    assert Params.for_cases().T_opt == 29.7
    assert Params(T_opt=29.7) == Params.for_cases()
    assert p.rho == 1.0 and p.R == 0.10 and p.growth == "printed"


@pytest.mark.parametrize("kw, field", [
    ({"DO_min": 1.0, "DO_crit": 0.3}, "DO_min < DO_crit"),
    ({"T_opt": 45.0}, "T_min < T_opt < T_max"),
    ({"UIA_crit": 2.0}, "UIA_crit < UIA_max"),
    ({"R": 0.0}, "Params.R"),
    ({"R": 1.5}, "Params.R"),
    ({"h": math.nan}, "Params.h"),
    ({"k_min": -1.0}, "Params.k_min"),
    ({"a": 1.0}, "Params.a"),
    ({"growth": "other"}, "Params.growth"),
    ({"m": math.inf}, "Params.m"),
])
def test_invalid_values_name_the_field(kw, field):
    with pytest.raises(ValueError, match=field.replace("(", r"\(").replace(")", r"\)")):
        Params(**kw)


def test_frozen_and_table():
    p = Params()
    with pytest.raises(Exception):
        p.h = 1.0
    t = p.table()
    assert set(t["name"]) >= {"h", "DO_crit", "R"}


def test_every_field_has_symbol_unit_doc_and_source():
    for f in fields(Params):
        for key in ("symbol", "unit", "doc", "source"):
            assert isinstance(f.metadata.get(key), str), f"Params.{f.name} lacks metadata[{key!r}]"
        assert f.metadata["doc"] and f.metadata["source"] and f.metadata["unit"], f.name
        if f.type in ("float", float):  # every number the model uses has a LaTeX symbol
            assert f.metadata["symbol"], f.name


def test_table_is_generated_from_the_metadata():
    p = Params.for_cases(R=0.07)
    t = p.table()
    assert list(t.columns) == ["name", "symbol", "value", "unit", "meaning", "source"]
    assert list(t["name"]) == [f.name for f in fields(Params)]
    row = t.set_index("name").loc["T_opt"]
    assert row["value"] == 29.7 and row["symbol"] == r"T_{\mathrm{opt}}" and row["unit"] == "degC"
    assert t.set_index("name").loc["R", "value"] == 0.07
    assert "Sink 2010" in t.set_index("name").loc["beta", "source"]
