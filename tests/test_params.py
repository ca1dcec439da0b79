import math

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
    assert set(t["symbol"]) >= {"h", "DO_crit", "R"}
