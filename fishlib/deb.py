"""A fish from another theory: the DEB standard model of Nile tilapia with its Add-my-Pet parameters.

The book's fish is the paper's Eq. 1 (:mod:`fishlib.model`). This module is a second, independent
structure for the same fish, to be used as a plant the controllers do not know (issue 22): the
standard Dynamic Energy Budget model ("std", Kooijman 2010, *Dynamic Energy Budget theory for
metabolic organisation*, 3rd ed., Cambridge UP) with the parameters of the Add-my-Pet (AmP) entry
*Oreochromis_niloticus* (author Bas Kooijman, submitted 2017/04/05, modified 2024/10/11 "mod_1",
curator Dina Lika, accepted 2024/10/11). The entry's files were read from the copy in the public
repository ``diogo-f-oliveira/DEB_ML_Init`` (``data/species/Oreochromis_niloticus/``, commit
fa876b0: ``pars_init_``, ``mydata_`` and ``predict_Oreochromis_niloticus.m``), not from the AmP
site itself; the chemical parameters (d_V, mu_E, w_E, ...) are those DEBtool's ``addchem.m`` /
``get_d_V.m`` / ``parscomp_st.m`` set for a ray-finned fish. Every value is in
``data/deb_oreochromis_niloticus.csv`` with its source. That the pars_init holds the entry's
estimates (AmP writes them back there) is supported by its ultimate weight: L_m^3 (1 + omega) =
3.69 kg at f = 1 against the entry's datum Wwi = 3.64 kg (fishbase).

**States and equations.** Scaled reserve density e = [E]/[E_m] in [0, 1] and structural length L
(cm). With the temperature factor ``TC`` and the scaled functional response f::

    de/dt = TC v (f - e) / L
    dL/dt = TC v (e - L / L_m) / (3 (e + g))            (growth, e >= L / L_m)
    dL/dt = TC v (e - L / L_m) / (3 (e + kap_G g))      (shrinking, e < L / L_m)

with {p_Am} = z [p_M] / kappa, [E_m] = {p_Am} / v, g = [E_G] / (kappa [E_m]), k_M = [p_M] / [E_G],
L_m = v / (k_M g) = z cm, kap_G = mu_V [M_V] / [E_G] (0.80). {p_T} = 0 in the entry (no heating
length). The maturity and reproduction branch (1 - kappa = 0.6 % of the mobilised reserve) does not
enter e, L or the wet weight and is not simulated, as the entry's own predictions of wet weight do.

*Decision (shrinking).* The std model is silent on what happens when the reserve cannot pay
somatic maintenance (kappa p_C < p_S). Here structure is burnt to pay the deficit and returns its
own energy, kap_G [E_G] per cm^3 (the denominator's g becomes kap_G g); the reserve keeps its
first-order dynamics. This is one of the rules discussed by Kooijman (2010, section 4.1.5); it keeps
the weight continuous and positive through a fast.

**Temperature.** Arrhenius with the entry's T_A = 8824 K and T_ref = 20 degC: every rate (v,
[p_M], {p_Am}) times ``TC = exp(T_A / T_ref - T_A / T)``. The entry has no upper or lower
boundary (T_AH, T_H), so the DEB fish grows faster the warmer the water, with no thermal optimum:
above about 32 degC it is wrong in the way the book's tau(T) is not. Stated, not changed.

**Feeding.** f in [0, 1] is the scaled functional response; the book's f is the fraction of
satiation, so it maps directly (f = 1: ad libitum). Assimilation p_A = f TC {p_Am} L^2.

**Wet weight** (the entry's expression): W = L^3 (1 + e omega), omega = m_Em w_E d_E / (d_V w_V)
(= 9.95: at e = 1 about 91 % of the wet weight is reserve), wet density 1 g/cm^3.

**Food in grams of feed.** Food eaten is the assimilated energy over the digestion efficiency:
p_A / (kap_X E_feed), kap_X = 0.8 (the entry's, an AmP default) and E_feed the gross energy of a
gram of feed as fed, :data:`fishlib.physiology.FEED_ENERGY_KCAL_G` = 4.0 kcal/g (a stated
assumption of the book, not sourced) = 16,736 J/g. The entry fitted no intake data, so this
accounting is not checked by the entry; :func:`physiology_checks` puts it beside the feeding tables.

**Water quality** (the entry has none). *Decision:* DO and UIA enter as in the book's model, as
factors of the feeding, f_eff = f sigma(DO) v(UIA) (:func:`fishlib.model.sigma`, :func:`fishlib.model.v`),
and the unionized ammonia kills as in the book (:func:`fishlib.model.daily_deaths` with k1(UIA)),
both with the paper's limits (``Params.for_cases()`` unless another Params is given). The reason:
the structural-error setting (issue 22) should change the growth structure only, not the water
rules a controller meets.

**What the checks say** (:func:`trial_fit`, :func:`physiology_checks`; measured on this code). As
published, the entry's fish grows too fast in warm water and too slowly for the Acta trial
(relative RMSE: Dampin 55 %, Workagegn 99 %, Acta 32 %, Bhujel 16 % with the entry's own f); with
one f per dataset (per ration for Bhujel), as a DEB modeller fits a new dataset: 26 %, 14 %, 32 %
(f at its bound 1) and 8.7 %. Its satiation intake in feed is a quarter of the feeding tables
(1.2 % BW a day at 50 g, 29.7 degC), its FCR on a feeding table 0.52 (below any published tilapia
FCR): the entry fitted growth and size only, no intake, so the level of its energy fluxes in grams
of feed rests on kap_X and the assumed feed energy. A 400 g fish fasted 28 days at 29.7 degC
loses 25 % (the reserve is 91 % of the wet weight). Gain at 22 / 30 degC is 0.41 (in the 0.2-0.8
floor); there is no thermal optimum below 38 degC.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import NamedTuple

import numpy as np
import pandas as pd

from . import model
from .checks import check_instance, check_int, check_real
from .data import DATA_DIR, read_checked_csv
from .params import Params
from .physiology import FEED_ENERGY_KCAL_G
from .plants import Plant

DEB_FILE = DATA_DIR / "deb_oreochromis_niloticus.csv"
FILE_COLUMNS = ("parameter", "value", "unit", "meaning", "source")
#: Gross energy of a gram of feed as fed, J/g (:data:`fishlib.physiology.FEED_ENERGY_KCAL_G`, an assumption).
FEED_ENERGY_J_G = FEED_ENERGY_KCAL_G * 4184.0
#: RK4 steps a day: the daily step of e and L (tests check it against the exact von Bertalanffy curve).
SUBSTEPS = 4
#: The entry's scaled functional responses for the Bhujel et al. (2007) rations (treatment -> f).
AMP_F_KEYS = {"1%BW": "f_tW1", "2%BW": "f_tW2", "3%BW": "f_tW3"}


@dataclass(frozen=True)
class DEBParams:
    """Primary DEB parameters (std model) that the growth of wet weight needs, with their compounds.

    Units: K, cm, d, J, g, mol. ``amp()`` reads the AmP entry's values from
    ``data/deb_oreochromis_niloticus.csv``. Compound parameters are properties.

    Examples
    --------
    >>> p = DEBParams.amp()
    >>> round(p.p_Am, 1), round(p.g, 4), round(p.L_m, 4), round(p.omega, 3), round(p.kap_G, 3)
    (1076.7, 0.1149, 6.9596, 9.95, 0.8)
    """

    T_ref: float
    T_A: float
    z: float
    kap_X: float
    v: float
    kap: float
    p_M: float
    p_T: float
    E_G: float
    del_M: float
    d_V: float
    d_E: float
    mu_E: float
    mu_V: float
    w_E: float
    w_V: float

    def __post_init__(self):
        for f in fields(self):
            val = getattr(self, f.name)
            if f.name == "p_T":
                check_real("DEBParams.p_T", val, 0.0, 0.0)  # the std model without a heating length
            elif f.name in ("kap", "kap_X"):
                check_real(f"DEBParams.{f.name}", val, 0.0, 1.0, lo_open=True)
            else:
                check_real(f"DEBParams.{f.name}", val, 0.0, lo_open=True)

    @classmethod
    def amp(cls, path=None) -> "DEBParams":
        """The AmP entry's parameters (``data/deb_oreochromis_niloticus.csv`` or ``path``)."""
        values = read_parameters(path)
        return cls(**{f.name: values[f.name] for f in fields(cls)})

    def replace(self, **changes) -> "DEBParams":
        """A copy with some fields changed, validated again.

        Examples
        --------
        >>> DEBParams.amp().replace(T_A=8000.0).T_A
        8000.0
        """
        bad = [k for k in changes if k not in {f.name for f in fields(self)}]
        if bad:
            raise ValueError(f"unknown DEBParams fields {bad}")
        return replace(self, **changes)

    @property
    def p_Am(self) -> float:
        """{p_Am}, J/d/cm^2: maximum surface-specific assimilation, z [p_M] / kappa."""
        return self.z * self.p_M / self.kap

    @property
    def E_m(self) -> float:
        """[E_m], J/cm^3: maximum reserve density."""
        return self.p_Am / self.v

    @property
    def k_M(self) -> float:
        """k_M, 1/d: somatic maintenance rate coefficient."""
        return self.p_M / self.E_G

    @property
    def g(self) -> float:
        """g, -: energy investment ratio."""
        return self.E_G / (self.kap * self.E_m)

    @property
    def L_m(self) -> float:
        """L_m, cm: maximum structural length (= z cm)."""
        return self.v / (self.k_M * self.g)

    @property
    def kap_G(self) -> float:
        """kap_G, -: growth efficiency, mu_V [M_V] / [E_G]."""
        return self.mu_V * self.d_V / self.w_V / self.E_G

    @property
    def omega(self) -> float:
        """omega, -: wet weight of a full reserve per unit structure, m_Em w_E d_E / (d_V w_V) (AmP's ``w``)."""
        m_Em = self.E_m * self.w_V / (self.mu_E * self.d_V)   # mol reserve per mol structure at e = 1
        return m_Em * self.w_E * self.d_E / (self.d_V * self.w_V)


