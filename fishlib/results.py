"""The paper's tables regenerated from fishlib, and printed beside the published values.

The published numbers live in ``data/paper_tables.csv`` and are only ever printed beside
ours: nothing here copies them into a result.
"""
from __future__ import annotations

import functools
from typing import Callable, Iterable, NamedTuple

import numpy as np
import pandas as pd

from .cache import cached, cached_many
from .checks import check_bool, check_choice, check_each, check_instance, check_int, check_real
from .controllers import MPC1, PID, BangBang, Controller, QLearning
from .data import DATA_DIR, SEASON_DAYS
from .regression import above, number
from .scenarios import CASE_WATER, Scenario, WaterProfile, case
from .simulate import ROW_KEYS, SUMMARY_KEYS, Result, simulate

PAPER_FILE = DATA_DIR / "paper_tables.csv"
#: The rows of the paper's Table 2: (case number, fish).
TABLE2_RUNS = ((1, 10), (2, 10), (3, 10), (3, 25))
#: The calibrated tables' columns: the paper's, then food in grams of feed (per average fish), the FCR
#: and the largest loss of the mean fish from its peak (what a starvation rule on lost weight would test).
CALIBRATED_KEYS = ROW_KEYS + ("feed_g", "fcr", "loss_from_peak")
#: Deviations beyond this (relative) are marked in the tables beside the paper.
FLAG_ABOVE = 0.10


def paper_table(table: int) -> pd.DataFrame:
    """The paper's published Table 1, 2 or 3 (from data/paper_tables.csv).

    Parameters
    ----------
    table : int
        The paper's table, 1, 2 or 3.

    Examples
    --------
    >>> paper_table(3)["food_g"].tolist()
    [2487.9, 3311.4]
    """
    if isinstance(table, (bool, np.bool_)) or table not in (1, 2, 3):
        raise ValueError(f"table must be 1, 2 or 3, got {table!r}")
    df = pd.read_csv(PAPER_FILE)
    return df[df["table"] == table].drop(columns="table").reset_index(drop=True)


def default_controllers() -> dict[str, Callable[[], Controller]]:
    """Factories of the feeding controllers of Table 2 available in this installation.

    Examples
    --------
    >>> list(default_controllers())
    ['Bang-bang', 'PID', 'MPC1']
    """
    # (casadi is a requirement and controllers imports MPC1 unconditionally: no ImportError guard)
    return {"Bang-bang": BangBang, "PID": PID, "MPC1": MPC1}


class RunKey(NamedTuple):
    """The key of a run in the tables' ``results`` dicts: ("Case 3", "MPC1", 10).

    A plain record, built by fishlib (:func:`run_table`, :func:`train_tables`); not checked:
    it is only a dict key, and looking up a wrong key raises KeyError naming it.

    A NamedTuple, so a plain tuple finds the same entry: ``results[("Case 3", "MPC1", 10)]``.

    Parameters
    ----------
    case : str
        The case's name, e.g. ``"Case 3"``.
    controller : str
        The controller's label in the table.
    n_fish : int
        Fish stocked.

    Examples
    --------
    >>> RunKey("Case 3", "MPC1", 10) == ("Case 3", "MPC1", 10)
    True
    """

    case: str
    controller: str
    n_fish: int


def season(scenario, make: Callable[[], Controller]) -> Result:
    """``simulate(scenario, make())``, once per build where the book caches, if ``make`` is a class.

    Tables 2-3's seasons recur across chapters (the results, the MPC² chapter, the
    assumptions' floor rule and the authors'-code readings run the same Case 3 MPC² season);
    a controller class with its defaults is keyed by its name, the scenario by its contents,
    both with fishlib's fingerprint (:func:`fishlib.cache.cached`). Any other factory (a
    lambda with options) is simulated as it is.

    Parameters
    ----------
    scenario : Scenario
        The season.
    make : callable
        A controller class (cached) or factory.

    Examples
    --------
    >>> season(case(3), BangBang).summary["deaths"]
    1
    """
    check_instance("scenario", scenario, Scenario, "a fishlib Scenario")
    _check_make("make", make)
    if isinstance(make, type) and issubclass(make, Controller):
        return cached("season", dict(scenario=scenario, controller=f"{make.__module__}.{make.__qualname__}"),
                      lambda: simulate(scenario, make()))
    return simulate(scenario, make())


def _check_make(name: str, make) -> None:
    if not callable(make):
        raise ValueError(f"{name} must be a controller class or a factory returning a controller, got {make!r}")


def run_table(controllers: dict[str, Callable[[], Controller]], runs: Iterable[tuple[int, int]] = TABLE2_RUNS,
              progress: bool = True, keys=None, **case_options) -> tuple[pd.DataFrame, dict]:
    """Simulate every (case, fish) run with every controller; returns (table, results).

    ``keys``: the summary columns (default :data:`fishlib.simulate.ROW_KEYS`, the paper's; the
    calibrated tables use :data:`CALIBRATED_KEYS`: food in grams of feed, the FCR, the loss from peak).

    ``results`` maps a :class:`RunKey` (case name, controller label, fish) to the :class:`Result`, so figures
    read the same seasons as the table. ``case_options`` (``water``, ``params``) go to
    :func:`fishlib.case`.

    Parameters
    ----------
    controllers : dict
        Label -> controller factory (a class or a callable).
    runs : sequence of (int, int)
        (case number 1-3, n_fish) pairs (default: Table 2's four runs).
    progress : bool
        Show progress bars.
    keys : sequence of str, optional
        Summary columns; None: :data:`fishlib.simulate.ROW_KEYS`.
    **case_options
        Keywords of :func:`fishlib.case` (``water``, ``params``).

    Examples
    --------
    >>> table, res = run_table({"Bang-bang": BangBang}, runs=((1, 10),), progress=False)
    >>> table[["case", "controller", "deaths", "n_fish"]].values.tolist()
    [['Case 1', 'Bang-bang', 0, 10]]
    >>> res[("Case 1", "Bang-bang", 10)]
    Result(Case 1, Bang-bang: deaths 0/10, RMSE 16.345 %, food 3500.0 g)
    """
    from .progress import tqdm

    if not (isinstance(controllers, dict) and controllers):
        raise ValueError(f"controllers must be a non-empty dict of label -> controller factory, got {controllers!r}")
    for label, make in controllers.items():
        if not isinstance(label, str):
            raise ValueError(f"controllers must have string labels, got {label!r}")
        _check_make(f"controllers[{label!r}]", make)
    runs = _runs("runs", runs)
    check_bool("progress", progress)
    if keys is not None:
        keys = tuple(check_each("keys", keys, lambda name, k: check_choice(name, k, SUMMARY_KEYS)))
    jobs = [(c, n, label, make) for c, n in runs for label, make in controllers.items()]
    rows, results = [], {}
    for c, n, label, make in tqdm(jobs, desc="closed loops", disable=not progress, leave=False):
        r = season(case(c, n_fish=n, **case_options), make)
        results[RunKey(f"Case {c}", label, n)] = r
        rows.append(r.row(keys, case=f"Case {c}", controller=label))
    return pd.DataFrame(rows), results


