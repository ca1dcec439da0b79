"""Call every public entry point of fishlib with bad inputs and classify what happens (issue 17, item 7).

Usage: ``python tools/probe_inputs.py [--limit SECONDS] [--only SUBSTRING ...] [--verbose]``
(``--only`` may be given several times: an entry point is probed if its name contains any).

What is probed: every public function and class defined in ``fishlib`` and its submodules
(walked with ``pkgutil``), and the public methods of each class that the probe can build.
Each entry point is first called with good arguments (its defaults, else a good value for
the parameter's name from :data:`GOOD`, else a per-entry override in :data:`OVERRIDES`);
if that baseline fails or takes longer than the time limit, the entry point is listed as
skipped and not probed. Then one parameter at a time is replaced by a bad value chosen by
the good value's type:

* numbers: NaN, inf, a bool, a string, a float for an int, a negative number where the
  name says the quantity is positive (:data:`POSITIVE`);
* bools: a string and the integer 2; strings: an unknown string and a number;
* sequences and arrays: empty, one element short, NaN inside, a string;
* dicts: a string and a dict with an unknown key; other objects: a string and a number;
* paths: a missing file and a file of garbage;

and every entry point is called once more with an unknown keyword argument.

Each bad call is classified:

* ``clear``: a ValueError or TypeError whose message names the argument (for files, an
  error naming the file counts too);
* ``wrong type``: any other exception, or a ValueError/TypeError that does not name it;
* ``silent``: it returned normally although the input is invalid;
* ``propagated`` (reported, not counted as silent): a NaN or inf given to an argument that
  the function's docstring declares unchecked (the docstring says "unchecked" and names
  the argument as ````arg````), and the answer is not a number where the input was not:
  a NaN input gives NaN (at the same position for "NaN inside" when the output has the
  input's shape), an inf input gives NaN or inf. This is IEEE propagation through a
  vectorised kernel (the RK4 states of fishlib.model). A kernel that turns the NaN into a
  number (``max(nan, 0) = 0``) is still ``silent``;
* ``documented`` (reported, not counted as silent): a value the probe would call invalid
  but that the function documents as valid; each case is listed in :data:`DOCUMENTED`
  with a phrase that must appear in the function's docstring (if the phrase is gone, the
  case is silent again);
* ``slow``: it did not finish within the time limit (not counted either way).

Rules of the bad values (each a decision, see the notes of issue 17, item 7):

* ``one short`` is generated only when another argument of the same call is a sequence
  of the same length (the two must agree); a lone sequence one element shorter is just
  another valid input (e.g. a shorter list of feeding levels).
* free-text labels (:data:`LABELS`: ``name``, ``title``, ``label``, ``desc``) get no
  ``unknown string``: any string is a valid label; a number still is a bad value.
* an unknown keyword: a TypeError raised by Python's own argument binding (no fishlib frame
  in the traceback, e.g. "takes no arguments", "unexpected keyword argument") is clear. A
  function with ``**kwargs`` that accepts it, forwards it and never rejects it is silent:
  the keyword was ignored.
* :data:`CHECKERS`: functions whose job is to raise on a bad value and whose message names
  the quantity they are told (their ``name`` argument) rather than their own parameter.
  An entry ``(name parameter, checked parameters)`` limits that to the checked value(s)
  (``fishlib.checks``): a bad ``name`` or bad bounds (``lo``, ``hi``, ``n``, ``choices``...) are
  the caller's bug, and the checker's error must name that parameter itself.

The counts are printed overall and per file. Deterministic (fixed seeds, sorted order);
caching is off (``FISHLIB_CACHE_DIR`` unset), progress bars are off, the C-level stderr of
CasADi is silenced. It prints the counts and every non-clear case, grouped by file.
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import inspect
import os
import pkgutil
import signal
import sys
import tempfile
import time
import warnings
from collections import defaultdict
from pathlib import Path

os.environ.pop("FISHLIB_CACHE_DIR", None)
os.environ["FISHLIB_PROGRESS"] = "off"
os.environ.setdefault("MPLBACKEND", "Agg")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402

import fishlib  # noqa: E402

#: Entry points not probed: they write the repository's files, start servers or read stdin.
NOT_PROBED = {
    "fishlib.estimation.write_calibration": "writes data/calibrated_parameters.csv by default",
    "fishlib.robustness.main": "the CLI: runs the whole study",
    "fishlib.cache.main": "the CLI: clears the cache directory",
    "fishlib.cache.clear_if_changed": "deletes its outputs",
    "fishlib.explorer.live.live_explorer": "needs a kernel",
    "fishlib.explorer.live.LiveExplorer": "needs a kernel",
}
#: Plain records: built by fishlib itself every day (unchecked for speed), checked where consumed
#: (e.g. simulate checks a controller's Decision); and the argument checkers themselves.
RECORDS = {"fishlib.controllers.base.Observation", "fishlib.controllers.base.Decision",
           "fishlib.controllers.mpc.SolveRecord", "fishlib.model.WaterFactors", "fishlib.results.RunKey",
           "fishlib.controllers.qlearning.agent.Job", "fishlib.explorer.grid.GridRuns", "fishlib.simulate.Result"}

#: Names of parameters whose value must be positive (a negative one is invalid).
POSITIVE = {"n", "n_fish", "n_days", "days", "horizon", "episodes", "k", "every", "w0", "w", "xi", "n_alive",
            "R", "lam", "dpi", "eps", "rel", "cv0", "s2", "span", "points", "refits", "n_boot", "DO", "UIA",
            "f", "target_g", "xtol", "p0", "r", "forget", "period", "num_envs", "n_envs", "n_plants", "dt_days",
            "width", "height", "window", "ncols", "n_participants", "k1_percent", "total_ammonia", "pH",
            "spike_day", "spike_height", "uia_level", "level", "chunksize", "workers", "max_tries", "substeps",
            "dt", "mornings", "biomass_start", "font_pt", "figure_px", "displayed_px", "T_sd", "DO_mean",
            "DO_cv", "UIA_mean", "UIA_cv", "alive", "weight", "reference", "phi", "day", "last_fit_day",
            "target_day", "n_error", "error_range", "n_time", "alpha", "gamma", "below", "threshold"}

#: Parameters that are free-text labels: any string is valid.
LABELS = {"name", "title", "label", "desc"}

#: Argument checkers: (qualified name) -> the parameter whose value their errors name.
CHECKERS = {"fishlib.model.check_finite": "name"}   # extended by the checks block below

UNKNOWN_KW = "probe_unknown_keyword"

#: Bad values the function documents as valid: (entry, argument, label) -> a phrase of its docstring.
DOCUMENTED = {
    ("fishlib.model.individual_rate", "w", "negative"): "Negative weights are treated as zero",
    ("fishlib.model.biomass_rate", "xi", "negative"): "a negative biomass counts as 0 g",
    ("fishlib.measurement.Sampling.cv", "day", "float for int"): "``day`` may be fractional",
    ("fishlib.regression.number", "x", "NaN"): "NaN prints ``nan``",
    ("fishlib.regression.number", "x", "inf"): "infinities ``inf``/``-inf``",
    ("fishlib.regression.numbers", "values", "NaN inside"): "NaN prints ``nan``",
    ("fishlib.regression.numbers", "values", "empty"): "An empty sequence gives the empty text",
    ("fishlib.regression.frame", "na_rep", "unknown string"): "a missing value prints ``na_rep``",
    ("fishlib.style.table", "uuid", "unknown string"): "The HTML id; by default one derived from the content",
    ("fishlib.explorer.core.survivor_text", "controller", "unknown string"): "any non-empty label",
    ("fishlib.studies.controller_sweep", "key", "unknown string"): "``key`` names the table's label column",
    ("fishlib.sweep.save_study", "path", "garbage file"): "A file already at ``path`` is replaced",
    ("fishlib.sweep.save_study", "info", "unknown key"): "``info`` is free metadata: any keys",
    ("fishlib.controllers.qlearning.grid.Grid", "pop_edges", "empty"): "Empty ``pop_edges`` give one population cell",
    ("fishlib.plots.closed_loop_grid", "title", "string for optional object"): "The figure's title: any text",
    ("fishlib.plots.tracking_and_feeding", "title", "string for optional object"): "The figure's title: any text",
    ("fishlib.plots.paired_intervals", "label", "string for optional object"): "``label`` is the x label: any text",
    ("fishlib.plots.estimate_history", "ylabel", "unknown string"): "legend entry: any text",
    ("fishlib.plots.holdout_prediction", "holdout", "unknown key"): "other keys are ignored",
    ("fishlib.plots.lambda_sweep", "bangbang", "unknown key"): "other keys are ignored",
    ("fishlib.plots.lambda_sweep", "paper_mpc1", "unknown key"): "other keys are ignored",
    ("fishlib.plots.lambda_sweep", "paper_bangbang", "unknown key"): "other keys are ignored",
    ("fishlib.plots.profile_likelihoods", "bootstrap", "NaN inside"): "rows with a NaN are dropped",
}



class Timeout(BaseException):  # not an Exception: fishlib code that catches Exception must not swallow it
    """The call took longer than the probe's time limit."""


