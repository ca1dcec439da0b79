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