def trained_agent(scenario, episodes: int = 4096, seed: int = 0, progress: bool = True, **options) -> QLearning:
    """``QLearning(**options)`` trained on ``scenario``, once per build where the book caches.

    Every chapter that needs an agent asks here or at :func:`trained_agents`, so one
    configuration has one cache key (:func:`fishlib.cache.cached`, on when
    ``FISHLIB_CACHE_DIR`` is set, as in the book).

    Parameters
    ----------
    scenario : Scenario
        The season to train on.
    episodes : int
        Training episodes of each agent (>= 1).
    seed : int
        Seeds the training.
    progress : bool
        Show progress bars.
    **options
        Options of :class:`fishlib.controllers.QLearning`.

    Examples
    --------
    >>> from fishlib import case
    >>> week = case(1).first_days(7)
    >>> trained_agent(week, episodes=4, progress=False, n_envs=2).Q.shape[1]  # two feeding levels
    2
    """
    return trained_agents([(scenario, episodes, seed, options)], progress)[0]


def _frame(name: str, value) -> pd.DataFrame:
    return check_instance(name, value, pd.DataFrame, "a pandas DataFrame")


def _metric_names(name: str, metrics, table: pd.DataFrame | None = None, what: str = "ours") -> list:
    """``metrics`` as a list of column names (of ``table``, if given), else ValueError naming ``name``."""
    if isinstance(metrics, (str, bytes)) or not hasattr(metrics, "__iter__"):
        raise ValueError(f"{name} must be a sequence of metric column names, got {metrics!r:.80}")
    metrics = list(metrics)
    if not metrics or not all(isinstance(m, str) for m in metrics):
        raise ValueError(f"{name} must be a non-empty sequence of metric column names, got {metrics!r:.80}")
    if table is not None:
        missing = [m for m in metrics if m not in table.columns]
        if missing:
            raise ValueError(f"{name} {missing} are not columns of {what}")
    return metrics


def _digits(name: str, digits) -> int:
    return check_int(name, digits, 0, 12)


def _runs(name: str, runs) -> tuple:
    """``runs`` as a tuple of (case number 1-3, n_fish >= 1) pairs, else ValueError naming ``name``.

    An empty sequence would give an empty table, so it is refused."""
    def pair(label, run):
        if isinstance(run, (str, bytes)) or not hasattr(run, "__len__") or len(run) != 2:
            raise ValueError(f"{label} must be a (case number, n_fish) pair, got {run!r:.80}")
        return check_int(f"{label} case number", run[0], 1, 3), check_int(f"{label} n_fish", run[1], 1)

    if not isinstance(runs, (str, bytes, dict)) and hasattr(runs, "__iter__") and not hasattr(runs, "__len__"):
        runs = tuple(runs)  # a generator of pairs
    return tuple(check_each(name, runs, pair))


def trained_agents(specs, progress: bool = True) -> list[QLearning]:
    """The trained Q-learning agents of ``specs``, once per build where the book caches.

    The one way to train and cache Q-learning agents: :func:`trained_agent`,
    :func:`train_table` and :func:`train_tables` call it, and so do the chapters' modules.
    Those not in the cache (:func:`fishlib.cache.cached_many`, on when ``FISHLIB_CACHE_DIR``
    is set, as in the book) are trained together, in one lock-step
    (:func:`fishlib.controllers.qlearning.train_together`, the engine that
    :meth:`QLearning.train` runs uncached), each to the table it would learn alone.

    Parameters
    ----------
    specs : sequence of tuple
        One ``(scenario, episodes, seed, options)`` per agent: the :class:`fishlib.Scenario`
        it trains on, the episodes, the seed and a dict of :class:`QLearning` options; or
        ``(scenario, episodes, seed, options, (name, plant_sampler))`` for domain
        randomisation, ``plant_sampler`` a callable ``(rng, n) -> n Params`` (see
        :meth:`QLearning.train`) and ``name`` the string that stands for it in the cache key
        (the same name must mean the same draw).
    progress : bool
        Show the training's progress bar.

    Returns
    -------
    list of QLearning
        The agents, in the order of ``specs``.

    Examples
    --------
    >>> from fishlib import case
    >>> week = case(1).first_days(7)
    >>> a, b = trained_agents([(week, 4, 0, dict(n_envs=2)), (week, 4, 0, dict(n_envs=2, gamma=0.5))],
    ...                       progress=False)
    >>> a.gamma, b.gamma
    (0.9, 0.5)
    """
    from .controllers.qlearning import Job, train_together

    if isinstance(specs, (str, bytes, dict)) or not hasattr(specs, "__iter__"):
        raise ValueError(f"specs must be a sequence of (scenario, episodes, seed, options), got {specs!r:.80}")
    specs = list(specs)
    samplers = []
    for i, spec in enumerate(specs):
        if isinstance(spec, (str, bytes)) or not hasattr(spec, "__len__") or len(spec) not in (4, 5):
            raise ValueError(f"specs[{i}] must be a (scenario, episodes, seed, options) tuple, got {spec!r:.80}")
        check_instance(f"specs[{i}] scenario", spec[0], Scenario, "a fishlib Scenario")
        check_instance(f"specs[{i}] options", spec[3], dict, "a dict of QLearning options")
        named = spec[4] if len(spec) == 5 else None
        if named is not None and not (isinstance(named, tuple) and len(named) == 2 and isinstance(named[0], str)
                                      and named[0] and callable(named[1])):
            raise ValueError(f"specs[{i}] plant sampler must be a (name, callable (rng, n) -> n Params) pair, "
                             f"got {named!r:.80}")
        samplers.append(named)
    specs = [(sc, e, s, dict(opts)) for sc, e, s, opts, *_ in specs]
    agents = [QLearning(**opts) for *_, opts in specs]
    # keyed by the untrained agent's settings, not by how they were spelled: QLearning() and
    # QLearning(lam=0.002) are one agent
    configs = [dict(scenario=sc, episodes=e, seed=s, agent=dict(vars(a))) for (sc, e, s, _), a in zip(specs, agents)]
    for c, named in zip(configs, samplers):
        if named is not None:
            c["plant_sampler"] = named[0]

    def train(missing):
        return train_together([Job(agents[i], *specs[i][:3], plant_sampler=None if samplers[i] is None
                                   else samplers[i][1]) for i in missing], progress=progress)

    return cached_many("qlearning", configs, train)


