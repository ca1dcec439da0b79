"""One physiology for four datasets: Eq. 1 fitted jointly to Dampin and three published trials.

The single-dataset fit (:mod:`fishlib.estimation`, ``Params.calibrated()``) holds at 29.7 degC
only. This module fits one set of shared parameters to all the growth data we have:

* ``dampin2012``: 12 four-weekly means, 5.57 -> 433 g in 336 days, pond water 29.7 degC;
* ``workagegn2012``: 3 treatments x 1 final mean (24, 30, 32 degC, 90 days, 10 % BW a day);
* ``actasci_strains``: 3 treatments x 1 final mean (22, 28, 30 degC, 60 days, satiation read);
* ``bhujel2007``: 3 rations (1, 2, 3 % BW a day) x 33-44 digitised points, 25 degC.

Small data: 21 numbers outside Dampin besides Bhujel's figure points. Shared: the intake
coefficient ``h_feed`` and exponent ``m`` (satiation intake in grams of feed a day,
``h_feed tau(T) sigma v w**m``), the catabolism ``k_min``, ``n`` (``j`` at the paper's 0.0132,
not identifiable), the temperature response ``T_min``, ``T_opt`` (``T_max`` = 40, ``kappa`` =
4.6 as printed). Per dataset: a growth level ``level_<dataset>`` (strain, site, diet).

Food is counted in grams of feed. A gram of feed eaten becomes ``CONVERSION`` grams of tissue
before catabolism: Yang's b (1 - a) (the energy fraction of intake that goes to growth) times
the energy ratio feed / fish (:data:`fishlib.physiology.FEED_ENERGY_KCAL_G`,
:data:`fishlib.physiology.FISH_ENERGY_KCAL_G`). The growth of dataset d is::

    dw/dt = level_d CONVERSION I - k(T) w**n,    I = min(ration w, h_feed tau sigma v w**m),

which is the paper's Eq. 1 with ``h = level_d * (CONVERSION / (b (1 - a))) * h_feed``: for
``form="paper"`` :func:`joint_params` returns a plain :class:`fishlib.Params` that
:mod:`fishlib.model` runs unchanged. ``form="fasting"`` is the structural alternative compared
with it: the catabolism falls with the ration, ``k w**n (phi + (1 - phi) I / I_sat)`` (a
fasting fish lowers its metabolism to a fraction phi of a fed one's). ``form="sda"`` bounds m, n
and phi to the range a fish biologist accepts (:data:`ACCEPTED`) and lets the fed increment
follow the food eaten, ``k w**n (phi + (1 - phi) I / (h_feed w**m))`` (specific dynamic action
and feeding activity scale with the meal, so a fish fed to satiation in cold water, eating
tau(T) of its maximum, pays less). Also compared (:data:`SPECS` takes them; not stored forms):
Dampin under a seasonal cycle of the pond's measured spread (:func:`season_T`), and an intake
exponent ``m_I`` apart from the anabolism's (efficiency ``(w / W_REF)**(m - m_I)``).

Literature facts enter as weighted residuals beside the data (:func:`fact_residual_table`):
satiation intake at 5, 50 and 400 g against farm feeding tables (log ratio, SD ln 2 / 2, so
the floor's factor 2 is two SDs), the thermal optimum (T_opt ~ N(29.5, 1.25), the 27-32 degC of
the literature as +-2 SD) and the 28-day fast of a 400 g fish at 29.7 degC, penalised outside a
loss of 5-20 % ("a few percent a week"). Data residuals are log(model / measured) / 0.05, each
dataset weighted 1 / (its number of points), so every dataset counts the same.

IPOPT solves on the CasADi graph (exact derivatives); :func:`fit_scipy` re-solves with SciPy's
least squares on a numpy copy of the same equations; :func:`gauss_newton` gives the
covariance; :func:`leave_one_out` refits without each dataset and predicts it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd

from . import model
from .checks import check_bool, check_choice, check_instance, check_int, check_keys, check_real
from .data import JOINT_DATASETS, JOINT_FILE, JOINT_SHARED, read_joint
from .estimation import growth_data, pond_water
from .params import Params
from .physiology import CONVERSION, TABLE_RATION, Feed
from .trials import trial_groups

DATASETS = JOINT_DATASETS
FORMS = tuple(JOINT_SHARED)
#: A short title of each dataset for figures and tables.
TITLES = {"dampin2012": "Dampin 2012: pond, 29.7 °C, fed", "workagegn2012": "Workagegn 2012: 24–32 °C, 10 % BW",
          "actasci_strains": "strains trial: 22–30 °C, satiation", "bhujel2007": "Bhujel 2007: 25 °C, 1–3 % BW"}
SHARED = JOINT_SHARED
#: Starting values and bounds of each parameter (natural units).
START = {"h_feed": 0.15, "m": 0.67, "n": 0.9, "k_min": 0.003, "T_min": 16.0, "T_opt": 31.0, "phi": 0.3, "level": 0.8,
         "m_I": 0.67, "t_warm": 84.0, "j": 0.07}
BOUNDS = {"h_feed": (0.01, 2.0), "m": (0.3, 1.0), "n": (0.5, 1.3), "k_min": (1e-5, 0.5), "T_min": (5.0, 23.0),
          "T_opt": (27.0, 38.0), "phi": (0.0, 1.0), "level": (0.05, 5.0), "m_I": (0.3, 1.0),
          "t_warm": (-336.0, 672.0), "j": (0.0, 0.2)}
#: The range a fish biologist accepts for the exponents (Yang 1998: m = 0.67, n = 0.81; DEB: 2/3 and 1;
#: farm feeding tables: intake ~ w**0.68) and for phi, the fasting fish's metabolism as a fraction of
#: one eating its maximum ration (fed routine metabolism, with the specific dynamic action, is about
#: 1.5-3 times the standard rate).
ACCEPTED = {"m": (0.5, 1.0), "n": (0.5, 1.0), "phi": (0.3, 1.0)}
#: What each form changes in Eq. 1 besides its parameters (:data:`SHARED`): ``season`` (Dampin's
#: water is the seasonal cycle of :func:`season_T`, its warmest day ``t_warm`` fitted, instead of
#: constant), ``fed_ref`` (with phi: "max" scales the fed increment of the catabolism by the food
#: eaten over the maximum ration ``h_feed w**m``; absent: by the fraction of satiation) and
#: ``bounds`` narrower than :data:`BOUNDS`. "sda" is the smallest change of Eq. 1 found to meet the
#: in-sample floors with every parameter in :data:`ACCEPTED` (see data/README.md).
SPECS = {"paper": {"season": False, "bounds": {}},
         "fasting": {"season": False, "bounds": {}},
         "sda": {"season": False, "fed_ref": "max", "bounds": dict(ACCEPTED)}}
SIGMA_LOG = 0.05          # log-weight residual scale of the data (about 5 %)
INTAKE_SD = math.log(2.0) / 2.0
T_OPT_PRIOR = (29.5, 1.25)
FAST = {"w0": 400.0, "days": 28, "T": 29.7, "lo": 0.05, "hi": 0.18, "sd": 0.02, "sharp": 400.0}
#: Width of the rounded min(ration, satiation) of a ration-limited trial, relative to the sum.
SMOOTH_MIN = 0.02
#: Feeding-table rations (fraction of body weight a day) the satiation intake is compared to,
#: the geometric means of the sourced rows of data/tilapia_physiology_facts.csv at each size.
INTAKE_FACTS = dict(TABLE_RATION)
INTAKE_T = 29.7


@dataclass(frozen=True)
class Group:
    """One treatment the joint fit simulates: its dataset, water, ration and measurements.

    Parameters
    ----------
    dataset : str
        The source's key.
    label : str
        The treatment's label.
    T : float
        Water temperature, degC.
    water : float
        The water factor v(UIA) sigma(DO), in (0, 1].
    ration : float, optional
        Daily ration, fraction of body weight (None: satiation).
    w0 : float
        Starting weight, g.
    days : ndarray
        Measurement days.
    weights : ndarray
        Measured mean weights, g.

    Examples
    --------
    >>> g = groups()[0]
    >>> g.dataset, g.T, g.ration, g.w0, len(g.days)
    ('dampin2012', 29.7, None, 5.57, 12)
    """

    dataset: str
    label: str
    T: float
    water: float           # sigma(DO) v(UIA) of the water, which scales intake (1 if not measured)
    ration: float | None   # fraction of body weight a day; None = satiation
    w0: float
    days: np.ndarray
    weights: np.ndarray

    def __post_init__(self):
        check_choice("Group.dataset", self.dataset, DATASETS + (FAST_GROUP,))
        check_instance("Group.label", self.label, str)
        check_real("Group.T", self.T)
        check_real("Group.water", self.water, 0.0, 1.0, lo_open=True)
        if self.ration is not None:
            check_real("Group.ration", self.ration, 0.0, 1.0, lo_open=True)
        check_real("Group.w0", self.w0, 0.0, lo_open=True)
        for name in ("days", "weights"):
            values = getattr(self, name)
            arr = None if isinstance(values, str) else np.asarray(values)
            if (arr is None or arr.dtype.kind not in "iuf" or arr.ndim != 1 or arr.size == 0
                    or not np.isfinite(arr).all() or (arr <= 0).any()):
                raise ValueError(f"Group.{name} must be a 1-D array of finite numbers > 0, got {values!r}")
        if np.shape(self.days) != np.shape(self.weights):
            raise ValueError(f"Group.days and Group.weights must have one value each per point, got shapes "
                             f"{np.shape(self.days)} and {np.shape(self.weights)}")


#: The dataset name of the literature's 28-day fast, simulated as a group by :func:`_scipy_residuals`.
FAST_GROUP = "fast"


def _check_values(values, level, form):
    """The form's shared parameters (a dict, each once, nothing else) and a level, within their bounds."""
    check_choice("form", form, FORMS)
    check_instance("values", values, dict)
    allowed = SHARED[form] + (("t_warm",) if SPECS[form]["season"] else ())
    missing = [k for k in allowed if k not in values]
    if missing:
        raise ValueError(f"values lacks the {form!r} form's parameters {missing}")
    unknown = [k for k in values if k not in allowed]
    if unknown:
        raise ValueError(f"values has keys {unknown} that are not parameters of the {form!r} form {allowed}")
    for k in allowed + ("level",):
        val = level if k == "level" else values[k]
        lo, hi = _bounds(form, k) if k != "t_warm" else BOUNDS["t_warm"]
        tol = 1e-6 * max(abs(lo), abs(hi))  # IPOPT may end a hair outside a bound
        if isinstance(val, bool) or not isinstance(val, (int, float, np.integer, np.floating)) or not (
                lo - tol <= float(val) <= hi + tol):
            name = "level" if k == "level" else f"values[{k!r}]"
            raise ValueError(f"{name} must be a number in [{lo:g}, {hi:g}], got {val!r}")