def _alarm(signum, frame):
    raise Timeout


class Missing:
    """No good value is known for a parameter."""


def good_values():
    """Good arguments by parameter name (built once; cheap objects only)."""
    from fishlib import Params, case, simulate
    from fishlib.controllers import BangBang
    from fishlib.model import water_factors

    sc = case(1).first_days(5)
    result = simulate(sc, BangBang())
    tmp = Path(tempfile.mkdtemp(prefix="probe_inputs_"))
    g = {
        "scenario": sc, "params": Params.for_cases(), "plant": Params.for_cases(), "default": Params.for_cases(),
        "base": None, "controller": BangBang(), "result": result, "number": 1, "case_number": 1, "n": 3,
        "days": np.arange(1, 6), "phi": 0.9, "rng": np.random.default_rng(0), "kind": "profile",
        "profile": {"T": [25.0, 26.0, 27.0], "DO": [5.0, 5.0, 5.0], "UIA": [0.0, 0.0, 0.0]}, "index": 0,
        "horizon": 3, "today": {"T": 28.0, "DO": 6.0, "UIA": 0.02}, "T": 29.7, "DO": 5.0, "UIA": 0.04,
        "pH": 8.0, "f": 1.0, "w": 6.24, "xi": 62.4, "n_alive": 10, "w0": 6.24, "total_ammonia": 0.8,
        "k1_percent": 10.0, "weight": [1.1, 0.9], "reference": [1.0, 1.0], "R": 0.1, "alive": [10, 10],
        "biomass_start": 100.0, "biomass_end": 110.0, "lam": 0.002, "carry": 0.0, "ss": np.random.SeedSequence(0),
        "water": water_factors(29.7, 5.0, 0.04, Params.for_cases()), "eps": 0.1, "x": [1.0, 2.0, 3.0],
        "jump": dict(day=100, before=10, after=1, w_before=105.66, w_after=391.93), "uia_level": 0.035,
        "spike_day": 75, "spike_height": 0.5, "spike_heights": (0.5,), "spike_days": (30,), "name": "x",
        "value": 1.0, "font_pt": 10.0, "dpi": 100.0, "figure_px": 800.0, "displayed_px": 784.0,
        "k1": 10.0, "path": None, "levels": [0.1, 1.0], "feed_levels": [0.1, 1.0], "rate": lambda x: -x,
        "distribution": "calibration", "width": 3, "height": 0.6, "day": 1, "tmp": tmp,
    }
    return g


#: Per-entry good arguments where the name alone is not enough (qualified name -> kwargs).
def overrides(g):
    from fishlib import Params
    from fishlib.controllers import BangBang
    from fishlib.scenarios import case

    sc = g["scenario"]
    return {
        "fishlib.model.step_day_water": {"water": g["water"]},
        "fishlib.model.rk4": {"rate": lambda x: -x, "x": 1.0},
        "fishlib.model.check_finite": {"name": "biomass", "value": 1.0},
        "fishlib.model.simulate_open_loop": {"f": np.ones(3), "T": np.full(3, 29.7), "DO": np.full(3, 5.0),
                                             "UIA": np.full(3, 0.04)},
        "fishlib.scenarios.Scenario": {"name": "s", "T": sc.T, "DO": sc.DO, "UIA": sc.UIA,
                                       "reference": sc.reference},
        "fishlib.scenarios.case_uia": {"number": 3, "days": np.arange(1, 101)},
        "fishlib.simulate.Result": {"scenario": sc, "controller": "x", "trajectory": g["result"].trajectory,
                                    "summary": dict(g["result"].summary)},
        "fishlib.simulate.simulate": {"scenario": sc, "controller": BangBang()},
        "fishlib.simulate.children": {"ss": np.random.SeedSequence(0), "n": 2},
        "fishlib.controllers.base.Observation": dict(day=1, index=0, weight_g=6.24, biomass_g=62.4, alive=10,
                                                     T=29.7, DO=2.0, UIA=0.04, reference_g=5.57),
        "fishlib.controllers.base.Decision": {"f": 0.5},
        "fishlib.controllers.policy.PolicyController": {"policy": lambda obs: 0},
        "fishlib.controllers.mpc.SolveRecord": dict(day=1, status="ok", return_status="x", iterations=1,
                                                    solve_time_s=0.0),
        "fishlib.rl.FishFeedingBatch": {"num_envs": 2},
        "fishlib.rl.observation_space": {"levels": np.array([0.1, 1.0])},
        "fishlib.rl.reward": {"weight": 1.1, "reference": 1.0, "f": 0.5, "lam": 0.002},
        "fishlib.rl.mean_reward": {"result": g["result"]},
        "fishlib.metrics.fcr": {"f": [1.0], "weight": [10.0], "alive": [10]},
        "fishlib.metrics.food_g": {"f": [1.0, 0.5], "weight": [10.0, 20.0]},
        "fishlib.metrics.stage_cost": {"weight": 1.1, "reference": 1.0, "f": 0.5},
        "fishlib.metrics.tracking_cost": {"f": [0.5, 0.0]},
        "fishlib.metrics.full_ration_runs": {"f": [1, 1, 0.5, 1]},
        "fishlib.metrics.longest_full_ration_run": {"f": [1, 1, 0.5, 1]},
        "fishlib.water.WaterModel": dict(T_mean=29.7, T_sd=2.0, DO_mean=9.6, DO_cv=0.1, UIA_mean=0.1, UIA_cv=0.5),
        "fishlib.water.ar1": {"n": 5},
        "fishlib.measurement.Sampling": {},
        "fishlib.explorer.core.setting_title": dict(uia_level=0.035, spike_day=75, spike_height=0.654, n_fish=10),
        "fishlib.explorer.core.survivor_text": {"controller": "PID"},
        "fishlib.explorer.core.make_controller": {"name": "PID"},
        "fishlib.explorer.core.sets_water": {"factory": BangBang},
        "fishlib.explorer.core.survivor_jump": {"result": g["result"]},
        "fishlib.explorer.grid.spike_index": {"grid": {"spike_days": [30, 75, 200]}, "height": 0, "day": 1},
        "fishlib.explorer.grid.spike_axis": {"spike_heights": (0.5, 1.0), "spike_days": (30, 75)},
        "fishlib.explorer.grid.default_indices": {"grid": {"levels": [0.035, 0.3], "spike_heights": [0.654, 1.0],
                                                           "spike_days": [30, 75, 200], "n_fish": [10, 25]}},
        "fishlib.explorer.grid.run_grid": dict(levels=(0.035,), spike_heights=(0.654,), spike_days=(75,),
                                               n_fish=(10,), controllers=("Bang-bang",), progress=False),
        "fishlib.data.load_reference": {"days": 30},
        "fishlib.plants.IndividualFish": {"params": Params.for_cases()},
        "fishlib.plants.PopulationPlant": {"params": Params.for_cases()},
        "fishlib.plants.step_day_scalar": {"xi": 62.4, "n_alive": 10},
        "fishlib.plants.box_plants": {"n": 2},
        "fishlib.plants.gaussian_plants": {"n": 2, "names": ("h",), "mean": [0.8], "cov": [[1e-4]]},
        "fishlib.plants.mean_weight": {"plant": _plant(sc)},
        "fishlib.plants.as_plant": {"plant": None, "default": Params.for_cases()},
        "fishlib.scenarios.spike_k1_window": {},
        "fishlib.scenarios.case": {"number": 1},
        "fishlib.controllers.qlearning.agent.QLearning": {"n_envs": 4},
        "fishlib.controllers.qlearning.training.row_max": {"X": np.ones((3, 2))},
        "fishlib.intuition.receding_horizon": {"scenario": case(1).first_days(10), "day": 3},
        "fishlib.intuition.p_only_pi_pid": {"scenario": g["scenario"]},
        "fishlib.intuition.pid_terms": {"result": g["result"]},
        "fishlib.results.first_cut_day": {"result": g["result"]},
        "fishlib.results.season": {"scenario": g["scenario"], "make": BangBang},
        "fishlib.results.paper_table": {"table": 2},
        "fishlib.results.run_table": {"controllers": {"Bang-bang": BangBang}, "runs": ((1, 10),),
                                      "progress": False},
        "fishlib.sweep.Setting": {},
        "fishlib.robustness.plants": {"n": 2},
        "fishlib.robustness.calibration_plants": {"n": 2},
        "fishlib.robustness.calibrated_box_plants": {"n": 2},
        "fishlib.robustness.bootstrap_ci": {"x": [1.0, 2.0, 3.0], "n_boot": 50},
        "fishlib.evidence.spike_scenario": {"width": 3, "height": 0.6},
        "fishlib.evidence.decisions_per_season": {},
        "fishlib.style.text_px": dict(font_pt=10.0, dpi=100.0, figure_px=800.0, displayed_px=784.0),
        **_physiology_joint_trials(g),
        **reach_overrides(g),
        **_rest(g),
    }