def train_table(runs=TABLE2_RUNS, episodes: int = 4096, seed: int = 0,
                progress: bool = True, label: str = "Q-learning", **options):
    """Train one agent per (case, fish) run from ``seed`` and simulate it there.

    Returns ``(table, results, agents)`` shaped like :func:`run_table`: ``table`` has
    columns case, controller, deaths, n_fish, rmse_pct, food_g; ``results`` and ``agents``
    map (case name, label, fish) to the Result and the trained QLearning. ``options`` go to
    :class:`fishlib.controllers.QLearning`; the runs' agents train together (:func:`trained_agents`).

    Parameters
    ----------
    runs : sequence of (int, int)
        (case number 1-3, n_fish) pairs (default: Table 2's four runs).
    episodes : int
        Training episodes of each agent (>= 1).
    seed : int
        Seeds the Q-learning trainings.
    progress : bool
        Show progress bars.
    label : str
        The controller column's label.
    **options
        Options of :class:`fishlib.controllers.QLearning`.

    Examples
    --------
    A short training (16 episodes; the book trains 4096) for one fish in Case 1:

    >>> table, results, agents = train_table(runs=((1, 1),), episodes=16, progress=False)
    >>> table[["case", "controller", "deaths", "n_fish", "rmse_pct"]].round(3)
         case  controller  deaths  n_fish  rmse_pct
    0  Case 1  Q-learning       0       1     2.714
    >>> list(agents)
    [RunKey(case='Case 1', controller='Q-learning', n_fish=1)]
    """
    if not isinstance(label, str):
        raise TypeError(f"label must be a string (the controller column's label), got {label!r}")
    return train_tables({label: options}, runs, episodes, seed, progress)[label]


def train_tables(variants: dict[str, dict], runs=TABLE2_RUNS, episodes: int = 4096, seed: int = 0,
                 progress: bool = True) -> dict:
    """:func:`train_table` for each variant, every agent of every variant trained together.

    ``variants`` maps a label to the options of its agents (:class:`QLearning`'s), which may
    also set the variant's own ``runs`` and ``episodes``. Returns label -> (table, results,
    agents), each as :func:`train_table` returns them under that label.

    Parameters
    ----------
    variants : dict
        Label -> QLearning options (which may set the variant's own ``runs`` and ``episodes``).
    runs : sequence of (int, int)
        (case number 1-3, n_fish) pairs (default: Table 2's four runs).
    episodes : int
        Training episodes of each agent (>= 1).
    seed : int
        Seeds the Q-learning trainings.
    progress : bool
        Show progress bars.

    Examples
    --------
    >>> out = train_tables({"gamma 0.9": {}, "gamma 0.5": dict(gamma=0.5, runs=((3, 1),))},
    ...                    runs=((1, 1),), episodes=16, progress=False)
    >>> {k: t.case.tolist() for k, (t, _, _) in out.items()}
    {'gamma 0.9': ['Case 1'], 'gamma 0.5': ['Case 3']}
    """
    check_instance("variants", variants, dict, "a dict of label -> QLearning options")
    runs = _runs("runs", runs)
    plan = []   # (label, scenario, episodes, options) per agent
    for label, opts in variants.items():
        opts = dict(check_instance(f"variants[{label!r}]", opts, dict, "a dict of QLearning options"))
        v_runs, v_episodes = opts.pop("runs", runs), opts.pop("episodes", episodes)
        v_runs = _runs(f"variants[{label!r}] runs", v_runs)
        plan += [(label, case(number, n_fish=n_fish), v_episodes, opts) for number, n_fish in v_runs]
    agents = trained_agents([(sc, e, seed, opts) for _, sc, e, opts in plan], progress)
    out = {label: ([], {}, {}) for label in variants}
    for (label, sc, _, _), ql in zip(plan, agents):
        rows, results, by_key = out[label]
        r = simulate(sc, ql)
        key = RunKey(sc.name, label, sc.n_fish)
        results[key], by_key[key] = r, ql
        rows.append(r.row(case=sc.name, controller=label))
    return {label: (pd.DataFrame(rows), results, by_key) for label, (rows, results, by_key) in out.items()}


def variants_frame(trained: dict, labels=None) -> pd.DataFrame:
    """The runs of :func:`train_tables`' variants as one long table, for comparing them.

    One row per run of each label of ``labels`` (default: all, in their order): variant,
    case, n_fish, rmse_pct, food_g and reward (:func:`fishlib.rl.mean_reward`, the
    criterion the agents learn).

    Parameters
    ----------
    trained : dict
        Label -> (table, results, agents), as :func:`train_tables` returns.
    labels : sequence of str, optional
        The variants to keep, in order; None: all.

    Examples
    --------
    >>> out = train_tables({"gamma 0.9": {}, "gamma 0.5": dict(gamma=0.5)}, runs=((1, 1),), episodes=16,
    ...                    progress=False)
    >>> variants_frame(out).round(4)
         variant    case  n_fish  rmse_pct     food_g  reward
    0  gamma 0.9  Case 1       1    2.7142  1812.5167 -0.0013
    1  gamma 0.5  Case 1       1    2.7142  1812.5167 -0.0013
    """
    from .rl import mean_reward

    check_instance("trained", trained, dict, "a dict of label -> (table, results, agents), as train_tables returns")
    for label, value in trained.items():
        if not (isinstance(value, tuple) and len(value) == 3 and isinstance(value[0], pd.DataFrame)
                and isinstance(value[1], dict)):
            raise ValueError(f"trained[{label!r}] must be a (table, results, agents) tuple, as train_tables "
                             f"returns, got {type(value).__name__}")
    if labels is not None:
        if isinstance(labels, (str, bytes)) or not hasattr(labels, "__iter__"):
            raise ValueError(f"labels must be None or a sequence of labels of trained, got {labels!r:.80}")
        labels = list(labels)
        unknown = [x for x in labels if x not in trained]
        if unknown:
            raise ValueError(f"labels {unknown!r} are not labels of trained (they are {list(trained)!r})")
    rows = []
    for label in (list(trained) if labels is None else labels):
        table, results, _ = trained[label]
        for row, r in zip(table.itertuples(), results.values()):
            rows.append(dict(variant=label, case=row.case, n_fish=row.n_fish, rmse_pct=row.rmse_pct,
                             food_g=row.food_g, reward=mean_reward(r)))
    return pd.DataFrame(rows)