def _check_array(name, values, lo=-math.inf):
    """A non-empty array of finite numbers >= lo (no bool, no string), as floats."""
    arr = None if isinstance(values, (str, bytes)) else np.asarray(values)
    if (arr is None or arr.dtype.kind not in "iuf" or arr.size == 0 or not np.isfinite(arr).all()
            or (arr < lo).any()):
        raise ValueError(f"{name} must be a finite number >= {lo:g} or an array of them, got {values!r}")
    return arr.astype(float)


def groups(trials_path=None) -> list[Group]:
    """Dampin (pond water: 29.7 degC, v(UIA) from the measured ammonia) and the trials' treatments.

    The trials' oxygen (5.7-6.7 mg/L where stated) is above DO_crit and their ammonia is not
    stated, so their water factor is 1; Dampin's is v(0.113 mg/L) = 0.961.

    Parameters
    ----------
    trials_path : str or Path, optional
        The trials file; None: the committed one.

    Examples
    --------
    >>> [(g.dataset, g.label) for g in groups()][:3]
    [('dampin2012', 'pond'), ('workagegn2012', '24C'), ('workagegn2012', '30C')]
    """
    d, w = growth_data(), pond_water()
    base = Params.for_cases()
    wf = float(model.sigma(w.DO, base) * model.v(w.UIA, base))
    out = [Group("dampin2012", "pond", w.T, wf, None, d.w0, d.days[1:].astype(float), d.mean[1:].astype(float))]
    try:
        trials = trial_groups(trials_path)
    except ValueError as exc:  # the file's own error, said of the argument that named it
        raise ValueError(f"trials_path: {exc}") from None
    for t in trials:
        out.append(Group(t.dataset, t.treatment, t.T, 1.0, t.ration, t.w0, t.days, t.weights))
    return out