def read_parameters(path=None) -> dict:
    """The parameter file as {parameter: value}, every row checked (ValueError naming file and line).

    Examples
    --------
    >>> v = read_parameters()
    >>> v["T_A"], v["kap"]
    (8824.0, 0.99404)
    """
    path = DEB_FILE if path is None else path
    df = read_checked_csv(path, FILE_COLUMNS)
    needed = {f.name for f in fields(DEBParams)} | set(AMP_F_KEYS.values()) | {"Ww_0"}
    out = {}
    for i, row in df.iterrows():
        line = i + 2
        name = row["parameter"]
        if not isinstance(name, str) or not name.strip():
            raise ValueError(f"data file {path}, line {line}: parameter must be named")
        if name in out:
            raise ValueError(f"data file {path}, line {line}: parameter {name!r} repeats an earlier row")
        val = pd.to_numeric(pd.Series([row["value"]]), errors="coerce").iloc[0]
        if not np.isfinite(val):
            raise ValueError(f"data file {path}, line {line}: value of {name} must be a number, got {row['value']!r}")
        if not isinstance(row["source"], str) or not row["source"].strip():
            raise ValueError(f"data file {path}, line {line}: {name} needs a source")
        out[name] = float(val)
    missing = sorted(needed - set(out))
    if missing:
        raise ValueError(f"data file {path} lacks the parameters {missing}")
    return out


