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
from .controllers import PID, BangBang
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
    """sigma(DO) with the paper's table values taken literally (DO_crit = 0.3, DO_min = 1)."""
    DO = np.asarray(DO, float)
    return np.clip((DO - 1.0) / (0.3 - 1.0), 0.0, 1.0) + 0.0  # + 0.0 turns -0.0 into 0.0


def do_limits() -> pd.DataFrame:
    """The oxygen factor at a few levels under our reading and under the literal table."""
    DO = np.array([0.2, 0.5, 0.8, 1.0, 2.0, 5.0])
    ours = model.sigma(DO, Params())
    return pd.DataFrame({"DO_mg_L": DO, "sigma (DO_min=0.3, DO_crit=1)": ours,
                         "sigma as printed (DO_min=1, DO_crit=0.3)": sigma_as_printed(DO)})


def season_effects() -> pd.DataFrame:
    """Bang-bang seasons under each alternative reading that changes the closed loop."""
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
    each time the sum passes a whole fish.
    """
    rows = []
    for number in (1, 2, 3):
        uia = case(number).UIA
        k1 = model.mortality(uia, Params.for_cases()) / 100.0
        for n in n_fish:
            out = {"case": f"Case {number}", "n_fish": n}
            for rule in ("floor", "round", "accumulate"):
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


def rho_for_maximum_case(target_g: float = 7922.9, n_fish: int = 10) -> float:
    """The photoperiod factor rho that would give the paper's Table 1 maximum case (bisection)."""
    u = sensitivity_inputs()["Maximum case"]

    def final(rho):
        w, alive = model.simulate_open_loop(6.24, **u, n_fish=n_fish, params=Params(rho=rho))
        return w[-1] * alive[-1]

    lo, hi = 0.05, 1.0
    if not (final(lo) < target_g < final(hi)):
        raise ValueError(f"target_g must be between {final(lo):.1f} and {final(hi):.1f} g")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if final(mid) < target_g else (lo, mid)
    return 0.5 * (lo + hi)


def metric_readings() -> pd.DataFrame:
    """The food and RMSE definitions against their alternatives, on bang-bang Case 1."""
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
    """
    P = Params.for_cases()
    rows = []
    for E in densities:
        p = P.replace(h=P.h * E ** (P.m - 1), k_min=P.k_min * E ** (P.n - 1))
        rows.append({**_probe("units", f"kcal with E = {E} kcal/g", params=p), "E_kcal_per_g": E})
    return pd.DataFrame(rows)


def switch_day_vs_swing(amplitudes=(0.0, 2.0, 3.0, 4.0, 4.32, 5.0)) -> pd.DataFrame:
    """The calibration curve: bang-bang's first reduced-feeding day against the T swing."""
    return pd.DataFrame({"T_amp_degC": amplitudes,
                         "first day f < 1": [first_reduced_feeding_day(replace(CASE_WATER, T_amp=a))
                                             for a in amplitudes]})
