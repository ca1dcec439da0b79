import math

import numpy as np
import pytest

from fishlib.checks import check_int, check_real


def test_check_real_accepts_and_converts():
    assert check_real("x", np.float32(0.5), 0, 1) == 0.5
    assert isinstance(check_real("x", 1, 0, 1), float)


@pytest.mark.parametrize("value", [math.nan, math.inf, True, "1", None, -0.1, 1.1])
def test_check_real_rejects_with_name_and_range(value):
    with pytest.raises(ValueError, match=r"alpha must be a finite number in \[0, 1\]"):
        check_real("alpha", value, 0, 1)


def test_open_bounds():
    with pytest.raises(ValueError, match=r"gamma must be a finite number in \[0, 1\)"):
        check_real("gamma", 1.0, 0, 1, hi_open=True)
    assert check_real("gamma", 0.0, 0, 1, hi_open=True) == 0.0


@pytest.mark.parametrize("value", [2.5, True, 0, 11, "3"])
def test_check_int_rejects(value):
    with pytest.raises(ValueError, match=r"n must be an integer in \[1, 10\]"):
        check_int("n", value, 1, 10)
    assert check_int("n", np.int64(3), 1, 10) == 3


def test_the_shared_checks_name_the_argument():
    from fishlib import checks as C

    assert C.check_choice("solver", "ipopt", ("ipopt", "sqpmethod")) == "ipopt"
    with pytest.raises(ValueError, match=r"solver must be one of \('ipopt', 'sqpmethod'\), got 'snopt'"):
        C.check_choice("solver", "snopt", ("ipopt", "sqpmethod"))
    with pytest.raises(ValueError, match="render_mode must be one of"):
        C.check_choice("render_mode", "human", (None, "rgb_array"))
    assert C.check_bool("retry", np.bool_(True)) is True
    with pytest.raises(ValueError, match="retry must be True or False, got 1"):
        C.check_bool("retry", 1)
    assert C.check_pair("b", [1, 2], 0, 3) == (1.0, 2.0)
    with pytest.raises(ValueError, match="low < high"):
        C.check_pair("b", (2, 1))
    with pytest.raises(ValueError, match=r"b\[1\] must be a finite number in \[0, 1\]"):
        C.check_pair("b", (0.5, 2), 0, 1)
    assert C.check_reals("lams", [1, 2], 2, 0.0) == (1.0, 2.0)
    with pytest.raises(ValueError, match=r"lams\[1\]"):
        C.check_reals("lams", (1, -1), 2, 0.0)
    with pytest.raises(ValueError, match="lams must be 2 numbers"):
        C.check_reals("lams", (1,), 2)
    assert C.check_keys("rates", None, ("f",)) == {}
    with pytest.raises(ValueError, match="rates must be a dict with keys among"):
        C.check_keys("rates", {"pH": 1}, ("f", "T"))
    with pytest.raises(ValueError, match="seed must be an integer in"):
        C.check_seed("seed", -1)
    with pytest.raises(ValueError, match="scenario must be a fishlib Scenario, got int"):
        C.check_instance("scenario", 3, dict, "a fishlib Scenario")
    np.testing.assert_array_equal(C.check_increasing("x", [0.1, 1.0], 0.1, 1, min_size=2), [0.1, 1.0])
    for bad, word in (([0.5], "at least 2"), ([0.5, 0.5], "strictly increasing"), ([0.0, 0.5], r"lie in \[0.1, 1\]"),
                      ([0.2, np.nan], "lie in")):
        with pytest.raises(ValueError, match=word):
            C.check_increasing("x", bad, 0.1, 1, min_size=2)
    with pytest.raises(ValueError, match=r"lie in \(0.0, 1.0\]"):
        C.check_increasing("pop", [0.0, 0.5], 0.0, 1.0, min_size=0, lo_open=True)
    a = C.check_profile("DO", [1, 2, 3], 3, 0.0)
    assert a.dtype == float and not a.flags.writeable
    for bad, word in (([1, 2], "one value per day"), ([1, np.inf, 2], "finite"), ([1, -1, 2], ">= 0")):
        with pytest.raises(ValueError, match=word):
            C.check_profile("DO", bad, 3, 0.0)


def test_scenario_replace_is_dataclasses_replace_and_with_its_alias():
    import fishlib as fl

    sc = fl.case(1)
    new = sc.replace(n_fish=3)
    assert new.n_fish == 3 and new.T is not sc.T and np.array_equal(new.T, sc.T) and sc.n_fish == 10
    assert not hasattr(fl.Scenario, "with_")   # one name (issue 19): replace
    with pytest.raises(ValueError, match="n_fish"):
        sc.replace(n_fish=0)


def test_check_each_checks_every_element_and_refuses_an_empty_sweep():
    from fishlib import checks as C

    # one checker for the sweeps of evidence, assumptions and results (it was written three times)
    assert C.check_each("lams", (0.1, 2), lambda n, v: C.check_real(n, v, 0)) == [0.1, 2.0]
    with pytest.raises(ValueError, match=r"lams\[1\] must be a finite number"):
        C.check_each("lams", [0.1, float("nan")], lambda n, v: C.check_real(n, v, 0))
    for bad in ((), "ab", {"a": 1}, 3):
        with pytest.raises(ValueError, match="lams must be a non-empty sequence"):
            C.check_each("lams", bad, lambda n, v: v)
    with pytest.raises(TypeError, match="check must be a callable"):
        C.check_each("lams", (1,), "check_real")