def amp_f() -> dict:
    """The entry's scaled functional responses for Bhujel et al. (2007), by treatment.

    Examples
    --------
    >>> amp_f()
    {'1%BW': 0.61881, '2%BW': 0.82241, '3%BW': 1.0}
    """
    v = read_parameters()
    return {trt: v[key] for trt, key in AMP_F_KEYS.items()}


def _deb(deb) -> DEBParams:
    return DEBParams.amp() if deb is None else check_instance("deb", deb, DEBParams, "a fishlib.deb.DEBParams or None")


def temp_factor(T, deb: DEBParams | None = None):
    """Arrhenius factor TC = exp(T_A / T_ref - T_A / (T + 273.15)) of a water at ``T`` degC.

    Examples
    --------
    >>> round(float(temp_factor(20.0)), 6), round(float(temp_factor(29.7)), 4)
    (1.0, 2.6224)
    """
    if isinstance(T, (bool, str, bytes)) or not isinstance(T, (int, float, np.integer, np.floating, np.ndarray, list, tuple)):
        raise ValueError(f"T must be a temperature in degC (a number or an array of numbers), got {T!r}")
    p = _deb(deb)
    T = np.asarray(T, float)
    if not np.isfinite(T).all() or (T <= -273.15).any():
        raise ValueError(f"T must be finite temperatures in degC above absolute zero, got {T!r:.80}")
    return np.exp(p.T_A / p.T_ref - p.T_A / (T + 273.15))


def wet_weight(L, e, deb: DEBParams | None = None):
    """Wet weight (g) of structural length ``L`` (cm) and scaled reserve ``e``: L^3 (1 + e omega).

    Examples
    --------
    >>> round(float(wet_weight(DEBParams.amp().L_m, 1.0)), 0)  # the ultimate weight at f = 1 (entry: 3640 g)
    3691.0
    """
    p = _deb(deb)
    return np.asarray(L, float) ** 3 * (1.0 + np.asarray(e, float) * p.omega)


def length(w, e, deb: DEBParams | None = None):
    """Structural length (cm) of a fish of ``w`` g with scaled reserve ``e`` (the inverse of :func:`wet_weight`).

    Examples
    --------
    >>> round(float(length(wet_weight(2.0, 0.5), 0.5)), 12)
    2.0
    """
    p = _deb(deb)
    w, e = np.asarray(w, float), np.asarray(e, float)
    if not np.isfinite(w).all() or (w <= 0).any():
        raise ValueError(f"w must be weights > 0 g, got {w!r:.80}")
    if not np.isfinite(e).all() or (e < 0).any() or (e > 1).any():
        raise ValueError(f"e must be scaled reserve densities in [0, 1], got {e!r:.80}")
    return (w / (1.0 + e * p.omega)) ** (1.0 / 3.0)


def _rates(e, L, f, TC, p: DEBParams):
    # the std model's e and L (module docstring); L > 0 always (shrinking is slow and exponential)
    dL_num = e - L / p.L_m
    denom = e + np.where(dL_num >= 0.0, p.g, p.kap_G * p.g)
    return TC * p.v * (f - e) / L, TC * p.v * dL_num / (3.0 * denom)