# physiology, joint_fit, trials
def _physiology_joint_trials(g):
    """Good arguments of fishlib.physiology, fishlib.joint_fit and fishlib.trials (one small fit: Acta Sci.)."""
    from fishlib import joint_fit as J
    from fishlib.physiology import Feed

    feed, fit = Feed.paper(), J.JointFit(datasets=("actasci_strains",), facts=False)
    shared = {"h_feed": 0.15, "m": 0.67, "n": 0.9, "k_min": 0.003, "T_min": 16.0, "T_opt": 31.0}
    theta = fit.start()
    grp = J.groups()[4]
    return {
        "fishlib.physiology.Feed": {"conversion": 1.089, "level": 1.0},
        "fishlib.physiology.ParamsFish": {"feed": feed},
        "fishlib.physiology.farm_fcr": {"feed": feed, "days": 28},
        "fishlib.physiology.fcr": {"feed_g": 150.0, "gain_g": 100.0},
        "fishlib.physiology.food_fed": {"f": 0.5, "w": 50.0, "feed": feed},
        "fishlib.physiology.maintenance_ration": {"w": 40.0, "T": 28.0, "feed": feed},
        "fishlib.physiology.physiology_checks": {"feed": feed, "seeds": 3},
        "fishlib.physiology.satiation_intake": {"w": 50.0, "feed": feed},
        "fishlib.physiology.starvation_death": {"weight": [70.0, 40.0], "peak": [100.0, 100.0], "fraction": 0.5},
        "fishlib.physiology.variable_water_finals": {"seeds": 3, "days": 28},
        "fishlib.joint_fit.Group": dict(dataset=grp.dataset, label=grp.label, T=grp.T, water=grp.water,
                                        ration=grp.ration, w0=grp.w0, days=grp.days, weights=grp.weights),
        "fishlib.joint_fit.JointFish": {"values": shared, "level": 0.8},
        "fishlib.joint_fit.JointFit": {"datasets": ("actasci_strains",), "facts": False},
        "fishlib.joint_fit.fit_scipy": {"fit": fit, "x0": theta, "max_nfev": 3},
        "fishlib.joint_fit.gauss_newton": {"fit": fit, "theta": theta},
        "fishlib.joint_fit.relative_rmse": {"fit": fit, "theta": theta},
        "fishlib.joint_fit.predict_dataset": {"dataset": "actasci_strains", "values": shared, "level": 0.8},
        "fishlib.joint_fit.season_T": {"day": np.arange(3.0), "t_warm": 84.0},
        "fishlib.joint_fit.simulate_group": {"g": grp, "values": shared, "level": 0.8},
        "fishlib.joint_fit.joint_table": {"fit": fit},
        "fishlib.joint_fit.leave_one_out": None,  # eight fits (about 90 s); its parts are probed
        "fishlib.joint_fit.write_joint": None,    # the four-dataset fit, then writes data/joint_parameters.csv
        "fishlib.trials.Trial": dict(dataset="bhujel2007", treatment="1%BW", T=25.0, ration=0.01, day0=0.0,
                                     w0=33.0, days=np.array([28.0, 56.0]), weights=np.array([35.0, 38.0])),
        "fishlib.trials.parse_ration": {"text": "3% BW/day"},
    }