def _ns(values: dict, form: str | None = None) -> SimpleNamespace:
    p = Params()
    extra = {"fed_ref": SPECS[form]["fed_ref"]} if form is not None and "fed_ref" in SPECS[form] else {}
    return SimpleNamespace(**{"T_max": p.T_max, "kappa": p.kappa, "j": p.j, **values, **extra})


def _rate(w, th, T, water, ration, f, ops):
    """dw/dt of the joint model (any backend); ``ration`` None: fed f x satiation."""
    w = ops.fmax(w, 1e-9)
    m_i = getattr(th, "m_I", None)
    isat = th.h_feed * model.tau(T, th, ops) * water * w**(th.m if m_i is None else m_i)
    intake = f * isat if ration is None else _smooth_min(ration * w, isat, ops)
    cat = model.catabolism(T, th, ops) * w**th.n
    if getattr(th, "phi", None) is not None:
        if getattr(th, "fed_ref", None) == "max":  # the fed increment follows the food eaten, I / (h_feed w**m)
            cat = cat * (th.phi + (1.0 - th.phi) * intake / (th.h_feed * w**(th.m if m_i is None else m_i)))
        else:
            cat = cat * (th.phi + (1.0 - th.phi) * intake / isat)
    if m_i is not None:  # the intake's exponent apart from the anabolism's: efficiency (w / W_REF)**(m - m_I)
        return th.level * CONVERSION * intake * (w / W_REF) ** (th.m - m_i) - cat
    return th.level * CONVERSION * intake - cat


#: Reference weight (g) at which a form with its own intake exponent m_I converts feed at level x CONVERSION.
W_REF = 50.0
#: Period (days) of Dampin's seasonal water: one cycle over the 336-day culture, so its mean and SD over the
#: culture are the pond's measured 29.7 and 2.06 degC exactly.
SEASON_PERIOD = 336.0


def pond_season(path=None) -> tuple[float, float]:
    """Mean (degC) and amplitude (sqrt(2) SD) of the pond's seasonal temperature cycle.

    Parameters
    ----------
    path : str or Path, optional
        The pond's conditions file; None: the committed one.

    Examples
    --------
    >>> mean, amp = pond_season()
    >>> mean, round(amp, 4)
    (29.7, 2.9133)
    """
    from .data import load_pond_conditions

    row = load_pond_conditions(path).loc["temperature"]
    return float(row["mean"]), math.sqrt(2.0) * float(row["std"])


def season_T(day, t_warm, ops=None):
    """Water temperature of Dampin's pond on culture day ``day`` (0-based) in its seasonal cycle.

    ``mean + amplitude cos(2 pi (day + 0.5 - t_warm) / SEASON_PERIOD)`` (:func:`pond_season`): the
    warmest water on culture day ``t_warm``, each day's value at its midpoint. ``ops`` None:
    numpy; :data:`fishlib.model.CASADI` for a symbolic ``t_warm``.

    Parameters
    ----------
    day : float or array
        Culture day, 0-based.
    t_warm : float or CasADi symbol
        Culture day of the warmest water.
    ops : namespace, optional
        None: numpy; :data:`fishlib.model.CASADI` for a symbolic ``t_warm``.

    Examples
    --------
    >>> round(float(season_T(83.5, 84.0)), 4), round(float(np.mean(season_T(np.arange(336), 10.0))), 10)
    (32.6133, 29.7)
    """
    check_choice("ops", ops, (None, model.NUMPY, model.CASADI))
    mean, amp = pond_season()
    if ops is None or ops is model.NUMPY:
        day = _check_array("day", day)
        t_warm = check_real("t_warm", t_warm)
        return mean + amp * np.cos(2.0 * math.pi * (np.asarray(day, float) + 0.5 - t_warm) / SEASON_PERIOD)
    import casadi as ca

    return mean + amp * ca.cos(2.0 * math.pi * (day + 0.5 - t_warm) / SEASON_PERIOD)


def _seasonal(form: str, g) -> bool:
    return bool(SPECS[form]["season"]) and g.dataset == "dampin2012"


def _bounds(form: str, name: str) -> tuple[float, float]:
    key = "level" if name.startswith("level") else name
    return SPECS[form]["bounds"].get(key, BOUNDS[key])


def _smooth_min(a, b, ops):
    """min(a, b) rounded within about 1 % of the kink, so the fit's objective stays smooth."""
    d = SMOOTH_MIN * (a + b)
    if ops is model.NUMPY:
        sqrt = np.sqrt
    else:
        import casadi as ca

        sqrt = ca.sqrt
    return 0.5 * (a + b - sqrt((a - b) ** 2 + d * d))


def _interp_matrix(days: np.ndarray, n_days: int) -> np.ndarray:
    """Linear interpolation of a daily trajectory (days 0..n_days) at fractional ``days``."""
    M = np.zeros((len(days), n_days + 1))
    for i, d in enumerate(days):
        lo = min(int(math.floor(d)), n_days - 1)
        t = d - lo
        M[i, lo], M[i, lo + 1] = 1.0 - t, t
    return M


def simulate_group(g: Group, values: dict, level: float, form: str = "paper", f: float = 1.0) -> np.ndarray:
    """Numpy trajectory of one group (days 0..ceil(last day)), RK4 with model.SUBSTEPS a day.

    Parameters
    ----------
    g : Group
        The treatment.
    values : dict
        The form's shared parameters, by name.
    level : float
        The site's growth level (> 0).
    form : str
        ``"paper"`` (Eq. 1) or ``"fasting"`` (catabolism falling with the ration).
    f : float
        Feeding, fraction of satiation, in [0, 1].

    Examples
    --------
    >>> g = groups()[0]
    >>> v = {"h_feed": 0.15, "m": 0.67, "n": 0.9, "k_min": 0.003, "T_min": 16.0, "T_opt": 31.0}
    >>> round(float(simulate_group(g, v, 0.8)[28]), 2)
    24.22
    """
    check_instance("g", g, Group, "a fishlib.joint_fit.Group")
    _check_values(values, level, form)
    f = check_real("f", f, 0.0, 1.0)
    if form == "fasting":
        th = _ns({**values, "level": level}, form)
    else:
        th = _ns({**{k: values[k] for k in SHARED[form]}, "level": level}, form)
    n = int(math.ceil(g.days.max()))
    w = np.empty(n + 1)
    w[0] = g.w0
    Ts = season_T(np.arange(n), values["t_warm"]) if _seasonal(form, g) else np.full(n, g.T)
    for d in range(n):
        w[d + 1] = max(model.rk4(lambda x: _rate(x, th, Ts[d], g.water, g.ration, f, model.NUMPY), w[d]), 0.0)
    return w


