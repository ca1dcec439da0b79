"""The numbers and tables of the model chapter (``book/model.ipynb``).

The chapter writes down the growth and population model, the parameters, the Cases' water,
the measured reference and the three scores; everything it quotes is computed here from
fishlib, nothing is typed in.
"""
from __future__ import annotations

import inspect
import re

import numpy as np
import pandas as pd

from .. import data, metrics, model, scenarios
from ..checks import check_real
from ..params import Params

#: The rations of the worked example's exercise (fractions of the maximal ration).
RATIONS = (1.0, 0.75, 0.5, 0.25)


def deaths_rule() -> str:
    """The first sentence of :func:`fishlib.model.daily_deaths`' documentation: the rule the page quotes.

    Examples
    --------
    >>> deaths_rule().startswith("Fish that die on a day")
    True
    """
    return inspect.getdoc(model.daily_deaths).splitlines()[0].rstrip(".") + "."


def _unit_md(unit: str) -> str:
    # "g^(1-m)/day" -> g$^{1-m}$/day, "degC" -> °C
    return re.sub(r"\^\(([^)]*)\)", r"$^{\1}$", unit).replace("degC", "°C")


def parameter_table(params: Params | None = None) -> str:
    """The parameters as a MyST table (``tab-params``), so that the symbols render as maths in HTML and PDF.

    Built from the metadata of the fields of :class:`fishlib.Params` (``Params().table()``):
    the values the code uses, not a copy of them.

    Parameters
    ----------
    params : Params, optional
        The parameter set whose values are shown; None: ``Params()``, the paper's printed values.

    Examples
    --------
    >>> md = parameter_table()
    >>> md.startswith(":::{table}") and "| $h$ | 0.8 |" in md and "`floor`" in md and "unionized" not in md
    True
    >>> "(issue" in md or "; issue" in md
    False
    """
    if params is not None and not isinstance(params, Params):
        raise ValueError(f"params must be None or a fishlib Params, got {type(params).__name__}")
    params = Params() if params is None else params
    t = params.table()
    t["symbol"] = [f"${s}$" if s else f"`{n}`" for s, n in zip(t.symbol, t.name)]
    t["value"] = [f"{v:g}" if isinstance(v, float) else f"`{v}`" for v in t.value]
    t["unit"] = t.unit.map(_unit_md)
    t["meaning"] = t.meaning.str.replace("unionized", "un-ionised")  # the book's one spelling
    t["source"] = t.source.str.replace(r"\s*\(issue \d+\)|;?\s*issue \d+", "", regex=True)  # no tracker talk
    t = t[["symbol", "value", "unit", "meaning", "source"]]
    head = "| " + " | ".join(t.columns) + " |\n|" + "---|" * len(t.columns) + "\n"
    rows = "".join("| " + " | ".join(map(str, r)) + " |\n" for r in t.itertuples(index=False))
    return (":::{table} The model's parameters, from `fishlib.Params` (grams, days).\n:name: tab-params\n"
            f":align: left\n\n{head}{rows}:::\n")


def switches(params: Params | None = None) -> list[str]:
    """The fields of :class:`fishlib.Params` that are not numbers: the readings of the printed model one can switch.

    Parameters
    ----------
    params : Params, optional
        The parameter set read; None: ``Params()``.

    Examples
    --------
    >>> switches()
    ['growth', 'mortality_term', 'deaths_rule']
    """
    if params is not None and not isinstance(params, Params):
        raise ValueError(f"params must be None or a fishlib Params, got {type(params).__name__}")
    t = (Params() if params is None else params).table()
    return [n for n, v in zip(t.name, t.value) if not isinstance(v, (int, float))]


def season(level: float = 1.0, scenario=None) -> dict:
    """Case 1 (ten fish) fed the constant ration ``level`` all season, open loop: the scores of the page.

    The scores use the season's mornings, days 1..D. ``fcr`` is the paper's accounting: the
    ration offered, R f w, over the gain of one average fish.

    Parameters
    ----------
    level : float
        The relative feeding f in [0, 1], every day.
    scenario : fishlib.Scenario, optional
        Default ``fishlib.case(1)``.

    Returns
    -------
    dict
        ``f``, ``final_g``, ``reference_g`` (day D), ``rmse_pct``, ``food_g`` (per fish), ``fcr``.

    Examples
    --------
    >>> s = season(1.0)
    >>> round(s["final_g"]), round(s["reference_g"]), round(s["rmse_pct"], 1), round(s["fcr"], 2)
    (1414, 433, 99.3, 10.53)
    """
    from ..scenarios import Scenario
    if scenario is not None and not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be None or a fishlib Scenario, got {type(scenario).__name__}")
    level = check_real("level", level, 0.0, 1.0)
    sc = scenarios.case(1) if scenario is None else scenario
    f = np.full(sc.n_days, level)
    w, _ = model.simulate_open_loop(sc.w0, f, sc.T, sc.DO, sc.UIA, n_fish=sc.n_fish, params=sc.params)
    w = w[:-1]  # the season's mornings
    food = metrics.food_g(f, w, sc.params.R)
    return {"f": level, "final_g": float(w[-1]), "reference_g": float(sc.reference[-1]),
            "rmse_pct": float(metrics.rmse_pct(w, sc.reference)), "food_g": float(food),
            "fcr": float(food / (w[-1] - w[0]))}