def reach_overrides(g):
    """Good arguments of the entry points that need built inputs (tables, studies, figures, files).

    Each baseline is kept well under a second: one-month seasons, a few plants, tiny episode counts.
    """
    import matplotlib.figure
    import pandas as pd

    from fishlib import Params, case, simulate
    from fishlib.controllers import BangBang, Constant
    from fishlib.controllers.qlearning import QLearning
    from fishlib.estimation import GrowthFit, gauss_newton, growth_data
    from fishlib.explorer.grid import precompute_grid, run_grid
    from fishlib.intuition import p_only_pi_pid, pid_terms
    from fishlib.intuition import receding_horizon as plans_of
    from fishlib.plants import box_plants
    from fishlib.results import paper_table, run_table
    from fishlib.robustness import STUDY_PATH, paired_differences, summary_table
    from fishlib.sweep import Setting, save_study

    tmp = g["tmp"]
    month = case(1).first_days(30)
    ours, _ = run_table({"Bang-bang": BangBang}, runs=((1, 10),), progress=False)
    beside = __import__("fishlib.results", fromlist=["x"]).beside_paper(ours, table=2)
    t2, t3 = paper_table(2), paper_table(3)
    verdicts = __import__("fishlib.results", fromlist=["x"]).conclusions(t2, t3)
    agent = QLearning(n_envs=2).train(month, episodes=4, seed=0, progress=False)
    study = pd.DataFrame({"distribution": "box", "plant": [0, 1, 2, 0, 1, 2], "setting": "model error",
                          "controller": ["bang-bang"] * 3 + ["PID"] * 3,
                          "rmse_pct": [10.0, 12.0, 14.0, 11.0, 15.0, 16.0]})
    committed = pd.read_parquet(STUDY_PATH).head(3)
    study2 = pd.concat([study, study.assign(setting="weighed", rmse_pct=study.rmse_pct + 1.0)], ignore_index=True)
    study_path = save_study(study, tmp / "study.parquet", info={"seed": 0})
    fit = GrowthFit(data=growth_data().upto(84))
    theta = np.array([0.7585, 0.0574])
    gn = gauss_newton(fit, theta)
    runs = run_grid(levels=(0.035,), spike_heights=(0.654,), spike_days=(75,), n_fish=(10,),
                    controllers=("Bang-bang",), progress=False)
    grid = precompute_grid(runs)
    fig = matplotlib.figure.Figure(dpi=100)
    fig.subplots().set_title("t", fontsize=8)
    result = simulate(month, BangBang())
    variants = p_only_pi_pid(month)
    ref = pd.DataFrame({"day": [0, 1, 2], "weight_g": [6.0, 7.0, 8.0], "std_g": [1.0, 1.0, 1.0]})
    flat = {k: np.ones(30) for k in ("f", "T", "DO", "UIA")}
    oat = {name: (flat, np.linspace(6, 50, 31), np.full(31, 10))
           for name in ("Maximum case", "Time-varying f", "Time-varying T", "Time-varying DO", "Time-varying UIA")}
    hist = pd.DataFrame({"episodes": [256, 512], "greedy_return": [-3.0, -1.0], "greedy_rmse_pct": [20.0, 15.0],
                         "policy_error": [30, 0]})
    pop = pd.DataFrame({"day": [0, 1] * 2, "model": ["individual"] * 2 + ["population"] * 2,
                        "population": [1, 1, 10, 10], "mean_g": [6.0, 7.0, 6.0, 7.0],
                        "total_g": [6.0, 7.0, 60.0, 70.0], "alive": [1, 1, 10, 10]})
    prof = {n: pd.DataFrame({"value": [0.5, 1.0, 1.5], "delta": [4.0, 0.0, 4.0]}) for n in ("h", "k_min")}
    cell = {"food_g": 3480.0, "rmse_pct": 16.0}
    lam = pd.DataFrame({"lam": [1e-4, 1e-3, 1e-2], "food_g": [3400.0, 3000.0, 2000.0], "rmse_pct": [15.0, 16.0, 30.0]})
    return {
        # regression
        "fishlib.regression.number": {"x": 498.31, "sig": 3},
        "fishlib.regression.numbers": {"values": [498.3, 34.71], "sig": 3},
        "fishlib.regression.frame": {"df": pd.DataFrame({"case": ["a", "b"], "rmse_pct": [16.3445, 7.10586]}),
                                     "decimals": 2},
        "fishlib.regression.above": {"x": 0.15, "limit": 0.10},
        # results
        "fishlib.results.as_text": {"beside": beside},
        "fishlib.results.beside_paper": {"ours": ours, "table": 2},
        "fishlib.results.deviations": {"ours": ours, "table": 2},
        "fishlib.results.flagged": {"beside": beside},
        "fishlib.results.narrow": {"table": beside},
        "fishlib.results.three_way": {"reproduction": t2, "calibrated": t2.assign(rmse_pct=1.0), "table": 2},
        "fishlib.results.conclusions": {"table2": t2, "table3": t3},
        "fishlib.results.conclusions_beside": {"verdicts": {"paper": verdicts}},
        "fishlib.results.style_conclusions": {"beside": __import__("fishlib.results", fromlist=["x"])
                                              .conclusions_beside({"paper": verdicts})},
        "fishlib.results.variants_frame": {"trained": {"v": (ours, {}, {})}},
        "fishlib.results.train_tables": {"variants": {"g": {}}, "runs": ((1, 1),), "episodes": 2},
        "fishlib.results.trained_agents": {"specs": [(month, 2, 0, dict(n_envs=2))]},
        # robustness
        "fishlib.robustness.check_rows": {"df": committed, "rows": [0], "days": 30},
        "fishlib.robustness.summary_table": {"df": study, "metrics": ("rmse_pct",)},
        "fishlib.robustness.paired_differences": {"df": study, "metrics": ("rmse_pct",), "n_boot": 50},
        "fishlib.robustness.formatted_summary": {"summary": summary_table(study, metrics=("rmse_pct",)),
                                                 "metrics": ("rmse_pct",)},
        "fishlib.robustness.setting_differences": {"df": study2, "setting": "weighed", "against": "model error",
                                                   "n_boot": 50},
        "fishlib.robustness.best_feedback": {"df": study, "distribution": "box", "setting": "model error"},
        "fishlib.robustness.headline_texts": {"h": {"d": 0.1, "d_lo": -0.2, "d_hi": 0.3, "best_me": "PID"}},
        "fishlib.robustness.interval_text": {"mean": 0.1, "lo": -0.2, "hi": 0.3, "digits": 2},
        "fishlib.robustness.joint_plant": {"values": dict(zip(*__import__("fishlib.robustness", fromlist=["x"])
                                                              .calibration_moments()[:2]))},
        "fishlib.robustness.setting_controllers": {"setting": Setting(), "controllers": {"bang-bang": BangBang()}},
        "fishlib.robustness.run_distribution": {"scenario": month, "distribution": "nominal", "plants_": [month.params],
                                                "controllers": {"bang-bang": BangBang()}, "progress": False},
        "fishlib.chapters.conclusions.at": {"t": pd.DataFrame({"case": ["Case 1"], "controller": ["PID"],
                                                               "n_fish": [10], "rmse_pct": [2.5]}),
                                            "case": "Case 1", "controller": "PID", "n_fish": 10, "metric": "rmse_pct"},
        "fishlib.chapters.conclusions.weighing_sentences": {"h": {"mpc1_vs_bb_nw": -0.8, "mpc1_vs_bb_nw_lo": -1.0,
                                                                  "mpc1_vs_bb_nw_hi": -0.5}},
        # sweep, studies
        "fishlib.sweep.run_cell": {"scenario": month, "plant": month.params, "setting": Setting(),
                                   "controller": BangBang(), "seed": np.random.SeedSequence(0)},
        "fishlib.sweep.run_study": {"scenario": month, "plants": box_plants(2, seed=0),
                                    "controllers": {"Bang-bang": BangBang()}},
        "fishlib.sweep.save_study": {"df": study, "path": tmp / "saved.parquet", "info": {"seed": 0}},
        "fishlib.sweep.load_study": {"path": study_path},
        "fishlib.sweep.study_info": {"path": study_path},
        "fishlib.studies.controller_sweep": {"scenario": month, "variants": {"f=0.5": lambda: Constant(0.5)}},
        # style
        "fishlib.style.table": {"data": pd.DataFrame({"a": [1.234, 5.0]}), "uuid": "demo"},
        "fishlib.style.png_metadata": {"fig": fig},
        "fishlib.style.smallest_text_px": {"fig": fig, "displayed_px": 784.0},   # a float: any width
        # plots
        "fishlib.plots.calibration_fit": dict(days=[0, 10], mean=[6.0, 20.0], sd=[0.5, 2.0],
                                              calibrated=[6.0 + 1.4 * d for d in range(11)],
                                              printed=[6.0 + d for d in range(11)], residuals=[0.3]),
        "fishlib.plots.case_water": {"cases": {1: month}, "params": Params.for_cases()},
        "fishlib.plots.joint_predictions": {"predictions": pd.DataFrame(
            {"dataset": ["a", "a"], "measured_g": [5.0, 50.0], "predicted_g": [6.0, 45.0],
             "fit": ["joint fit", "left out"]})},
        "fishlib.plots.closed_loop_grid": {"results": result},
        "fishlib.plots.controllers_bars": {"tables": {"paper": pd.concat([t2, t3])}},
        "fishlib.plots.error_grids": {"bounds": {"uniform": [-0.5, 0.0, 0.5]}},
        "fishlib.plots.estimate_history": {"day": [1, 2, 3], "estimate": [1.0, 0.9, 0.8], "truth": 0.8},
        "fishlib.plots.greedy_policies": {"policies": {"all alive": ([-0.5, 0.0, 0.3], [1.0, 0.1])}},
        "fishlib.plots.growth_factors": {"params": {"paper": Params()}, "n": 20},
        "fishlib.plots.holdout_prediction": dict(days=[0, 10, 20], mean=[6.0, 9.5, 13.0], sd=[0.5, 1.0, 1.0],
                                                 holdout={"days": np.array([0, 10, 20]),
                                                          "prediction": np.array([6.0, 9.0, 12.0]),
                                                          "last_fit_day": 10}),
        "fishlib.plots.label_panel": {"ax": matplotlib.figure.Figure().subplots(), "column": "f"},
        "fishlib.plots.lambda_sweep": dict(sweep=lam, bangbang=cell, paper_mpc1=cell, paper_bangbang=cell,
                                           lam_saving=2e-3),
        "fishlib.plots.one_at_a_time": {"runs": oat},
        "fishlib.plots.paired_intervals": {"pdiff": paired_differences(study, metrics=("rmse_pct",), n_boot=50),
                                           "metric": "rmse_pct"},
        "fishlib.plots.pid_intuition": {"variants": variants, "terms": pid_terms(variants["PID"])},
        "fishlib.plots.population_check": {"runs": pop},
        "fishlib.plots.profile_likelihoods": dict(profiles=prof, theta=[1.0, 1.0], cov=np.eye(2) * 0.0625,
                                                  threshold=3.84, bootstrap=np.ones((5, 2))),
        "fishlib.plots.receding_horizon": dict(zip(("plans", "result"), plans_of(case(1).first_days(20), day=10))),
        "fishlib.plots.reference_growth": {"reference": ref, "measured": pd.DataFrame(
            {"day": [0, 2], "mean_weight_g": [6.0, 8.0], "std_weight_g": [1.0, 1.0]})},
        "fishlib.plots.reference_line": {"ax": matplotlib.figure.Figure().subplots(),
                                         "trajectory": pd.DataFrame({"day": [1, 2], "reference_g": [6.0, 7.0]})},
        "fishlib.plots.study_boxes": {"df": study, "metrics": ("rmse_pct",)},
        "fishlib.plots.tracking_and_feeding": {"results": result},
        "fishlib.plots.training_curves": {"histories": {"Case 1": hist}},
        "fishlib.plots.trajectory_line": {"ax": matplotlib.figure.Figure().subplots(), "column": "f",
                                          "trajectory": pd.DataFrame({"day": [1, 2], "f": [1.0, 0.1]})},
        # estimation
        "fishlib.estimation.GrowthData": {"days": np.array([0.0, 28.0, 56.0]), "mean": np.array([6.0, 20.0, 50.0]),
                                          "sd": np.array([0.5, 2.0, 4.0])},
        "fishlib.estimation.Calibration": {"fit": fit, "theta": theta, "gn": gn,
                                           "boot": np.array([[0.700, 0.047], [0.706, 0.049]])},
        "fishlib.estimation.bootstrap": {"fit": fit, "theta": theta, "s2": gn["s2"], "refits": 2},
        "fishlib.estimation.correlation": {"cov": np.array([[4.0, 1.0], [1.0, 1.0]]), "names": ["h", "k_min"]},
        "fishlib.estimation.fit_scipy": {"fit": fit, "x0": theta},
        "fishlib.estimation.gauss_newton": {"fit": fit, "theta": theta},
        "fishlib.estimation.identifiability": {
            "S": pd.DataFrame({"h": [5.8, 9.2], "k_min": [-0.22, -0.38]}, index=[28, 56]),
            "subsets": {"h": ("h",), "h, k_min": ("h", "k_min")}},
        "fishlib.estimation.profile": {"fit": fit, "theta": theta, "s2": gn["s2"], "name": "h", "points": 3},
        "fishlib.estimation.profile_interval": {"prof": pd.DataFrame({"value": [1.0, 2.0, 3.0, 4.0],
                                                                      "delta": [8.0, 0.0, 2.0, 6.0]}),
                                                "threshold": 4.0},
        "fishlib.estimation.save_calibration": {"table": __import__("fishlib.estimation", fromlist=["x"])
                                                .read_calibration(), "path": tmp / "cal.csv"},
        "fishlib.estimation.sensitivity": {"fit": fit, "theta": theta, "names": ("h", "k_min")},
        "fishlib.estimation.to_frame": {"cal": __import__("fishlib.estimation", fromlist=["x"]).Calibration(
            fit, theta, gn, np.array([[0.700, 0.047], [0.706, 0.049]]),
            holdout={"in_rmse_pct": 0.0, "out_rmse_pct": 7.6})},   # to_frame stores the hold-out errors
        # qlearning
        "fishlib.controllers.qlearning.inspection.q_table_frame": {"agent": agent},
        "fishlib.controllers.qlearning.training.stack_params": {"plants": [Params(), Params(h=0.4)], "n": 2},
        "fishlib.controllers.qlearning.inspection.td_example": {"agent": agent, "result": simulate(month, agent), "day": 5},
        "fishlib.controllers.qlearning.training.td_update": dict(Q=np.zeros((2, 2)), s=np.array([0]), a=np.array([1]),
                                                        r=np.array([-1.0]), s_next=np.array([1]),
                                                        done=np.array([True]), alpha=0.5, gamma=0.9),
        "fishlib.controllers.qlearning.agent.train_together": {
            "jobs": [__import__("fishlib.controllers.qlearning", fromlist=["x"]).Job(QLearning(n_envs=2), month, 2)]},
        # cache, atomic, data
        "fishlib.cache.atomic_write": {"path": tmp / "entry.bin", "data": b"x"},
        "fishlib.cache.cached": {"name": "probe", "config": {"n": 1}, "compute": lambda: 1},
        "fishlib.cache.cached_many": {"name": "probe", "configs": [{"n": 1}], "compute": lambda idx: [1 for _ in idx]},
        "fishlib.cache.entry_path": {"name": "probe", "config": {"n": 1}},
        "fishlib.cache.key": {"name": "probe", "config": {"n": 1}},
        "fishlib.cache.remove_stale_tmp": {"folder": tmp},
        "fishlib.atomic.fsync_dir": {"folder": tmp},
        "fishlib.atomic.remove_stale_in": {"folder": tmp},
        "fishlib.atomic.remove_stale_temps": {"target": tmp / "target.bin"},
        "fishlib.atomic.temp_file": {"target": tmp / "target.bin"},
        "fishlib.atomic.write_atomic": {"target": tmp / "target.bin", "write": b"x"},
        "fishlib.data.read_checked_csv": {"path": str(Path(fishlib.__file__).parent.parent / "data"
                                                      / "tilapia_growth_dampin2012.csv"), "columns": ("day",)},
        # explorer
        "fishlib.explorer.static.static_explorer_html": {"grid": grid},
        "fishlib.explorer.grid.grid_run": dict(grid=grid, controller="Bang-bang", level=0, spike=1, fish=0),
        "fishlib.explorer.grid.grid_summary": dict(grid=grid, level=0, spike=1),
        "fishlib.explorer.grid.precompute_grid": {"runs": runs},
    }