class JointFish:
    """One fish of a joint-fit form, for :func:`fishlib.physiology.physiology_checks`.

    ``values`` are the form's shared parameters, ``level`` the growth level of the site it
    stands for (default: Dampin's). ``rate(w, f, T, DO, UIA)`` is dw/dt (g/day) fed ``f`` x
    satiation, ``satiation_intake(w, T, DO, UIA)`` in g feed a day, ``dampin_T`` the daily
    temperatures of Dampin's water in that form (None: constant 29.7 degC).

    Parameters
    ----------
    values : dict
        The form's shared parameters, by name.
    level : float
        The growth level of the site it stands for.
    form : str
        ``"paper"`` (Eq. 1) or ``"fasting"`` (catabolism falling with the ration).

    Examples
    --------
    >>> v = {"h_feed": 0.15, "m": 0.67, "n": 0.9, "k_min": 0.003, "T_min": 16.0, "T_opt": 31.0}
    >>> fish = JointFish(v, 0.8)
    >>> round(float(fish.satiation_intake(50.0, 29.7)), 4), round(float(fish.rate(50.0, 0.0, 29.7, None, None)), 4)
    (2.062, -0.1215)
    """

    def __init__(self, values: dict, level: float, form: str = "paper"):
        _check_values(values, level, form)
        self.form, self.values, self.level = form, {k: float(values[k]) for k in SHARED[form]}, float(level)
        self._th = _ns({**self.values, "level": self.level}, form)
        self._p = Params.for_cases()
        self.dampin_T = season_T(np.arange(336), self.values["t_warm"]) if SPECS[form]["season"] else None

    def _water(self, DO, UIA):
        water = 1.0
        if DO is not None:
            water = water * model.sigma(DO, self._p)
        if UIA is not None:
            water = water * model.v(UIA, self._p)
        return water

    def rate(self, w, f, T, DO, UIA):
        """dw/dt, g/day, of a fish of ``w`` g (>= 0) fed ``f`` (in [0, 1]) x satiation (numpy; arrays broadcast).

        Parameters
        ----------
        w : float or array
            Weight of a fish, g.
        f : float or array
            Feeding, fraction of satiation, in [0, 1].
        T : float or array
            Water temperature, degC.
        DO, UIA : float or array
            Dissolved oxygen and unionized ammonia, mg/L.
        """
        _check_array("w", w, 0.0)
        if (_check_array("f", f, 0.0) > 1.0).any():
            raise ValueError(f"f must be a fraction of satiation in [0, 1], got {f!r}")
        return self._rate_unchecked(w, f, T, DO, UIA)

    def _rate_unchecked(self, w, f, T, DO, UIA):
        w = np.asarray(w, float)
        return np.where(w > 0.0, _rate(np.maximum(w, 1e-300), self._th, T, self._water(DO, UIA), None, f, model.NUMPY),
                        0.0)

    def satiation_intake(self, w, T, DO=None, UIA=None):
        """Satiation intake in g feed a day of a fish of ``w`` g (> 0).

        Parameters
        ----------
        w : float or array
            Weight of a fish, g.
        T : float or array
            Water temperature, degC.
        DO, UIA : float or array, optional
            Dissolved oxygen and unionized ammonia, mg/L; None: unlimiting water.
        """
        w = _check_array("w", w, 0.0)
        if (w <= 0.0).any():
            raise ValueError(f"w must be > 0 g, got {w!r}")
        th = self._th
        m = getattr(th, "m_I", th.m)
        return th.h_feed * model.tau(T, th) * self._water(DO, UIA) * w**m


