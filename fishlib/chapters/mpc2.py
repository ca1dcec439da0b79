"""The MPC² chapter's numbers and tables: defaults, first cut, target sweep, smoothing, retry.

Each function returns what one part of ``book/mpc2.ipynb`` prints or cites; :func:`numbers`
gathers the values its prose glues.
"""
from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

#: "Feeds fully": f above this (the solver stops within its tolerance of the bound f = 1).
F_FULL = 0.999
#: What the paper does not give and why we chose it, per input (the defaults table).
WHY = {"f": "as MPC¹", "T": "pond mean = $T_{opt}$ of the Cases; $T_{min}$ to a warm pond",
       "DO": "common aeration set point; critical value to near saturation",
       "UIA": "half of, and never above, UIA$_{crit}$"}
_UNITS = {"f": "", "T": " °C", "DO": " mg/L", "UIA": " mg/L"}
#: The sweep of targets and bounds (Case 3, ten fish): label -> MPC2 options.
SWEEP_VARIANTS = {
    "default": {},
    "T_d = 28 °C": dict(targets={"T": 28.0}),
    "T_d = 31.5 °C": dict(targets={"T": 31.5}),
    "T rate 0.25 °C/day": dict(rates={"T": 0.25}),
    "DO_d = 2 mg/L": dict(targets={"DO": 2.0}),
    "UIA_d = 0.05 mg/L": dict(targets={"UIA": 0.05}),
    "UIA bounds [0, 0.7]": dict(bounds={"UIA": (0.0, 0.7)}),
    "λ1 = 0.01": dict(lams=(0.01, 0.2, 0.5, 0.5)),
}
#: The smoothing width of the fmin/fmax kinks measured in the chapter.
SMOOTH_EPS = 1e-3


def defaults_table() -> str:
    """MPC²'s targets, bounds and rate limits, read from :mod:`fishlib.controllers.mpc`, as a MyST table.

    Examples
    --------
    >>> md = defaults_table()
    >>> md.startswith(":::{table}") and "| $T$ | 29.7 °C |" in md
    True
    """
    from ..controllers.mpc import MPC2_BOUNDS, MPC2_RATES, MPC2_TARGETS

    rows = []
    for k in ("f", "T", "DO", "UIA"):
        lo, hi = MPC2_BOUNDS[k]
        u = _UNITS[k]
        target = f"{MPC2_TARGETS[k]:g}{u}" if k in MPC2_TARGETS else "—"
        rate = f"{MPC2_RATES[k]:g}{u}" if MPC2_RATES[k] is not None else "none"
        label = {"f": "$f$", "T": "$T$"}.get(k, k)
        rows.append(f"| {label} | {target} | [{lo:g}, {hi:g}]{u} | {rate} | {WHY[k]} |")
    return (":::{table} MPC²'s defaults where the paper is silent.\n:name: tab-mpc2-defaults\n:align: left\n\n"
            "| input | target | bounds | rate limit per day | why |\n|---|---|---|---|---|\n"
            + "\n".join(rows) + "\n:::\n")


def first_cut(result, f_full: float = F_FULL) -> dict:
    """The first day a season feeds less than ``f_full``, and the tracking error that morning.

    Parameters
    ----------
    result : fishlib.simulate.Result
        A season.
    f_full : float
        The ration counted as full, in (0, 1].

    Returns
    -------
    dict
        ``day`` (int; None if the season never cuts), ``all_full_before`` (bool) and
        ``e_pct`` (relative error of the mean weight that morning, %).

    Examples
    --------
    >>> import fishlib as fl
    >>> from fishlib.controllers import BangBang
    >>> x = first_cut(fl.simulate(fl.case(1), BangBang()))
    >>> x["day"], x["all_full_before"], x["e_pct"] > 0
    (135, True, True)
    """
    from ..checks import check_instance, check_real
    from ..simulate import Result

    check_instance("result", result, Result)
    f_full = check_real("f_full", f_full, 0.0, 1.0, lo_open=True)
    t = result.trajectory
    cut = np.flatnonzero(t.f.to_numpy() < f_full)
    if not len(cut):
        return dict(day=None, all_full_before=True, e_pct=float("nan"))
    i = int(cut[0])
    return dict(day=int(t.day.iloc[i]), all_full_before=bool((t.f.iloc[:i] >= f_full).all()),
                e_pct=float(100 * (t.weight_g.iloc[i] - t.reference_g.iloc[i]) / t.reference_g.iloc[i]))