def performance_table(controllers: dict[str, Callable[[], Controller]] | None = None, qlearning: bool = True,
                      seed: int = 0, progress: bool = True) -> pd.DataFrame:
    """The paper's Table 2: Cases 1-3 at 10 fish and Case 3 at 25 fish, every controller.

    Columns: case, controller, deaths, n_fish, rmse_pct, food_g. With ``qlearning`` a
    Q-learning agent is trained from ``seed`` for each run (it learns per scenario) and joins
    the table like any other controller.

    Parameters
    ----------
    controllers : dict, optional
        Label -> controller factory; None: :func:`default_controllers`.
    qlearning : bool
        Train and include Q-learning.
    seed : int
        Seeds the Q-learning trainings.
    progress : bool
        Show progress bars.

    Examples
    --------
    >>> performance_table({"Bang-bang": BangBang}, qlearning=False, progress=False).round(2)
         case controller  deaths  n_fish  rmse_pct   food_g
    0  Case 1  Bang-bang       0      10     16.34  3499.95
    1  Case 2  Bang-bang       0      10     16.33  3465.91
    2  Case 3  Bang-bang       1      10     17.30  3426.64
    3  Case 3  Bang-bang       4      25     34.32  4159.22
    """
    check_bool("qlearning", qlearning)
    check_int("seed", seed, 0)
    table = run_table(default_controllers() if controllers is None else controllers, progress=progress)[0]
    if qlearning:
        ql = train_table(TABLE2_RUNS, seed=seed, progress=progress)[0]
        # Q-learning's row goes last within each run, as in the paper
        run_index = {(f"Case {c}", n): i for i, (c, n) in enumerate(TABLE2_RUNS)}
        table = pd.concat([table, ql], ignore_index=True)
        key = [run_index[k] for k in zip(table["case"], table["n_fish"])]
        table = table.iloc[np.argsort(key, kind="stable")].reset_index(drop=True)
    return table


def mpc2_table(make=None, progress: bool = True) -> pd.DataFrame:
    """The paper's Table 3: MPC2 in Case 3 at 10 and 25 fish.

    Parameters
    ----------
    make : callable, optional
        Factory of the MPC2 controller; None: ``MPC2`` with its defaults.
    progress : bool
        Show progress bars.

    Examples
    --------
    With a two-day horizon (the book's MPC2 plans five days and takes seconds a season):

    >>> from fishlib.controllers import MPC2
    >>> mpc2_table(make=lambda: MPC2(horizon=2), progress=False).round(2)
         case controller  deaths  n_fish  rmse_pct   food_g
    0  Case 3       MPC2       0      10      7.14  2469.72
    1  Case 3       MPC2       0      25     23.45  3266.54
    """
    if make is None:
        from .controllers import MPC2 as make
    _check_make("make", make)
    return run_table({"MPC2": make}, runs=((3, 10), (3, 25)), progress=progress)[0]


def _dev(ours: float, paper: float) -> float:
    if paper is None or not np.isfinite(paper):
        return np.nan
    if paper == 0:
        return 0.0 if ours == 0 else np.inf
    return (ours - paper) / abs(paper)


def _fmt_dev(d: float) -> str:
    if not np.isfinite(d):
        return "" if np.isnan(d) else "inf *"
    # printed text is regression-checked: no digit (nor flag) that the last bits decide
    text = number(100 * d, decimals=1)
    return ("" if text.startswith("-") else "+") + text + " %" + (" *" if above(abs(d), FLAG_ABOVE) else "")


def beside_paper(ours: pd.DataFrame, table: int, metrics=None) -> pd.DataFrame:
    """Ours beside the paper's values, with the relative deviation: a numeric table.

    ``ours`` needs the key columns of the table (``case``, and for Tables 2-3 ``controller``
    and ``n_fish``) and the metric columns. Returns the keys, then per metric ``m`` the
    columns ``m`` (ours), ``"m (paper)"`` (NaN where the paper has no value) and, except for
    deaths, ``"m dev"``, the relative deviation (ours - paper) / |paper|. Numbers stay
    numbers: :func:`narrow` displays them (formatted, deviations over :data:`FLAG_ABOVE` shaded),
    :func:`as_text` prints the same formatting as plain text.

    Parameters
    ----------
    ours : pandas.DataFrame
        Our table (its key and metric columns).
    table : int
        The paper's table, 1, 2 or 3.
    metrics : sequence of str, optional
        Metric columns; None: weight_g and deaths (Table 1), else deaths, rmse_pct and food_g.

    Examples
    --------
    >>> table, _ = run_table({"Bang-bang": BangBang}, runs=((1, 10),), progress=False)
    >>> b = beside_paper(table, table=2)
    >>> round(float(b.loc[0, "food_g dev"]), 4), float(b.loc[0, "food_g (paper)"])
    (0.0058, 3479.7)
    """
    _frame("ours", ours)
    paper = paper_table(table)
    keys = ["case"] if table == 1 else ["case", "controller", "n_fish"]
    if metrics is None:
        metrics = ["weight_g", "deaths"] if table == 1 else ["deaths", "rmse_pct", "food_g"]
    metrics = _metric_names("metrics", metrics, ours)
    merged = ours.merge(paper[keys + metrics], on=keys, how="left", suffixes=("", "_paper"))
    out = merged[keys].copy()
    for m in metrics:
        o, p = merged[m].astype(float), merged[m + "_paper"].astype(float)
        out[m], out[f"{m} (paper)"] = o, p
        if m != "deaths":
            out[f"{m} dev"] = [_dev(a, b) for a, b in zip(o, p)]
    if "n_fish" not in out:  # the deaths are printed out of the stock (Table 1: 10 fish)
        out.attrs["n_fish"] = merged["n_fish"].tolist() if "n_fish" in merged else [10] * len(out)
    return out


def _formatters(beside: pd.DataFrame) -> dict:
    """Column -> f(value, row position) -> str, the one formatting of a :func:`beside_paper` table."""
    n = beside["n_fish"].tolist() if "n_fish" in beside else beside.attrs.get("n_fish", [10] * len(beside))

    def deaths(v, i):
        return f"{int(v)}/{int(n[i])}" if np.isfinite(v) else ""

    def value(v, i, decimals=3):
        return number(v, decimals=decimals)

    def paper(v, i, decimals=3):
        return number(v, decimals=decimals) if np.isfinite(v) else ""

    out = {}
    for c in beside.columns:
        if c in ("deaths", "deaths (paper)"):
            out[c] = deaths
        elif c.endswith(" dev"):
            out[c] = lambda v, i: _fmt_dev(v)
        elif c.endswith(" (paper)"):
            out[c] = (lambda v, i: paper(v, i, 2)) if c.endswith("_g (paper)") else paper  # its grams have 2 at most
        elif c not in ("case", "controller", "n_fish") and pd.api.types.is_float_dtype(beside[c]):
            # grams to 0.1 g: more digits would be decided by the CPU's last bits (fishlib.regression)
            out[c] = (lambda v, i: value(v, i, 1)) if c.endswith("_g") else value
    return out