class JointFit:
    """Weighted least squares of the joint model over ``datasets`` (CasADi graph, IPOPT).

    ``form`` is "paper" (Eq. 1) or "fasting" (catabolism falling with the ration). ``facts``
    adds the literature residuals (intake, T_opt prior, the fast). ``names`` are the free
    parameters: the shared ones of ``form`` and ``level_<dataset>`` of each fitted dataset.

    Parameters
    ----------
    datasets : sequence of str
        The datasets fitted.
    form : str
        ``"paper"`` (Eq. 1) or ``"fasting"`` (catabolism falling with the ration).
    facts : bool
        Add the literature residuals.
    trials_path : str or Path, optional
        The trials file; None: the committed one.

    Examples
    --------
    Workagegn's three temperatures alone, the physiology held at a trial value, its level fitted:

    >>> fit = JointFit(datasets=("workagegn2012",), facts=False)
    >>> x = fit.start()
    >>> sol = fit.fit(fixed={n: x[i] for i, n in enumerate(fit.names) if not n.startswith("level")})
    >>> sol["success"], round(float(sol["theta"][-1]), 3)
    (True, 0.463)
    """

    def __init__(self, datasets=DATASETS, form: str = "paper", facts: bool = True, trials_path=None):
        import casadi as ca

        check_choice("form", form, FORMS)
        facts = check_bool("facts", facts)
        if isinstance(datasets, str) or not isinstance(datasets, (tuple, list)):
            raise ValueError(f"datasets must be a tuple or list of distinct names among {DATASETS}, got {datasets!r}")
        datasets = tuple(datasets)
        if not datasets or any(d not in DATASETS for d in datasets) or len(set(datasets)) != len(datasets):
            raise ValueError(f"datasets must be distinct names among {DATASETS}, got {datasets!r}")
        self.form, self.datasets, self.facts = form, datasets, facts
        self.groups = [g for g in groups(trials_path) if g.dataset in datasets]
        self.names = SHARED[form] + tuple(f"level_{d}" for d in datasets)
        theta = ca.SX.sym("theta", len(self.names))
        sym = dict(zip(self.names, [theta[i] for i in range(len(self.names))]))
        shared = {k: sym[k] for k in SHARED[form]}
        res, self._rows = [], []
        npts = {d: sum(len(g.days) for g in self.groups if g.dataset == d) for d in datasets}
        preds = []
        for g in self.groups:
            th = _ns({**shared, "level": sym[f"level_{g.dataset}"]}, form)
            ws = ca.SX.sym("w")
            n = int(math.ceil(g.days.max()))
            w, traj = ca.SX(g.w0), [ca.SX(g.w0)]
            if _seasonal(form, g):
                Ts = ca.SX.sym("T")
                day = ca.Function("day", [ws, theta, Ts], [ca.fmax(model.rk4(
                    lambda x: _rate(x, th, Ts, g.water, g.ration, 1.0, model.CASADI), ws), 0.0)])
                for d in range(n):
                    w = day(w, theta, season_T(d, sym["t_warm"], model.CASADI))
                    traj.append(w)
            else:
                day = ca.Function("day", [ws, theta], [ca.fmax(model.rk4(
                    lambda x: _rate(x, th, g.T, g.water, g.ration, 1.0, model.CASADI), ws), 0.0)])
                for _ in range(n):
                    w = day(w, theta)
                    traj.append(w)
            pred = ca.mtimes(ca.DM(_interp_matrix(g.days, n)), ca.vertcat(*traj))
            preds.append(pred)
            res.append(ca.log(pred / ca.DM(g.weights)) / (SIGMA_LOG * math.sqrt(npts[g.dataset])))
            self._rows += [("data", g.dataset, g.label, float(d)) for d in g.days]
        self.predict_fn = ca.Function("predict", [theta], [ca.vertcat(*preds)])
        if facts:
            th = _ns({**shared, "level": 1.0}, form)
            for w_fact, ration in INTAKE_FACTS.items():
                isat = th.h_feed * model.tau(INTAKE_T, th, model.CASADI) * w_fact**th.m
                res.append(ca.log(isat / (ration * w_fact)) / INTAKE_SD)
                self._rows.append(("intake", "feeding tables", f"{w_fact:g} g", INTAKE_T))
            res.append((shared["T_opt"] - T_OPT_PRIOR[0]) / T_OPT_PRIOR[1])
            self._rows.append(("prior", "T_opt", "27-32 degC", T_OPT_PRIOR[0]))
            ws = ca.SX.sym("w")
            day = ca.Function("fast", [ws, theta], [ca.fmax(model.rk4(
                lambda x: _rate(x, th, FAST["T"], 1.0, None, 0.0, model.CASADI), ws), 0.0)])
            w = ca.SX(FAST["w0"])
            for _ in range(FAST["days"]):
                w = day(w, theta)
            loss = 1.0 - w / FAST["w0"]
            s = FAST["sharp"]
            soft = (ca.log1p(ca.exp(s * (loss - FAST["hi"]))) + ca.log1p(ca.exp(s * (FAST["lo"] - loss)))) / s
            res.append(soft / FAST["sd"])
            self._rows.append(("fast", "28-day fast", "400 g, 29.7 degC", FAST["hi"]))
            self.fast_fn = ca.Function("fast_loss", [theta], [loss])
        r = ca.vertcat(*res)
        self.residual_fn = ca.Function("residuals", [theta], [r])
        self.jacobian_fn = ca.Function("jacobian", [theta], [ca.jacobian(r, theta)])
        self.lb = np.array([_bounds(form, n)[0] for n in self.names])
        self.ub = np.array([_bounds(form, n)[1] for n in self.names])
        self.scale = np.array([max(abs(v), 1e-3) for v in self.start()])
        x = ca.SX.sym("x", len(self.names))
        self._nlp = {"x": x, "f": 0.5 * ca.sumsqr(self.residual_fn(x * self.scale))}
        self._solver_fn = None

    def start(self) -> np.ndarray:
        """The starting values (natural units)."""
        return np.array([START["level" if n.startswith("level") else n] for n in self.names], float)

    @property
    def _solver(self):
        if self._solver_fn is None:
            import casadi as ca

            self._solver_fn = ca.nlpsol("joint", "ipopt", self._nlp, {
                "print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-10,
                "ipopt.max_iter": 1000})
        return self._solver_fn

    def _check_theta(self, theta, name: str = "theta") -> np.ndarray:
        """``theta`` as a float array if it holds one finite number per name of :attr:`names`, else ValueError."""
        arr = None if isinstance(theta, (str, bytes)) else np.asarray(theta)
        if (arr is None or arr.dtype.kind not in "iuf" or arr.shape != (len(self.names),)
                or not np.isfinite(arr).all()):
            raise ValueError(f"{name} must be {len(self.names)} finite numbers, one per parameter {self.names}, "
                             f"got {theta!r}")
        return arr.astype(float)

    def residuals(self, theta) -> np.ndarray:
        """The weighted residuals (data, then facts), see :attr:`rows`.

        Parameters
        ----------
        theta : array_like
            Values of ``fit.names``, natural units.
        """
        return np.asarray(self.residual_fn(self._check_theta(theta))).ravel()

    def jacobian(self, theta) -> np.ndarray:
        """d residuals / d theta (natural units), exact (CasADi).

        Parameters
        ----------
        theta : array_like
            Values of ``fit.names``, natural units.
        """
        return np.asarray(self.jacobian_fn(self._check_theta(theta)))

    def predict(self, theta) -> np.ndarray:
        """Model weights (g) at every measured point, in the order of :attr:`rows`' data rows.

        Parameters
        ----------
        theta : array_like
            Values of ``fit.names``, natural units.
        """
        return np.asarray(self.predict_fn(self._check_theta(theta))).ravel()

    @property
    def rows(self) -> pd.DataFrame:
        """What each residual is: kind, dataset (or fact), treatment, day (or the fact's value)."""
        return pd.DataFrame(self._rows, columns=["kind", "dataset", "treatment", "day"])

    def fit(self, x0=None, fixed: dict | None = None) -> dict:
        """IPOPT estimate from ``x0`` (natural units; default :meth:`start`); ``fixed`` pins parameters.

        Parameters
        ----------
        x0 : array_like, optional
            Starting values (natural units); None: :meth:`start`.
        fixed : dict, optional
            Name -> value pinning parameters.
        """
        x0 = self.start() if x0 is None else self._check_theta(x0, "x0")
        fixed = check_keys("fixed", fixed, self.names)
        for n, val in fixed.items():
            check_real(f"fixed[{n!r}]", val)
        lb, ub = self.lb / self.scale, self.ub / self.scale
        z0 = np.clip(x0 / self.scale, lb, ub)
        for n, val in fixed.items():
            i = self.names.index(n)
            lb[i] = ub[i] = z0[i] = val / self.scale[i]
        sol = self._solver(x0=z0, lbx=lb, ubx=ub)
        theta = np.asarray(sol["x"]).ravel() * self.scale
        stats = self._solver.stats()
        return {"theta": theta, "cost": float(sol["f"]), "rss": float(2 * sol["f"]),
                "success": bool(stats["success"]), "status": stats["return_status"]}

    def values(self, theta) -> dict:
        """``theta`` as a dict by name.

        Parameters
        ----------
        theta : array_like
            Values of ``fit.names``, natural units.
        """
        return dict(zip(self.names, (float(t) for t in self._check_theta(theta))))