def numbers(table: pd.DataFrame, results: dict) -> dict:
    """The values the chapter's prose cites, keyed by their glue names (formatted strings).

    ``table`` and ``results`` are ``run_table({"MPC2": MPC2}, runs=((3, 10), (3, 25)))``;
    MPC¹'s Case 3 season is run here for the comparison in the text.

    Parameters
    ----------
    table : DataFrame
        :func:`fishlib.results.run_table`'s table of MPC²'s Case 3 runs with 10 and 25 fish.
    results : dict
        Its results: (case, controller, n_fish) -> :class:`fishlib.simulate.Result`.

    Examples
    --------
    >>> from fishlib.controllers import MPC2
    >>> from fishlib.results import run_table
    >>> table, results = run_table({"MPC2": MPC2}, runs=((3, 10), (3, 25)), progress=False)  # doctest: +SKIP
    >>> numbers(table, results)["mpc2_first_cut_10"]  # doctest: +SKIP
    '84'
    """
    from .. import case
    from ..controllers import MPC1, MPC2
    from ..controllers.mpc import MPC2_RATES, MPC2_TARGETS
    from ..results import paper_table, run_table

    out = {"mpc2_lams": ", ".join(f"{x:g}" for x in MPC2().lams), "mpc2_f_full": f"{F_FULL:g}"}
    for (_, _, n), r in results.items():
        x = first_cut(r)
        if not x["all_full_before"]:  # the prose says "fully until"
            raise RuntimeError(f"MPC2 with {n} fish cuts the ration before day {x['day']} and feeds fully again")
        out[f"mpc2_first_cut_{n}"] = f"{x['day']}"
        out[f"mpc2_first_cut_e_{n}"] = f"{x['e_pct']:+.1f}"
    c3 = case(3)
    out.update(mpc2_spike=f"{c3.UIA.max():.2f}", mpc2_do_start=f"{c3.DO[0]:g}",
               mpc2_do_target=f"{MPC2_TARGETS['DO']:g}", mpc2_do_rate=f"{MPC2_RATES['DO']:g}",
               mpc2_uia_target=f"{MPC2_TARGETS['UIA']:g}",
               mpc2_uia_wide=f"{SWEEP_VARIANTS['UIA bounds [0, 0.7]']['bounds']['UIA'][1]:g}")
    t1, _ = run_table({"MPC1": MPC1}, runs=((3, 10),), progress=False)
    out.update(mpc2_mpc1_rmse=f"{t1.rmse_pct.iloc[0]:.1f}", mpc2_mpc1_food=f"{t1.food_g.iloc[0]:.0f}")
    m = table.merge(paper_table(3), on=["case", "controller", "n_fish"], suffixes=("", "_p"))
    out["mpc2_food_dev_max"] = f"{100 * ((m.food_g - m.food_g_p).abs() / m.food_g_p).max():.1f}"
    out["mpc2_rmse_10"] = f"{table[table.n_fish == 10].rmse_pct.iloc[0]:.1f}"
    return out


def figure(results: dict, n: int):
    """Fig. 7 of the paper: MPC²'s Case 3 season with ``n`` fish, the uncontrolled water in grey.

    Parameters
    ----------
    results : dict
        :func:`fishlib.results.run_table`'s results holding ``("Case 3", "MPC2", n)``.
    n : int
        The number of fish of the season shown (10 or 25, a run of ``results``).

    Examples
    --------
    >>> fig = figure(results, 10)  # doctest: +SKIP
    """
    from .. import case
    from ..plots import closed_loop_grid

    fig = closed_loop_grid(results[("Case 3", "MPC2", n)], water=True, uncontrolled=case(3, n_fish=n),
                           title=f"MPC², Case 3, {n} fish")
    fig.axes[4].set_ylim(0, 0.1)  # the day-75 spike would flatten the controlled UIA
    return fig


def target_sweep() -> pd.DataFrame:
    """One MPC² choice changed at a time (:data:`SWEEP_VARIANTS`), Case 3 with ten fish.

    Examples
    --------
    >>> target_sweep().variant.tolist()[:2]  # doctest: +SKIP
    ['default', 'T_d = 28 °C']
    """
    from .. import case
    from ..controllers import MPC2
    from ..studies import controller_sweep

    sweep, _ = controller_sweep(case(3), {label: (lambda kw=kw: MPC2(**kw)) for label, kw in SWEEP_VARIANTS.items()})
    return sweep.rename(columns={"failed_solves": "failed"})[
        ["variant", "deaths", "failed", "rmse_pct", "food_g", "T_mean", "DO_mean", "UIA_max"]]


def smoothing_error(eps: float = SMOOTH_EPS) -> float:
    """Largest gap between the smoothed and the exact σ(DO) on DO in [0, 3] mg/L.

    Parameters
    ----------
    eps : float, optional
        The smoothing width of the fmin/fmax kinks, mg/L (> 0; default :data:`SMOOTH_EPS`, 1e-3).

    Examples
    --------
    >>> round(smoothing_error(1e-3), 6)
    0.0005
    """
    import casadi as ca

    from .. import model
    from ..checks import check_real
    from ..controllers.mpc import smooth_ops
    from ..params import Params

    eps = check_real("eps", eps, 0.0, lo_open=True)
    p = Params.for_cases()
    x = ca.SX.sym("DO")
    smooth_sigma = ca.Function("s", [x], [model.sigma(x, p, smooth_ops(eps))])
    grid = np.linspace(0, 3, 3001)
    return float(np.max(np.abs(np.asarray(smooth_sigma(grid)).ravel() - model.sigma(grid, p))))