# calibration, assumptions, batching, evidence, results, robustness, style, simulate, base, mpc, model, plants, checks
_CHECKED = "probe_quantity"   # the checkers' name: distinctive, so a message naming it is not a coincidence
CHECKERS.update({f"fishlib.checks.{fn}": ("name", (arg,)) for fn, arg in (
    ("check_real", "value"), ("check_int", "value"), ("check_choice", "value"), ("check_bool", "value"),
    ("check_instance", "value"), ("check_seed", "value"), ("check_pair", "pair"), ("check_reals", "values"),
    ("check_keys", "given"), ("check_increasing", "values"), ("check_profile", "values"), ("check_each", "values"))})
DOCUMENTED.update({
    ("fishlib.robustness.headline_texts", "h", "unknown key"): "one text per number",
    ("fishlib.style.table", "caption", "string for optional object"): "The table's caption: any text",
    ("fishlib.farmer.load_agent", "path", "missing file"): "or None if it is not there",
    ("fishlib.style.table", "na_note", "unknown string"): "as :data:`MISSING`: any",
    **{(f"fishlib.checks.{fn}", "hi", "inf"): "A bound may be infinite"
       for fn in ("check_real", "check_int", "check_pair", "check_reals", "check_increasing")},
    ("fishlib.checks.check_instance", "what", "string for optional object"): "``what`` is any text",
    ("fishlib.checks.check_instance", "value", "unknown key"): "instance of ``cls`` is valid",
})


def _rest(g):
    """Good arguments of calibration, assumptions, batching, evidence, results, robustness, style, simulate,
    controllers.base/mpc, model, plants and checks (each well under a second)."""
    import pandas as pd

    from fishlib import Params, case, simulate
    from fishlib.controllers import MPC1, BangBang
    from fishlib.evidence import code_growth_params
    from fishlib.scenarios import CASE_WATER

    month = case(1).first_days(30)
    seasons = [case(1).first_days(3), case(3).first_days(3)]
    solver, kkt, tol_du, tol_pr = MPC1().lockstep_functions(Params.for_cases())
    t = g["result"].trajectory
    tables = pd.DataFrame([
        dict(table=1, case="Time-varying UIA", controller="open loop", n_fish=10, deaths_floor=0,
             deaths_accumulate=1, starved_floor=0, starved_accumulate=0, weight_g_floor=5000.0),
        dict(table=2, case="Case 3", controller="Bang-bang", n_fish=10, deaths_floor=1,
             deaths_accumulate=2, starved_floor=0, starved_accumulate=0, rmse_pct_floor=16.0,
             rmse_pct_accumulate=16.5, food_g_floor=3400.0, food_g_accumulate=3230.0)])
    long = pd.DataFrame({"reading": ["book", "code"], "case": ["Case 1", "Case 1"],
                         "controller": ["Bang-bang", "Bang-bang"], "n_fish": [10, 10], "rmse_pct": [16.34, 20.0]})
    n = _CHECKED
    return {
        "fishlib.calibration.first_reduced_feeding_day": {"water": CASE_WATER},
        "fishlib.calibration.full_ration_final_weight": {"water": CASE_WATER},
        "fishlib.calibration.calibrate_case_water_to_reference": dict(params=Params.calibrated(), lo=2.0, hi=3.0,
                                                                      tol=0.25),
        "fishlib.assumptions.starved_fish": dict(alive=list(t["alive"]), deaths=list(t["deaths"]),
                                                 UIA=list(t["UIA"]), params=Params.for_cases()),
        "fishlib.assumptions.deaths_rule_effect": {"tables": tables},
        "fishlib.assumptions.deaths_rule_tables": None,   # Tables 1-3 twice, MPC included (> 4 s); checked first
        "fishlib.batching.LockstepSolver": dict(solver=solver, kkt=kkt, n_participants=2, tol_du=tol_du,
                                                tol_pr=tol_pr),
        "fishlib.batching.run_lockstep": dict(jobs=[lambda c, sc=sc: simulate(sc, c) for sc in seasons],
                                              prototype=MPC1(), params=seasons[0].params),
        "fishlib.evidence.ration_effect": {"results": {("Case 1", "Bang-bang", 10): simulate(month, BangBang())}},
        "fishlib.evidence.readings_table": {"readings": {"book": (Params.for_cases(), CASE_WATER)}, "mpc2": False},
        "fishlib.evidence.side_by_side": {"long": long, "metric": "rmse_pct"},
        "fishlib.evidence.table1_readings": {"readings": {"code": (code_growth_params(Params()), Params())}},
        "fishlib.evidence.qlearning_with_code_settings": {"episodes": 2, "lams": (0.1,)},
        "fishlib.results.performance_table": {"controllers": {"Bang-bang": BangBang}, "qlearning": False},
        "fishlib.results.train_table": {"runs": ((1, 1),), "episodes": 2},
        "fishlib.results.calibrated_tables": None,   # MPC1 and MPC2 on the calibrated Cases (3 s); checked first
        "fishlib.results.book_tables": None,         # every table of the book (minutes); checked first
        "fishlib.robustness.run_robustness": dict(n_plants=1, mpc2_plants=0, episodes=2, days=5),
        "fishlib.plants.IndividualFish": {"params": Params.for_cases(growth="per_capita")},
        "fishlib.checks.check_real": {"name": n, "value": 0.5, "lo": 0.0, "hi": 1.0},
        "fishlib.checks.check_int": {"name": n, "value": 1, "lo": 0, "hi": 10},
        "fishlib.checks.check_choice": {"name": n, "value": "a", "choices": ("a", "b")},
        "fishlib.checks.check_bool": {"name": n, "value": True},
        "fishlib.checks.check_instance": {"name": n, "value": {}, "cls": dict},
        "fishlib.checks.check_seed": {"name": n, "value": 1},
        "fishlib.checks.check_pair": {"name": n, "pair": (1.0, 2.0), "lo": 0.0, "hi": 3.0},
        "fishlib.checks.check_reals": {"name": n, "values": [1.0], "n": 1, "lo": 0.0, "hi": 3.0},
        "fishlib.checks.check_keys": {"name": n, "given": {"a": 1}, "allowed": ("a",)},
        "fishlib.checks.check_increasing": {"name": n, "values": [1.0, 2.0], "lo": 0.0, "hi": 3.0},
        "fishlib.checks.check_profile": {"name": n, "values": [1.0, 2.0], "n": 2, "lo": 0.0},
        "fishlib.checks.check_each": {"name": n, "values": [1.0, 2.0], "check": fishlib.checks.check_real},
    }