def relative_rmse(fit: JointFit, theta) -> dict:
    """Relative RMSE (%) of each fitted dataset at ``theta``: sqrt(mean((model - measured) / measured)**2).

    Parameters
    ----------
    fit : JointFit
        The joint fit.
    theta : array_like
        Values of ``fit.names``, natural units.

    Examples
    --------
    >>> fit = JointFit(datasets=("workagegn2012",), facts=False)
    >>> round(relative_rmse(fit, fit.start())["workagegn2012"], 1)
    196.0
    """
    check_instance("fit", fit, JointFit, "a fishlib.joint_fit.JointFit")
    pred = fit.predict(theta)
    obs = np.concatenate([g.weights for g in fit.groups])
    ds = np.concatenate([[g.dataset] * len(g.days) for g in fit.groups])
    rel = (pred - obs) / obs
    return {d: float(100 * np.sqrt(np.mean(rel[ds == d] ** 2))) for d in fit.datasets}


def gauss_newton(fit: JointFit, theta) -> dict:
    """Gauss-Newton covariance at ``theta``: with the residual scales as absolute SDs, and s**2-scaled.

    Parameters at a bound are left out (their rows of the covariance are NaN).

    Parameters
    ----------
    fit : JointFit
        The joint fit.
    theta : array_like
        Values of ``fit.names``, natural units.

    Examples
    --------
    >>> fit = JointFit(datasets=("workagegn2012",), facts=False)
    >>> gn = gauss_newton(fit, fit.start())
    >>> gn["cov"].shape
    (7, 7)
    """
    check_instance("fit", fit, JointFit, "a fishlib.joint_fit.JointFit")
    theta = fit._check_theta(theta)
    J, r = fit.jacobian(theta), fit.residuals(theta)
    free = (theta > fit.lb * (1 + 1e-6) + 1e-9) & (theta < fit.ub * (1 - 1e-6) - 1e-9)
    Jf = J[:, free]
    N, p = Jf.shape
    cov = np.full((len(theta), len(theta)), np.nan)
    inv = np.linalg.pinv(Jf.T @ Jf)
    s2 = float(r @ r / max(N - p, 1))
    cov_abs = cov.copy()
    idx = np.flatnonzero(free)
    cov_abs[np.ix_(idx, idx)] = inv
    cov[np.ix_(idx, idx)] = s2 * inv
    return {"cov": cov, "cov_absolute": cov_abs, "s2": s2, "dof": N - p, "free": free}


def fit_scipy(fit: JointFit, x0, max_nfev: int = 400) -> np.ndarray:
    """The same optimum by scipy.optimize.least_squares on the numpy model (finite differences).

    An independent check of :meth:`JointFit.fit`: the residuals are rebuilt from
    :func:`simulate_group` (numpy RK4), the solver is SciPy's trust region from ``x0``.

    Parameters
    ----------
    fit : JointFit
        The joint fit.
    x0 : array_like
        Starting values (natural units).
    max_nfev : int
        Largest number of residual evaluations (>= 1).

    Examples
    --------
    >>> fit = JointFit(datasets=("workagegn2012",), facts=False)
    >>> fixed = fit.start()
    >>> res = _scipy_residuals(fit, fixed)
    >>> bool(np.allclose(res, fit.residuals(fixed), rtol=1e-9))
    True
    """
    from scipy.optimize import least_squares

    check_instance("fit", fit, JointFit, "a fishlib.joint_fit.JointFit")
    x0, max_nfev = fit._check_theta(x0, "x0"), check_int("max_nfev", max_nfev, 1)
    lb, ub = fit.lb / fit.scale, fit.ub / fit.scale
    z0 = np.clip(x0 / fit.scale, lb + 1e-9 * (ub - lb), ub - 1e-9 * (ub - lb))
    sol = least_squares(lambda z: _scipy_residuals(fit, z * fit.scale), z0, bounds=(lb, ub), jac="2-point", x_scale="jac",
                        xtol=1e-12, ftol=1e-12, gtol=1e-10, max_nfev=max_nfev)
    return sol.x * fit.scale


def _scipy_residuals(fit: JointFit, theta) -> np.ndarray:
    v = fit.values(theta)
    shared = {k: v[k] for k in SHARED[fit.form]}
    npts = {d: sum(len(g.days) for g in fit.groups if g.dataset == d) for d in fit.datasets}
    out = []
    for g in fit.groups:
        traj = simulate_group(g, shared, v[f"level_{g.dataset}"], fit.form)
        pred = _interp_matrix(g.days, len(traj) - 1) @ traj
        out.append(np.log(pred / g.weights) / (SIGMA_LOG * math.sqrt(npts[g.dataset])))
    if fit.facts:
        th = _ns({**shared, "level": 1.0}, fit.form)
        for w_fact, ration in INTAKE_FACTS.items():
            isat = th.h_feed * model.tau(INTAKE_T, th) * w_fact**th.m
            out.append([math.log(isat / (ration * w_fact)) / INTAKE_SD])
        out.append([(shared["T_opt"] - T_OPT_PRIOR[0]) / T_OPT_PRIOR[1]])
        fg = Group(FAST_GROUP, "", FAST["T"], 1.0, None, FAST["w0"], np.array([float(FAST["days"])]), np.ones(1))
        loss = 1.0 - simulate_group(fg, shared, 1.0, fit.form, f=0.0)[-1] / FAST["w0"]
        s = FAST["sharp"]
        soft = (np.logaddexp(0.0, s * (loss - FAST["hi"])) + np.logaddexp(0.0, s * (FAST["lo"] - loss))) / s
        out.append([soft / FAST["sd"]])
    return np.concatenate([np.atleast_1d(np.asarray(o, float)) for o in out])