def flagged(beside: pd.DataFrame) -> pd.DataFrame:
    """Booleans shaped like ``beside``: the deviations over :data:`FLAG_ABOVE` (the marked cells).

    Parameters
    ----------
    beside : pandas.DataFrame
        A :func:`beside_paper` table.

    Examples
    --------
    >>> table, _ = run_table({"Bang-bang": BangBang}, runs=((1, 10),), progress=False)
    >>> flagged(beside_paper(table, table=2)).loc[0, ["food_g dev", "food_g"]].tolist()  # food within 10 %
    [False, False]
    """
    _frame("beside", beside)
    dev = [c for c in beside.columns if c.endswith(" dev")]
    out = pd.DataFrame(False, index=beside.index, columns=beside.columns)
    out[dev] = beside[dev].abs().to_numpy() > FLAG_ABOVE  # inf counts, NaN (no paper value) does not
    return out


def as_text(beside: pd.DataFrame) -> str:
    """A :func:`beside_paper` table as plain text, for printed cells (:func:`narrow` displays it).

    Deaths as "d/n", grams with 1 decimal (the paper's with its 2) and other metrics with 3,
    deviations in percent with ``" *"`` beyond
    :data:`FLAG_ABOVE`; other columns as they are.

    Parameters
    ----------
    beside : pandas.DataFrame
        A :func:`beside_paper` table.

    Examples
    --------
    >>> table, _ = run_table({"Bang-bang": BangBang}, runs=((1, 10),), progress=False)
    >>> print(as_text(beside_paper(table, table=2)[["case", "deaths", "food_g", "food_g (paper)", "food_g dev"]]))
      case deaths food_g food_g (paper) food_g dev
    Case 1   0/10 3500.0        3479.70     +0.6 %
    """
    text = _frame("beside", beside).copy()
    for c, fmt in _formatters(beside).items():
        text[c] = [fmt(v, i) for i, v in enumerate(beside[c])]
    return text.to_string(index=False)


def deviations(ours: pd.DataFrame, table: int, metrics=None) -> pd.DataFrame:
    """Numeric relative deviations (ours - paper) / paper per key and metric, long format.

    Parameters
    ----------
    ours : pandas.DataFrame
        Our table (its key and metric columns).
    table : int
        The paper's table, 1, 2 or 3.
    metrics : sequence of str, optional
        Metric columns; None: weight_g (Table 1), else rmse_pct and food_g.

    Examples
    --------
    >>> ours, _ = run_table({"Bang-bang": BangBang}, runs=((1, 10),), progress=False)
    >>> deviations(ours, 2)[["metric", "ours", "paper", "rel_dev"]].round(4)
         metric       ours     paper  rel_dev
    0  rmse_pct    16.3445    14.109   0.1584
    1    food_g  3499.9506  3479.700   0.0058
    """
    _frame("ours", ours)
    paper = paper_table(table)
    keys = ["case"] if table == 1 else ["case", "controller", "n_fish"]
    if metrics is None:
        metrics = ["weight_g"] if table == 1 else ["rmse_pct", "food_g"]
    metrics = _metric_names("metrics", metrics, ours)
    merged = ours.merge(paper[keys + metrics], on=keys, how="inner", suffixes=("", "_paper"))
    rows = []
    for _, r in merged.iterrows():
        for m in metrics:
            rows.append({**{k: r[k] for k in keys}, "metric": m, "ours": r[m], "paper": r[m + "_paper"],
                         "rel_dev": _dev(float(r[m]), float(r[m + "_paper"]))})
    return pd.DataFrame(rows)


# --- the tables on the calibrated model (fishlib.joint_fit, Params.calibrated) -------------

#: The waters :func:`calibrated_water` knows: ``"case"`` the reproduction's Case water as it is
#: (:data:`fishlib.scenarios.CASE_WATER`: only the fish changes), ``"pond"`` the pond's measured
#: mean with a seasonal cycle of its measured spread, and the two rules that tune a swing for a
#: fish, kept for the single-dataset fit (``"reference"``, ``"day135"``).
CALIBRATED_WATERS = ("case", "pond", "reference", "day135")


# A bisection over ~10 seasons for the tuned rules; Params and the returned WaterProfile are
# frozen, so one answer per process is safe.
@functools.lru_cache(maxsize=8)
def calibrated_water(params=None, rule: str = "case"):
    """The water of the calibrated Tables 2-3.

    ``rule="case"`` (default): the Cases' water of the reproduction, unchanged
    (:data:`fishlib.scenarios.CASE_WATER`, 29.7 +- 4.32 degC over 56 days, DO 2.0 +- 0.5 mg/L):
    the tables then differ from the reproduction's by the fish alone. The joint fit's fish fed
    f = 1 there ends near the reference's last weight (it tolerates the swing, as fish that
    grow from 22 to 32 degC do), so no water needs tuning.

    ``rule="pond"``: Dampin's pond as measured, its mean temperature 29.7 degC with a seasonal
    cycle of its measured spread over the season (amplitude sqrt(2) x 2.06 degC, one period per
    336-day season, :func:`fishlib.joint_fit.pond_season`), DO at the Cases' 2.0 mg/L; tests
    the controllers in a slow cycle the fish was measured in rather than a fast one.

    ``"reference"`` and ``"day135"`` tune the temperature swing for a fish and are kept for the
    single-dataset fit (:meth:`fishlib.Params.single_fit`), which wastes away in the Case water:
    ``"day135"`` is the reproduction's rule (the smallest swing whose bang-bang season first
    feeds f < 1 on day 135 or later), ``"reference"`` the swing at which one fish fed f = 1
    ends at the reference's last weight
    (:func:`fishlib.calibration.calibrate_case_water_to_reference`). ``params`` default:
    ``Params.calibrated()``.

    Examples
    --------
    >>> calibrated_water() == CASE_WATER
    True
    >>> round(calibrated_water(rule="pond").T_amp, 3)
    2.913

    The tuned rules are for a fish that needs them: the printed model's fish outgrow the
    reference in any of these waters:

    >>> from fishlib import Params
    >>> calibrated_water(Params.for_cases(), rule="reference")
    Traceback (most recent call last):
    ...
    ValueError: no swing up to hi=8.0 degC brings the fish down to the reference's 433.3 g
    """
    from .calibration import calibrate_case_water, calibrate_case_water_to_reference
    from .params import Params

    check_choice("rule", rule, CALIBRATED_WATERS)
    params = Params.calibrated() if params is None else check_instance("params", params, Params,
                                                                       "a fishlib Params or None")
    if rule == "case":
        return CASE_WATER
    if rule == "pond":
        from .joint_fit import pond_season

        mean, amp = pond_season()
        return WaterProfile(T_mean=mean, T_amp=amp, T_period=float(SEASON_DAYS), DO_mean=CASE_WATER.DO_mean)
    if rule == "day135":
        return calibrate_case_water(params=params)
    return calibrate_case_water_to_reference(params)