# end calibration, assumptions, batching, evidence, results, robustness, style, simulate, base, mpc, model, plants,
# checks


def _plant(sc):
    from fishlib.plants import PopulationPlant

    p = PopulationPlant(sc.params)
    p.reset(sc)
    return p


#: Good arguments of methods, by (class qualified name, method) -> kwargs.
METHOD_ARGS = {
    ("fishlib.rl.FishFeedingEnv", "step"): {"action": 0},
    ("fishlib.rl.FishFeedingBatch", "step"): {"actions": np.array([0, 1])},
    ("fishlib.rl.FishFeedingBatch", "advance"): {"actions": np.array([0, 1])},
    ("fishlib.measurement.Sampling", "cv"): {"day": 1},
    ("fishlib.measurement.Sampling", "is_sampling_day"): {"index": 0},
    ("fishlib.scenarios.Scenario", "first_days"): {"days": 3},
    ("fishlib.scenarios.WaterProfile", "temperature"): {"day": np.array([1, 15])},
    ("fishlib.scenarios.WaterProfile", "oxygen"): {"day": np.array([1, 15])},
    ("fishlib.simulate.Result", "row"): {"keys": ("deaths",)},
    # physiology, joint_fit, trials
    ("fishlib.joint_fit.JointFit", "residuals"): {"theta": np.array([0.15, 0.67, 0.9, 0.003, 16.0, 31.0, 0.8])},
    ("fishlib.joint_fit.JointFit", "jacobian"): {"theta": np.array([0.15, 0.67, 0.9, 0.003, 16.0, 31.0, 0.8])},
    ("fishlib.joint_fit.JointFit", "predict"): {"theta": np.array([0.15, 0.67, 0.9, 0.003, 16.0, 31.0, 0.8])},
    ("fishlib.joint_fit.JointFit", "values"): {"theta": np.array([0.15, 0.67, 0.9, 0.003, 16.0, 31.0, 0.8])},
    ("fishlib.joint_fit.JointFit", "fit"): {"x0": np.array([0.15, 0.67, 0.9, 0.003, 16.0, 31.0, 0.8]),
                                            "fixed": {"h_feed": 0.15, "m": 0.67, "n": 0.9, "k_min": 0.003,
                                                      "T_min": 16.0, "T_opt": 31.0}},
    ("fishlib.physiology.ParamsFish", "rate"): {"w": 50.0, "f": 1.0, "T": 29.7, "DO": 9.6, "UIA": 0.1126},
    ("fishlib.physiology.ParamsFish", "satiation_intake"): {"w": 50.0, "T": 29.7},
    ("fishlib.joint_fit.JointFish", "rate"): {"w": 50.0, "f": 1.0, "T": 29.7, "DO": 9.6, "UIA": 0.1126},
    ("fishlib.joint_fit.JointFish", "satiation_intake"): {"w": 50.0, "T": 29.7},
    # end physiology, joint_fit, trials
    # one NLP handed in by an MPC1 in a lockstep season: a lone call waits for the batch forever
    ("fishlib.batching.LockstepSolver", "solve"): None,
}
# estimation: GrowthFit's methods (a default fit: h, k_min), GrowthData.upto; files it documents as replaced
METHOD_ARGS.update({
    ("fishlib.estimation.GrowthData", "upto"): {"last_day": 56},
    ("fishlib.estimation.GrowthFit", "predict"): {"theta": np.array([0.7585, 0.0574])},
    ("fishlib.estimation.GrowthFit", "season"): {"theta": np.array([0.7585, 0.0574])},
    ("fishlib.estimation.GrowthFit", "jacobian"): {"theta": np.array([0.7585, 0.0574])},
    ("fishlib.estimation.GrowthFit", "residuals"): {"theta": np.array([0.7585, 0.0574])},
})
DOCUMENTED.update({
    ("fishlib.estimation.save_calibration", "path", "garbage file"): "A file already at ``path`` is replaced",
})
# end estimation
#: Methods not probed (they need a season in progress or state the probe does not build).
SKIP_METHODS = {"setup", "make_step", "render", "close", "measure", "reset", "sample", "seasonal_mean", "train",
                "observe", "action", "observation", "parameters", "state_estimate", "lockstep_functions",
                "solve_stats", "cost", "update", "replace", "with_", "step"}


def is_number(v):
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def bad_values(name, good, others=()):
    """(label, bad value) pairs for a parameter whose good value is ``good``.

    ``others`` are the good values of the call's other arguments ("one short" needs a partner).
    """
    out = []
    if name == "path" or (isinstance(good, (str, Path)) and str(good).endswith((".csv", ".parquet", ".json"))):
        return [("missing file", "/nonexistent/probe_inputs.csv"), ("garbage file", str(GARBAGE))]
    if isinstance(good, (bool, np.bool_)):
        return [("string for bool", "no"), ("int 2 for bool", 2)]
    if is_number(good):
        out = [("NaN", float("nan")), ("inf", float("inf")), ("bool", True), ("string", "3")]
        if isinstance(good, (int, np.integer)):
            out.append(("float for int", 1.5))
        if name in POSITIVE and good > 0:
            out.append(("negative", -1 if isinstance(good, (int, np.integer)) else -1.0))
        return out
    if isinstance(good, str):
        if name in LABELS:
            return [("number for string", 3)]
        return [("unknown string", "bogus_probe"), ("number for string", 3)]
    if isinstance(good, dict):
        return [("string for dict", "x"), ("unknown key", {**good, "bogus_probe": 1})]
    plain = isinstance(good, (list, np.ndarray)) or type(good) is tuple   # not a NamedTuple
    if plain and len(good) > 0 and all(is_number(x) for x in np.ravel(good)):
        arr = np.asarray(good, float)
        out = [("empty", type(good)() if not isinstance(good, np.ndarray) else np.array([])),
               ("NaN inside", np.where(np.arange(arr.size).reshape(arr.shape) == 0, np.nan, arr)),
               ("string for sequence", "x")]
        if arr.ndim == 1 and arr.size > 1 and any(_same_length(o, arr.size) for o in others):
            out.append(("one short", good[:-1]))
        return out
    if good is None:
        return [("string for optional object", "x")]
    if callable(good) and not inspect.isclass(good):
        return [("string for callable", "x")]
    return [("string for object", "x"), ("number for object", 3)]


def _same_length(value, n):
    plain = isinstance(value, (list, np.ndarray)) or type(value) is tuple
    return plain and np.ndim(value) == 1 and len(value) == n