def _day(e, L, f, TC, p: DEBParams, substeps: int = SUBSTEPS):
    """One day of RK4 on (e, L) at constant f and TC."""
    h = 1.0 / substeps
    for _ in range(substeps):
        a1, b1 = _rates(e, L, f, TC, p)
        a2, b2 = _rates(e + 0.5 * h * a1, L + 0.5 * h * b1, f, TC, p)
        a3, b3 = _rates(e + 0.5 * h * a2, L + 0.5 * h * b2, f, TC, p)
        a4, b4 = _rates(e + h * a3, L + h * b3, f, TC, p)
        e = e + h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
        L = L + h / 6.0 * (b1 + 2 * b2 + 2 * b3 + b4)
    return e, L


def satiation_feed(L, TC, deb: DEBParams | None = None, water=1.0):
    """Satiation intake, g feed a day, of a fish of structural length ``L`` at temperature factor ``TC``.

    ``TC {p_Am} L^2 water / (kap_X E_feed)`` (module docstring); ``water`` = sigma(DO) v(UIA).

    Examples
    --------
    >>> p = DEBParams.amp()
    >>> round(float(satiation_feed(length(50.0, 1.0), temp_factor(29.7))), 3)  # g feed a day, 50 g fish
    0.58
    """
    p = _deb(deb)
    return TC * p.p_Am * np.asarray(L, float) ** 2 * water / (p.kap_X * FEED_ENERGY_J_G)


class Growth(NamedTuple):
    """A DEB fish's daily trajectory: ``weight`` (g), ``e``, ``L`` (cm) on days 0..n; ``feed_g`` eaten each day.

    Examples
    --------
    >>> g = grow(50.0, 7)
    >>> len(g.weight), len(g.feed_g)
    (8, 7)
    """

    weight: np.ndarray
    e: np.ndarray
    L: np.ndarray
    feed_g: np.ndarray


def _profile(name, value, days, lo=-np.inf, hi=np.inf):
    arr = None if isinstance(value, (str, bytes, bool)) else np.asarray(value)
    if arr is None or arr.dtype.kind not in "iuf" or arr.ndim > 1 or (arr.ndim == 1 and arr.size != days):
        raise ValueError(f"{name} must be a number or {days} daily numbers, got {value!r:.80}")
    arr = np.broadcast_to(arr.astype(float), (days,))
    if not np.isfinite(arr).all() or (arr < lo).any() or (arr > hi).any():
        raise ValueError(f"{name} must be finite numbers in [{lo:g}, {hi:g}], got {value!r:.80}")
    return arr


def grow(w0: float, days: int, T=29.7, f=1.0, deb: DEBParams | None = None, e0: float | None = None,
         ration=None, water: float = 1.0) -> Growth:
    """Grow one DEB fish from ``w0`` g for ``days`` days at ``T(t)`` degC fed ``f(t)``.

    Parameters
    ----------
    w0 : float
        Starting wet weight, g (> 0).
    days : int
        Days to simulate (>= 1).
    T, f : float or array of ``days`` floats
        Water temperature (degC) and scaled functional response (in [0, 1]) of each day.
    deb : DEBParams
        Default: the AmP entry's.
    e0 : float
        Starting scaled reserve; default the first day's f (the AmP convention: a fish in
        equilibrium with its food), solved jointly with ``ration`` if one is given.
    ration : float, optional
        A fixed ration (fraction of body weight a day, in feed): each day f = min(1, ration w /
        satiation intake), recomputed at the day's start weight (``f`` is then ignored).
    water : float
        sigma(DO) v(UIA) of the water, in [0, 1], multiplying f.

    Returns
    -------
    Growth

    Examples
    --------
    >>> g = grow(5.57, 336)  # Dampin's start, 29.7 degC, ad libitum
    >>> round(float(g.weight[-1]), 1), round(float(g.e[-1]), 6)
    (951.6, 1.0)
    """
    p = _deb(deb)
    w0 = check_real("w0", w0, 0.0, lo_open=True)
    days = check_int("days", days, 1)
    Ts = _profile("T", T, days, -50.0, 60.0)
    water = check_real("water", water, 0.0, 1.0)
    if ration is not None:
        ration = check_real("ration", ration, 0.0, 1.0, lo_open=True)
    else:
        fs = _profile("f", f, days, 0.0, 1.0)
    TCs = temp_factor(Ts, p)

    def ration_f(w, L, TC):
        return min(1.0, ration * w / float(satiation_feed(L, TC, p)))

    if e0 is None:
        if ration is None:
            e = float(fs[0]) * water
        else:  # e0 = f0 and f0 depends on L(w0, e0): a fixed point, contracting
            e = 1.0
            for _ in range(50):
                e = ration_f(w0, float(length(w0, e, p)), float(TCs[0])) * water
    else:
        e = check_real("e0", e0, 0.0, 1.0)
    L = float(length(w0, e, p))
    W, E, Ls, feed = np.empty(days + 1), np.empty(days + 1), np.empty(days + 1), np.empty(days)
    W[0], E[0], Ls[0] = w0, e, L
    for d in range(days):
        TC = float(TCs[d])
        fd = ration_f(W[d], L, TC) if ration is not None else float(fs[d])
        feed[d] = fd * water * float(satiation_feed(L, TC, p))  # fed at the day's start, as a farmer weighs it
        e, L = _day(e, L, fd * water, TC, p)
        e, L = float(e), float(L)
        W[d + 1], E[d + 1], Ls[d + 1] = float(wet_weight(L, e, p)), e, L
    return Growth(W, E, Ls, feed)