def predict_dataset(dataset: str, values: dict, level: float, form: str = "paper") -> pd.DataFrame:
    """Predicted and measured weights of one dataset's points, with the relative error.

    Parameters
    ----------
    dataset : str
        The dataset predicted.
    values : dict
        The form's shared parameters, by name.
    level : float
        The site's growth level (> 0).
    form : str
        ``"paper"`` (Eq. 1) or ``"fasting"`` (catabolism falling with the ration).

    Examples
    --------
    >>> v = {"h_feed": 0.15, "m": 0.67, "n": 0.9, "k_min": 0.003, "T_min": 16.0, "T_opt": 31.0}
    >>> predict_dataset("actasci_strains", v, 0.8)[["treatment", "day", "measured_g"]].values.tolist()[0]
    ['22C', 60.0, 10.52]
    """
    check_choice("dataset", dataset, DATASETS)
    _check_values(values, level, form)
    rows = []
    for g in groups():
        if g.dataset != dataset:
            continue
        traj = simulate_group(g, values, level, form)
        pred = _interp_matrix(g.days, len(traj) - 1) @ traj
        rows += [{"dataset": dataset, "treatment": g.label, "day": float(d), "measured_g": float(o),
                  "predicted_g": float(p), "rel_error": float((p - o) / o)} for d, o, p in zip(g.days, g.weights, pred)]
    return pd.DataFrame(rows)


def leave_one_out(form: str = "paper", fits: dict | None = None) -> pd.DataFrame:
    """Leave-one-dataset-out: refit without each dataset, predict it; relative RMSE (%).

    Two predictions of the left-out dataset, both with the physiology fitted without it:
    ``rmse_new_site_pct`` with its growth level set to the geometric mean of the other
    datasets' levels (a site never seen), ``rmse_level_refit_pct`` with only its own level
    fitted to it (does the physiology - temperature response, size scaling, ration
    response - carry over?). ``fits`` may pass prebuilt {dataset: JointFit without it}.

    Parameters
    ----------
    form : str
        ``"paper"`` (Eq. 1) or ``"fasting"`` (catabolism falling with the ration).
    fits : dict, optional
        Left-out dataset -> an already built JointFit without it; None: built here.

    Examples
    --------
    Eight fits (about two minutes):

    >>> loo = leave_one_out("paper")  # doctest: +SKIP
    >>> loo[["left_out", "rmse_new_site_pct", "rmse_level_refit_pct"]]  # doctest: +SKIP
    """
    check_choice("form", form, FORMS)
    for d, fit in check_keys("fits", fits, DATASETS).items():
        check_instance(f"fits[{d!r}]", fit, JointFit, "a fishlib.joint_fit.JointFit")
        if fit.form != form or set(fit.datasets) != set(DATASETS) - {d}:
            raise ValueError(f"fits[{d!r}] must be a {form!r} fit of every dataset but {d}, got a {fit.form!r} fit "
                             f"of {fit.datasets}")
    rows = []
    for d in DATASETS:
        others = tuple(x for x in DATASETS if x != d)
        fit = (fits or {}).get(d) or JointFit(others, form)
        sol = fit.fit()
        v = fit.values(sol["theta"])
        shared = {k: v[k] for k in SHARED[form]}
        level_new = float(np.exp(np.mean([np.log(v[f"level_{o}"]) for o in others])))
        new = predict_dataset(d, shared, level_new, form)
        one = JointFit((d,), form, facts=False)
        x0 = np.array([shared.get(n, level_new) for n in one.names])
        site = ("t_warm",) if SPECS[form]["season"] and d == "dampin2012" else ()  # the pond's calendar is the site's
        sol1 = one.fit(x0=x0, fixed={k: shared[k] for k in SHARED[form] if k not in site})
        level_fit = float(sol1["theta"][-1])
        refit = predict_dataset(d, {**shared, **{k: float(sol1["theta"][one.names.index(k)]) for k in site}},
                                level_fit, form)
        rows.append({"left_out": d, "success": sol["success"] and sol1["success"], "level_new_site": level_new,
                     "level_refit": level_fit,
                     "rmse_new_site_pct": float(100 * np.sqrt(np.mean(new["rel_error"] ** 2))),
                     "rmse_level_refit_pct": float(100 * np.sqrt(np.mean(refit["rel_error"] ** 2))),
                     **{f"shared_{k}": val for k, val in shared.items()}})
    return pd.DataFrame(rows)


def dataset_predictions(loo: pd.DataFrame, path=None) -> pd.DataFrame:
    """Every dataset's points predicted twice: by the stored joint fit and left out of it.

    ``loo`` is :func:`leave_one_out`'s table for the stored form; each left-out dataset is
    predicted with the physiology fitted without it and its own level refitted (its
    ``rmse_level_refit_pct``). Columns: those of :func:`predict_dataset` and ``fit``
    ("joint fit" or "left out").

    Parameters
    ----------
    loo : pandas.DataFrame
        :func:`leave_one_out`'s table for the stored form.
    path : str or Path, optional
        The stored fit's file; None: data/joint_parameters.csv.

    Examples
    --------
    >>> loo = leave_one_out("paper")  # doctest: +SKIP
    >>> dataset_predictions(loo).groupby("fit").size().tolist()  # doctest: +SKIP
    [163, 163]
    """
    df = read_joint(path)
    form = df["form"].iloc[0]
    loo = check_instance("loo", loo, pd.DataFrame, "a leave_one_out table")
    need = ["left_out", "level_refit"] + [f"shared_{k}" for k in SHARED[form]]
    missing = [c for c in need if c not in loo.columns]
    if missing or sorted(loo["left_out"]) != sorted(DATASETS):
        raise ValueError(f"loo must be leave_one_out({form!r})'s table (one row per dataset, columns {need}); "
                         f"lacking {missing}, rows {list(loo['left_out']) if 'left_out' in loo else []}")
    v = dict(zip(df["parameter"], df["estimate"].astype(float)))
    shared = {k: v[k] for k in SHARED[form]}
    frames = []
    for d in DATASETS:
        frames.append(predict_dataset(d, shared, v[f"level_{d}"], form).assign(fit="joint fit"))
        row = loo.set_index("left_out").loc[d]
        out = {k: float(row[f"shared_{k}"]) for k in SHARED[form]}
        frames.append(predict_dataset(d, out, float(row["level_refit"]), form).assign(fit="left out"))
    return pd.concat(frames, ignore_index=True)