def _flat_numbers(value, depth=0):
    """The numbers inside a returned value (numbers, arrays, tuples, lists), flattened; None if none."""
    if depth > 3:
        return None
    if isinstance(value, (bool, np.bool_)):
        return None
    if isinstance(value, (int, float, np.integer, np.floating)):
        return np.array([float(value)])
    if isinstance(value, np.ndarray) and value.dtype.kind in "fiu":
        return value.astype(float).ravel()
    if isinstance(value, (tuple, list)):
        parts = [x for x in (_flat_numbers(v, depth + 1) for v in value) if x is not None]
        return np.concatenate(parts) if parts else None
    return None


def propagated(fn, pname, label, bad, value):
    """Whether a returned ``value`` is IEEE propagation of a non-finite ``bad`` (see the module docstring)."""
    if label not in ("NaN", "inf", "NaN inside"):
        return False
    doc = inspect.getdoc(fn) or ""
    if "unchecked" not in doc or f"``{pname}``" not in doc:
        return False
    if isinstance(value, np.ndarray) and label == "NaN inside" and np.shape(value) == np.shape(bad):
        return bool(np.isnan(value.ravel()[0]))
    nums = _flat_numbers(value)
    if nums is None:
        return False
    return bool(np.isnan(nums).any()) if "NaN" in label else bool((~np.isfinite(nums)).any())


def raised_by_binding(exc):
    """True if ``exc`` was raised by Python's argument binding (no fishlib frame in its traceback)."""
    tb, root = exc.__traceback__, str(Path(fishlib.__file__).parent)
    while tb is not None:
        if tb.tb_frame.f_code.co_filename.startswith(root):
            return False
        tb = tb.tb_next
    return True


GARBAGE = Path(tempfile.mkdtemp(prefix="probe_garbage_")) / "garbage.csv"


def _write_garbage():
    GARBAGE.write_bytes(b"\x00\xffnot,a\ncsv\x00\x01\x02" * 10)
    GARBAGE.with_suffix(".json").unlink(missing_ok=True)


_write_garbage()


def names_argument(exc, name, value):
    msg = str(exc)
    if name in msg:
        return True
    if isinstance(value, str) and value.startswith(("/nonexistent", str(GARBAGE.parent))) and value in msg:
        return True
    return False


def call(fn, kwargs, limit):
    """Run ``fn(**kwargs)`` within ``limit`` seconds: ("ok", value) / ("raised", exc) / ("slow", None)."""
    _write_garbage()   # a writer given it replaces it: every call gets the garbage again
    signal.setitimer(signal.ITIMER_REAL, limit)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return "ok", fn(**kwargs)
    except Timeout:
        return "slow", None
    except BaseException as exc:  # noqa: BLE001 - classified, not handled
        if isinstance(exc, KeyboardInterrupt):
            raise
        if isinstance(exc, SystemError) and isinstance(exc.__cause__ or exc.__context__, Timeout):
            return "slow", None   # the alarm fired inside a C callback (CasADi's DM.__array__)
        return "raised", exc
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        _close_figures()


def _close_figures():
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")


def baseline_kwargs(qual, fn, g, over, skip_self=False):
    """The good kwargs of ``fn`` (None if a required parameter has no known good value)."""
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return None, None
    given = over.get(qual, {})
    if given is None:
        return None, None
    kwargs, params = {}, []
    for i, (pname, p) in enumerate(sig.parameters.items()):
        if skip_self and i == 0:
            continue
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        if pname in given:
            kwargs[pname] = given[pname]
        elif p.default is not p.empty:
            if p.default is None and pname in g and pname in ("params", "plant") and qual.endswith("Plant"):
                kwargs[pname] = g[pname]
            else:
                kwargs[pname] = p.default
        elif pname in g:
            kwargs[pname] = g[pname]
        else:
            return None, None
        params.append(pname)
    for pname in ("progress",):
        if pname in kwargs:
            kwargs[pname] = False
    return kwargs, sig


class Probe:
    def __init__(self, limit, verbose):
        self.limit, self.verbose = limit, verbose
        self.cases = []       # (file, entry, argument, label, outcome, detail)
        self.skipped = []     # (file, entry, reason)
        self.seconds = defaultdict(float)   # entry -> seconds spent on it

    def record(self, file, entry, arg, label, outcome, detail):
        self.cases.append((file, entry, arg, label, outcome, detail))

    def probe(self, file, qual, fn, g, over, skip_self=False, instance_factory=None):
        t = time.perf_counter()
        try:
            return self._probe(file, qual, fn, g, over, skip_self, instance_factory)
        finally:
            self.seconds[qual] += time.perf_counter() - t

    def _probe(self, file, qual, fn, g, over, skip_self=False, instance_factory=None):
        kwargs, sig = baseline_kwargs(qual, fn, g, over, skip_self)
        if kwargs is None:
            self.skipped.append((file, qual, "no good arguments known"))
            return None
        target = fn if instance_factory is None else (lambda **kw: getattr(instance_factory(), fn.__name__)(**kw))
        t0 = time.perf_counter()
        status, value = call(target, dict(kwargs), self.limit)
        if status != "ok":
            why = "slow baseline" if status == "slow" else f"baseline raised {type(value).__name__}: {value}"[:160]
            self.skipped.append((file, qual, why))
            return None
        base_value = value
        limit = min(self.limit, max(0.5, 4 * (time.perf_counter() - t0)))
        for pname, good in kwargs.items():
            if pname in ("progress",) or (pname == "ops"):
                continue
            others = [v for k, v in kwargs.items() if k != pname]
            for label, bad in bad_values(pname, good, others):
                status, value = call(target, {**kwargs, pname: bad}, limit)
                self.classify(file, qual, pname, label, bad, status, value, fn, kwargs)
        accepts_any = any(p.kind == p.VAR_KEYWORD for p in sig.parameters.values())
        status, value = call(target, {**kwargs, UNKNOWN_KW: 1}, limit)
        self.classify(file, qual, UNKNOWN_KW, "unknown keyword" + (" (**kwargs)" if accepts_any else ""), 1,
                      status, value, fn, kwargs)
        return base_value

    def classify(self, file, qual, pname, label, bad, status, value, fn=None, kwargs=None):
        doc = " ".join((inspect.getdoc(fn) or "").split()) if fn is not None else ""
        phrase = DOCUMENTED.get((qual, pname, label))
        checked = CHECKERS.get(qual)
        if isinstance(checked, tuple):   # (name parameter, the checked values): bounds must name themselves
            checked = checked[0] if pname in checked[1] else None
        if status == "slow":
            self.record(file, qual, pname, label, "slow", "")
        elif status == "ok" and phrase is not None and phrase in doc:
            self.record(file, qual, pname, label, "documented", f"documented: {phrase!r}; returned {_short(value)}")
        elif status == "ok" and fn is not None and propagated(fn, pname, label, bad, value):
            self.record(file, qual, pname, label, "propagated", f"returned {_short(value)}")
        elif status == "ok":
            self.record(file, qual, pname, label, "silent", f"returned {_short(value)}")
        elif pname == UNKNOWN_KW and isinstance(value, TypeError) and raised_by_binding(value):
            self.record(file, qual, pname, label, "clear", f"{type(value).__name__}: {_short(value)}")
        elif (checked and kwargs and isinstance(value, (ValueError, TypeError)) and pname != checked
              and str(kwargs.get(checked)) in str(value)):
            self.record(file, qual, pname, label, "clear", f"{type(value).__name__}: {_short(value)}")
        elif isinstance(value, (ValueError, TypeError)) and names_argument(value, pname, bad):
            self.record(file, qual, pname, label, "clear", f"{type(value).__name__}: {_short(value)}")
        elif isinstance(value, OSError) and isinstance(bad, str) and bad in str(value):   # names the file
            self.record(file, qual, pname, label, "clear", f"{type(value).__name__}: {_short(value)}")
        else:
            self.record(file, qual, pname, label, "wrong type", f"{type(value).__name__}: {_short(value)}")


def _short(x, n=110):
    try:
        s = repr(x) if not isinstance(x, BaseException) else str(x)
    except Exception:  # noqa: BLE001
        s = f"<{type(x).__name__}>"
    s = " ".join(s.split())
    return s if len(s) <= n else s[:n] + "..."