def von_bertalanffy(w0: float, t, f: float, T: float, deb: DEBParams | None = None):
    """The exact wet weight at times ``t`` (days) at constant ``f`` and ``T``, starting at e = f.

    L(t) = L_inf - (L_inf - L_0) exp(-r_B t), L_inf = f L_m, r_B = TC k_M / (3 (1 + f / g)): the
    entry's own prediction of its time-weight data (``predict_Oreochromis_niloticus.m``).

    Examples
    --------
    >>> round(float(von_bertalanffy(5.57, 336.0, 1.0, 29.7)), 1)  # as grow's example
    951.6
    """
    p = _deb(deb)
    w0 = check_real("w0", w0, 0.0, lo_open=True)
    f, T = check_real("f", f, 0.0, 1.0, lo_open=True), check_real("T", T)
    t = np.asarray(t, float)
    L0, Linf = float(length(w0, f, p)), f * p.L_m
    rB = float(temp_factor(T, p)) * p.k_M / (3.0 * (1.0 + f / p.g))
    L = Linf - (Linf - L0) * np.exp(-rB * t)
    return wet_weight(L, f, p)


# --- the trials (the book's metric: relative RMSE of the measured means) ---------------------
def _predict_group(g, f: float, deb: DEBParams, variant: str) -> np.ndarray:
    n = int(math.ceil(g.days.max()))
    if variant == "ration" and g.ration is not None:
        traj = grow(g.w0, n, g.T, deb=deb, ration=g.ration, water=g.water).weight
    else:
        traj = grow(g.w0, n, g.T, f, deb=deb, water=g.water).weight
    return np.interp(g.days, np.arange(n + 1), traj)


def _rel(pred, obs):
    return (pred - obs) / obs


def _fit_f(mine, p: DEBParams) -> float:
    """The f in [0.05, 1] that minimises the squared relative errors of the groups ``mine`` (bounded Brent)."""
    from scipy.optimize import minimize_scalar

    def sse(x):
        return float(sum(np.sum(_rel(_predict_group(g, x, p, "fitted"), g.weights) ** 2) for g in mine))

    res = minimize_scalar(sse, bounds=(0.05, 1.0), method="bounded", options={"xatol": 1e-6})
    return 1.0 if sse(1.0) <= sse(float(res.x)) else float(res.x)   # Brent never lands on the bound itself


def trial_fit(deb: DEBParams | None = None) -> pd.DataFrame:
    """Relative RMSE (%) of the DEB fish against every dataset of the joint fit, three ways.

    The datasets and their starts, water and rations are :func:`fishlib.joint_fit.groups` (Dampin
    and the three trials; each treatment starts at its first measured mean), the metric is
    :func:`fishlib.joint_fit.relative_rmse`'s (over every later point of the dataset). Variants:

    * ``amp``: the entry as published: f = 1 (ad libitum; Workagegn's 10 % BW a day is more
      than either fish eats), except Bhujel's rations at the entry's own fitted f (0.619, 0.822, 1);
    * ``ration``: each ration read through the DEB feed accounting (f = min(1, ration w /
      satiation intake), :func:`grow`), satiation where no ration was stated;
    * ``fitted``: what a DEB modeller does with a new dataset: one f per dataset (each treatment of
      Bhujel its own, as the entry), fitted in (0, 1] to the same metric; the temperatures share it.

    Examples
    --------
    Four datasets, three variants (about 10 s):

    >>> t = trial_fit()  # doctest: +SKIP
    >>> t.pivot(index="dataset", columns="variant", values="rmse_pct").round(1)  # doctest: +SKIP
    """
    from .joint_fit import DATASETS, groups

    p = _deb(deb)
    gs = groups()
    fs_amp = amp_f()
    rows = []
    for ds in DATASETS:
        mine = [g for g in gs if g.dataset == ds]
        obs = np.concatenate([g.weights for g in mine])
        n = len(obs)
        for variant in ("amp", "ration", "fitted"):
            if variant == "fitted":
                if ds == "bhujel2007":  # one f per ration, as the entry
                    f_of = {}
                    for g in mine:
                        f_of[g.label] = _fit_f([g], p)
                else:
                    f_of = dict.fromkeys((g.label for g in mine), _fit_f(mine, p))
            elif variant == "amp":
                f_of = {g.label: fs_amp[g.label] if ds == "bhujel2007" else 1.0 for g in mine}
            else:
                f_of = {g.label: 1.0 for g in mine}
            pred = np.concatenate([_predict_group(g, f_of[g.label], p, variant) for g in mine])
            rmse = float(100 * np.sqrt(np.mean(_rel(pred, obs) ** 2)))
            f_text = ("ration" if variant == "ration" and mine[0].ration is not None
                      else ", ".join(f"{k} {v:.3f}" for k, v in f_of.items()) if ds == "bhujel2007"
                      else f"{next(iter(f_of.values())):.3f}")
            rows.append({"dataset": ds, "variant": variant, "f": f_text, "n_points": n, "rmse_pct": rmse,
                         "final_pred_g": float(pred[-1]), "final_obs_g": float(obs[-1])})
    return pd.DataFrame(rows)


