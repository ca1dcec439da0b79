import pytest

import fishlib as fl
from fishlib.controllers import PID, BangBang, Observation


def _obs(w, ref, day=1):
    return Observation(day=day, index=day - 1, weight_g=w, biomass_g=10 * w, alive=10, T=29.7, DO=5, UIA=0.04,
                       reference_g=ref)


def test_bang_bang_hand_steps():
    c = BangBang()
    c.setup(fl.case(1), fl.Params.for_cases())
    assert c.make_step(_obs(5.0, 6.0)).f == 1.0
    assert c.make_step(_obs(6.0, 6.0)).f == 0.1  # e <= 0 -> off
    assert c.make_step(_obs(7.0, 6.0)).f == 0.1


def test_pid_hand_steps():
    c = PID(kp=0.1, ki=0.01, kd=0.5)
    c.setup(fl.case(1), fl.Params.for_cases())
    # day 1: e = 2, I = 2, D = 0 -> 0.2 + 0.02 = 0.22
    assert c.make_step(_obs(4.0, 6.0)).f == pytest.approx(0.22)
    # day 2: e = 3, I = 5, D = 1 -> 0.3 + 0.05 + 0.5 = 0.85
    assert c.make_step(_obs(3.0, 6.0, 2)).f == pytest.approx(0.85)
    # day 3: e = -1, I = 4, D = -4 -> -0.1 + 0.04 - 2 -> saturated at 0.1
    assert c.make_step(_obs(7.0, 6.0, 3)).f == pytest.approx(0.1)


def test_pid_winds_up_and_clamping_does_not():
    printed, clamped = PID(), PID(anti_windup="clamping")
    for c in (printed, clamped):
        c.setup(fl.case(1), fl.Params.for_cases())
    for d in range(1, 31):  # 30 days of +5 g error: saturated at f = 1
        printed.make_step(_obs(1.0, 6.0, d))
        clamped.make_step(_obs(1.0, 6.0, d))
    assert printed.integral == pytest.approx(150.0)
    assert clamped.integral < 1.0
    # then the fish is 1 g ahead: the wound-up PID still feeds fully, the clamped one backs off
    assert printed.make_step(_obs(7.0, 6.0, 31)).f == 1.0
    assert clamped.make_step(_obs(7.0, 6.0, 31)).f < 1.0


def test_pid_bad_gains():
    with pytest.raises(ValueError, match="ki"):
        PID(ki=-1)
    with pytest.raises(ValueError, match="anti_windup"):
        PID(anti_windup="magic")


def test_clamped_integral_puts_output_at_the_limit():
    c = PID(kp=0.1, ki=12, kd=0.0, anti_windup="clamping")
    c.setup(fl.case(1), fl.Params.for_cases())
    assert c.make_step(_obs(5.0, 6.0)).f == 1.0  # e = 1: u = 0.1 + 12 > 1
    assert c.integral == pytest.approx((1.0 - 0.1) / 12)
    assert c.make_step(_obs(60.0, 6.0, 2)).f == 0.1  # e = -54: pd alone is below the limit
    assert c.integral == pytest.approx(0.0)  # clamped to zero, never past it
