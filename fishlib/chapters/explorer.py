"""The explorer chapter's numbers and tables, read from the precomputed grid of seasons.

``book/explorer.ipynb`` shows the kernel-free explorer (:mod:`fishlib.explorer`), its
summary tables and cites the numbers of :func:`numbers`, all read from
:func:`fishlib.explorer.precompute_grid`'s grid.
"""
from __future__ import annotations

import pandas as pd

#: Human headers with units for :func:`fishlib.explorer.grid_summary`'s columns.
HEADERS = {"controller": "controller", "n_fish": "fish", "deaths": "deaths", "rmse_pct": "RMSE [%]",
           "food_g": "food [g]", "final_weight_g": "final weight [g]", "failed_solves": "failed solves"}


def summary_table(summary: pd.DataFrame, uuid: str, caption: str):
    """A :func:`fishlib.explorer.grid_summary` table for the page: human headers with units, counts as integers.

    Parameters
    ----------
    summary : DataFrame
        :func:`fishlib.explorer.grid_summary`: one row per (controller, n_fish) with its metrics.
    uuid : str
        The table's HTML id (unique on the page), passed to :func:`fishlib.style.table`.
    caption : str
        The caption above the table.

    Examples
    --------
    >>> df = pd.DataFrame({"controller": ["Bang-bang"], "n_fish": [10], "deaths": [1], "rmse_pct": [17.304],
    ...                    "food_g": [3426.6], "final_weight_g": [438.2], "failed_solves": [0]})
    >>> html = summary_table(df, "demo", "Default setting").to_html()
    >>> "RMSE [%]" in html and "17.30" in html and "3,426.6" in html
    True
    """
    from ..style import table

    return table(summary, uuid, columns={"rmse_pct": "d2", "food_g": "d1", "final_weight_g": "d1"},
                 headers={c: HEADERS[c] for c in summary.columns if c in HEADERS}, caption=caption)


def numbers(grid: dict, runs) -> dict:
    """The numbers the page's prose cites: the grid's axes and what chosen seasons of it show.

    Parameters
    ----------
    grid : dict
        :func:`fishlib.explorer.precompute_grid` of ``runs``: the grid's axes and stored seasons.
    runs : fishlib.explorer.grid.GridRuns
        :func:`fishlib.explorer.run_grid`: the grid's seasons, counted for the settings and seasons numbers.

    Examples
    --------
    >>> from fishlib.explorer import precompute_grid, run_grid
    >>> runs = run_grid()  # doctest: +SKIP
    >>> numbers(precompute_grid(runs), runs)["explorer_n_settings"]  # doctest: +SKIP
    28
    """
    from ..explorer import default_indices, grid_run, spike_index
    from ..params import Params

    d = default_indices(grid)
    severe = spike_index(grid, 1, d["day"])
    late = spike_index(grid, 1, len(grid["spike_days"]) - 1)
    high = len(grid["levels"]) - 1

    def run(controller, spike, fish=d["fish"], level=d["level"]):
        return grid_run(grid, controller, level, spike, fish)

    out = {f"explorer_level{k}": v for k, v in enumerate(grid["levels"])}
    for k, (h, k1) in enumerate(zip(grid["spike_heights"], grid["spike_k1"])):
        out[f"explorer_height{k}"], out[f"explorer_k1_{k}"] = h, k1
    out.update({f"explorer_day{k}": v for k, v in enumerate(grid["spike_days"])})
    for k, v in enumerate(grid["n_fish"]):
        out[f"explorer_fish{k}"] = v
        out[f"explorer_paper_deaths{k}"] = run("Bang-bang", d["spike"], k)["s"]["deaths"]
        out[f"explorer_severe_left{k}"] = v - run("Bang-bang", severe, k)["s"]["deaths"]
    jump = run("Bang-bang", severe)["jump"]
    uia_crit = Params().UIA_crit
    out.update(explorer_n_settings=len(runs.levels) * len(runs.spikes) * len(runs.n_fish),
               explorer_n_seasons=runs.n_simulated,
               explorer_jump_before=jump["w_before"], explorer_jump_after=jump["w_after"],
               explorer_ql_severe_rmse=run("Q-learning", severe)["s"]["rmse_pct"],
               explorer_bb_severe_rmse=run("Bang-bang", severe)["s"]["rmse_pct"],
               explorer_ql_severe_weight=run("Q-learning", severe)["s"]["final_weight_g"],
               explorer_late_weight=run("Bang-bang", late)["s"]["final_weight_g"],
               explorer_ref_final=grid["reference"][-1],
               explorer_high_rmse=run("Bang-bang", 0, level=high)["s"]["rmse_pct"],
               explorer_mpc2_rmse=run("MPC2", 0, level=high)["s"]["rmse_pct"],
               explorer_level1_ratio=grid["levels"][1] / uia_crit, explorer_uia_crit=uia_crit)
    return out