def rations(levels=RATIONS) -> pd.DataFrame:
    """:func:`season` at each ration of ``levels``: one row per ration (the FCR exercise).

    Parameters
    ----------
    levels : sequence of float, optional
        The rations, each a fraction of satiation in [0, 1] (default :data:`RATIONS`: 1, 0.75, 0.5, 0.25).

    Examples
    --------
    >>> t = rations((1.0, 0.5))
    >>> t.round(2)["fcr"].tolist()
    [10.53, 6.23]
    """
    if isinstance(levels, (str, bytes)) or not hasattr(levels, "__len__") or len(levels) == 0:
        raise ValueError(f"levels must be a non-empty sequence of ration levels, got {levels!r}")
    levels = [check_real("levels[]", x, 0.0, 1.0) for x in levels]
    return pd.DataFrame([season(x) for x in levels])


def fcr_accounts() -> pd.DataFrame:
    """One full-ration season of Case 1 (ten fish), its FCR counted three ways.

    * the paper's accounting: the ration offered, R f w, over the gain (``fcr_paper`` of
      :func:`fishlib.simulate`'s summary);
    * the paper's fish, counting the feed it can eat (its intake term, ``Feed.paper()``):
      the summary's ``fcr``;
    * the calibrated fish (``Params.calibrated()``), whose intake term reads in grams of feed
      (``Feed.of``): the summary's ``fcr``, in farm units (g feed per g gain).

    A closed-loop season through :func:`fishlib.simulate` with a constant ration, so the
    gain runs to the season's end (the worked example stops at day D's morning).

    Examples
    --------
    >>> t = fcr_accounts()
    >>> t.round(2)["FCR"].tolist()
    [10.43, 3.65, 2.68]
    """
    from ..controllers import Constant
    from ..simulate import simulate

    paper = simulate(scenarios.case(1), Constant(1.0)).summary
    calibrated = simulate(scenarios.case(1, params=Params.calibrated()), Constant(1.0)).summary
    return pd.DataFrame({
        "model and food counted": ["paper's fish, ration offered R f w (the paper's FCR)",
                                   "paper's fish, feed it can eat",
                                   "calibrated fish, feed it eats (farm units)"],
        "final weight [g]": [paper["final_weight_g"], paper["final_weight_g"], calibrated["final_weight_g"]],
        "FCR": [paper["fcr_paper"], paper["fcr"], calibrated["fcr"]],
    })


def numbers() -> dict:
    """Every number the model chapter's prose quotes, by its glue name (text, formatted as the page prints it).

    Examples
    --------
    >>> n = numbers()
    >>> n["uia_case1"], n["spike_day"], n["spike_k1"], n["season_days"], n["ex_fcr"], n["n_switches"]
    ('0.04', '75', '18', '336', '10.5', 'three')
    """
    case_params = Params.for_cases()
    cases = {k: scenarios.case(k) for k in (1, 2, 3)}
    water = scenarios.CASE_WATER
    c2, c3 = cases[2].UIA, cases[3].UIA
    out = {
        "deaths_rule": deaths_rule(),
        "uia_case1": f"{cases[1].UIA[0]:.2f}",
        "uia_crit": f"{case_params.UIA_crit:g}",
        "uia2_min": f"{c2.min():.3f}",
        "uia2_max": f"{c2.max():.3f}",
        "uia_spike": f"{c3.max():.3f}",
        "spike_day": f"{int(cases[3].days[np.argmax(c3)])}",
        "spike_k1": f"{model.mortality(c3.max(), case_params):.0f}",
    }
    for name in ("T_mean", "T_amp", "T_period", "DO_mean", "DO_amp", "DO_period"):
        out[name] = f"{getattr(water, name):g}"
    growth, ref = data.load_growth(), data.load_reference()
    last = growth.iloc[-1]
    out.update(season_days=f"{int(ref.day.iloc[-1])}", n_weighings=f"{len(growth)}",
               w_first=f"{ref.weight_g.iloc[0]:.2f}", w_last=f"{ref.weight_g.iloc[-1]:.0f}",
               std_last_pct=f"{100 * last.std_weight_g / last.mean_weight_g:.0f}")
    ex = season(1.0)
    out.update(ex_final=f"{ex['final_g']:.0f}", ex_ref=f"{ex['reference_g']:.0f}", ex_rmse=f"{ex['rmse_pct']:.0f}",
               ex_food=f"{ex['food_g'] / 1000:.1f}", ex_fcr=f"{ex['fcr']:.1f}")
    accounts = fcr_accounts()["FCR"].tolist()
    out.update(fcr_paper_sim=f"{accounts[0]:.1f}", fcr_eaten=f"{accounts[1]:.1f}", fcr_farm=f"{accounts[2]:.1f}")
    words = {1: "one", 2: "two", 3: "three", 4: "four", 5: "five"}
    n = len(switches())
    out["n_switches"] = words.get(n, str(n))
    return out

