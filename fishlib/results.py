"""The paper's tables regenerated from fishlib, and printed beside the published values.

The published numbers live in ``data/paper_tables.csv`` and are only ever printed beside
ours: nothing here copies them into a result.
"""
from __future__ import annotations

from typing import Callable, Iterable

import numpy as np
import pandas as pd

from .controllers import PID, BangBang, Controller
from .data import DATA_DIR
from .scenarios import case
from .simulate import Result, simulate

PAPER_FILE = DATA_DIR / "paper_tables.csv"
#: The rows of the paper's Table 2: (case number, fish).
TABLE2_RUNS = ((1, 10), (2, 10), (3, 10), (3, 25))
#: Deviations beyond this (relative) are marked in the tables beside the paper.
FLAG_ABOVE = 0.10


def paper_table(table: int) -> pd.DataFrame:
    """The paper's published Table 1, 2 or 3 (from data/paper_tables.csv)."""
    if table not in (1, 2, 3):
        raise ValueError(f"table must be 1, 2 or 3, got {table!r}")
    df = pd.read_csv(PAPER_FILE)
    return df[df["table"] == table].drop(columns="table").reset_index(drop=True)


def default_controllers() -> dict[str, Callable[[], Controller]]:
    """Factories of the feeding controllers of Table 2 available in this installation."""
    ctrls: dict[str, Callable[[], Controller]] = {"Bang-bang": BangBang, "PID": PID}
    try:
        from .controllers import MPC1  # noqa: F401

        ctrls["MPC1"] = MPC1
    except ImportError:  # pragma: no cover - MPC needs casadi
        pass
    return ctrls


def summary_row(result: Result, **keys) -> dict:
    s = result.summary
    return {**keys, "deaths": s["deaths"], "n_fish": s["n_fish"], "rmse_pct": s["rmse_pct"], "food_g": s["food_g"]}


def run_table(controllers: dict[str, Callable[[], Controller]], runs: Iterable[tuple[int, int]] = TABLE2_RUNS,
              progress: bool = True) -> tuple[pd.DataFrame, dict]:
    """Simulate every (case, fish) run with every controller; returns (table, results).

    ``results`` maps (case name, controller label, fish) to the :class:`Result`, so figures
    read the same seasons as the table.
    """
    from .progress import tqdm

    jobs = [(c, n, label, make) for c, n in runs for label, make in controllers.items()]
    rows, results = [], {}
    for c, n, label, make in tqdm(jobs, desc="closed loops", disable=not progress, leave=False):
        r = simulate(case(c, n_fish=n), make())
        results[(f"Case {c}", label, n)] = r
        rows.append(summary_row(r, case=f"Case {c}", controller=label))
    return pd.DataFrame(rows), results


def performance_table(controllers: dict[str, Callable[[], Controller]] | None = None, qlearning: bool = True,
                      seed: int = 0, progress: bool = True) -> pd.DataFrame:
    """The paper's Table 2: Cases 1-3 at 10 fish and Case 3 at 25 fish, every controller.

    Columns: case, controller, deaths, n_fish, rmse_pct, food_g. With ``qlearning`` a
    Q-learning agent is trained from ``seed`` for each run (it learns per scenario) and joins
    the table like any other controller.
    """
    table = run_table(default_controllers() if controllers is None else controllers, progress=progress)[0]
    if qlearning:
        from .controllers.qlearning import train_table

        ql = train_table(TABLE2_RUNS, seed=seed, progress=progress)[0]
        # Q-learning's row goes last within each run, as in the paper
        run_index = {(f"Case {c}", n): i for i, (c, n) in enumerate(TABLE2_RUNS)}
        table = pd.concat([table, ql], ignore_index=True)
        key = [run_index[k] for k in zip(table["case"], table["n_fish"])]
        table = table.iloc[np.argsort(key, kind="stable")].reset_index(drop=True)
    return table


def mpc2_table(make=None, progress: bool = True) -> pd.DataFrame:
    """The paper's Table 3: MPC2 in Case 3 at 10 and 25 fish."""
    if make is None:
        from .controllers import MPC2 as make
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
    return f"{100 * d:+.1f} %" + (" *" if abs(d) > FLAG_ABOVE else "")


def beside_paper(ours: pd.DataFrame, table: int, metrics=None) -> pd.DataFrame:
    """Ours beside the paper's values, with the relative deviation (cells over 10 % marked ``*``).

    ``ours`` needs the key columns of the table (``case``, and for Tables 2-3 ``controller``
    and ``n_fish``) and the metric columns. Returns a DataFrame of formatted strings.
    """
    paper = paper_table(table)
    keys = ["case"] if table == 1 else ["case", "controller", "n_fish"]
    if metrics is None:
        metrics = ["weight_g", "deaths"] if table == 1 else ["deaths", "rmse_pct", "food_g"]
    merged = ours.merge(paper[keys + metrics], on=keys, how="left", suffixes=("", "_paper"))
    out = merged[keys].copy()
    for m in metrics:
        o, p = merged[m].astype(float), merged[m + "_paper"].astype(float)
        if m == "deaths":
            n = merged["n_fish"] if "n_fish" in merged else 10
            out["deaths"] = [f"{int(a)}/{int(k)}" for a, k in zip(o, np.broadcast_to(n, o.shape))]
            out["deaths (paper)"] = [f"{int(b)}/{int(k)}" if np.isfinite(b) else ""
                                     for b, k in zip(p, np.broadcast_to(n, o.shape))]
            continue
        out[m] = [f"{a:.3f}" for a in o]
        out[f"{m} (paper)"] = [f"{b:.3f}" if np.isfinite(b) else "" for b in p]
        out[f"{m} dev"] = [_fmt_dev(_dev(a, b)) for a, b in zip(o, p)]
    return out


def deviations(ours: pd.DataFrame, table: int, metrics=None) -> pd.DataFrame:
    """Numeric relative deviations (ours - paper) / paper per key and metric, long format."""
    paper = paper_table(table)
    keys = ["case"] if table == 1 else ["case", "controller", "n_fish"]
    if metrics is None:
        metrics = ["weight_g"] if table == 1 else ["rmse_pct", "food_g"]
    merged = ours.merge(paper[keys + metrics], on=keys, how="inner", suffixes=("", "_paper"))
    rows = []
    for _, r in merged.iterrows():
        for m in metrics:
            rows.append({**{k: r[k] for k in keys}, "metric": m, "ours": r[m], "paper": r[m + "_paper"],
                         "rel_dev": _dev(float(r[m]), float(r[m + "_paper"]))})
    return pd.DataFrame(rows)


def styled(beside: pd.DataFrame):
    """A pandas Styler of a :func:`beside_paper` table with the cells over 10 % highlighted."""
    def mark(col):
        return ["background-color: #ffd6d6" if isinstance(v, str) and v.endswith("*") else "" for v in col]

    import hashlib

    # a content-derived id keeps the HTML identical from build to build (pandas draws a random one)
    uid = hashlib.sha1(beside.to_csv().encode()).hexdigest()[:10]
    return beside.style.set_uuid(uid).apply(mark).hide(axis="index")