def entry_points(only):
    """(file, qualified name, object) of every public function and class, sorted."""
    out = []
    for info in sorted(pkgutil.walk_packages(fishlib.__path__, "fishlib."), key=lambda m: m.name):
        try:
            mod = importlib.import_module(info.name)
        except Exception as exc:  # noqa: BLE001 - an optional dependency missing: say so
            out.append((info.name, info.name, exc))
            continue
        file = str(Path(mod.__file__).relative_to(Path(fishlib.__file__).parent.parent))
        for name, obj in sorted(vars(mod).items()):
            if name.startswith("_") or getattr(obj, "__module__", None) != mod.__name__:
                continue
            if inspect.isfunction(obj) or inspect.isclass(obj):
                qual = f"{mod.__name__}.{name}"
                if only and not any(o in qual for o in only):
                    continue
                out.append((file, qual, obj))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--limit", type=float, default=2.0, help="seconds per call (default 2)")
    ap.add_argument("--only", action="append", default=[],
                    help="probe only entry points whose name contains this (repeatable: any of them)")
    ap.add_argument("--verbose", action="store_true", help="also list the clear cases")
    args = ap.parse_args(argv)
    signal.signal(signal.SIGALRM, _alarm)
    os.chdir(tempfile.mkdtemp(prefix="probe_cwd_"))   # a writer given "x" as its target writes here
    np.random.seed(0)
    t0 = time.perf_counter()
    devnull = os.open(os.devnull, os.O_WRONLY)
    saved = os.dup(2)
    os.dup2(devnull, 2)   # CasADi and tqdm write to the C-level stderr
    try:
        with contextlib.redirect_stdout(sys.stderr):
            g = good_values()
            over = overrides(g)
            probe = Probe(args.limit, args.verbose)
            for file, qual, obj in entry_points(args.only):
                if isinstance(obj, Exception):
                    probe.skipped.append((file, qual, f"import failed: {obj}"))
                    continue
                if qual in RECORDS:
                    probe.skipped.append((file, qual, "a record or an argument checker (see RECORDS)"))
                    continue
                if qual in NOT_PROBED:
                    probe.skipped.append((file, qual, NOT_PROBED[qual]))
                    continue
                if inspect.isclass(obj) and issubclass(obj, BaseException):
                    continue
                instance = probe.probe(file, qual, obj, g, over)
                if inspect.isclass(obj) and instance is not None:
                    ctor = baseline_kwargs(qual, obj, g, over)[0]
                    for mname, meth in sorted(vars(obj).items()):
                        if mname.startswith("_") or mname in SKIP_METHODS or not inspect.isfunction(meth):
                            continue
                        mq = f"{qual}.{mname}"
                        over[mq] = METHOD_ARGS.get((qual, mname), {})
                        probe.probe(file, mq, meth, g, over, skip_self=True,
                                    instance_factory=lambda obj=obj, ctor=ctor: _fresh(obj, ctor))
    finally:
        os.dup2(saved, 2)
        os.close(devnull)
    report(probe, time.perf_counter() - t0)
    return 0


#: Instances whose methods are probed, where ``cls(**ctor)`` is not enough (e.g. a trained agent):
#: (class qualified name) -> a callable returning a fresh instance. Filled by the modules' blocks.
INSTANCE_FACTORIES: dict = {}


def _fresh(cls, ctor):
    factory = INSTANCE_FACTORIES.get(f"{cls.__module__}.{cls.__qualname__}")
    if factory is not None:
        return factory()
    inst = cls(**ctor)
    if hasattr(inst, "reset") and "rl" in cls.__module__:
        inst.reset(seed=0)
    return inst


def report(probe, seconds):
    counts = defaultdict(int)
    for case in probe.cases:
        counts[case[4]] += 1
    entries = {c[1] for c in probe.cases}
    print(f"probed {len(entries)} entry points with {len(probe.cases)} bad calls in {seconds:.0f} s; "
          f"{len(probe.skipped)} entry points skipped")
    kinds = ("clear", "wrong type", "silent", "propagated", "documented", "slow")
    for k in kinds:
        print(f"  {k:10s} {counts[k]}")
    per_file = defaultdict(lambda: defaultdict(int))
    for case in probe.cases:
        per_file[case[0]][case[4]] += 1
    skipped = defaultdict(int)
    for file, _, _ in probe.skipped:
        skipped[file] += 1
    print("\nper file (" + " / ".join(kinds[:-1]) + " / skipped entry points):")
    for file in sorted(set(per_file) | set(skipped)):
        print(f"  {file}: " + " / ".join(str(per_file[file][k]) for k in kinds[:-1]) + f" / {skipped[file]}")
    by_file = defaultdict(list)
    for case in probe.cases:
        if case[4] in ("wrong type", "silent", "propagated", "documented") or (probe.verbose and case[4] == "clear"):
            by_file[case[0]].append(case)
    for file in sorted(by_file):
        print(f"\n{file}")
        for _, entry, arg, label, outcome, detail in by_file[file]:
            print(f"  [{outcome}] {entry.split('.', 1)[1]}({arg}= {label}): {detail}")
    print("\nslowest entry points (s):", ", ".join(f"{q.split('.', 1)[1]} {t:.1f}" for q, t in
                                             sorted(probe.seconds.items(), key=lambda kv: -kv[1])[:12]))
    print("\nskipped:")
    for file, qual, why in sorted(probe.skipped):
        print(f"  {qual}: {why}")


# qlearning, cache, atomic, explorer
def _trained_qlearning(_cache={}):
    """A copy of a QLearning trained for 2 episodes on a month of Case 1 and set up for it (cheap)."""
    import copy

    from fishlib import case
    from fishlib.controllers.qlearning import QLearning

    if not _cache:
        month = case(1).first_days(30)
        agent = QLearning(n_envs=2).train(month, episodes=2, seed=0, progress=False)
        agent.setup(month, month.params)
        _cache["agent"] = agent
    return copy.deepcopy(_cache["agent"])


INSTANCE_FACTORIES["fishlib.controllers.qlearning.agent.QLearning"] = _trained_qlearning
METHOD_ARGS.update({
    ("fishlib.controllers.qlearning.agent.QLearning", "greedy_policy"): {},
    ("fishlib.controllers.qlearning.agent.QLearning", "save"): {"path": Path(tempfile.mkdtemp(prefix="probe_ql_"))
                                                          / "agent.npz"},
    ("fishlib.controllers.qlearning.agent.QLearning", "epsilon"): {"episode": 0, "episodes": 4},
    ("fishlib.controllers.qlearning.agent.QLearning", "state"): {"obs": fishlib.controllers.Observation(
        day=1, index=0, weight_g=6.24, biomass_g=62.4, alive=10, T=29.7, DO=5.0, UIA=0.04, reference_g=6.24)},
    ("fishlib.controllers.qlearning.grid.Grid", "index"): {"error": 0.0, "alive_fraction": 1.0, "day_index": 0},
})
DOCUMENTED.update({
    # a bare name is a relative path (a file of the current folder); a cleaner of a folder that
    # does not exist removes nothing; inf: never by age (only dead writers' files)
    ("fishlib.atomic.temp_file", "target", "string for object"): "a bare name is a file there",
    ("fishlib.atomic.write_atomic", "target", "string for object"): "a bare name is a file there",
    ("fishlib.atomic.remove_stale_temps", "target", "string for object"): "a bare name is a file there",
    ("fishlib.atomic.remove_stale_in", "folder", "string for object"): "A folder that does not exist holds no",
    ("fishlib.cache.remove_stale_tmp", "folder", "string for object"): "A folder that does not exist holds no",
    **{(f, "max_age_s", "inf"): "``max_age_s=inf`` never removes by age" for f in (
        "fishlib.atomic.remove_stale_temps", "fishlib.atomic.remove_stale_in", "fishlib.cache.remove_stale_tmp")},
    ("fishlib.cache.atomic_write", "path", "garbage file"): "A file already at ``path`` is replaced",
    # the cache cannot know what a result depends on: any keys
    **{(f"fishlib.cache.{f}", "config", "unknown key"): "``config`` is free: any keys"
       for f in ("key", "entry_path", "cached")},
    # a grid from precompute_grid holds many keys; a missing one is an error (tests/test_probe_rest.py)
    **{(f, "grid", "unknown key"): "Other keys of ``grid`` are ignored" for f in (
        "fishlib.explorer.grid.default_indices", "fishlib.explorer.grid.spike_index",
        "fishlib.explorer.grid.grid_run", "fishlib.explorer.grid.grid_summary",
        "fishlib.explorer.static.static_explorer_html")},
    ("fishlib.explorer.grid.spike_axis", "spike_heights", "one short"): "The two axes are independent: any lengths",
    ("fishlib.explorer.grid.spike_axis", "spike_days", "one short"): "The two axes are independent: any lengths",
    ("fishlib.controllers.qlearning.agent.QLearning.save", "path", "garbage file"): "``.npz`` is appended to a path",
})
# end qlearning, cache, atomic, explorer


if __name__ == "__main__":
    sys.exit(main())