# --- the stored joint fit (data/joint_parameters.csv) ----------------------------------------
def joint_table(form: str = "paper", fit: JointFit | None = None) -> pd.DataFrame:
    """Fit all four datasets and tabulate: one row per parameter, estimate and Gauss-Newton interval.

    Columns: ``parameter``, ``form``, ``estimate``, ``se_gn`` (s**2-scaled; NaN at a bound),
    ``gn_lo``, ``gn_hi`` (95 %), ``lower_bound``, ``upper_bound``, ``at_bound``, ``s2``,
    ``rss``, and ``rmse_<dataset>_pct``, the fit's relative RMSE of each dataset.

    Parameters
    ----------
    form : str
        ``"paper"`` (Eq. 1) or ``"fasting"`` (catabolism falling with the ration).
    fit : JointFit, optional
        An already built fit of ``form``; None: built here.

    Examples
    --------
    One form's fit (about 10 s):

    >>> table = joint_table("paper")  # doctest: +SKIP
    >>> table[["parameter", "estimate", "gn_lo", "gn_hi", "at_bound"]].head(2)  # doctest: +SKIP
      parameter  estimate     gn_lo     gn_hi  at_bound
    0    h_feed  0.283...
    """
    check_choice("form", form, FORMS)
    if fit is None:
        fit = JointFit(DATASETS, form)
    check_instance("fit", fit, JointFit, "a fishlib.joint_fit.JointFit")
    if fit.form != form:
        raise ValueError(f"form must be the fit's form {fit.form!r}, got {form!r}")
    sol = fit.fit()
    if not sol["success"]:
        raise RuntimeError(f"the joint fit failed: {sol['status']}")
    theta = sol["theta"]
    gn = gauss_newton(fit, theta)
    se = np.sqrt(np.diag(gn["cov"]))
    rm = relative_rmse(fit, theta)
    df = pd.DataFrame({"parameter": fit.names, "form": form, "estimate": theta, "se_gn": se,
                       "gn_lo": theta - 1.959963984540054 * se, "gn_hi": theta + 1.959963984540054 * se,
                       "lower_bound": fit.lb, "upper_bound": fit.ub, "at_bound": ~gn["free"],
                       "s2": gn["s2"], "rss": sol["rss"]})
    for d, v in rm.items():
        df[f"rmse_{d}_pct"] = v
    return df


def write_joint(path=None, form: str = "paper") -> pd.DataFrame:
    """Run :func:`joint_table` and write it atomically (a temporary file, then os.replace).

    Written through :func:`fishlib.atomic.write_atomic`, like every file fishlib writes.

    Parameters
    ----------
    path : str or Path, optional
        Where to write; None: data/joint_parameters.csv.
    form : str
        ``"paper"`` (Eq. 1) or ``"fasting"`` (catabolism falling with the ration).

    Examples
    --------
    The four-dataset fit takes about 20 s; the stored file is what it wrote:

    >>> table = write_joint()  # doctest: +SKIP
    >>> table.equals(read_joint())  # doctest: +SKIP
    True
    """
    from .atomic import write_atomic

    path = Path(JOINT_FILE if path is None else path)
    check_choice("form", form, FORMS)
    df = joint_table(form)
    write_atomic(path, lambda tmp: df.to_csv(tmp, index=False, float_format="%.12g"))
    return df


def joint_params(dataset: str = "dampin2012", path=None, growth: str = "per_capita", **overrides) -> Params:
    """The joint fit as :class:`fishlib.Params` for one dataset's growth level: :meth:`Params.calibrated`.

    Eq. 1 unchanged: ``h = level * (CONVERSION / (b (1 - a))) * h_feed``, ``m``, ``n``,
    ``k_min``, ``T_min``, ``T_opt`` from the file, ``feed_conversion = level * CONVERSION`` (so
    ``Feed.of(params)`` reads the intake as :func:`joint_feed` does); T_max, kappa, j and the
    water limits keep the paper's values; ``mortality_term="deaths"`` and ``growth="per_capita"``.
    Only the "paper" form maps onto Params.

    Parameters
    ----------
    dataset : str
        Whose growth level (a dataset of the fit; default Dampin's pond).
    path : str or Path, optional
        The stored fit's file; None: data/joint_parameters.csv.
    growth : str
        The reading: ``"per_capita"`` (the fit's) or ``"printed"``.
    **overrides
        Fields to change afterwards.

    Examples
    --------
    >>> p = joint_params()
    >>> p == Params.calibrated(), p.T_min < 24.0
    (True, True)
    """
    return Params.calibrated(growth=growth, path=path, dataset=dataset, **overrides)


def joint_feed(dataset: str = "dampin2012", path=None) -> Feed:
    """How :func:`joint_params`' intake reads in grams of feed: Feed(CONVERSION, level of ``dataset``).

    Parameters
    ----------
    dataset : str
        Whose growth level (a dataset of the fit; default Dampin's pond).
    path : str or Path, optional
        The stored fit's file; None: data/joint_parameters.csv.

    Examples
    --------
    >>> round(joint_feed().conversion, 4)
    1.089
    """
    check_choice("dataset", dataset, DATASETS)
    df = read_joint(path)
    v = dict(zip(df["parameter"], df["estimate"].astype(float)))
    return Feed(CONVERSION, v[f"level_{dataset}"])


def joint_fish(dataset: str = "dampin2012", path=None) -> JointFish:
    """The stored joint fit, any form, as a :class:`JointFish` at the growth level of ``dataset``.

    Parameters
    ----------
    dataset : str
        Whose growth level (a dataset of the fit; default Dampin's pond).
    path : str or Path, optional
        The stored fit's file; None: data/joint_parameters.csv.

    Examples
    --------
    >>> fish = joint_fish()
    >>> fish.form in FORMS, fish.dampin_T is None
    (True, True)
    """
    check_choice("dataset", dataset, DATASETS)
    df = read_joint(path)
    form = df["form"].iloc[0]
    v = dict(zip(df["parameter"], df["estimate"].astype(float)))
    return JointFish({k: v[k] for k in SHARED[form]}, v[f"level_{dataset}"], form)


if __name__ == "__main__":  # make calibrate: the preset, after fishlib.estimation's single-dataset fit
    print(write_joint()[["parameter", "estimate", "gn_lo", "gn_hi", "at_bound"]].to_string(index=False))