def calibrated_tables(params=None, water=None, qlearning: bool = True, seed: int = 0,
                      progress: bool = True) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Tables 2 and 3 on the calibrated model: same runs, controllers and metrics as the reproduction.

    With ``params`` (default ``Params.calibrated()``, the joint fit) and ``water`` (default
    :func:`calibrated_water`: the Case water unchanged). Q-learning is trained from ``seed`` on
    each calibrated scenario. Returns (table 2, table 3) shaped like :func:`performance_table`
    and :func:`mpc2_table`, with three more columns (:data:`CALIBRATED_KEYS`): ``feed_g``, grams of
    feed per average fish (f x the fitted satiation intake), ``fcr``, the stock's feed over its
    biomass gain, and ``loss_from_peak``.

    Parameters
    ----------
    params : Params, optional
        The calibrated model; None: ``Params.calibrated()``.
    water : WaterProfile, optional
        The water; None: :func:`calibrated_water`.
    qlearning : bool
        Train and include Q-learning.
    seed : int
        Seeds the Q-learning trainings.
    progress : bool
        Show progress bars.
    """
    from .params import Params

    # checked before the minutes of work
    params = Params.calibrated() if params is None else check_instance("params", params, Params,
                                                                       "a fishlib Params or None")
    check_bool("qlearning", qlearning)
    check_int("seed", seed, 0)
    check_bool("progress", progress)
    if water is not None:
        check_instance("water", water, WaterProfile, "a fishlib.scenarios.WaterProfile or None")
    water = calibrated_water(params) if water is None else water
    table2 = run_table(default_controllers(), progress=progress, keys=CALIBRATED_KEYS, water=water, params=params)[0]
    if qlearning:
        scenarios = [case(c, n_fish=n, water=water, params=params) for c, n in TABLE2_RUNS]
        agents = trained_agents([(sc, 4096, seed, {}) for sc in scenarios], progress)
        rows = [simulate(sc, ql).row(CALIBRATED_KEYS, case=sc.name, controller="Q-learning")
                for sc, ql in zip(scenarios, agents)]
        run_index = {(f"Case {c}", n): i for i, (c, n) in enumerate(TABLE2_RUNS)}
        table2 = pd.concat([table2, pd.DataFrame(rows)], ignore_index=True)
        key = [run_index[k] for k in zip(table2["case"], table2["n_fish"])]
        table2 = table2.iloc[np.argsort(key, kind="stable")].reset_index(drop=True)
    from .controllers import MPC2

    table3 = run_table({"MPC2": MPC2}, runs=((3, 10), (3, 25)), progress=progress, keys=CALIBRATED_KEYS, water=water,
                       params=params)[0]
    return table2, table3


def three_way(reproduction: pd.DataFrame, calibrated: pd.DataFrame, table: int,
              metrics=("deaths", "rmse_pct", "food_g")) -> pd.DataFrame:
    """Each metric three times: the reproduction, the calibrated model and the paper.

    ``reproduction`` and ``calibrated`` are tables like :func:`performance_table`'s (keys
    case, controller, n_fish); the paper's values come from data/paper_tables.csv.
    Returns one row per run: the keys, then per metric ``m`` the numeric columns
    ``"m repro"``, ``"m calib"`` and ``"m paper"`` (NaN where a table has no value);
    :func:`narrow` displays it.

    Parameters
    ----------
    reproduction, calibrated : pandas.DataFrame
        Tables like :func:`performance_table`'s.
    table : int
        The paper's table, 1, 2 or 3.
    metrics : sequence of str
        The metric columns compared.

    Examples
    --------
    >>> t2 = paper_table(2)
    >>> three_way(t2, t2.assign(rmse_pct=1.0), table=2).loc[0, ["rmse_pct calib", "rmse_pct paper"]].tolist()
    [1.0, 14.109]
    """
    keys = ["case", "controller", "n_fish"]
    _frame("reproduction", reproduction)
    _frame("calibrated", calibrated)
    metrics = _metric_names("metrics", metrics, reproduction, "reproduction")
    _metric_names("metrics", metrics, calibrated, "calibrated")
    paper = paper_table(table)
    merged = (reproduction[keys + list(metrics)]
              .merge(calibrated[keys + list(metrics)], on=keys, how="left", suffixes=(" repro", " calib"))
              .merge(paper[keys + list(metrics)].rename(columns={m: f"{m} paper" for m in metrics}), on=keys,
                     how="left"))
    out = merged[keys].copy()
    for m in metrics:
        for src in ("repro", "calib", "paper"):
            out[f"{m} {src}"] = merged[f"{m} {src}"].astype(float)
    return out


def _cell(t: pd.DataFrame, c: str, ctrl: str, n: int, m: str) -> float:
    row = t[(t["case"] == c) & (t["controller"] == ctrl) & (t["n_fish"] == n)]
    return float(row[m].iloc[0]) if len(row) else np.nan


def conclusions(table2: pd.DataFrame, table3: pd.DataFrame) -> pd.DataFrame:
    """The paper's main conclusions, each tested on one pair of Tables 2 and 3.

    Returns one row per conclusion: ``conclusion``, ``value`` (the number the test
    reads) and ``holds`` (bool). Run it on the paper's tables, the reproduction and the
    calibrated model to see which conclusions survive.

    Parameters
    ----------
    table2, table3 : pandas.DataFrame
        A pair of Tables 2 and 3 (the paper's, the reproduction's or the calibrated model's).

    Examples
    --------
    On the paper's own tables every conclusion holds:

    >>> verdicts = conclusions(paper_table(2), paper_table(3))
    >>> bool(verdicts["holds"].all()), round(float(verdicts.loc[0, "value"]), 2)  # MPC2 saves 20 % of the food
    (True, 20.19)
    """
    t = pd.concat([_frame("table2", table2), _frame("table3", table3)], ignore_index=True)
    c3 = [("Case 3", 10), ("Case 3", 25)]
    mpc2_saving = np.mean([1 - _cell(t, c, "MPC2", n, "food_g") / _cell(t, c, "Bang-bang", n, "food_g") for c, n in c3])
    mpc1_saving = np.mean([1 - _cell(t, f"Case {k}", "MPC1", 10, "food_g") / _cell(t, f"Case {k}", "Bang-bang", 10,
                                                                                       "food_g") for k in (1, 2, 3)])
    ff = [x for x in ("Bang-bang", "PID", "MPC1", "Q-learning")]
    best_ff = min(_cell(t, "Case 3", x, 10, "rmse_pct") for x in ff)
    mpc2_rmse = _cell(t, "Case 3", "MPC2", 10, "rmse_pct")
    mpc1_c3 = _cell(t, "Case 3", "MPC1", 10, "rmse_pct")
    classic_c3 = min(_cell(t, "Case 3", x, 10, "rmse_pct") for x in ("Bang-bang", "PID"))
    ql_food = np.mean([_cell(t, f"Case {k}", "Q-learning", 10, "food_g") / _cell(t, f"Case {k}", "Bang-bang", 10,
                                                                                  "food_g") for k in (1, 2, 3)])
    rmse25 = np.mean([_cell(t, "Case 3", x, 25, "rmse_pct") / _cell(t, "Case 3", x, 10, "rmse_pct") for x in ff])
    deaths_mpc2 = sum(_cell(t, c, "MPC2", n, "deaths") for c, n in c3)
    deaths_ff = min(_cell(t, "Case 3", x, n, "deaths") for x in ("Bang-bang", "PID", "MPC1") for n in (10, 25))
    rows = [
        ("MPC2 saves food against bang-bang in Case 3 (mean saving, %)", 100 * mpc2_saving, mpc2_saving > 0.05),
        ("MPC1 saves food against bang-bang in Cases 1-3 (mean saving, %)", 100 * mpc1_saving, mpc1_saving > 0.05),
        ("MPC2 tracks best: its RMSE over the best feeding-only RMSE (Case 3, 10 fish)", mpc2_rmse / best_ff,
         mpc2_rmse < best_ff),
        ("MPC1 tracks better than bang-bang and PID in Case 3 (RMSE ratio)", mpc1_c3 / classic_c3, mpc1_c3 < classic_c3),
        ("MPC2 prevents the deaths that feeding control cannot (deaths under MPC2)", deaths_mpc2,
         deaths_mpc2 == 0 and deaths_ff > 0),
        ("Q-learning feeds far less than bang-bang (food ratio, Cases 1-3)", ql_food, ql_food < 0.5),
        ("25 fish track worse than 10 (RMSE ratio 25/10 fish, Case 3)", rmse25, rmse25 > 1.2),
    ]
    return pd.DataFrame(rows, columns=["conclusion", "value", "holds"])


# --- the tables every results page reads, computed once per build ---------------------------

def first_cut_day(result: Result, below: float = 1.0) -> int | None:
    """The first day on which ``result``'s controller fed less than ``below`` (None: never).

    A day counts when its ``f`` is below ``below`` by more than 1e-6, so a solver's rounding
    of a full ration does not count as a cut.

    Parameters
    ----------
    result : Result
        A season.
    below : float
        The feeding level a cut goes below, in (0, 1].

    Examples
    --------
    >>> first_cut_day(simulate(case(1), BangBang()))  # the Cases' water was calibrated for this
    135
    """
    check_real("below", below, 0.0, 1.0, lo_open=True)
    t = check_instance("result", result, Result, "a fishlib Result").trajectory
    cut = t.loc[t["f"] < below - 1e-6, "day"]
    return int(cut.iloc[0]) if len(cut) else None


def book_tables(seed: int = 0, progress: bool = False) -> dict:
    """Tables 2 and 3 of the reproduction and of the calibrated model, computed once per build.

    Returns a dict: ``table2``, ``table3`` (:func:`performance_table`, :func:`mpc2_table`),
    ``cal2``, ``cal3`` (:func:`calibrated_tables` with its defaults) and ``mpc2_first_cut``
    (fish -> the first day MPC2 feeds f < 1 in the reproduction's Case 3,
    :func:`first_cut_day`). The results chapter and the closing chapter both read it; with
    ``$FISHLIB_CACHE_DIR`` set (the book build) the second reader loads the first one's
    tables from :func:`fishlib.cache.cached`, keyed by ``seed`` and fishlib's fingerprint.

    Parameters
    ----------
    seed : int
        Seeds the Q-learning trainings.
    progress : bool
        Show progress bars.
    """
    check_int("seed", seed, 0)
    check_bool("progress", progress)

    def compute():
        from .controllers import MPC2

        t3, res3 = run_table({"MPC2": MPC2}, runs=((3, 10), (3, 25)), progress=progress)
        cal2, cal3 = calibrated_tables(seed=seed, progress=progress)
        return {"table2": performance_table(seed=seed, progress=progress), "table3": t3, "cal2": cal2, "cal3": cal3,
                "mpc2_first_cut": {n: first_cut_day(res3[("Case 3", "MPC2", n)]) for n in (10, 25)}}

    return cached("book_tables", dict(seed=seed), compute)


# --- narrow tables for the book's text column (issue 10, section 5) -------------------------

#: Short headers of the metrics in the narrow tables (the units as in the figures' labels).
SHORT = {"deaths": "deaths", "rmse_pct": "RMSE [%]", "food_g": "food [g]", "weight_g": "weight [g]"}
#: Headers of the key columns.
KEY_HEADERS = {"case": "case", "controller": "controller", "n_fish": "fish"}


def _source(column: str) -> tuple[str, str]:
    """A :func:`beside_paper` or :func:`three_way` column -> (metric, source)."""
    metric, _, src = column.partition(" ")
    return metric, src.strip("()") or "ours"


def narrow(table: pd.DataFrame, digits: int | dict = 2, sources=None, extra: dict | None = None):
    """A :func:`beside_paper` or :func:`three_way` table for the text column: a Styler, two-level headers.

    The one display of a table beside the paper. The key columns go under an empty top level
    (case, without its word "Case"; controller; fish), each metric's columns under its short
    name (:data:`SHORT`), one column per source (``ours``/``paper``/``dev`` for
    :func:`beside_paper`, ``repro``/``calib``/``paper`` for :func:`three_way`). The table
    stays numeric: the Styler prints deaths as integers, metrics with ``digits`` decimals and
    deviations in percent, and shades the deviations beyond :data:`FLAG_ABOVE` (the
    deviation's cell, or ours where the deviations are not shown), through
    :func:`fishlib.style.table`.

    Parameters
    ----------
    table : DataFrame
        Numeric, from :func:`beside_paper` or :func:`three_way`.
    digits : int or dict
        Decimals of the metrics, or metric -> decimals (default 2 for a metric not named).
    sources : sequence of str, optional
        The sources to show (default: all), e.g. ``("ours", "paper")`` leaves out the deviations.
    extra : dict, optional
        Column label -> values, appended as ``(label, "ours")`` (e.g. food at another ration).

    Returns
    -------
    pandas.io.formats.style.Styler

    Raises
    ------
    ValueError
        A column that is neither a key nor a known metric's, or a source the table lacks.

    Examples
    --------
    >>> ours = paper_table(3).assign(rmse_pct=[7.0, 21.335])
    >>> st = narrow(beside_paper(ours, table=3), digits=1, sources=("ours", "paper"))
    >>> st.data[("RMSE [%]", "ours")].tolist(), st.data[("", "case")].tolist()
    ([7.0, 21.335], ['3', '3'])
    >>> "7.0" in st.to_html()
    True
    """
    from . import style

    _frame("table", table)
    if isinstance(digits, dict):
        digits = {m: _digits(f"digits[{m!r}]", d) for m, d in digits.items()}
    else:
        _digits("digits", digits)
    if extra is not None:
        check_instance("extra", extra, dict, "None or a dict of column label -> values")
    keys = [k for k in KEY_HEADERS if k in table]
    data, fmt, flag_of = {}, {}, {}
    for k in keys:
        data[("", KEY_HEADERS[k])] = (table[k].str.replace("Case ", "", regex=False) if k == "case"
                                     else table[k]).tolist()
    if "n_fish" not in table and "n_fish" in table.attrs:  # Table 1: the deaths are out of this stock
        data[("", "fish")] = list(table.attrs["n_fish"])
    marks = flagged(table)  # metric -> its rows beyond FLAG_ABOVE
    over = {_source(c)[0]: marks[c].to_numpy() for c in table.columns if c.endswith(" dev")}
    shown = {_source(c) for c in table.columns if c not in keys}
    if sources is not None and not set(sources) <= {src for _, src in shown}:
        raise ValueError(f"sources must be among {sorted({src for _, src in shown})}, got {list(sources)!r}")
    for c in table.columns:
        if c in keys:
            continue
        metric, src = _source(c)
        if metric not in SHORT:
            raise ValueError(f"table has a column {c!r} that is not a known metric")
        if sources is not None and src not in sources:
            continue
        col = (SHORT[metric], src)
        data[col] = table[c].to_numpy(float)
        d = digits.get(metric, 2) if isinstance(digits, dict) else digits
        fmt[col] = (_fmt_dev if src == "dev" else
                    "{:.0f}" if metric == "deaths" else "{:." + str(d) + "f}")
        if metric in over:
            show_dev = (metric, "dev") in shown and (sources is None or "dev" in sources)
            if src == ("dev" if show_dev else "ours"):
                flag_of[col] = over[metric]
    for label, values in (extra or {}).items():
        col = (label, "ours")
        data[col] = np.asarray(list(values), float)
        fmt[col] = "{:." + str(digits if isinstance(digits, int) else 2) + "f}"
    out = pd.DataFrame(data)
    out.columns = pd.MultiIndex.from_tuples(out.columns)
    flags = pd.DataFrame(False, index=out.index, columns=out.columns)
    for col, f in flag_of.items():
        flags[col] = f
    return style.table(out, flags=flags, formatter=fmt, na_rep="")


def conclusions_beside(verdicts: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """The :func:`conclusions` of several table sets side by side, numbers kept as numbers.

    ``verdicts`` maps a source label (e.g. ``paper``, ``repro``, ``calib``) to the output of
    :func:`conclusions`. Columns: ``conclusion``, one value column per source, then one
    ``"<source> holds"`` column (bool) per source. :func:`style_conclusions` displays it.

    Parameters
    ----------
    verdicts : dict
        Source label -> the output of :func:`conclusions`.

    Examples
    --------
    >>> paper = conclusions(paper_table(2), paper_table(3))
    >>> out = conclusions_beside({"paper": paper})
    >>> out["paper"].round(2).tolist()[:2], out["paper holds"].tolist()[:2]
    ([20.19, 13.28], [True, True])
    """
    check_instance("verdicts", verdicts, dict, "a dict of source label -> conclusions() table")
    if not verdicts:
        raise ValueError("verdicts must name at least one source, got {}")
    for src, v in verdicts.items():
        if not isinstance(v, pd.DataFrame) or not {"conclusion", "value", "holds"} <= set(v.columns):
            raise ValueError(f"verdicts[{src!r}] must be a conclusions() table (columns conclusion, value, holds), "
                             f"got {type(v).__name__}")
    first = next(iter(verdicts.values()))
    out = pd.DataFrame({"conclusion": first["conclusion"].to_numpy()})
    for src, v in verdicts.items():
        out[src] = v["value"].to_numpy(float)
    for src, v in verdicts.items():
        out[f"{src} holds"] = v["holds"].to_numpy(bool)
    return out


def style_conclusions(beside: pd.DataFrame, digits: int = 2):
    """:func:`conclusions_beside` for display: each value with ✓ (holds) or ✗, the bools hidden.

    Parameters
    ----------
    beside : pandas.DataFrame
        A :func:`conclusions_beside` table.
    digits : int
        Decimals shown, in [0, 12].

    Examples
    --------
    >>> v = pd.DataFrame({"conclusion": ["a", "b"], "value": [1.234, -2.0], "holds": [True, False]})
    >>> html = style_conclusions(conclusions_beside({"paper": v}), digits=1).to_html()
    >>> "1.2 ✓" in html and "-2.0 ✗" in html and "holds" not in html
    True
    """
    from .style import table

    _frame("beside", beside)
    _digits("digits", digits)
    holds = [c for c in beside.columns if c.endswith(" holds")]
    styler = beside.style
    for col in holds:
        src = col[: -len(" holds")]
        for i, ok in zip(beside.index, beside[col]):
            styler = styler.format(f"{{:.{digits}f}} {'✓' if ok else '✗'}", subset=pd.IndexSlice[[i], [src]])
    # the verdicts' cells ("12.34 ✓") do not wrap
    return table(styler.hide(holds, axis="columns")).set_table_styles(
        [{"selector": "td:not(:first-child)", "props": "white-space: nowrap"}], overwrite=False)