# --- physiology checks, the DEB twin of fishlib.physiology.physiology_checks -----------------
POND_T = 29.7


def fast_loss(w0: float = 400.0, days: int = 28, T: float = POND_T, deb: DEBParams | None = None,
              e0: float = 1.0) -> float:
    """Fraction of its weight a DEB fish of ``w0`` g (reserve ``e0``) loses fasted ``days`` days at ``T``.

    Examples
    --------
    >>> round(fast_loss(), 3)  # issue 18's floor: <= 0.20
    0.25
    """
    g = grow(w0, days, T, 0.0, deb=deb, e0=e0)
    return float(1.0 - g.weight[-1] / w0)


def gain_ratio(T: float, w0: float = 50.0, days: int = 28, T_ref: float = 30.0, deb: DEBParams | None = None) -> float:
    """Gain at ``T`` over gain at ``T_ref``, same fish (e = 1), same days, ad libitum.

    Examples
    --------
    >>> round(gain_ratio(22.0), 3)
    0.412
    """
    T, T_ref = check_real("T", T), check_real("T_ref", T_ref)
    g = grow(w0, days, T, 1.0, deb=deb).weight[-1] - w0
    g_ref = grow(w0, days, T_ref, 1.0, deb=deb).weight[-1] - w0
    return float(g / g_ref)


def maintenance_ration(w: float, T: float, deb: DEBParams | None = None) -> float:
    """Ration (fraction of body weight a day, in feed) that holds a fish of ``w`` g at e = f: dL/dt = 0.

    At e = f the structure stops growing when f = L / L_m; the fish of ``w`` g then has
    L^3 (1 + omega L / L_m) = w (solved by bisection) and eats f x its satiation intake.

    Examples
    --------
    >>> round(100 * maintenance_ration(50.0, 25.0), 3)  # % BW a day
    0.45
    """
    p = _deb(deb)
    w, T = check_real("w", w, 0.0, lo_open=True), check_real("T", T)
    lo, hi = 0.0, p.L_m
    if float(wet_weight(hi, 1.0, p)) < w:
        return float("inf")   # beyond the ultimate weight: no ration holds it
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if float(wet_weight(mid, mid / p.L_m, p)) < w else (lo, mid)
    L = 0.5 * (lo + hi)
    return float((L / p.L_m) * satiation_feed(L, temp_factor(T, p), p) / w)


def farm_fcr(w0: float = 5.0, days: int = 168, T: float = POND_T, deb: DEBParams | None = None) -> dict:
    """FCR of one DEB fish fed the farm feeding table (:func:`fishlib.physiology.table_ration`), capped at satiation.

    Examples
    --------
    >>> round(farm_fcr(days=28)["fcr"], 3)  # below any published tilapia FCR (see the module docstring)
    0.402
    """
    from .physiology import fcr, table_ration

    p = _deb(deb)
    w0, days, T = check_real("w0", w0, 0.0, lo_open=True), check_int("days", days, 1), check_real("T", T)
    TC = float(temp_factor(T, p))
    e = 1.0
    L = float(length(w0, e, p))
    w, eaten = w0, 0.0
    for _ in range(days):
        sat = float(satiation_feed(L, TC, p))
        f = min(1.0, float(table_ration(w)) * w / sat)
        eaten += f * sat
        e, L = (float(x) for x in _day(e, L, f, TC, p))
        w = float(wet_weight(L, e, p))
    return {"feed_g": eaten, "gain_g": w - w0, "final_g": w, "fcr": fcr(eaten, w - w0)}