def smoothing_study(eps: float = SMOOTH_EPS, n_days: int = 120) -> pd.DataFrame:
    """Both solvers, exact and smoothed kinks, default bounds and DO targeted at its kink (Case 3, 10 fish).

    Parameters
    ----------
    eps : float, optional
        The smoothing width of the smoothed runs (> 0; default :data:`SMOOTH_EPS`).
    n_days : int, optional
        The first days of Case 3 run (1 to the season's length; default 120).

    Examples
    --------
    >>> smoothing_study(n_days=3)[["setting", "solver", "failed"]].values.tolist()[:2]
    [['default bounds', 'sqpmethod', 0], ['default bounds', 'sqpmethod', 0]]
    """
    from ..checks import check_int, check_real
    eps = check_real("eps", eps, 0.0, 1.0, lo_open=True)
    n_days = check_int("n_days", n_days, 1, 336)
    from .. import case, simulate
    from ..controllers import MPC2

    short = case(3).first_days(n_days)
    kink = dict(bounds={"DO": (0.3, 8.0)}, targets={"DO": 1.0})
    rows = []
    for setting, kw in (("default bounds", {}), ("DO_d at the kink", kink)):
        for solver in ("sqpmethod", "ipopt"):
            for smooth in (None, eps):
                m = MPC2(solver=solver, smooth=smooth, **kw)
                r = simulate(short, m)
                st = m.solve_stats()
                rows.append({"setting": setting, "solver": solver, "smooth": smooth, "failed": r.summary["failed_solves"],
                             "iter median": st.iterations.median(), "iter max": st.iterations.max(),
                             "rmse_pct": r.summary["rmse_pct"], "food_g": r.summary["food_g"]})
    return pd.DataFrame(rows)


def retry_study(n_days: int = 60, horizon: int = 10) -> pd.DataFrame:
    """The SQP alone, with its IPOPT retry, and IPOPT alone: Case 1, one fish, a long horizon.

    Parameters
    ----------
    n_days : int, optional
        The first days of Case 1 run (1 to the season's length; default 60).
    horizon : int, optional
        MPC²'s prediction horizon, days (>= 1; default 10, longer than the chapter's default).

    Examples
    --------
    >>> retry_study(n_days=3, horizon=3)["failed"].tolist()
    [0, 0, 0]
    """
    from .. import case, simulate
    from ..controllers import MPC2
    from ..controllers.mpc import SolverFailureWarning

    first = case(1, n_fish=1).first_days(n_days)
    rows = {}
    for label, kw in (("SQP alone", dict(retry=False)), ("SQP + IPOPT retry", {}),
                      ("IPOPT alone", dict(solver="ipopt", retry=False))):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SolverFailureWarning)  # the SQP alone fails on purpose here
            m = MPC2(horizon=horizon, **kw)
            r = simulate(first, m)
        rows[label] = {"failed": r.summary["failed_solves"], "iter median": m.solve_stats().iterations.median(),
                       "rmse_pct": r.summary["rmse_pct"], "food_g": r.summary["food_g"]}
    return pd.DataFrame.from_dict(rows, orient="index")


def solver_numbers(eps: float, err: float, retry: pd.DataFrame) -> dict:
    """The glue values of the solver sections, from :func:`smoothing_error` and :func:`retry_study`.

    Parameters
    ----------
    eps : float
        The smoothing width measured (:data:`SMOOTH_EPS`).
    err : float
        :func:`smoothing_error` at ``eps`` (the largest σ(DO) gap, dimensionless).
    retry : DataFrame
        :func:`retry_study`: rows ``"SQP alone"``, ``"SQP + IPOPT retry"``, ``"IPOPT alone"``.

    Examples
    --------
    >>> retry = pd.DataFrame({"failed": [48, 0, 0], "iter median": [30.0, 4.0, 4.0], "rmse_pct": [21.3, 0.286, 0.286]},
    ...                      index=["SQP alone", "SQP + IPOPT retry", "IPOPT alone"])
    >>> x = solver_numbers(1e-3, 5e-4, retry)
    >>> x["mpc2_sqp_alone_failed"], x["mpc2_retry_rmse"], x["mpc2_smooth_err"]
    (48, '0.29', '5.0e-04')
    """
    from ..controllers.mpc import MPC2_SQP_MAX_ITER

    return {"mpc2_smooth_err": f"{err:.1e}", "mpc2_smooth_eps": f"{eps:g}", "mpc2_sqp_cap": MPC2_SQP_MAX_ITER,
            "mpc2_ipopt_iter": f"{retry.loc['IPOPT alone', 'iter median']:g}",
            "mpc2_sqp_alone_failed": int(retry.loc["SQP alone", "failed"]),
            "mpc2_retry_failed": int(retry.loc["SQP + IPOPT retry", "failed"]),
            "mpc2_sqp_alone_rmse": f"{retry.loc['SQP alone', 'rmse_pct']:.2f}",
            "mpc2_retry_rmse": f"{retry.loc['SQP + IPOPT retry', 'rmse_pct']:.2f}",
            "mpc2_ipopt_rmse": f"{retry.loc['IPOPT alone', 'rmse_pct']:.2f}"}
