"""Measured effects of the readings we chose where the paper is ambiguous.

Each function runs the book's reading and the other reading through the same fishlib code
and returns a small DataFrame, so the assumptions chapter states numbers, not prose alone.
The probe is bang-bang feeding (the paper's simplest controller, and fast) unless a row says
otherwise.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from . import metrics, model
from .calibration import first_reduced_feeding_day
from .checks import check_bool, check_each, check_instance, check_int, check_real
from .controllers import PID, BangBang
from .data import STOCKING_WEIGHT_G
from .params import Params
from .scenarios import CASE_WATER, WaterProfile, case, sensitivity_inputs
from .simulate import simulate


def _probe(label: str, reading: str, number: int = 1, n_fish: int = 10, params: Params | None = None,
           water: WaterProfile = CASE_WATER, controller=BangBang) -> dict:
    sc = case(number, n_fish=n_fish, water=water, params=params)
    r = simulate(sc, controller())
    first = metrics.full_ration_runs(r.trajectory["f"])
    return {"assumption": label, "reading": reading, "run": f"{r.controller}, Case {number}, {n_fish} fish",
            "deaths": f"{r.summary['deaths']}/{n_fish}", **r.row(("rmse_pct", "food_g", "final_weight_g")),
            "first f = 1 stretch ends": first[0][1] if first else 0}


def sigma_as_printed(DO):
    """sigma(DO) with the paper's table values taken literally (DO_crit = 0.3, DO_min = 1).

    Parameters
    ----------
    DO : float or array
        Dissolved oxygen, mg/L.

    Examples
    --------
    >>> sigma_as_printed([0.2, 0.5, 1.0, 2.0]).round(3).tolist()  # more oxygen, less growth
    [1.0, 0.714, 0.0, 0.0]
    """
    arr = np.asarray(DO)
    if arr.dtype.kind not in "iuf" or not np.isfinite(arr).all() or (arr < 0).any():
        raise ValueError(f"DO must be finite numbers >= 0 mg/L, got {DO!r}")
    DO = arr.astype(float)
    return np.clip((DO - 1.0) / (0.3 - 1.0), 0.0, 1.0) + 0.0  # + 0.0 turns -0.0 into 0.0


def do_limits() -> pd.DataFrame:
    """The oxygen factor at a few levels under our reading and under the literal table.

    Examples
    --------
    >>> table = do_limits()
    >>> list(table.columns)
    ['DO_mg_L', 'sigma (DO_min=0.3, DO_crit=1)', 'sigma as printed (DO_min=1, DO_crit=0.3)']
    >>> table.round(3).to_numpy()[[1, 4]].tolist()  # at 0.5 and 2 mg/L the readings disagree
    [[0.5, 0.286, 0.714], [2.0, 1.0, 0.0]]
    """
    DO = np.array([0.2, 0.5, 0.8, 1.0, 2.0, 5.0])
    ours = model.sigma(DO, Params())
    return pd.DataFrame({"DO_mg_L": DO, "sigma (DO_min=0.3, DO_crit=1)": ours,
                         "sigma as printed (DO_min=1, DO_crit=0.3)": sigma_as_printed(DO)})


def season_effects() -> pd.DataFrame:
    """Bang-bang seasons under each alternative reading that changes the closed loop.

    Examples
    --------
    >>> effects = season_effects()
    >>> effects.loc[[0, 3, 4], ["reading", "deaths", "rmse_pct"]].round(2)
                   reading deaths  rmse_pct
    0  the book's readings   0/10     16.34
    3            rho = 0.8   0/10     30.35
    4            rho = 1.2   0/10      8.09
    """
    P = Params.for_cases()
    yang = P.replace(T_min=15.0, T_max=41.0)
    rows = [
        _probe("reference run", "the book's readings", params=P),
        _probe("T_opt in Cases 1-3", "T_opt = 33 degC as printed in the table", params=P.replace(T_opt=33.0)),
        _probe("T_min, T_max", "Yang (1998): 15 and 41 degC", params=yang),
        _probe("photoperiod rho", "rho = 0.8", params=P.replace(rho=0.8)),
        _probe("photoperiod rho", "rho = 1.2", params=P.replace(rho=1.2)),
        _probe("k1 in percent", "k1 read as a fraction (k1 = 100 x ours)", params=P.replace(Z=P.Z * 100)),
        _probe("continuous mortality term", "only dead fish remove biomass", params=P.replace(mortality_term="deaths")),
        _probe("continuous mortality term", "only dead fish remove biomass (Case 3)", number=3,
               params=P.replace(mortality_term="deaths")),
        _probe("reference run", "the book's readings (Case 3)", number=3, params=P),
        _probe("xi**m on total biomass", "per-capita growth, 10 fish", number=3, params=P.replace(growth="per_capita")),
        _probe("xi**m on total biomass", "per-capita growth, 25 fish", number=3, n_fish=25,
               params=P.replace(growth="per_capita")),
        _probe("reference run", "the book's readings (Case 3, 25 fish)", number=3, n_fish=25, params=P),
        _probe("calibrated water", "water held at the optimum (29.7 degC, 5 mg/L)",
               water=WaterProfile(T_amp=0.0, DO_mean=5.0), params=P),
        _probe("PID windup", "PID as printed (winds up)", controller=PID, params=P),
        _probe("PID windup", "PID with clamping anti-windup", controller=lambda: PID(anti_windup="clamping"),
               params=P),
    ]
    return pd.DataFrame(rows)


def death_rules(n_fish=(10, 25)) -> pd.DataFrame:
    """Deaths over the season of each Case under three readings of INT(p k1).

    Deaths in the printed model depend only on the UIA profile, not on feeding, so no
    controller is needed. ``floor`` (ours): floor(p k1/100) fish a day; ``round``: the
    nearest integer; ``accumulate``: fractional deaths p k1/100 accumulate and a fish dies
    each time the sum passes a whole fish. Case 3's spike is ``SPIKE_K1`` (18 %/day), except
    for ``accumulate``, which is paired with :data:`ACCUMULATE_SPIKE_K1` (15.2 %/day), the
    middle of the window in which it kills the paper's 1 of 10 and 4 of 25 on the spike day.

    Parameters
    ----------
    n_fish : sequence of int
        The stocks.

    Examples
    --------
    >>> death_rules(n_fish=(10,))
         case  n_fish  floor  round  accumulate
    0  Case 1      10      0      0           1
    1  Case 2      10      0      0           1
    2  Case 3      10      1      2           2
    """
    n_fish = check_each("n_fish", n_fish, lambda n, v: check_int(n, v, 1))
    rows = []
    for number in (1, 2, 3):
        k1s = {}
        for rule in ("floor", "round", "accumulate"):
            spike = {"spike_height": model.uia_for_mortality(ACCUMULATE_SPIKE_K1)} \
                if number == 3 and rule == "accumulate" else {}
            k1s[rule] = model.mortality(case(number, **spike).UIA, Params.for_cases()) / 100.0
        for n in n_fish:
            out = {"case": f"Case {number}", "n_fish": n}
            for rule, k1 in k1s.items():
                p, acc = n, 0.0
                for k in k1:
                    if rule == "floor":
                        d = int(np.floor(p * k + 1e-9))
                    elif rule == "round":
                        d = int(np.round(p * k))
                    else:
                        acc += p * k
                        d = int(np.floor(acc + 1e-9))
                        acc -= d
                    p -= min(d, p)
                out[rule] = n - p
            rows.append(out)
    return pd.DataFrame(rows)


def rho_for_maximum_case(target_g: float = 7922.9, n_fish: int = 10, xtol: float = 1e-9) -> float:
    """The photoperiod factor rho that would give the paper's Table 1 maximum case (Brent's method).

    The one ρ solver of the book (:func:`fishlib.evidence.rho_for_table1_maximum` calls it with
    the target read from data/paper_tables.csv).

    Parameters
    ----------
    target_g : float
        Total weight (g) the maximum case should end at; the paper's Table 1 prints 7922.9 g.
    n_fish : int
        Fish stocked (the paper's 10).
    xtol : float
        Absolute tolerance on rho, in (0, 1].

    Returns
    -------
    float
        The rho in [0.05, 1] at which the maximum case ends at ``target_g``.

    Examples
    --------
    The root is searched only for a target that rho in [0.05, 1] can reach (the default
    target, 7922.9 g, gives rho = 0.628):

    >>> rho_for_maximum_case(target_g=1.0)
    Traceback (most recent call last):
    ...
    ValueError: target_g must be between 114.1 and 26379.4 g
    """
    from scipy.optimize import brentq

    target_g = check_real("target_g", target_g, 0.0, lo_open=True)
    n_fish = check_int("n_fish", n_fish, 1)
    xtol = check_real("xtol", xtol, 0.0, 1.0, lo_open=True)
    u = sensitivity_inputs()["Maximum case"]

    def gap(rho):
        w, alive = model.simulate_open_loop(STOCKING_WEIGHT_G, **u, n_fish=n_fish, params=Params(rho=rho))
        return w[-1] * alive[-1] - target_g

    lo, hi = 0.05, 1.0
    if not (gap(lo) < 0 < gap(hi)):
        raise ValueError(f"target_g must be between {gap(lo) + target_g:.1f} and {gap(hi) + target_g:.1f} g")
    return float(brentq(gap, lo, hi, xtol=xtol))


def metric_readings() -> pd.DataFrame:
    """The food and RMSE definitions against their alternatives, on bang-bang Case 1.

    Examples
    --------
    >>> metric_readings()["value"].round(2).tolist()
    [3499.95, 34999.51, 1049.99, 16.34, 14.73, 6.56]
    """
    sc = case(1)
    r = simulate(sc, BangBang())
    t = r.trajectory
    w, ref, f = t["weight_g"], t["reference_g"], t["f"]
    R = sc.params.R
    rows = [
        ("food", "per average fish, R f w summed (ours)", metrics.food_g(f, w, R)),
        ("food", "whole pond, R f w p summed", float(R * np.sum(f * w * t["alive"]))),
        ("food", "per average fish with a 3 % ration (R = 0.03)", metrics.food_g(f, w, 0.03)),
        ("RMSE", "relative, % (ours)", metrics.rmse_pct(w, ref)),
        ("RMSE", "absolute, g", float(np.sqrt(np.mean((w - ref) ** 2)))),
        ("RMSE", "absolute / mean reference, %", float(100 * np.sqrt(np.mean((w - ref) ** 2)) / ref.mean())),
    ]
    return pd.DataFrame(rows, columns=["metric", "definition", "value"])


def energy_units(densities=(1.0, 1.5, 2.0)) -> pd.DataFrame:
    """If the model's state were kcal, not g: an energy density E (kcal/g) rescales h and k_min.

    With xi_kcal = E xi_g, the model in grams has h E**(m-1) and k_min E**(n-1). The paper
    gives no energy density, so E here is hypothetical; E = 1 is our reading.

    Parameters
    ----------
    densities : sequence of float
        Energy densities E, kcal/g (> 0).

    Examples
    --------
    >>> energy_units(densities=(1.0, 2.0))[["reading", "rmse_pct"]].round(2)
                        reading  rmse_pct
    0  kcal with E = 1.0 kcal/g     16.34
    1  kcal with E = 2.0 kcal/g     30.55
    """
    P = Params.for_cases()
    densities = check_each("densities", densities, lambda n, v: check_real(n, v, 0.0, lo_open=True))
    rows = []
    for E in densities:
        p = P.replace(h=P.h * E ** (P.m - 1), k_min=P.k_min * E ** (P.n - 1))
        rows.append({**_probe("units", f"kcal with E = {E} kcal/g", params=p), "E_kcal_per_g": E})
    return pd.DataFrame(rows)


def switch_day_vs_swing(amplitudes=(0.0, 2.0, 3.0, 4.0, 4.32, 5.0)) -> pd.DataFrame:
    """The calibration curve: bang-bang's first reduced-feeding day against the T swing.

    Parameters
    ----------
    amplitudes : sequence of float
        Temperature swings A, degC.

    Examples
    --------
    >>> switch_day_vs_swing(amplitudes=(0.0, 4.32))  # the Cases' swing, 4.32 degC: day 135
       T_amp_degC  first day f < 1
    0        0.00             87.0
    1        4.32            135.0
    """
    check_each("amplitudes", amplitudes, lambda n, v: check_real(n, v, 0.0))
    return pd.DataFrame({"T_amp_degC": amplitudes,
                         "first day f < 1": [first_reduced_feeding_day(replace(CASE_WATER, T_amp=a))
                                             for a in amplitudes]})


DEATHS_RULES = ("floor", "accumulate")
#: The Case 3 spike (k1 in %/day) the accumulate alternative is paired with: the middle of its
#: window [13.2, 17.2) (``scenarios.spike_k1_window``), so that it too kills the paper's 1 of 10
#: and 4 of 25 on the spike day (the default floor rule uses ``scenarios.SPIKE_K1`` = 18, the
#: middle of [16, 20); 18 would kill 2 of 10 and 5 of 25 under accumulate).
ACCUMULATE_SPIKE_K1 = 15.2


def _daily(name: str, values) -> np.ndarray:
    # one finite value >= 0 per day, at least one day
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a 1-D sequence of numbers, got {values!r}") from None
    if arr.ndim != 1 or arr.size == 0 or not np.isfinite(arr).all() or (arr < 0).any():
        raise ValueError(f"{name} must be a non-empty 1-D sequence of finite numbers >= 0 (one per day), "
                         f"got {values!r}")
    return arr


def _counts(name: str, values) -> np.ndarray:
    arr = _daily(name, values)
    if (arr != np.floor(arr)).any():
        raise ValueError(f"{name} must hold whole fish counts, got {values!r}")
    return arr


def starved_fish(alive, deaths, UIA, params: Params) -> int:
    """Fish that the starvation rule killed in a season (biomass 0 g), beyond the deaths rule.

    ``alive`` are the morning counts, ``deaths`` the deaths at each day's end, ``UIA`` the
    day's ammonia. The deaths rule's own deaths are replayed (with its carry); a day on which
    more fish died than the rule kills is a starvation day (all the fish died).

    Parameters
    ----------
    alive : array_like of int
        Morning counts of fish alive.
    deaths : array_like of int
        Deaths at each day's end.
    UIA : array_like
        The day's unionized ammonia, mg/L.
    params : Params
        The model (its deaths rule).

    Examples
    --------
    >>> from fishlib.scenarios import case
    >>> t = simulate(case(3), BangBang()).trajectory  # the spike kills 1 fish; none starves
    >>> int(t["deaths"].sum()), starved_fish(t["alive"], t["deaths"], t["UIA"], Params.for_cases())
    (1, 0)
    >>> starved_fish([10, 0], [10, 0], [0.0, 0.0], Params.for_cases())  # 10 died with no ammonia
    10
    """
    alive, deaths = _counts("alive", alive), _counts("deaths", deaths)
    UIA = _daily("UIA", UIA)
    if not len(alive) == len(deaths) == len(UIA):
        raise ValueError(f"alive, deaths and UIA must have one value per day each, got lengths "
                         f"{len(alive)}, {len(deaths)}, {len(UIA)}")
    check_instance("params", params, Params, "a fishlib Params")
    carry, starved = 0.0, 0
    for n, d, u in zip(alive.astype(int), deaths.astype(int), UIA):
        if n <= 0:
            break
        rule, carry = model.daily_deaths(n, u, params, carry)
        starved += max(int(d) - int(rule), 0)
    return starved


def deaths_rule_tables(qlearning: bool = True, episodes: int = 4096, seed: int = 0,
                       progress: bool = True) -> pd.DataFrame:
    """Tables 1-3 under both readings of INT(p k1): ``floor`` (ours) and ``accumulate``.

    Every run of the paper's tables is simulated twice through the same code, once per
    ``Params.deaths_rule``: Table 1's five open-loop seasons (10 fish, T_opt = 33 degC),
    Table 2's feeding controllers (bang-bang, PID, MPC1 and, with ``qlearning``, an agent
    trained from ``seed`` on each run under that rule) and Table 3's MPC2; Case 3's spike is
    the middle of each rule's window (``SPIKE_K1`` = 18 %/day for floor,
    :data:`ACCUMULATE_SPIKE_K1` = 15.2 for accumulate), so both keep the paper's 1 of 10 and
    4 of 25 on the spike day. The starvation rule (biomass 0 g: every fish dies) acts under
    both. Returns one row per run: table, case, controller, n_fish, and for each rule
    deaths, starved (the fish the starvation rule killed beyond the deaths rule, see
    :func:`starved_fish`), rmse_pct, food_g (Tables 2-3) or the final total weight_g
    (Table 1), suffixed ``_floor`` and ``_accumulate``.

    Parameters
    ----------
    qlearning : bool
        Train and include Q-learning.
    episodes : int
        Training episodes (>= 1).
    seed : int
        Seeds the trainings.
    progress : bool
        Show progress bars.
    """
    check_bool("qlearning", qlearning)
    check_int("episodes", episodes, 1)
    check_int("seed", seed, 0)
    check_bool("progress", progress)
    from .progress import tqdm
    from .results import TABLE2_RUNS, default_controllers, season, trained_agents
    from .studies import sensitivity_runs

    rows = {}

    def put(key, rule, **values):
        rows.setdefault(key, {"table": key[0], "case": key[1], "controller": key[2], "n_fish": key[3]})
        rows[key].update({f"{k}_{rule}": v for k, v in values.items()})

    ctrls = dict(default_controllers())
    jobs = [(2, c, n, label, make) for c, n in TABLE2_RUNS for label, make in ctrls.items()]
    if qlearning:
        jobs += [(2, c, n, "Q-learning", None) for c, n in TABLE2_RUNS]
    try:
        from .controllers import MPC2

        jobs += [(3, 3, n, "MPC2", MPC2) for n in (10, 25)]
    except ImportError:  # pragma: no cover - MPC needs casadi
        pass
    for rule in tqdm(DEATHS_RULES, desc="deaths rules", disable=not progress):
        p1 = Params(deaths_rule=rule)
        for name, (u, w, alive) in sensitivity_runs(10, p1).items():
            starved = starved_fish(alive[:-1], alive[:-1] - alive[1:], np.broadcast_to(u["UIA"], alive[:-1].shape), p1)
            put((1, name, "open loop", 10), rule, deaths=10 - int(alive[-1]), starved=starved,
                weight_g=float(w[-1] * alive[-1]))
        p = Params.for_cases(deaths_rule=rule)

        def scenario(c, n):
            spike = {} if c != 3 or rule == "floor" else {"spike_height": model.uia_for_mortality(ACCUMULATE_SPIKE_K1)}
            return case(c, n_fish=n, params=p, **spike)

        learned = [(c, n) for _, c, n, _, make in jobs if make is None]   # trained together
        agents = dict(zip(learned, trained_agents([(scenario(c, n), episodes, seed, {}) for c, n in learned],
                                                  progress=False)))
        for table, c, n, label, make in tqdm(jobs, desc=f"Tables 2-3 ({rule})", disable=not progress, leave=False):
            sc = scenario(c, n)
            r = simulate(sc, agents[c, n]) if make is None else season(sc, make)
            s, t = r.summary, r.trajectory
            put((table, f"Case {c}", label, n), rule, deaths=s["deaths"],
                starved=starved_fish(t["alive"], t["deaths"], t["UIA"], p), rmse_pct=s["rmse_pct"],
                food_g=s["food_g"])
    return pd.DataFrame(list(rows.values()))


def deaths_rule_effect(tables: pd.DataFrame) -> dict:
    """Headline numbers of :func:`deaths_rule_tables` for the assumptions chapter's prose.

    What the accumulate alternative changes against our floor rule, and the starvation rule.

    Parameters
    ----------
    tables : pandas.DataFrame
        The output of :func:`deaths_rule_tables`.

    Examples
    --------
    A two-row stand-in for the tables (one open-loop season, one closed loop):

    >>> tables = pd.DataFrame([
    ...     dict(table=1, case="Time-varying UIA", controller="open loop", n_fish=10, deaths_floor=0,
    ...          deaths_accumulate=1, starved_floor=0, starved_accumulate=0, weight_g_floor=5000.0),
    ...     dict(table=2, case="Case 3", controller="Bang-bang", n_fish=10, deaths_floor=1,
    ...          deaths_accumulate=2, starved_floor=0, starved_accumulate=0, rmse_pct_floor=16.0,
    ...          rmse_pct_accumulate=16.5, food_g_floor=3400.0, food_g_accumulate=3230.0)])
    >>> effect = deaths_rule_effect(tables)
    >>> effect["runs_more_deaths"], effect["max_abs_rmse_change"], round(effect["max_abs_food_change_pct"], 6)
    (1, 0.5, 5.0)
    >>> effect["uia_alive_floor"], effect["uia_alive_accumulate"]
    (10, 9)
    """
    check_instance("tables", tables, pd.DataFrame, "a DataFrame (deaths_rule_tables)")
    need = ["table", "case", "controller"] + [f"{m}_{r}" for m in ("deaths", "starved") for r in DEATHS_RULES]
    need += ["rmse_pct_floor", "rmse_pct_accumulate", "food_g_floor", "food_g_accumulate", "weight_g_floor"]
    missing = [c for c in need if c not in tables.columns]
    if missing:
        raise ValueError(f"tables lacks the columns {missing} (give deaths_rule_tables' table)")
    if not ((tables.table == 1) & (tables.case == "Time-varying UIA")).any() or not (tables.table >= 2).any():
        raise ValueError("tables needs Table 1's 'Time-varying UIA' row and at least one row of Tables 2-3")
    t2 = tables[tables.table >= 2]
    d_rmse = t2["rmse_pct_accumulate"] - t2["rmse_pct_floor"]
    d_food = (t2["food_g_accumulate"] - t2["food_g_floor"]) / t2["food_g_floor"]
    uia = tables[(tables.table == 1) & (tables.case == "Time-varying UIA")].iloc[0]
    ql = t2[t2.controller == "Q-learning"]
    out = {
        "runs": int(len(t2)),
        "runs_more_deaths": int((t2["deaths_accumulate"] > t2["deaths_floor"]).sum()),
        "max_abs_rmse_change": float(d_rmse.abs().max()),
        "max_abs_food_change_pct": float(100 * d_food.abs().max()),
        "uia_alive_floor": int(10 - uia["deaths_floor"]),
        "uia_alive_accumulate": int(10 - uia["deaths_accumulate"]),
        "uia_weight_floor": float(uia["weight_g_floor"]),
        "all_runs": int(len(tables)),
        "starved_floor": int(tables["starved_floor"].sum()),
        "starved_accumulate": int(tables["starved_accumulate"].sum()),
    }
    classic = t2[t2.controller != "Q-learning"]
    out["max_abs_rmse_change_model_based"] = float((classic["rmse_pct_accumulate"]
                                                    - classic["rmse_pct_floor"]).abs().max())
    if len(ql):
        out["ql_max_rmse_change"] = float((ql["rmse_pct_accumulate"] - ql["rmse_pct_floor"]).max())
    return out


def death_days(number: int, n_fish: int = 10, params: Params | None = None, **case_options) -> list[int]:
    """Days on which fish die in Case ``number``, while the biomass stays above 0 g.

    Deaths depend on the UIA profile only, not on the feeding.

    Parameters
    ----------
    number : int
        The case, 1-3.
    n_fish : int
        Fish stocked (>= 1).
    params : Params, optional
        The model; None: the Cases' (``Params.for_cases()``).
    **case_options
        Keywords of :func:`fishlib.case`.

    Examples
    --------
    >>> death_days(3), death_days(3, n_fish=25), death_days(1)  # the spike on day 75
    ([75], [75, 75, 75, 75], [])
    """
    p = Params.for_cases() if params is None else params
    alive, carry, days = n_fish, 0.0, []
    for day, u in enumerate(case(number, n_fish=n_fish, params=p, **case_options).UIA, start=1):
        d, carry = model.daily_deaths(alive, u, p, carry)
        alive -= int(d)
        days += [day] * int(d)
    return days
