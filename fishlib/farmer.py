"""The farmer's study (issue 22): which feeding earns the most by harvest, and how sure can we be?

Every controller of the book, the farmer's baselines and the economic MPC, scored by profit
(:func:`fishlib.economics.economic_summary`, Thai prices) and by tracking (RMSE), on one
season and four kinds of plant and weighing, every choice stated:

* **Season** (:func:`farmer_scenario`): the robustness study's redesigned nominal setting
  (issue 20): the calibrated preset (:meth:`fishlib.Params.calibrated`), Case 1 with 10 fish,
  the Case water tuned for that fish (:func:`fishlib.results.calibrated_water`), the reachable
  reference (:func:`fishlib.scenarios.reachable_reference`), 336 days, and every season in the
  pond (:class:`fishlib.pond.Pond` with its defaults: the water is the pond's answer, energy
  billed). Harvest: the season's last day. Every controller's model is the preset.
* **Cells** (distribution, plant, setting), :func:`cells`:

  - ``("nominal", 0, "exact")``: the model itself, the true mean weight every morning (one season);
  - ``("nominal", k, "noisy weighing")``: the model, weighed by a sample of 5 fish every 7 days
    with the data's spread (:class:`fishlib.measurement.Sampling`), k = 0..n-1 the seeds;
  - ``("box", k, "exact")``: model error, plant k of :func:`fishlib.plants.box_plants` (h, rho,
    m, n, k_min, j, T_opt each uniform in +-10 % around the preset);
  - ``("DEB", k, "exact")``: structural error, DEB fish k of :func:`fishlib.deb.deb_plants`
    (the Add-my-Pet standard model, its growth parameters +-10 %); the controllers keep the
    book's model.
* **Controllers** (:func:`farmer_controllers`): bang-bang, PID (clamping anti-windup), MPC1,
  the economic MPC (:class:`fishlib.controllers.economic.EconomicMPC1`), the feeding table, open
  loop at full ration, and Q-learning trained on the nominal model (the tracking agent of the
  book, :func:`fishlib.results.trained_agent`, saved beside the table so that rows can be
  rechecked without training).
* **Common random numbers**: every cell has one SeedSequence, ``[seed, distribution, setting,
  k]``, shared by all controllers, so differences between controllers are paired
  (:func:`fishlib.robustness.paired_differences`).

The table (:func:`run_farmer`) has one row per (distribution, plant, setting, controller): the
season's summary (:data:`fishlib.simulate.SUMMARY_KEYS` and the pond's energy) and its
economics (:data:`fishlib.economics.ECONOMIC_KEYS`). ``python -m fishlib.farmer`` (``make
farmer``) writes it to ``data/farmer_study.parquet`` and ``.json``; :func:`check_rows`
recomputes rows of it exactly.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd

from .checks import check_choice, check_int
from .params import Params

DATA = Path(__file__).resolve().parent.parent / "data"
STUDY_PATH = DATA / "farmer_study.parquet"
AGENT_PATH = DATA / "farmer_qlearning.npz"
#: (distribution, setting) pairs of the study, in order
GROUPS = (("nominal", "exact"), ("nominal", "noisy weighing"), ("box", "exact"), ("DEB", "exact"))
DISTRIBUTIONS = ("nominal", "box", "DEB")
SETTINGS = ("exact", "noisy weighing")
CONTROLLERS = ("bang-bang", "PID", "MPC1", "Economic MPC", "feeding table", "open loop", "Q-learning")
BOX_REL = 0.10
#: relative tolerance of :func:`check_rows` on real columns (counts compare exactly)
CHECK_RTOL = 1e-9


def farmer_scenario(days: int | None = None):
    """The farmer's nominal season: the redesigned robustness study's (module docstring).

    Parameters
    ----------
    days : int, optional
        Keep only the first ``days`` days (1 to 336); None: the whole season.

    Examples
    --------
    >>> sc = farmer_scenario()
    >>> sc.name, sc.n_fish, sc.n_days, sc.params == Params.calibrated()
    ('Case 1', 10, 336, True)
    """
    from .results import calibrated_water
    from .scenarios import case

    p = Params.calibrated()
    sc = case(1, n_fish=10, water=calibrated_water(p), params=p, reference="reachable")
    return sc if days is None else sc.first_days(check_int("days", days, 1, sc.n_days))


def farmer_controllers(agent=None) -> dict:
    """Label -> controller (the Q-learning agent only when ``agent``, a trained QLearning, is given).

    Parameters
    ----------
    agent : fishlib.controllers.QLearning, optional
        A trained Q-learning agent added as ``"Q-learning"``; None: no Q-learning.

    Examples
    --------
    >>> list(farmer_controllers())
    ['bang-bang', 'PID', 'MPC1', 'Economic MPC', 'feeding table', 'open loop']
    """
    from .controllers import MPC1, PID, BangBang, FeedingTable, OpenLoop, QLearning
    from .controllers.economic import EconomicMPC1

    out = {"bang-bang": BangBang(), "PID": PID(anti_windup="clamping"), "MPC1": MPC1(),
           "Economic MPC": EconomicMPC1(), "feeding table": FeedingTable(), "open loop": OpenLoop(1.0)}
    if agent is not None:
        if not isinstance(agent, QLearning):
            raise ValueError(f"agent must be None or a trained fishlib QLearning, got {type(agent).__name__}")
        out["Q-learning"] = agent
    return out


def cells(n: int) -> list[tuple[str, int, str]]:
    """The study's (distribution, plant, setting) cells with ``n`` plants or seeds per group.

    Parameters
    ----------
    n : int
        Plants (or measurement seeds) per group, >= 1 (the nominal, exact group has one).

    Examples
    --------
    >>> cells(2)
    [('nominal', 0, 'exact'), ('nominal', 0, 'noisy weighing'), ('nominal', 1, 'noisy weighing'), ('box', 0, 'exact'), ('box', 1, 'exact'), ('DEB', 0, 'exact'), ('DEB', 1, 'exact')]
    """
    n = check_int("n", n, 1)
    return [(d, k, s) for d, s in GROUPS for k in range(1 if (d, s) == ("nominal", "exact") else n)]


def _plant(distribution: str, k: int, n: int, seed: int):
    """Plant k of n of a distribution (the whole draw is redone: cheap, and the same draw)."""
    from .deb import deb_plants
    from .plants import box_plants

    p = Params.calibrated()
    ss = np.random.SeedSequence([seed, DISTRIBUTIONS.index(distribution)])
    if distribution == "nominal":
        return p
    if distribution == "box":
        return box_plants(n, BOX_REL, base=p, seed=ss)[k]
    return deb_plants(n, BOX_REL, params=p, seed=ss)[k]


def cell_seed(distribution: str, k: int, setting: str, seed: int = 0) -> np.random.SeedSequence:
    """The SeedSequence of a cell, shared by every controller (common random numbers).

    Parameters
    ----------
    distribution : str
        The plants' distribution, one of :data:`DISTRIBUTIONS` (``"nominal"``, ``"box"``, ``"DEB"``).
    k : int
        The plant's (or seed's) index in its group, >= 0 (below the group's ``n``).
    setting : str
        The measurement setting, one of :data:`SETTINGS` (``"exact"``, ``"noisy weighing"``).

    seed : int, optional
        The study's base seed, >= 0 (default 0); the same seed gives the same seasons.

    Examples
    --------
    >>> cell_seed("box", 3, "exact").entropy
    [0, 1, 0, 3]
    """
    check_choice("distribution", distribution, DISTRIBUTIONS)
    check_choice("setting", setting, SETTINGS)
    return np.random.SeedSequence([check_int("seed", seed, 0), DISTRIBUTIONS.index(distribution),
                                   SETTINGS.index(setting), check_int("k", k, 0)])


def run_cell(scenario, distribution: str, k: int, setting: str, controller, n: int, seed: int = 0) -> dict:
    """One season of one cell: its summary and its economics as one dict.

    Parameters
    ----------
    scenario : fishlib.scenarios.Scenario
        The season (:func:`farmer_scenario`).

    distribution : str
        The plants' distribution, one of :data:`DISTRIBUTIONS` (``"nominal"``, ``"box"``, ``"DEB"``).
    k : int
        The plant's (or seed's) index in its group, >= 0 (below the group's ``n``).
    setting : str
        The measurement setting, one of :data:`SETTINGS` (``"exact"``, ``"noisy weighing"``).

    controller : object
        The controller run (a fishlib controller instance, as :func:`farmer_controllers` gives).
    n : int
        Plants per group of the draw the plant comes from, >= 1 (the draw is redone, so ``n`` fixes plant ``k``).

    seed : int, optional
        The study's base seed, >= 0 (default 0); the same seed gives the same seasons.

    Examples
    --------
    >>> from fishlib.controllers import BangBang
    >>> row = run_cell(farmer_scenario(days=30), "box", 0, "exact", BangBang(), n=2)
    >>> round(row["rmse_pct"], 3), round(row["profit"], 3)
    (2.286, 7.129)
    """
    from .economics import economic_summary
    from .measurement import Sampling
    from .plants import PopulationPlant
    from .pond import Pond
    from .simulate import children, simulate

    plant = _plant(distribution, k, n, seed)
    if isinstance(plant, Params):
        plant = PopulationPlant(plant)
    measurement = Sampling(k=5, every=7) if setting == "noisy weighing" else None
    _, sim_ss = children(cell_seed(distribution, k, setting, seed), 2)
    r = simulate(scenario, controller, plant=plant, measurement=measurement, seed=sim_ss, pond=Pond())
    return {**r.summary, **economic_summary(r)}


def _run_chunk(days, todo, ctrls, n, seed):
    """Seasons of ``todo`` [((distribution, k, setting), label)]: (rows, CPU seconds per label)."""
    import copy
    import warnings

    sc = farmer_scenario(days)
    rows, seconds = [], dict.fromkeys(ctrls, 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # solver failures are counted in failed_solves, not printed
        for (d, k, s), lab in todo:
            t0 = time.process_time()
            out = run_cell(sc, d, k, s, copy.copy(ctrls[lab]), n, seed)
            seconds[lab] += time.process_time() - t0
            rows.append({"distribution": d, "plant": k, "setting": s, "controller": lab, **out})
    return rows, seconds


def run_farmer(n: int = 30, seed: int = 0, agent=None, days: int | None = None, progress: bool = True,
               controllers: dict | None = None, workers: int = 1) -> tuple[pd.DataFrame, dict]:
    """Run every cell under every controller; returns (table, info).

    ``controllers`` defaults to :func:`farmer_controllers` of ``agent``; ``days`` shortens the
    season (a quick run of the pipeline). ``workers`` > 1 runs the seasons in that many local
    processes (the cells dealt out in turn); every cell has its own seed, so the table is the
    same row for row whatever ``workers`` (only the solve times differ). ``info`` holds the
    configuration and the CPU seconds per controller.

    Parameters
    ----------
    n : int, optional
        Plants (or measurement seeds) per group, >= 1 (default 30).

    seed : int, optional
        The study's base seed, >= 0 (default 0); the same seed gives the same seasons.

    agent : fishlib.controllers.QLearning, optional
        A trained Q-learning agent to include among the default controllers; None: none.
    days : int, optional
        Shorten the season to its first ``days`` days (1 to 336); None: the whole season.
    progress : bool, optional
        Show a tqdm bar (default True).
    controllers : dict, optional
        Label -> controller to run instead of :func:`farmer_controllers` of ``agent``.
    workers : int, optional
        Local processes the seasons are dealt out to, 1 to 64 (default 1: in this process).

    Examples
    --------
    >>> from fishlib.controllers import BangBang
    >>> df, info = run_farmer(n=2, days=10, progress=False, controllers={"bang-bang": BangBang()})
    >>> len(df), list(df.columns[:4]), info["n"]
    (7, ['distribution', 'plant', 'setting', 'controller'], 2)
    """
    if controllers is not None and not isinstance(controllers, dict):
        raise ValueError(f"controllers must be None or a dict of label -> controller, got {type(controllers).__name__}")
    from .progress import tqdm

    n = check_int("n", n, 1)
    workers = check_int("workers", workers, 1, 64)
    sc = farmer_scenario(days)
    ctrls = farmer_controllers(agent) if controllers is None else controllers
    todo = [(c, lab) for c in cells(n) for lab in ctrls]
    chunks = [todo[w::workers] for w in range(workers)] if workers > 1 else [todo]
    seconds = dict.fromkeys(ctrls, 0.0)
    rows = []
    if workers == 1:
        for item in tqdm(todo, desc="farmer study", disable=not progress):
            r, sec = _run_chunk(days, [item], ctrls, n, seed)
            rows += r
            seconds[item[1]] += sec[item[1]]
    else:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(workers) as ex:
            futures = [ex.submit(_run_chunk, days, chunk, ctrls, n, seed) for chunk in chunks]
            for fut in tqdm(futures, desc="farmer study", disable=not progress):
                r, sec = fut.result()
                rows += r
                for k, v in sec.items():
                    seconds[k] += v
        order = {(c, lab): i for i, (c, lab) in enumerate(todo)}
        rows.sort(key=lambda r: order[((r["distribution"], r["plant"], r["setting"]), r["controller"])])
    info = {"n": n, "seed": seed, "days": sc.n_days, "controllers": {k: repr(v) for k, v in ctrls.items()},
            "cpu_seconds": seconds, "groups": [list(g) for g in GROUPS]}
    return pd.DataFrame(rows), info


def load_agent(path=None):
    """The study's Q-learning agent (``data/farmer_qlearning.npz``), or None if it is not there.

    Parameters
    ----------
    path : str or Path, optional
        The agent's ``.npz`` file; None: :data:`AGENT_PATH`.

    Examples
    --------
    >>> load_agent().Q.shape[1], load_agent("no/such/agent.npz") is None
    (2, True)
    """
    from .controllers import QLearning

    path = AGENT_PATH if path is None else Path(path)
    return QLearning.load(path) if path.is_file() else None


def check_rows(df: pd.DataFrame, rows, info: dict, agent=None) -> pd.DataFrame:
    """Recompute ``rows`` (index labels of ``df``) and compare them with the table.

    Returns one row per recomputed season: its labels, the largest relative difference over
    the real columns (not the solve times, :data:`fishlib.sweep.TIMING_COLUMNS`), whether the
    counts match, and ``ok``. Exact to :data:`CHECK_RTOL`.

    Parameters
    ----------
    df : DataFrame
        The study's table (:func:`run_farmer`).
    rows : iterable
        Index labels of ``df`` to recompute.
    info : dict
        :func:`run_farmer`'s info for ``df`` (its ``days``, ``n`` and ``seed`` are read).
    agent : fishlib.controllers.QLearning, optional
        The agent the study ran, needed to recompute its Q-learning rows; None: no Q-learning.

    Examples
    --------
    >>> from fishlib.controllers import BangBang
    >>> df, info = run_farmer(n=1, days=10, progress=False, controllers={"bang-bang": BangBang()})
    >>> check_rows(df, [0, 2], info)[["distribution", "setting", "ok"]].to_dict("records")
    [{'distribution': 'nominal', 'setting': 'exact', 'ok': True}, {'distribution': 'box', 'setting': 'exact', 'ok': True}]
    """
    import warnings

    from .sweep import TIMING_COLUMNS

    sc = farmer_scenario(None if info["days"] == 336 else info["days"])
    ctrls = farmer_controllers(agent)
    out = []
    for i in rows:
        row = df.loc[i]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            new = run_cell(sc, row["distribution"], int(row["plant"]), row["setting"], ctrls[row["controller"]],
                           info["n"], info["seed"])
        worst, counts = 0.0, True
        for key, val in new.items():
            if key in TIMING_COLUMNS:   # wall time: never the same twice
                continue
            old = row[key]
            if isinstance(val, (int, np.integer)):
                counts &= int(old) == int(val)
            elif np.isfinite(val) or np.isfinite(old):
                worst = max(worst, abs(val - old) / max(abs(old), 1e-12))
        out.append({"distribution": row["distribution"], "plant": int(row["plant"]), "setting": row["setting"],
                    "controller": row["controller"], "max_rel_diff": worst, "counts_equal": counts,
                    "ok": counts and worst <= CHECK_RTOL})
    return pd.DataFrame(out)


def feed_per_gain(w, T: float = 29.7, params: Params | None = None, DO: float = 8.0, UIA: float = 0.0):
    """Grams of feed per gram of net growth of a fish of ``w`` g fed to satiation (the model's, default the preset).

    ``satiation_intake / individual_rate(f=1)``: the day's FCR of one fish; inf where the fish
    does not grow. The model's economics in one curve: with catabolism ``k w**n`` rising faster
    than anabolism ``w**m`` (n > m), a bigger fish pays more feed for each gram.

    Parameters
    ----------
    w : float or array of float
        The fish's weight, g (> 0).
    T : float, optional
        Water temperature, °C (default 29.7).
    params : Params, optional
        The model's parameters; None: ``Params.calibrated()``.
    DO : float, optional
        Dissolved oxygen, mg/L (default 8.0).
    UIA : float, optional
        Un-ionised ammonia, mg/L (default 0.0).

    Examples
    --------
    >>> [round(float(x), 2) for x in feed_per_gain([5.0, 50.0, 300.0])]
    [1.25, 1.41, 2.81]
    """
    if isinstance(w, (bool, str, bytes)):
        raise ValueError(f"w must be a weight in g (a number or an array of numbers > 0), got {w!r}")
    from . import model
    from .physiology import Feed, satiation_intake

    p = Params.calibrated() if params is None else params
    w = np.asarray(w, float)
    feed = satiation_intake(w, T, p, Feed.of(p), DO, UIA)
    gain = model.individual_rate(w, 1.0, T, DO, UIA, p)
    return np.where(gain > 0, feed / np.where(gain > 0, gain, 1.0), np.inf)


def ranking(df: pd.DataFrame, metrics=("profit", "rmse_pct")) -> pd.DataFrame:
    """Mean of each metric per (distribution, setting, controller), with its rank in the group.

    Profit ranks high first; every other metric (RMSE, feed) low first. Columns: distribution,
    setting, controller, n, then ``<metric>`` and ``<metric>_rank`` per metric.

    Parameters
    ----------
    df : DataFrame
        The study's table: columns distribution, setting, controller and ``metrics``.
    metrics : sequence of str, optional
        The columns averaged and ranked; the first sorts the result (default profit, then RMSE).

    Examples
    --------
    >>> df = pd.DataFrame({"distribution": "box", "plant": [0, 1, 0, 1], "setting": "exact",
    ...                    "controller": ["a", "a", "b", "b"], "profit": [1.0, 3.0, 5.0, 1.0]})
    >>> ranking(df, ("profit",))[["controller", "profit", "profit_rank"]].to_dict("records")
    [{'controller': 'b', 'profit': 3.0, 'profit_rank': 1}, {'controller': 'a', 'profit': 2.0, 'profit_rank': 2}]
    """
    from .checks import check_instance

    check_instance("df", df, pd.DataFrame, "a pandas DataFrame (the study's table)")
    missing = [c for c in ("distribution", "setting", "controller", *metrics) if c not in df.columns]
    if missing:
        raise ValueError(f"df lacks the columns {missing}")
    keys = ["distribution", "setting", "controller"]
    out = df.groupby(keys, sort=False)[list(metrics)].mean().reset_index()
    out.insert(3, "n", df.groupby(keys, sort=False).size().to_numpy())
    for m in metrics:
        out[f"{m}_rank"] = out.groupby(["distribution", "setting"])[m].rank(
            ascending=m != "profit", method="min").astype(int)
    first = metrics[0]
    return out.sort_values(["distribution", "setting", f"{first}_rank"], kind="stable",
                           key=lambda s: s.map({d: i for i, d in enumerate(DISTRIBUTIONS)}) if s.name == "distribution"
                           else s).reset_index(drop=True)


#: How the chapter names the study's groups (distribution, setting).
GROUP_LABELS = {("nominal", "exact"): "nominal plant", ("nominal", "noisy weighing"): "noisy weighing",
                ("box", "exact"): "model error (box)", ("DEB", "exact"): "structural error (DEB)"}


def rank_table(df: pd.DataFrame, metric: str = "profit") -> tuple[pd.DataFrame, pd.DataFrame]:
    """(means, ranks) of ``metric``: one row per controller, one column per group (:data:`GROUP_LABELS`).

    Parameters
    ----------
    df : DataFrame
        The study's table (:func:`run_farmer`).
    metric : str, optional
        The column averaged and ranked (default ``"profit"``, ranked high first).

    Examples
    --------
    >>> df = pd.DataFrame({"distribution": "box", "plant": [0, 0], "setting": "exact",
    ...                    "controller": ["MPC1", "PID"], "profit": [1.0, 2.0]})
    >>> means, ranks = rank_table(df)
    >>> ranks.to_dict()
    {'model error (box)': {'PID': 1, 'MPC1': 2}}
    """
    r = ranking(df, (metric,))
    r["group"] = [GROUP_LABELS[(d, s)] for d, s in zip(r["distribution"], r["setting"])]
    groups = [g for g in GROUP_LABELS.values() if g in set(r["group"])]
    order = [c for c in CONTROLLERS if c in set(r["controller"])]
    means = r.pivot(index="controller", columns="group", values=metric).loc[order, groups]
    ranks = r.pivot(index="controller", columns="group", values=f"{metric}_rank").loc[order, groups]
    means.columns.name = ranks.columns.name = None
    means.index.name = ranks.index.name = None
    return means, ranks


def paired(df: pd.DataFrame, baseline: str = "MPC1", metrics=("profit", "rmse_pct"), n_boot: int = 2000,
           seed: int = 0) -> pd.DataFrame:
    """:func:`fishlib.robustness.paired_differences` against ``baseline``, with a ``group`` label column.

    Parameters
    ----------
    df : DataFrame
        The study's table (:func:`run_farmer`).
    baseline : str, optional
        The controller the others are compared with (default ``"MPC1"``).
    metrics : sequence of str, optional
        The columns differenced (default profit and RMSE).
    n_boot : int, optional
        Bootstrap resamples of each interval, >= 1 (default 2000).
    seed : int, optional
        The bootstrap's seed, >= 0 (default 0).

    Examples
    --------
    >>> df = pd.DataFrame({"distribution": "box", "plant": [0, 1, 0, 1], "setting": "exact",
    ...                    "controller": ["MPC1", "MPC1", "PID", "PID"], "profit": [1.0, 2.0, 2.0, 4.0]})
    >>> paired(df, metrics=("profit",), n_boot=100)[["group", "controller", "mean_diff"]].to_dict("records")
    [{'group': 'model error (box)', 'controller': 'PID', 'mean_diff': 1.5}]
    """
    from .robustness import paired_differences

    out = paired_differences(df, metrics=metrics, baseline=baseline, n_boot=n_boot, seed=seed)
    out.insert(0, "group", [GROUP_LABELS[(d, s)] for d, s in zip(out["distribution"], out["setting"])])
    return out


def feed_per_gain_figure(prices=None, params: Params | None = None, w_max: float = 450.0):
    """:func:`feed_per_gain` over the weights of a season against the break-even FCR of ``prices``.

    Break-even: fish price / feed price (kg feed a kg of fish may cost and still pay for its
    feed). Sized for the book's column; call ``fishlib.style.use()`` first.

    Parameters
    ----------
    prices : fishlib.economics.Prices, optional
        The prices of the break-even line; None: ``Prices.thailand()``.
    params : Params, optional
        The model's parameters; None: ``Params.calibrated()``.
    w_max : float, optional
        The largest weight shown, g (10 to 5000; default 450).

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> fig = feed_per_gain_figure()
    >>> round(float(fig.axes[0].lines[2].get_ydata()[0]), 3)   # 73.9 / 28.4
    2.602
    >>> plt.close(fig)
    """
    from .economics import Prices
    if prices is not None and not isinstance(prices, Prices):
        raise ValueError(f"prices must be None or a fishlib.economics.Prices, got {type(prices).__name__}")
    import matplotlib.pyplot as plt

    from .checks import check_real
    from .economics import Prices

    prices = Prices.thailand() if prices is None else prices
    w = np.linspace(1.0, check_real("w_max", w_max, 10.0, 5000.0), 300)
    fig, ax = plt.subplots(figsize=(7.5, 2.8))
    for T, ls in ((29.7, "-"), (26.0, "--")):
        ax.plot(w, feed_per_gain(w, T, params), ls=ls, label=f"feed per gram grown at full ration, {T:g} °C")
    ax.axhline(prices.fish_per_kg / prices.feed_per_kg, color="k", lw=1, ls=":",
               label="break-even: fish price / feed price")
    ax.set(xlabel="Mean weight [g]", ylabel="g feed per g grown", ylim=(0.0, 5.0))
    ax.legend(loc="upper left", frameon=False)
    return fig


def main(argv=None) -> int:
    """``python -m fishlib.farmer [--n 30] [--episodes 4096] [--workers 1] [--out data/farmer_study.parquet]``.

    Every value is checked before the training starts.

    Parameters
    ----------
    argv : list of str, optional
        The command-line arguments; None: ``sys.argv[1:]``.

    Examples
    --------
    >>> main(["--n", "0"])
    Traceback (most recent call last):
    ...
    ValueError: n must be an integer in [1, inf], got 0
    """
    from .results import trained_agent
    from .sweep import save_study

    ap = argparse.ArgumentParser(description="the farmer's study (issue 22)")
    ap.add_argument("--n", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--episodes", type=int, default=4096)
    ap.add_argument("--out", default=str(STUDY_PATH))
    ap.add_argument("--workers", type=int, default=1)
    a = ap.parse_args(argv)
    check_int("n", a.n, 1)
    check_int("episodes", a.episodes, 1)
    check_int("workers", a.workers, 1, 64)
    t0 = time.process_time()
    agent = trained_agent(farmer_scenario(), a.episodes, a.seed, progress=True)
    train_s = time.process_time() - t0
    out = Path(a.out)
    agent.save(out.with_name("farmer_qlearning.npz"), overwrite=True)
    df, info = run_farmer(a.n, a.seed, agent, workers=a.workers)
    info.update(episodes=a.episodes, train_cpu_seconds=train_s)
    save_study(df, out, info)
    print(f"wrote {out} ({len(df)} rows)")
    return 0


if __name__ == "__main__":   # pragma: no cover
    raise SystemExit(main())
