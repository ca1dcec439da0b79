"""Controllers without a model: constant feeding, bang-bang and PID (paper Sec. 3.1-3.2)."""
from __future__ import annotations

from ..checks import check_real
from .base import Controller, Decision, Observation

F_MIN, F_MAX = 0.1, 1.0


def _check_f(name: str, f: float) -> float:
    return check_real(name, f, 0.0, 1.0)


def _bangbang_f(weight_g: float, reference_g: float, f_on: float = F_MAX, f_off: float = F_MIN) -> float:
    """The bang-bang rule (paper Eq. 4): ``f_on`` while the fish are below the reference, else ``f_off``.

    The one definition: :class:`BangBang` and the Q-learning chapter's continuation
    (:func:`fishlib.controllers.qlearning.bangbang_action_values`) call it. A kernel, hence
    private: the arguments are not checked (``BangBang`` checks its levels once).

    Parameters
    ----------
    weight_g : float
        The mean weight the controller sees (g).
    reference_g : float
        The day's reference weight (g).
    f_on, f_off : float
        Feeding levels below and at/above the reference (the paper's 1 and 0.1).

    Examples
    --------
    >>> _bangbang_f(6.0, 6.24), _bangbang_f(6.24, 6.24)
    (1.0, 0.1)
    """
    return f_on if reference_g - weight_g > 0 else f_off


class Constant(Controller):
    """Feed a constant relative ration ``f`` in [0, 1] every day.

    Parameters
    ----------
    f : float
        The feeding rate of every day, in [0, 1].

    Examples
    --------
    >>> import fishlib as fl
    >>> fl.simulate(fl.case(1), Constant(0.0)).summary["food_g"]
    0.0
    """

    name = "Constant"

    def __init__(self, f: float = 1.0):
        self.f = _check_f("f", f)

    def make_step(self, obs: Observation) -> Decision:
        return Decision(f=self.f)

    def __repr__(self) -> str:
        return f"Constant(f={self.f})"


class BangBang(Controller):
    """f = f_on if w_ref - w > 0 else f_off (paper Eq. 4: 1 and 0.1).

    With weighing by sampling (:mod:`fishlib.measurement`) ``w`` is the last sample's mean,
    held between weighings: bang-bang has no model to predict with.

    Parameters
    ----------
    f_on : float
        Feeding while the fish are below the reference, in [0, 1] (the paper's 1).
    f_off : float
        Feeding at or above the reference, in [0, 1] (the paper's 0.1).

    Examples
    --------
    >>> import fishlib as fl
    >>> fl.simulate(fl.case(1), BangBang())
    Result(Case 1, Bang-bang: deaths 0/10, RMSE 16.345 %, food 3500.0 g)
    """

    name = "Bang-bang"

    def __init__(self, f_on: float = F_MAX, f_off: float = F_MIN):
        self.f_on = _check_f("f_on", f_on)
        self.f_off = _check_f("f_off", f_off)

    def make_step(self, obs: Observation) -> Decision:
        return Decision(f=_bangbang_f(obs.weight_g, obs.reference_g, self.f_on, self.f_off))


ANTI_WINDUP = (None, "clamping")


class PID(Controller):
    """f = kp e + ki sum(e) dt + kd de/dt, e = w_ref - w in grams, saturated to [0.1, 1].

    Discrete with dt = 1 day: the integral is the running sum of the daily errors and the
    derivative the backward difference (zero on the first day). ``anti_windup=None`` is the
    paper's loop, exactly as printed: the integral keeps growing while f is saturated, so it
    stays at f = 1 long after the fish pass the reference. ``anti_windup="clamping"``
    clamps the integral, on days when the unsaturated output is beyond a limit, to the value
    that puts the output exactly at that limit: the integral stores no more than the
    saturated actuator can use, so the output leaves saturation as soon as the error turns.

    With weighing by sampling (:mod:`fishlib.measurement`) the error uses the last sample,
    held between weighings; the integral keeps adding that held error every day.

    Parameters
    ----------
    kp, ki, kd : float
        Proportional (1/g), integral (1/(g day)) and derivative (day/g) gains, >= 0 (the paper's
        0.1, 12, 0.01).
    anti_windup : str, optional
        None (the paper's loop) or ``"clamping"``.
    f_min, f_max : float
        The saturation of the output, 0 <= f_min < f_max <= 1 (the paper's 0.1 and 1).

    Examples
    --------
    >>> PID()
    PID(kp=0.1, ki=12.0, kd=0.01, anti_windup=None)
    >>> PID(kp=-1.0)
    Traceback (most recent call last):
    ...
    ValueError: kp must be a finite number in [0.0, inf], got -1.0
    """

    name = "PID"

    def __init__(self, kp: float = 0.1, ki: float = 12.0, kd: float = 0.01, anti_windup: str | None = None,
                 f_min: float = F_MIN, f_max: float = F_MAX):
        for name, g in (("kp", kp), ("ki", ki), ("kd", kd)):
            check_real(name, g, 0.0)
        if anti_windup not in ANTI_WINDUP:
            raise ValueError(f"anti_windup must be one of {ANTI_WINDUP}, got {anti_windup!r}")
        self.kp, self.ki, self.kd = float(kp), float(ki), float(kd)
        self.anti_windup = anti_windup
        self.f_min = _check_f("f_min", f_min)
        self.f_max = _check_f("f_max", f_max)
        if self.f_min >= self.f_max:
            raise ValueError(f"f_min must be < f_max, got {f_min} and {f_max}")
        if anti_windup:
            self.name = "PID (anti-windup)"

    def setup(self, scenario, params) -> None:
        super().setup(scenario, params)
        self.integral = 0.0
        self.prev_error = None

    def make_step(self, obs: Observation) -> Decision:
        e = obs.reference_g - obs.weight_g
        de = 0.0 if self.prev_error is None else e - self.prev_error
        self.prev_error = e
        self.integral += e
        pd_part = self.kp * e + self.kd * de
        u = pd_part + self.ki * self.integral
        if self.anti_windup == "clamping" and self.ki > 0:
            # keep only the integral that puts the output at the limit it is pushed beyond
            # (never past zero, so a large error cannot flip the integral's sign)
            if u > self.f_max:
                self.integral = min(self.integral, max((self.f_max - pd_part) / self.ki, 0.0))
            elif u < self.f_min:
                self.integral = max(self.integral, min((self.f_min - pd_part) / self.ki, 0.0))
        return Decision(f=min(max(u, self.f_min), self.f_max))

    def __repr__(self) -> str:
        return f"PID(kp={self.kp}, ki={self.ki}, kd={self.kd}, anti_windup={self.anti_windup!r})"
