"""The intuition figures' numbers: two independent computations that must agree."""
import numpy as np
import pytest

import fishlib as fl
from fishlib import intuition
from fishlib.controllers import PID, BangBang


def test_pid_terms_rebuild_the_printed_pid_ration():
    r = fl.simulate(fl.case(1), PID())
    terms = intuition.pid_terms(r)
    # recomputed from the trajectory alone, the clipped sum is the ration the PID fed, every day
    np.testing.assert_array_equal(np.clip(terms.u, 0.1, 1.0), terms.f)
    assert terms.D.iloc[0] == 0.0
    assert terms.I.iloc[0] == pytest.approx(12.0 * terms.error_g.iloc[0])


def test_pid_terms_differ_from_the_anti_windup_ration():
    # with anti-windup the integral is clamped, so the printed-PID terms no longer rebuild f
    r = fl.simulate(fl.case(1), PID(anti_windup="clamping"))
    terms = intuition.pid_terms(r)
    assert np.any(np.clip(terms.u, 0.1, 1.0) != terms.f)


def test_p_only_pi_pid_share_kp():
    res = intuition.p_only_pi_pid(fl.case(1))
    assert list(res) == ["P only", "PI", "PID"]
    # P only feeds proportionally to the error (clipped), day by day
    t = res["P only"].trajectory
    np.testing.assert_allclose(t.f, np.clip(0.1 * (t.reference_g - t.weight_g), 0.1, 1.0))


def test_receding_horizon_first_prediction_is_the_plant():
    plans, result = intuition.receding_horizon(fl.case(1), 130)
    t = result.trajectory.set_index("day")
    assert sorted(plans.morning.unique()) == [130, 131]
    for m in (130, 131):
        p = plans[plans.morning == m]
        assert list(p.k) == list(range(6)) and p.applied.sum() == 1
        # the applied first move is the ration fed that day ...
        assert p.f.iloc[0] == pytest.approx(t.loc[m, "f"], abs=1e-12)
        # ... and the model's first predicted morning is the plant's next morning (same RK4, no deaths)
        assert p.weight_pred_g.iloc[0] == pytest.approx(t.loc[m + 1, "weight_g"], rel=1e-12)
    assert np.all((plans.f >= 0.1 - 1e-9) & (plans.f <= 1 + 1e-9))


@pytest.mark.parametrize("kw", [{"day": 0}, {"day": 400}, {"day": 1.5}, {"mornings": 0}])
def test_receding_horizon_rejects_bad_days(kw):
    args = {"day": 130, **kw}
    with pytest.raises(ValueError, match="day|mornings"):
        intuition.receding_horizon(fl.case(1), **args)


def test_pid_terms_rejects_bad_input():
    r = fl.simulate(fl.case(1), BangBang())
    with pytest.raises(ValueError, match="kp"):
        intuition.pid_terms(r, kp=-1)
    with pytest.raises(ValueError, match="result"):
        intuition.pid_terms("season")