def physiology_checks(deb: DEBParams | None = None) -> pd.DataFrame:
    """The DEB fish through the book's physiology checks, beside the same literature values and floors.

    Columns as :func:`fishlib.physiology.physiology_checks` (``check``, ``model``, ``literature``,
    ``floor``, ``source``, ``pass``). Not run: the one fish in the pond's variable water
    (Arrhenius makes it a question of the mean temperature only) and the temperature-resolved
    satiation rows that have no literature value. The Dampin row is the entry as published (f = 1).

    Examples
    --------
    >>> t = physiology_checks()
    >>> int(t["pass"].eq(True).sum()), len(t)
    (3, 10)
    """
    from .joint_fit import groups
    from .physiology import TABLE_RATION

    p = _deb(deb)
    rows = []

    def add(check, value, lit, floor, source, ok):
        rows.append({"check": check, "model": float(value), "literature": lit, "floor": floor, "source": source,
                     "pass": None if ok is None else bool(ok)})

    tables = "farm feeding tables (Guabi chart; Skretting; feed-mill guide), data/tilapia_physiology_facts.csv"
    TC = float(temp_factor(POND_T, p))
    for w in (5.0, 50.0, 400.0):
        pct = 100 * float(satiation_feed(length(w, 1.0, p), TC, p)) / w
        lit = 100 * TABLE_RATION[w]
        add(f"satiation intake {w:g} g, 29.7 degC (% BW/day)", pct, f"{lit:.2f}", "within x2", tables,
            0.5 <= pct / lit <= 2.0)
    loss = fast_loss(deb=p)
    add("weight lost, 400 g fasted 28 days at 29.7 degC (%)", 100 * loss,
        "a few % a week; trout 14.5 % in 3 weeks at 12 degC", "<= 20", "issue 18; J. Fish Biol. 1981 (trout)",
        loss <= 0.20)
    mr = 100 * maintenance_ration(50.0, 25.0, p)
    add("maintenance ration, 50 g at 25 degC (% BW/day)", mr, "< 1 (1 % BW/day doubled 33 g broodfish in 112 days)",
        "< 1", "Bhujel et al. 2007 (data/tilapia_growth_trials.csv)", mr < 1.0)
    r22, r26 = gain_ratio(22.0, deb=p), gain_ratio(26.0, deb=p)
    add("gain at 22 degC / gain at 30 degC (50 g, 28 days)", r22, "0.55 (SGR ratio, 1.4 g fish, 60 days)",
        "0.2-0.8", "Acta Sci. strains trial (data/tilapia_growth_trials.csv); issue 18", 0.2 <= r22 <= 0.8)
    add("gain at 26 degC / gain at 30 degC (50 g, 28 days)", r26, "between the 22 degC ratio and 1", f"({r22:.2f}, 1)",
        "Workagegn 2012 24 degC SGR ratio 0.78", max(r22, 0.0) < r26 < 1.0)
    grid = np.round(np.arange(20.0, 38.01, 0.5), 1)
    gains = [grow(50.0, 28, T, 1.0, deb=p).weight[-1] for T in grid]
    topt = float(grid[int(np.argmax(gains))])
    add("thermal optimum for growth (degC; grid 20-38)", topt, "27-32", "27-32",
        "Mengistu et al. 2020; Al-Asgah & Ali 1997", 27.0 <= topt <= 32.0)
    farm = farm_fcr(deb=p)
    add("FCR, feeding-table ration 5 g for 168 days at 29.7 degC", farm["fcr"], "1.1-1.2 (ponds); 2.43 (tanks, 32 degC)",
        "1.2-2.5", "Duodu et al. 2020; Workagegn 2012; issue 18", 1.2 <= farm["fcr"] <= 2.5)
    d = next(g for g in groups() if g.dataset == "dampin2012")  # the pond's water: sigma v = 0.961
    rm = float(100 * np.sqrt(np.mean(_rel(_predict_group(d, 1.0, p, "amp"), d.weights) ** 2)))
    add("Dampin fit, relative RMSE (%), the entry as published (f = 1)", rm, "-", "<= 10", "Dampin et al. 2012",
        rm <= 10.0)
    return pd.DataFrame(rows)


