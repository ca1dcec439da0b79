"""Fitting the individual growth model (paper Eq. 1) to the measured tilapia.

The printed parameters, taken in grams, grow one fish from 6.24 g to about 22 kg in 336
days at full ration in optimal water; the measured Nile tilapia of Dampin et al. (2012)
reach 433 g. This module fits the model to those 13 measured means.

Choices (each stated in the calibration chapter):

* **Water during the fit.** Held constant at the pond's measured means: T = 29.7 degC (which
  is T_opt of the Cases, so tau = 1), DO = 9.6 mg/L (above DO_crit, so sigma = 1) and
  unionized ammonia from the measured total ammonia (0.83 mg/L at pH 8.3) by the equilibrium
  of Emerson et al. (1975)::

      pKa = 0.09018 + 2729.92 / (T + 273.15),   fraction = 1 / (1 + 10**(pKa - pH)),

  which gives pKa = 9.104, fraction = 0.1356 and UIA = 0.113 mg/L (v = 0.961). Only the
  means were published, not the daily series, so a constant is the simplest defensible
  reading.
* **Ration.** f = 1 (the pond's fish were fed; the ration was not published): the fit
  identifies rho h f_pond, reported as h with rho = 1.
* **Start.** The day-0 mean, 5.57 g, is the initial weight; the other 12 means are fitted.
* **Weights.** Residuals (w_model - w_measured) / SD with the measured standard deviations.
  Those are the spread of individual fish, not the error of the mean (the number of fish
  weighed is not published), so they are used as *relative* weights: the Gauss-Newton
  covariance is scaled by the residual variance s**2 = RSS / (N - p), and the parametric
  bootstrap draws noise s SD_i. :func:`gauss_newton` also returns the covariance with the
  SDs taken as absolute errors, for comparison.
* **Integration.** RK4 with :data:`fishlib.model.SUBSTEPS` sub-steps per day, one step per
  day, exactly as :func:`fishlib.model.step_individual`: the CasADi graph is built from the
  same :func:`fishlib.model.individual_rate`.

The estimates are solved by IPOPT on the CasADi graph (exact first and second derivatives)
and cross-checked by :func:`fit_scipy` (SciPy's least squares on the numpy model).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from types import SimpleNamespace

import numpy as np
import pandas as pd

from . import model
from .atomic import write_atomic
from .checks import check_bool, check_increasing, check_instance, check_int, check_real, check_seed
from .data import CALIBRATED_FILE, DATA_DIR, load_growth, load_pond_conditions, read_calibration  # noqa: F401
from .params import CALIBRATED, Params, read_checked_calibration

#: Parameters that change the growth of one fish in constant water.
CANDIDATES = ("h", "b", "a", "rho", "m", "n", "k_min", "j")
#: The estimated parameters (chosen by the identifiability analysis, see the chapter).
ESTIMATED = CALIBRATED  # ("h", "k_min"), the rows of data/calibrated_parameters.csv
BOOTSTRAP_REFITS = 200
BOOTSTRAP_SEED = 0
#: Chi-square(1) 95 % quantile: the profile-likelihood threshold of a 95 % interval.
CHI2_1_95 = 3.841458820694124
Z_95 = 1.959963984540054
# Lower bounds of the candidates (Params' own): > 0, or >= 0 for a and j
_NONNEGATIVE = ("a", "j")
#: The keys of gauss_newton's dict.
_GN_KEYS = ("cov", "cov_absolute_sd", "s2", "dof")


def _numbers(name: str, value, what: str) -> np.ndarray:
    # np.asarray(float) would read True as 1 and "3" as 3.0
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be {what}, got {value!r}")
    return arr.astype(float)


def unionized_fraction(T, pH):
    """Fraction of total ammonia that is unionized NH3 (Emerson et al. 1975).

    ``pKa = 0.09018 + 2729.92 / (T + 273.15)``, ``fraction = 1 / (1 + 10**(pKa - pH))``, T in degC.

    Parameters
    ----------
    T : float or array
        Temperature, degC.
    pH : float or array
        The water's pH.

    Examples
    --------
    >>> round(float(unionized_fraction(29.7, 8.3)), 4)
    0.1356
    """
    T = _numbers("T", T, "a finite temperature in degC above -273.15")
    pH = _numbers("pH", pH, "in [0, 14]")
    if not np.all(np.isfinite(T)) or np.any(T <= -273.15):
        raise ValueError(f"T must be a finite temperature in degC above -273.15, got {T!r}")
    if not np.all(np.isfinite(pH)) or np.any((pH < 0) | (pH > 14)):
        raise ValueError(f"pH must be in [0, 14], got {pH!r}")
    pka = 0.09018 + 2729.92 / (T + 273.15)
    return 1.0 / (1.0 + 10.0 ** (pka - pH))


def unionized_ammonia(total_ammonia, T, pH):
    """Unionized ammonia (mg/L) from total ammonia (mg/L), temperature (degC) and pH.

    Parameters
    ----------
    total_ammonia : float or array
        Total ammonia, mg/L.
    T : float or array
        Temperature, degC.
    pH : float or array
        The water's pH.

    Examples
    --------
    >>> round(float(unionized_ammonia(0.83, 29.7, 8.3)), 3)  # the pond's means
    0.113
    """
    tan = _numbers("total_ammonia", total_ammonia, ">= 0 mg/L")
    if not np.all(np.isfinite(tan)) or np.any(tan < 0):
        raise ValueError(f"total_ammonia must be >= 0 mg/L, got {total_ammonia!r}")
    return tan * unionized_fraction(T, pH)


@dataclass(frozen=True)
class PondWater:
    """The constant water of the fit: the pond's measured means.

    Parameters
    ----------
    T : float
        Temperature, degC.
    DO : float
        Dissolved oxygen, mg/L.
    total_ammonia : float
        Total ammonia, mg/L.
    pH : float
        The water's pH.

    Examples
    --------
    >>> w = PondWater(T=29.7, DO=9.6, total_ammonia=0.83, pH=8.3)
    >>> round(w.uia_fraction, 4), round(w.UIA, 3)
    (0.1356, 0.113)
    """

    T: float
    DO: float
    total_ammonia: float
    pH: float

    def __post_init__(self) -> None:
        check_real("T", self.T, -273.15, lo_open=True)
        check_real("DO", self.DO, 0.0)
        check_real("total_ammonia", self.total_ammonia, 0.0)
        check_real("pH", self.pH, 0.0, 14.0)

    @property
    def uia_fraction(self) -> float:
        return float(unionized_fraction(self.T, self.pH))

    @property
    def UIA(self) -> float:
        return float(unionized_ammonia(self.total_ammonia, self.T, self.pH))


def pond_water(path=None) -> PondWater:
    """The pond's measured mean water (data/tilapia_pond_conditions_dampin2012.csv).

    Parameters
    ----------
    path : str or Path, optional
        The file; None: the committed one under data/.

    Examples
    --------
    >>> pond_water()
    PondWater(T=29.7, DO=9.6, total_ammonia=0.83, pH=8.3)
    """
    c = load_pond_conditions(path)["mean"]
    return PondWater(T=float(c["temperature"]), DO=float(c["dissolved_oxygen"]),
                     total_ammonia=float(c["ammonia"]), pH=float(c["pH"]))


@dataclass(frozen=True)
class GrowthData:
    """Measured means and SDs; ``days[0]`` is the start (its mean is the initial weight).

    Parameters
    ----------
    days : ndarray
        Measurement days; ``days[0]`` is the start.
    mean : ndarray
        Measured mean weights, g.
    sd : ndarray
        Their standard deviations, g.

    Examples
    --------
    >>> growth_data().upto(56).days.tolist()
    [0, 28, 56]
    """

    days: np.ndarray
    mean: np.ndarray
    sd: np.ndarray

    def __post_init__(self) -> None:
        # GrowthFit indexes its day-by-day trajectory by these days, from day 0
        days = _numbers("days", self.days, "whole days, strictly increasing from day 0")
        if days.ndim != 1 or days.size < 2:
            raise ValueError(f"days must be a 1-D sequence of at least 2 days (the start and one weighing), "
                             f"got {self.days!r}")
        if not (np.isfinite(days).all() and (days == np.round(days)).all() and days[0] == 0
                and (np.diff(days) > 0).all()):
            raise ValueError(f"days must be whole days, strictly increasing from day 0, got {self.days!r}")
        for name in ("mean", "sd"):
            arr = _numbers(name, getattr(self, name), f"{days.size} finite numbers > 0 (g), one per entry of days")
            if arr.shape != days.shape or not np.isfinite(arr).all() or (arr <= 0).any():
                raise ValueError(f"{name} must be {days.size} finite numbers > 0 (g), one per entry of days, "
                                 f"got {getattr(self, name)!r}")
        for name in ("days", "mean", "sd"):   # arrays as given (an int days stays int); lists become arrays
            object.__setattr__(self, name, np.asarray(getattr(self, name)))

    @property
    def w0(self) -> float:
        return float(self.mean[0])

    def upto(self, last_day: int) -> "GrowthData":
        """The measurements up to day ``last_day`` (a finite number; at least 3 must remain).

        Parameters
        ----------
        last_day : float
            The last day kept (at least 3 measurements must remain).

        Examples
        --------
        >>> growth_data().upto(84).mean.tolist()
        [5.57, 24.46, 65.42, 113.61]
        """
        check_real("last_day", last_day)
        keep = self.days <= last_day
        if keep.sum() < 3:
            raise ValueError(f"last_day must keep at least 3 measurements, got {last_day!r}")
        return GrowthData(self.days[keep], self.mean[keep], self.sd[keep])


def growth_data(path=None) -> GrowthData:
    """The 13 measured 4-weekly means of Dampin et al. (2012).

    Parameters
    ----------
    path : str or Path, optional
        The file; None: the committed one under data/.

    Examples
    --------
    >>> growth_data().w0  # g, the first measured mean
    5.57
    """
    g = load_growth(path)
    return GrowthData(g["day"].to_numpy(int), g["mean_weight_g"].to_numpy(float), g["std_weight_g"].to_numpy(float))


def _check_names(names) -> tuple[str, ...]:
    if isinstance(names, str) or not isinstance(names, (tuple, list, np.ndarray)):
        raise ValueError(f"names must be a sequence of distinct parameters among {CANDIDATES}, got {names!r}")
    names = tuple(names)
    if not names or len(set(names)) != len(names) or any(n not in CANDIDATES for n in names):
        raise ValueError(f"names must be distinct parameters among {CANDIDATES}, got {names!r}")
    return names


class GrowthFit:
    """Weighted least squares of Eq. 1 for the parameters ``names``, the others at ``base``.

    ``predict`` and ``jacobian`` are CasADi functions of the parameter values (natural
    units); ``fit`` solves with IPOPT (exact Hessian), silenced.

    Parameters
    ----------
    names : sequence of str
        The estimated parameters (fields of :class:`fishlib.Params`).
    data : GrowthData, optional
        The measurements; None: :func:`growth_data`.
    water : PondWater, optional
        The constant water; None: :func:`pond_water`.
    base : Params, optional
        Values of the parameters not estimated; None: ``Params.for_cases()``.
    f : float
        The feeding, fraction of satiation, in (0, 1].

    Examples
    --------
    The first two months (days 28 and 56) fitted by h and k_min: two parameters, two means.

    >>> fit = GrowthFit(data=growth_data().upto(56))
    >>> sol = fit.fit()
    >>> sol["success"], sol["theta"].round(4).tolist(), bool(sol["rss"] < 1e-12)
    (True, [0.4459, 0.0031], True)
    >>> fit.predict(sol["theta"]).round(2).tolist(), fit.y.tolist()
    ([24.46, 65.42], [24.46, 65.42])
    """

    def __init__(self, names=ESTIMATED, data: GrowthData | None = None, water: PondWater | None = None,
                 base: Params | None = None, f: float = 1.0):
        import casadi as ca

        self.names = _check_names(names)
        self.data = growth_data() if data is None else check_instance("data", data, GrowthData, "a GrowthData or None")
        self.water = pond_water() if water is None else check_instance("water", water, PondWater, "a PondWater or None")
        self.base = Params.for_cases() if base is None else check_instance("base", base, Params, "a Params or None")
        check_real("f", f, 0.0, 1.0, lo_open=True)
        self.f = f
        self.scale = np.array([getattr(self.base, n) for n in self.names], float)
        # SX throughout: the season unrolled into one expression graph, cheap exact Hessians
        theta = ca.SX.sym("theta", len(self.names))
        sym = SimpleNamespace(**{fl.name: getattr(self.base, fl.name) for fl in fields(self.base)})
        for i, n in enumerate(self.names):
            setattr(sym, n, theta[i])
        T, DO, UIA = self.water.T, self.water.DO, self.water.UIA
        ws = ca.SX.sym("w")
        nxt = model.rk4(lambda x: model.individual_rate(x, f, T, DO, UIA, sym, model.CASADI), ws, 1.0)
        day = ca.Function("day", [ws, theta], [ca.fmax(nxt, 0.0)])
        w, traj = ca.SX(self.data.w0), [ca.SX(self.data.w0)]
        for _ in range(int(self.data.days[-1])):  # calling the one-day function inlines it
            w = day(w, theta)
            traj.append(w)
        traj = ca.vertcat(*traj)
        pred = traj[[int(d) for d in self.data.days[1:]]]
        self.predict_fn = ca.Function("predict", [theta], [pred])
        self.jacobian_fn = ca.Function("sensitivities", [theta], [ca.jacobian(pred, theta)])
        self.season_fn = ca.Function("season", [theta], [traj])
        # scaled decision variable x = theta / scale and the data as a parameter, for the NLP
        x = ca.SX.sym("x", len(self.names))
        y = ca.SX.sym("y", pred.shape[0])
        r = (self.predict_fn(x * self.scale) - y) / self.data.sd[1:]
        # the solver is built on the first fit: its exact Hessian costs more to generate than
        # the graph itself, and sensitivities and predictions do not need it
        self._nlp = {"x": x, "p": y, "f": 0.5 * ca.sumsqr(r)}
        self._solver_fn = None

    @property
    def _solver(self):
        if self._solver_fn is None:
            import casadi as ca

            self._solver_fn = ca.nlpsol("wls", "ipopt", self._nlp, {
                "print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-12,
                "ipopt.acceptable_tol": 1e-12, "ipopt.max_iter": 500})
        return self._solver_fn

    @property
    def y(self) -> np.ndarray:
        return self.data.mean[1:]

    @property
    def sd(self) -> np.ndarray:
        return self.data.sd[1:]

    def _vector(self, what: str, values, n: int, meaning: str) -> np.ndarray:
        try:
            v = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{what} must be {n} numbers ({meaning}), got {values!r}") from None
        if v.shape != (n,):
            raise ValueError(f"{what} must be {n} values ({meaning}), got shape {v.shape}: {values!r}")
        if not np.isfinite(v).all():
            raise ValueError(f"{what} must be finite numbers ({meaning}), got {v.tolist()}")
        return v

    def _theta(self, theta, what: str = "theta") -> np.ndarray:
        # a NaN or negative parameter would otherwise come back as weights clipped to 0 g
        t = self._vector(what, theta, len(self.names), f"one for each of {self.names}")
        for name, v in zip(self.names, t):
            if v < 0 or (v == 0 and name not in _NONNEGATIVE):
                bound = ">= 0" if name in _NONNEGATIVE else "> 0"
                raise ValueError(f"{what}: {name} must be {bound} (Params.{name}), got {v!r}")
        return t

    def _y(self, y) -> np.ndarray:
        if y is None:
            return self.y
        return self._vector("y", y, len(self.y), f"weights in g on the measurement days {self.data.days[1:].tolist()}")

    def predict(self, theta) -> np.ndarray:
        """Model weights (g) at the measurement days after the start; ``theta`` is checked.

        Parameters
        ----------
        theta : array_like
            Values of ``fit.names``, natural units (> 0).
        """
        return np.asarray(self.predict_fn(self._theta(theta))).ravel()

    def season(self, theta) -> np.ndarray:
        """Model weight (g) on days 0..last measurement day.

        Parameters
        ----------
        theta : array_like
            Values of ``fit.names``, natural units (> 0).
        """
        return np.asarray(self.season_fn(self._theta(theta))).ravel()

    def residuals(self, theta, y=None) -> np.ndarray:
        """Weighted residuals (w_model - w_measured) / SD.

        Parameters
        ----------
        theta : array_like
            Values of ``fit.names``, natural units (> 0).
        y : array_like, optional
            Weights to fit, one per measurement day after the start; None: the measured means.
        """
        return (self.predict(theta) - self._y(y)) / self.sd

    def jacobian(self, theta) -> np.ndarray:
        """d residual / d theta (natural units), exact (CasADi).

        Parameters
        ----------
        theta : array_like
            Values of ``fit.names``, natural units (> 0).
        """
        return np.asarray(self.jacobian_fn(self._theta(theta))) / self.sd[:, None]

    def fit(self, y=None, x0=None, fixed: dict | None = None) -> dict:
        """IPOPT estimate; ``fixed`` pins some of ``names`` to values (for profiles).

        ``y`` (default the measured means) must be one finite weight per measurement day
        after the start, ``x0`` (natural units) and the ``fixed`` values positive: anything
        else raises ValueError before IPOPT sees it.

        Parameters
        ----------
        y : array_like, optional
            Weights to fit, one per measurement day after the start; None: the measured means.
        x0 : array_like, optional
            Starting values (natural units, > 0); None: the base parameters'.
        fixed : dict, optional
            Name -> value pinning some of ``names`` (profiles; > 0).
        """
        y = self._y(y)
        x0 = np.ones(len(self.names)) if x0 is None else self._theta(x0, "x0") / self.scale
        if fixed is not None and not isinstance(fixed, dict):
            raise ValueError(f"fixed must be a dict of parameter -> value, got {fixed!r}")
        lb, ub = np.full(len(self.names), 1e-6), np.full(len(self.names), 1e3)
        for n, val in (fixed or {}).items():
            if n not in self.names:
                raise ValueError(f"fixed names {n!r}, which this fit does not estimate; it estimates {self.names}")
            val = check_real(f"fixed[{n!r}]", val, 0.0, lo_open=True)
            i = self.names.index(n)
            lb[i] = ub[i] = x0[i] = val / self.scale[i]
        sol = self._solver(x0=x0, p=y, lbx=lb, ubx=ub)
        theta = np.asarray(sol["x"]).ravel() * self.scale
        stats = self._solver.stats()
        # IPOPT stops with "search direction too small" when the tolerance is below what
        # rounding allows; such a point counts as converged if its scaled gradient vanishes
        free = lb < ub
        grad = (self.jacobian(theta) * self.scale).T @ self.residuals(theta, y)
        gnorm = float(np.max(np.abs(grad[free]))) if free.any() else 0.0
        ok = bool(stats["success"]) or (stats["return_status"] == "Search_Direction_Becomes_Too_Small"
                                        and gnorm < 1e-8)
        return {"theta": theta, "rss": float(2 * sol["f"]), "success": ok, "status": stats["return_status"],
                "gradient": gnorm}


def fit_scipy(fit: GrowthFit, x0=None) -> np.ndarray:
    """The same estimate by scipy.optimize.least_squares on the numpy model (finite differences).

    An independent check of :meth:`GrowthFit.fit`: numpy RK4 (:func:`fishlib.model.step_individual`)
    instead of the CasADi graph, a trust-region least-squares solver instead of IPOPT.

    Parameters
    ----------
    fit : GrowthFit
        The fit (its data, water, base parameters and estimated names).
    x0 : array_like, optional
        Starting values (natural units, > 0); None: the base parameters'.

    Examples
    --------
    >>> fit = GrowthFit(data=growth_data().upto(56))
    >>> ipopt = fit.fit()["theta"]
    >>> bool(np.allclose(fit_scipy(fit, x0=ipopt), ipopt, rtol=1e-6))
    True
    """
    from scipy.optimize import least_squares

    check_instance("fit", fit, GrowthFit)
    if x0 is not None:
        x0 = fit._theta(x0, "x0")
        if ((x0 / fit.scale < 1e-6) | (x0 / fit.scale > 1e3)).any():
            raise ValueError(f"x0 must lie within [1e-6, 1e3] x the fit's base values {fit.scale.tolist()}, "
                             f"got {x0.tolist()}")
    w = fit.water
    steps = np.arange(1, int(fit.data.days[-1]) + 1)

    def res(x):
        p = fit.base.replace(**dict(zip(fit.names, x * fit.scale)))
        traj, _ = model.simulate_open_loop(fit.data.w0, np.full(steps.size, fit.f), np.full(steps.size, w.T),
                                           np.full(steps.size, w.DO), np.full(steps.size, w.UIA), params=p,
                                           individual=True)
        return (traj[fit.data.days[1:]] - fit.y) / fit.sd

    x0 = np.ones(len(fit.names)) if x0 is None else np.asarray(x0, float) / fit.scale
    out = least_squares(res, x0, jac="3-point", bounds=(1e-6, 1e3), xtol=1e-15, ftol=1e-15, gtol=1e-15,
                        x_scale="jac")
    return out.x * fit.scale


def gauss_newton(fit: GrowthFit, theta) -> dict:
    """Gauss-Newton covariance at ``theta``: scaled by s**2 = RSS/(N-p), and with SDs absolute.

    Parameters
    ----------
    fit : GrowthFit
        The fit (its data, water, base parameters and estimated names).
    theta : array_like
        Values of ``fit.names``, natural units (> 0).

    Examples
    --------
    At the estimate of the first three months (h = 0.7585, k_min = 0.0574, from ``fit.fit()``):

    >>> fit = GrowthFit(data=growth_data().upto(84))  # three means, two parameters
    >>> gn = gauss_newton(fit, [0.7585, 0.0574])
    >>> gn["dof"], round(gn["s2"], 4), gn["cov"].shape
    (1, 0.1129, (2, 2))
    """
    check_instance("fit", fit, GrowthFit)
    J = fit.jacobian(theta)
    r = fit.residuals(theta)
    N, p = J.shape
    if N <= p:
        raise ValueError(f"need more measurements ({N}) than parameters ({p})")
    s2 = float(r @ r / (N - p))
    inv = np.linalg.inv(J.T @ J)
    return {"cov": s2 * inv, "cov_absolute_sd": inv, "s2": s2, "dof": N - p}


def sensitivity(fit: GrowthFit, theta, names=CANDIDATES) -> pd.DataFrame:
    """Scaled sensitivities (d w_i / d log q_j) / SD_i of the predictions to each of ``names``.

    Evaluated at ``theta`` (the estimate of ``fit.names``), the other parameters at
    ``fit.base``. Columns are parameters, rows measurement days.

    Parameters
    ----------
    fit : GrowthFit
        The fit (its data, water, base parameters and estimated names).
    theta : array_like
        Values of ``fit.names``, natural units (> 0).
    names : sequence of str
        Parameters whose sensitivities are computed.

    Examples
    --------
    At the paper's h and k_min, over the first two months:

    >>> fit = GrowthFit(data=growth_data().upto(56))
    >>> S = sensitivity(fit, [fit.base.h, fit.base.k_min], names=("h", "b", "k_min"))
    >>> S.round(3).reset_index()  # h and b enter only as their product: equal columns
       day       h       b  k_min
    0   28  18.541  18.541 -0.182
    1   56  36.381  36.381 -0.406
    """
    check_instance("fit", fit, GrowthFit)
    fit._theta(theta)   # checked; the values go on as given
    names = _check_names(names)
    base = fit.base.replace(**dict(zip(fit.names, theta)))
    full = GrowthFit(names, fit.data, fit.water, base, fit.f)
    q = np.array([getattr(base, n) for n in names])
    S = full.jacobian(q) * q[None, :]
    return pd.DataFrame(S, columns=list(names), index=pd.Index(fit.data.days[1:], name="day"))


def identifiability(S: pd.DataFrame, subsets: dict) -> pd.DataFrame:
    """Singular values and the largest |correlation| of each parameter subset's sensitivities.

    ``subsets`` maps a label to a tuple of column names of ``S``. The correlation is that of
    the Gauss-Newton covariance (S^T S)^-1 (inf when S is rank deficient).

    Parameters
    ----------
    S : pandas.DataFrame
        Scaled sensitivities (:func:`sensitivity`).
    subsets : dict
        Label -> tuple of column names of ``S``.

    Examples
    --------
    Sensitivities of two weighings (rounded, at the estimate of :class:`GrowthFit`'s example):

    >>> S = pd.DataFrame({"h": [5.8, 9.2], "b": [5.8, 9.2], "k_min": [-0.22, -0.38]}, index=[28, 56])
    >>> table = identifiability(S, {"h": ("h",), "h, k_min": ("h", "k_min"), "h, b": ("h", "b")})
    >>> table[["parameters", "condition number"]].round(1)  # h with b cannot be told apart
      parameters  condition number
    0          h               1.0
    1   h, k_min             658.2
    2       h, b               inf
    """
    check_instance("S", S, pd.DataFrame, "a DataFrame of sensitivities (sensitivity's)")
    if not isinstance(subsets, dict) or not subsets:
        raise ValueError(f"subsets must be a non-empty dict of label -> tuple of columns of S, got {subsets!r}")
    for label, cols in subsets.items():
        if (isinstance(cols, str) or not isinstance(cols, (tuple, list)) or not cols or len(set(cols)) != len(cols)
                or any(c not in S.columns for c in cols)):
            raise ValueError(f"subsets[{label!r}] must be a tuple of distinct columns of S {tuple(S.columns)}, "
                             f"got {cols!r}")
        values = S[list(cols)].to_numpy()
        if S.empty or values.dtype.kind not in "iuf" or not np.isfinite(values).all():
            raise ValueError(f"S must hold finite sensitivities (at least one row) in the columns {tuple(cols)}")
    rows = []
    for label, cols in subsets.items():
        A = S[list(cols)].to_numpy()
        sv = np.linalg.svd(A, compute_uv=False)
        # fewer measurements than parameters: svd returns only len(A) values, the rest are 0
        full_rank = len(sv) == len(cols) and sv[-1] > 1e-12 * sv[0]
        cond = sv[0] / sv[-1] if full_rank else np.inf
        if np.isfinite(cond):
            C = np.linalg.inv(A.T @ A)
            d = np.sqrt(np.diag(C))
            R = C / np.outer(d, d)
            maxcorr = float(np.max(np.abs(R - np.eye(len(cols))))) if len(cols) > 1 else 0.0
        else:
            maxcorr = 1.0
        rows.append({"parameters": ", ".join(cols), "singular values": ", ".join(f"{s:.3g}" for s in sv),
                     "condition number": cond, "max |correlation|": maxcorr})
    return pd.DataFrame(rows)


def correlation(cov: np.ndarray, names) -> pd.DataFrame:
    """The correlation matrix of the covariance ``cov``, rows and columns labelled by ``names``.

    Parameters
    ----------
    cov : ndarray
        A covariance matrix.
    names : sequence of str
        The labels of its rows and columns.

    Examples
    --------
    >>> correlation(np.array([[4.0, 1.0], [1.0, 1.0]]), ["h", "k_min"])
             h  k_min
    h      1.0    0.5
    k_min  0.5    1.0
    """
    arr = _numbers("cov", cov, "a square covariance matrix")
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1] or arr.size == 0 or not np.isfinite(arr).all() \
            or (np.diag(arr) <= 0).any():
        raise ValueError(f"cov must be a finite square covariance matrix with a positive diagonal, got {cov!r}")
    if isinstance(names, str) or not isinstance(names, (tuple, list, np.ndarray, pd.Index)) \
            or len(names) != arr.shape[0]:
        raise ValueError(f"names must be a sequence of {arr.shape[0]} labels, one per row of cov, got {names!r}")
    d = np.sqrt(np.diag(cov))
    return pd.DataFrame(cov / np.outer(d, d), index=list(names), columns=list(names))


def profile(fit: GrowthFit, theta, s2: float, name: str, span: float = 4.0, points: int = 21,
            se: float | None = None) -> pd.DataFrame:
    """Profile likelihood of ``name``: refit the others with it fixed on a grid.

    The grid spans ``span`` Gauss-Newton standard errors either side of the estimate.
    Returns value and delta = (RSS - RSS_min) / s2, to compare with chi2(1) = 3.84.

    Parameters
    ----------
    fit : GrowthFit
        The fit (its data, water, base parameters and estimated names).
    theta : array_like
        Values of ``fit.names``, natural units (> 0).
    s2 : float
        Residual variance scale s**2 = RSS/(N - p) (> 0).
    name : str
        The profiled parameter (one of ``fit.names``).
    span : float
        Grid half-width in Gauss-Newton standard errors (> 0).
    points : int
        Grid size (>= 3).
    se : float, optional
        The standard error used for the span; None: Gauss-Newton's.

    Examples
    --------
    >>> fit = GrowthFit(data=growth_data().upto(84))
    >>> theta = fit.fit()["theta"]
    >>> prof = profile(fit, theta, gauss_newton(fit, theta)["s2"], "h", points=5)
    >>> prof["value"].round(3).tolist()  # the grid point at -4 se is negative: dropped
    [0.368, 0.758, 1.149, 1.539]
    >>> prof["delta"].round(2).tolist()  # zero at the estimate
    [17.53, 0.0, 3.86, 14.13]
    """
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 3:
        raise ValueError(f"points must be an integer >= 3, got {points!r}")
    check_instance("fit", fit, GrowthFit)
    if name not in fit.names:
        raise ValueError(f"name must be one of the fit's parameters {fit.names}, got {name!r}")
    s2 = check_real("s2", s2, 0.0, lo_open=True)   # the profile is divided by it
    span = check_real("span", span, 0.0, lo_open=True)
    if se is not None:
        se = check_real("se", se, 0.0, lo_open=True)
    theta = fit._theta(theta)
    i = fit.names.index(name)
    rss0 = float(np.sum(fit.residuals(theta) ** 2))
    if se is None:
        se = float(np.sqrt(gauss_newton(fit, theta)["cov"][i, i]))
    grid = theta[i] + np.linspace(-span, span, points) * se
    grid = grid[grid > 0]
    rows = []
    for val in grid:
        out = fit.fit(x0=theta, fixed={name: val})
        rows.append({"parameter": name, "value": val, "delta": (out["rss"] - rss0) / s2, "success": out["success"]})
    return pd.DataFrame(rows)


def profile_interval(prof: pd.DataFrame, threshold: float = CHI2_1_95) -> tuple[float, float]:
    """Where the profile crosses ``threshold`` either side of its minimum (linear interpolation).

    ``prof`` is a :func:`profile` table (``value`` increasing, ``delta`` finite), ``threshold``
    a number > 0. A side where the profile stays below ``threshold`` gives NaN (an open interval).

    Parameters
    ----------
    prof : pandas.DataFrame
        A :func:`profile` table.
    threshold : float
        The level crossed (> 0; chi2(1) at 95 %).

    Examples
    --------
    >>> prof = pd.DataFrame({"value": [1.0, 2.0, 3.0, 4.0], "delta": [8.0, 0.0, 2.0, 6.0]})
    >>> [float(x) for x in profile_interval(prof, threshold=4.0)]
    [1.5, 3.5]
    """
    check_instance("prof", prof, pd.DataFrame, "a DataFrame (profile's)")
    threshold = check_real("threshold", threshold, 0.0, lo_open=True)
    if not {"value", "delta"} <= set(prof.columns) or prof.empty:
        raise ValueError(f"prof must have columns value and delta (profile's) and at least one row, "
                         f"got columns {list(prof.columns)} and {len(prof)} rows")
    check_increasing("prof['value']", _numbers("prof['value']", prof["value"], "finite numbers"))
    if not np.isfinite(_numbers("prof['delta']", prof["delta"], "finite numbers")).all():
        raise ValueError(f"prof['delta'] must be finite numbers, got {prof['delta'].tolist()}")
    v, d = prof["value"].to_numpy(), prof["delta"].to_numpy()
    k = int(np.argmin(d))
    out = []
    for side in (range(k, 0, -1), range(k, len(v) - 1)):
        bound = np.nan
        for a in side:
            b = a - 1 if side.step == -1 else a + 1
            if d[b] >= threshold > d[a]:
                bound = v[a] + (threshold - d[a]) * (v[b] - v[a]) / (d[b] - d[a])
                break
        out.append(bound)
    return out[0], out[1]


def bootstrap(fit: GrowthFit, theta, s2: float, refits: int = BOOTSTRAP_REFITS, seed: int = BOOTSTRAP_SEED,
              progress: bool = True) -> np.ndarray:
    """Parametric bootstrap: refit ``refits`` data sets model(theta) + N(0, s2 SD**2), seeded.

    Returns the (refits, p) estimates; a failed refit is recorded as a row of NaN.

    Parameters
    ----------
    fit : GrowthFit
        The fit (its data, water, base parameters and estimated names).
    theta : array_like
        Values of ``fit.names``, natural units (> 0).
    s2 : float
        Residual variance scale s**2 = RSS/(N - p) (> 0).
    refits : int
        Bootstrap refits (>= 1).
    seed : int
        Seeds the bootstrap.
    progress : bool
        Show progress bars.

    Examples
    --------
    >>> fit = GrowthFit(data=growth_data().upto(84))
    >>> theta = fit.fit()["theta"]
    >>> boot = bootstrap(fit, theta, gauss_newton(fit, theta)["s2"], refits=3, progress=False)
    >>> boot.shape, boot[:, 0].round(3).tolist()  # three refits of h and k_min
    ((3, 2), [0.7, 0.706, 1.083])
    """
    from .progress import tqdm

    if isinstance(refits, bool) or not isinstance(refits, (int, np.integer)) or refits < 2:
        raise ValueError(f"refits must be an integer >= 2, got {refits!r}")
    check_instance("fit", fit, GrowthFit)
    rng = np.random.default_rng(check_seed("seed", seed))
    check_bool("progress", progress)
    s2 = check_real("s2", s2, 0.0)   # the noise variance factor: 0 gives refits of the model itself
    mean = fit.predict(theta)
    noise = rng.standard_normal((refits, mean.size)) * math.sqrt(s2) * fit.sd
    out = np.full((refits, len(fit.names)), np.nan)
    for k in tqdm(range(refits), desc="bootstrap refits", disable=not progress, leave=False):
        sol = fit.fit(y=mean + noise[k], x0=theta)
        if sol["success"]:
            out[k] = sol["theta"]
    return out


@dataclass
class Calibration:
    """Everything the calibration computes: estimates, intervals, covariance, hold-out.

    Parameters
    ----------
    fit : GrowthFit
        The fit.
    theta : ndarray
        The estimate.
    gn : dict
        The Gauss-Newton covariance (:func:`gauss_newton`).
    boot : ndarray
        Bootstrap estimates, (refits, p) (:func:`bootstrap`).
    profiles : dict
        Name -> profile table (:func:`profile`).
    holdout : dict
        The hold-out test (:func:`holdout`).

    Examples
    --------
    The first three months' estimate with three bootstrap refits (those of :func:`bootstrap`'s
    example, rounded):

    >>> fit = GrowthFit(data=growth_data().upto(84))
    >>> theta = np.array([0.7585, 0.0574])
    >>> boot = np.array([[0.700, 0.047], [0.706, 0.049], [1.083, 0.108]])
    >>> cal = Calibration(fit, theta, gauss_newton(fit, theta), boot)
    >>> cal.intervals()[["parameter", "paper", "estimate", "se_gn", "boot_refits"]].round(3)
      parameter  paper  estimate  se_gn  boot_refits
    0         h  0.800     0.758  0.195            3
    1     k_min  0.001     0.057  0.032            3
    """

    fit: GrowthFit
    theta: np.ndarray
    gn: dict
    boot: np.ndarray
    profiles: dict = field(default_factory=dict)
    holdout: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        # the record is read long after it is built (intervals, to_frame): a bad field fails here
        check_instance("fit", self.fit, GrowthFit)
        p = len(self.fit.names)
        self.fit._theta(self.theta)
        gn = self.gn
        if not (isinstance(gn, dict) and {"cov", "s2"} <= set(gn) and set(gn) <= set(_GN_KEYS)):
            raise ValueError(f"gn must be gauss_newton's dict (keys {_GN_KEYS}, at least cov and s2), got {gn!r}")
        cov = _numbers("gn['cov']", gn["cov"], f"a {p} x {p} covariance")
        if cov.shape != (p, p) or not np.isfinite(cov).all() or (np.diag(cov) < 0).any():
            raise ValueError(f"gn['cov'] must be a finite {p} x {p} covariance (diagonal >= 0), got {gn['cov']!r}")
        check_real("gn['s2']", gn["s2"], 0.0)
        boot = _numbers("boot", self.boot, f"an (n, {p}) array of bootstrap estimates")
        # a failed refit is a whole row of NaN (bootstrap's); any other non-finite value is wrong
        rows_ok = np.isfinite(boot).all(axis=-1) | np.isnan(boot).all(axis=-1) if boot.ndim == 2 else False
        if boot.ndim != 2 or boot.shape[0] < 2 or boot.shape[1] != p or not np.all(rows_ok):
            raise ValueError(f"boot must be an (n >= 2, {p}) array of estimates, finite or a whole row of NaN "
                             f"(a failed refit), got {self.boot!r}")
        if not (isinstance(self.profiles, dict) and set(self.profiles) <= set(self.fit.names)
                and all(isinstance(v, pd.DataFrame) for v in self.profiles.values())):
            raise ValueError(f"profiles must be a dict of parameter among {self.fit.names} -> profile's DataFrame, "
                             f"got {self.profiles!r}")
        check_instance("holdout", self.holdout, dict, "a dict (holdout's)")

    @property
    def names(self):
        return self.fit.names

    def intervals(self) -> pd.DataFrame:
        """Estimate, GN standard error and 95 % intervals (GN, profile, bootstrap percentile)."""
        se = np.sqrt(np.diag(self.gn["cov"]))
        ok = self.boot[np.isfinite(self.boot).all(axis=1)]
        rows = []
        for i, n in enumerate(self.names):
            lo, hi = np.percentile(ok[:, i], [2.5, 97.5])
            plo, phi = profile_interval(self.profiles[n]) if n in self.profiles else (np.nan, np.nan)
            rows.append({"parameter": n, "paper": getattr(self.fit.base, n), "estimate": self.theta[i], "se_gn": se[i],
                         "gn_lo": self.theta[i] - Z_95 * se[i], "gn_hi": self.theta[i] + Z_95 * se[i],
                         "profile_lo": plo, "profile_hi": phi, "boot_lo": lo, "boot_hi": hi,
                         "boot_mean": ok[:, i].mean(), "boot_sd": ok[:, i].std(ddof=1),
                         "boot_refits": len(ok)})
        return pd.DataFrame(rows)


def holdout(names=ESTIMATED, last_fit_day: int = 224, data: GrowthData | None = None) -> dict:
    """Fit the weeks up to ``last_fit_day`` (default week 32) and predict the later weeks.

    Returns the estimate, and the RMSE % (relative, as fishlib.metrics) and weighted RMS
    (residual / SD) in sample and out of sample, with the full-fit's in-sample values.

    Parameters
    ----------
    names : sequence of str
        The estimated parameters (fields of :class:`fishlib.Params`).
    last_fit_day : int
        The last day fitted; later days are predicted.
    data : GrowthData, optional
        The measurements; None: :func:`growth_data`.

    Examples
    --------
    Fit days 28 and 56, predict days 84 and 112:

    >>> h = holdout(last_fit_day=56, data=growth_data().upto(112))
    >>> h["days"].tolist(), round(h["in_rmse_pct"], 6), round(h["out_rmse_pct"], 1)
    ([28, 56, 84, 112], 0.0, 42.6)
    """
    data = growth_data() if data is None else check_instance("data", data, GrowthData, "a GrowthData or None")
    real = isinstance(last_fit_day, (int, float, np.integer, np.floating)) and not isinstance(last_fit_day, bool)
    if not (real and data.days[2] <= last_fit_day < data.days[-1]):
        raise ValueError(f"last_fit_day must be in [{data.days[2]}, {data.days[-1]}), got {last_fit_day!r}")
    short = GrowthFit(names, data.upto(last_fit_day))
    sol = short.fit()
    full = GrowthFit(names, data)
    pred = full.predict(sol["theta"])
    inside = full.data.days[1:] <= last_fit_day
    rel = (pred - full.y) / full.y
    z = (pred - full.y) / full.sd
    return {"theta": sol["theta"], "last_fit_day": last_fit_day, "prediction": pred, "days": full.data.days[1:],
            "in_rmse_pct": float(100 * np.sqrt(np.mean(rel[inside] ** 2))),
            "out_rmse_pct": float(100 * np.sqrt(np.mean(rel[~inside] ** 2))),
            "in_wrms": float(np.sqrt(np.mean(z[inside] ** 2))), "out_wrms": float(np.sqrt(np.mean(z[~inside] ** 2)))}


def calibrate(names=ESTIMATED, refits: int = BOOTSTRAP_REFITS, seed: int = BOOTSTRAP_SEED, progress: bool = True,
              profiles: bool = True, fit: GrowthFit | None = None, profile_points: int = 21) -> Calibration:
    """The full calibration: IPOPT fit, GN covariance, profiles, bootstrap, hold-out.

    ``fit`` reuses an already built :class:`GrowthFit` of ``names`` (building one costs more
    than solving it); ``profile_points`` is the grid size of each profile. The stored file
    (``make calibrate``) uses the defaults.

    Parameters
    ----------
    names : sequence of str
        The estimated parameters (fields of :class:`fishlib.Params`).
    refits : int
        Bootstrap refits (>= 1).
    seed : int
        Seeds the bootstrap.
    progress : bool
        Show progress bars.
    profiles : bool
        Compute the profile likelihoods.
    fit : GrowthFit, optional
        An already built fit of ``names``; None: built here.
    profile_points : int
        Grid size of each profile (>= 3).

    Examples
    --------
    A calibration on the first three months, two bootstrap refits, no profiles:

    >>> small = GrowthFit(data=growth_data().upto(84))
    >>> cal = calibrate(refits=2, profiles=False, fit=small, progress=False)
    >>> cal.names, cal.theta.round(3).tolist(), cal.boot.shape
    (('h', 'k_min'), [0.758, 0.057], (2, 2))
    """
    # checked before the fit, which takes a minute
    check_int("refits", refits, 2)
    check_seed("seed", seed)
    check_bool("progress", progress)
    check_bool("profiles", profiles)
    check_int("profile_points", profile_points, 3)
    names = _check_names(names)
    if fit is None:
        fit = GrowthFit(names)
    elif not isinstance(fit, GrowthFit):
        raise ValueError(f"fit must be a GrowthFit or None, got {type(fit).__name__}")
    elif tuple(fit.names) != tuple(names):
        raise ValueError(f"fit must estimate names={tuple(names)!r}, got a fit of {fit.names!r}")
    sol = fit.fit()
    if not sol["success"]:
        raise RuntimeError(f"the calibration fit failed: {sol['status']}")
    theta = sol["theta"]
    gn = gauss_newton(fit, theta)
    profs = {}
    if profiles:
        se = np.sqrt(np.diag(gn["cov"]))
        profs = {n: profile(fit, theta, gn["s2"], n, points=profile_points, se=se[i]) for i, n in enumerate(fit.names)}
    boot = bootstrap(fit, theta, gn["s2"], refits, seed, progress)
    return Calibration(fit, theta, gn, boot, profs, holdout(names))


def to_frame(cal: Calibration, seed: int = BOOTSTRAP_SEED) -> pd.DataFrame:
    """The stored form of a calibration (data/calibrated_parameters.csv), one row per parameter.

    Columns: the :meth:`Calibration.intervals` table, the covariance column ``cov_<name>``
    of each estimated parameter, and the fit's s2, RSS, bootstrap seed and hold-out errors.

    Parameters
    ----------
    cal : Calibration
        A calibration (:func:`calibrate`).
    seed : int
        The bootstrap's seed, stored with the table.

    Examples
    --------
    A calibration put together by hand (the estimate and refits of :class:`Calibration`'s
    example, hold-out errors made up for the layout):

    >>> fit = GrowthFit(data=growth_data().upto(84))
    >>> theta = np.array([0.7585, 0.0574])
    >>> boot = np.array([[0.700, 0.047], [0.706, 0.049]])
    >>> errors = {"in_rmse_pct": 0.0, "out_rmse_pct": 7.6}
    >>> frame = to_frame(Calibration(fit, theta, gauss_newton(fit, theta), boot, holdout=errors))
    >>> frame["parameter"].tolist(), [c for c in frame.columns if c.startswith("cov_")]
    (['h', 'k_min'], ['cov_h', 'cov_k_min'])
    >>> frame["holdout_out_rmse_pct"].tolist(), frame["bootstrap_seed"].tolist()
    ([7.6, 7.6], [0, 0])
    """
    check_instance("cal", cal, Calibration, "a Calibration (calibrate's)")
    check_seed("seed", seed)
    for k in ("in_rmse_pct", "out_rmse_pct"):
        if k not in cal.holdout:
            raise ValueError(f"cal.holdout must hold {k} (holdout's errors) to be stored, got keys {list(cal.holdout)}")
        check_real(f"cal.holdout[{k!r}]", cal.holdout[k], 0.0)
    iv = cal.intervals()
    for j, n in enumerate(cal.names):
        iv[f"cov_{n}"] = cal.gn["cov"][:, j]
    h = cal.holdout
    iv["s2"] = cal.gn["s2"]
    iv["rss"] = float(np.sum(cal.fit.residuals(cal.theta) ** 2))
    iv["bootstrap_seed"] = seed
    iv["holdout_in_rmse_pct"], iv["holdout_out_rmse_pct"] = h["in_rmse_pct"], h["out_rmse_pct"]
    return iv


def save_calibration(table: pd.DataFrame, path=None):
    """Write a :func:`to_frame` table to ``path`` (default data/calibrated_parameters.csv), atomically.

    The table goes to a temporary file beside ``path``, is read back by
    :func:`fishlib.params.read_checked_calibration` (a table that :meth:`Params.calibrated`
    would refuse is never written) and then replaces ``path`` in one rename
    (:func:`fishlib.atomic.write_atomic`): a reader, or a writer killed mid-write, sees the
    old whole file or the new one. A file already at ``path`` is replaced. Returns the path.

    Parameters
    ----------
    table : pandas.DataFrame
        A :func:`to_frame` table.
    path : str or Path, optional
        Where to write; None: data/calibrated_parameters.csv.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = save_calibration(read_calibration(), Path(folder, "cal.csv"))
    ...     Params.single_fit(path=path) == Params.single_fit(), sorted(p.name for p in Path(folder).iterdir())
    (True, ['cal.csv'])
    """
    from pathlib import Path

    if not isinstance(table, pd.DataFrame):
        raise TypeError(f"table must be a pandas DataFrame (to_frame's), got {type(table).__name__}")
    path = Path(CALIBRATED_FILE if path is None else path)

    def write(tmp):
        table.to_csv(tmp, index=False, float_format="%.12g")
        try:
            read_checked_calibration(tmp)
        except ValueError as exc:
            raise ValueError(f"refusing to write {path}: {exc}") from None

    return write_atomic(path, write)


def write_calibration(path=None, refits: int = BOOTSTRAP_REFITS, seed: int = BOOTSTRAP_SEED,
                      progress: bool = True) -> pd.DataFrame:
    """Run :func:`calibrate` and write its table (``make calibrate``, :func:`save_calibration`); returns it.

    Parameters
    ----------
    path : str or Path, optional
        Where to write; None: data/calibrated_parameters.csv.
    refits : int
        Bootstrap refits (>= 1).
    seed : int
        Seeds the bootstrap.
    progress : bool
        Show progress bars.
    """
    df = to_frame(calibrate(refits=refits, seed=seed, progress=progress), seed)
    save_calibration(df, path)
    return df


if __name__ == "__main__":  # make calibrate (then fishlib.joint_fit, the preset)
    print(write_calibration().to_string(index=False))
