from dataclasses import replace

import pytest

from fishlib.calibration import calibrate_case_water, first_reduced_feeding_day
from fishlib.scenarios import CASE_WATER


@pytest.mark.parametrize("period", [56.0, 84.0])
def test_calibrated_swing_meets_the_target_day(period):
    # The swing is reported to 0.01 degC. At an 84-day period the bisection ends at about 4.711
    # degC, which rounded to nearest (4.71) switches on day 134: the reported swing must be the
    # rounded value that still meets the target (4.72), as at 56 days (the book's 4.32).
    water = calibrate_case_water(base=replace(CASE_WATER, T_period=period))
    assert first_reduced_feeding_day(water) >= 135
    assert first_reduced_feeding_day(replace(water, T_amp=water.T_amp - 0.01)) < 135  # and it is the smallest