# --- the plant -------------------------------------------------------------------------------
class DEBPlant(Plant):
    """Fish of the DEB standard model as the plant of :func:`fishlib.simulate.simulate`.

    Every fish has its own reserve e and structure L. ``reset`` stocks ``scenario.n_fish`` fish
    of ``scenario.w0 (1 + cv0 z)`` g (z standard normal, truncated at +-3; cv0 = 0: identical fish)
    with reserve ``e0`` (default 1: fingerlings from a hatchery fed ad libitum; a stated
    assumption). ``step(f, T, DO, UIA)`` integrates one day at f_eff = f sigma(DO) v(UIA) and
    Arrhenius TC(T), then applies the book's deaths (:func:`fishlib.model.daily_deaths` with the
    ``params`` deaths rule, drawn at random among the fish, seeded by the plant's rng) and its
    starvation rule (a fish at or below :data:`fishlib.model.MIN_WEIGHT_G` dies); returns the day's
    deaths. ``eaten_g`` is the feed the fish ate that day (g, all fish, at the day's start sizes),
    ``feed_g`` its running total since ``reset``.

    Examples
    --------
    >>> from fishlib.scenarios import case
    >>> plant = DEBPlant()
    >>> plant.reset(case(1), np.random.default_rng(0))
    >>> plant.step(1.0, 29.7, 8.0, 0.04), plant.alive
    (0, 10)
    >>> round(float(plant.weights[0]), 3), round(plant.eaten_g, 3)  # 6.24 g stocked; g feed, all 10 fish
    (6.613, 1.45)
    """

    def __init__(self, deb: DEBParams | None = None, params: Params | None = None, cv0: float = 0.0,
                 e0: float = 1.0, substeps: int = SUBSTEPS):
        self.deb = _deb(deb)
        self.params = Params.for_cases() if params is None else check_instance(
            "params", params, Params, "a fishlib Params (its water limits and deaths rule) or None")
        self.cv0 = check_real("cv0", cv0, 0.0, 1.0 / 3.0, hi_open=True)
        self.e0 = check_real("e0", e0, 0.0, 1.0, lo_open=True)
        self.substeps = check_int("substeps", substeps, 1)
        self.e = self.L = np.zeros(0)

    def reset(self, scenario, rng=None) -> None:
        n = int(scenario.n_fish)
        self._rng = rng if rng is not None else np.random.default_rng(0)
        z = np.clip(self._rng.standard_normal(n), -3.0, 3.0) if self.cv0 > 0 else np.zeros(n)
        w = scenario.w0 * (1.0 + self.cv0 * z)
        self.e = np.full(n, self.e0)
        self.L = length(w, self.e, self.deb)
        self.carry, self.eaten_g, self.feed_g = 0.0, 0.0, 0.0

    @property
    def alive(self) -> int:
        return int(self.L.size)

    @property
    def weights(self) -> np.ndarray:
        return wet_weight(self.L, self.e, self.deb)

    @property
    def biomass(self) -> float:
        return float(self.weights.sum()) if self.L.size else 0.0

    def step(self, f, T, DO, UIA) -> int:
        if self.L.size == 0:
            self.eaten_g = 0.0
            return 0
        f = check_real("f", f, 0.0, 1.0)
        T, DO, UIA = check_real("T", T), check_real("DO", DO, 0.0), check_real("UIA", UIA, 0.0)
        p = self.deb
        water = float(model.sigma(DO, self.params) * model.v(UIA, self.params))
        TC = float(temp_factor(T, p))
        self.eaten_g = float(np.sum(f * water * satiation_feed(self.L, TC, p)))
        self.feed_g += self.eaten_g
        e, L = _day(self.e, self.L, f * water, TC, p, self.substeps)
        model.check_finite("structural length", L)
        w = wet_weight(L, e, p)
        deaths, self.carry = model.daily_deaths(np.int64(L.size), UIA, self.params, self.carry)
        starved = np.flatnonzero(w <= model.MIN_WEIGHT_G)
        deaths = max(int(deaths), starved.size)
        if deaths:
            others = deaths - starved.size
            if others:
                fed = np.setdiff1d(np.arange(L.size), starved)
                starved = np.concatenate([starved, self._rng.choice(fed, size=others, replace=False)])
            e, L = np.delete(e, starved), np.delete(L, starved)
        if L.size == 0:
            self.carry = 0.0
        self.e, self.L = e, L
        return deaths

    def __repr__(self) -> str:
        return f"DEBPlant(cv0={self.cv0:g}, e0={self.e0:g})"


#: The DEB parameters a DEB plant box varies (:func:`deb_plants`): the ones that set growth and
#: maintenance (kap, near 1, is left: +-10 % would leave (0, 1]).
DEB_BOX_NAMES = ("z", "v", "p_M", "E_G", "T_A")


def deb_plants(n: int, rel: float = 0.10, params: Params | None = None, seed=0, cv0: float = 0.0) -> list:
    """``n`` :class:`DEBPlant` fish: :data:`DEB_BOX_NAMES` each uniform in +-``rel`` around the AmP entry.

    The structural-error plants of the farmer's study (issue 22): another theory's fish, whose
    own parameters are as uncertain as the box plants' (+-10 %, the robustness study's
    :data:`fishlib.robustness.BOX_REL`; an assumption, the entry gives no standard errors).
    ``params`` gives the water limits and deaths rule (default ``Params.for_cases()``);
    ``seed`` an int, SeedSequence or Generator.

    Parameters
    ----------
    n : int
        Fish (plants) drawn, >= 1.
    rel : float, optional
        Half-width of each parameter's uniform box, relative to the AmP value, 0 to 0.5 (default 0.10).
    params : Params, optional
        The water limits and deaths rule of every plant; None: ``Params.for_cases()``.
    seed : int, SeedSequence or Generator, optional
        The draw's seed (default 0); the same seed gives the same fish.
    cv0 : float, optional
        Coefficient of variation of the stocking weights of each plant's fish, in [0, 1/3) (default 0: identical fish).

    Examples
    --------
    >>> fish = deb_plants(2, seed=0)
    >>> [round(float(f.deb.z / DEBParams.amp().z), 3) for f in fish]
    [1.027, 1.083]
    """
    from .plants import _rng

    n = check_int("n", n, 1)
    rel = check_real("rel", rel, 0.0, 0.5)
    base = DEBParams.amp()
    u = _rng(seed).uniform(-1.0, 1.0, size=(n, len(DEB_BOX_NAMES)))
    return [DEBPlant(base.replace(**{k: getattr(base, k) * (1.0 + rel * x) for k, x in zip(DEB_BOX_NAMES, row)}),
                     params=params, cv0=cv0) for row in u]


__all__ = ["DEBParams", "read_parameters", "amp_f", "temp_factor", "wet_weight", "length", "satiation_feed", "Growth",
           "grow", "von_bertalanffy", "trial_fit", "fast_loss", "gain_ratio", "maintenance_ration", "farm_fcr",
           "physiology_checks", "DEBPlant", "FEED_ENERGY_J_G", "DEB_FILE", "deb_plants", "DEB_BOX_NAMES"]
