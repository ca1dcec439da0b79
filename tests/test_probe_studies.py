"""Issue 17, item 7: bad inputs to the study, sweep, style, plot, cache and explorer entry points
raise a clear ValueError/TypeError naming the argument (tools/probe_inputs.py's cases), and
fishlib/cache.py writes through fishlib/atomic.py."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import fishlib as fl
from fishlib import atomic, cache, progress, regression, studies, style, sweep
from fishlib import robustness as rb
from fishlib.controllers import BangBang
from fishlib.explorer import core, figure, grid

ROOT = Path(__file__).resolve().parent.parent
SHORT = fl.case(1).first_days(5)


def raises(exc, name):
    """pytest.raises(exc) whose message must name the argument."""
    return pytest.raises(exc, match=name)


# --- robustness ---------------------------------------------------------------------------------

@pytest.mark.parametrize("seed", [float("nan"), 1.5, "3", True, -1])
def test_plant_draws_refuse_a_bad_seed(seed):
    for draw in (rb.calibration_plants, rb.calibrated_box_plants):
        with raises(ValueError, "seed"):
            draw(2, seed=seed)


def test_plant_draws_still_take_ints_seedsequences_and_generators():
    a = rb.calibration_plants(2, seed=0)
    assert [round(p.h, 4) for p in a] == [0.8173, 0.8135]
    assert rb.calibrated_box_plants(2, seed=np.random.SeedSequence(1)) == \
        rb.calibrated_box_plants(2, seed=np.random.SeedSequence(1))
    assert len(rb.calibration_plants(2, seed=np.random.default_rng(0))) == 2


@pytest.mark.parametrize("distribution", ["bogus", 3, None])
def test_study_controllers_refuses_an_unknown_distribution(distribution):
    with raises(ValueError, "distribution"):
        rb.study_controllers(distribution)


@pytest.mark.parametrize("agents", ["x", {"nominal": "not an agent"}, {"bogus": None}])
def test_study_controllers_refuses_agents_that_are_not_trained_agents(agents):
    with raises(ValueError, "agents"):
        rb.study_controllers("box", agents)


def test_bootstrap_ci_refuses_a_statistic_that_is_not_callable():
    with raises(ValueError, "stat"):
        rb.bootstrap_ci([1.0, 2.0, 3.0], stat="mean")
    with raises(ValueError, "x must"):
        rb.bootstrap_ci("abc")


def test_summaries_refuse_metrics_that_are_not_a_list_of_names():
    df = pd.DataFrame({"distribution": "box", "plant": [0, 1], "setting": "s", "controller": "c",
                       "rmse_pct": [1.0, 2.0]})
    for fn in (rb.summary_table, rb.paired_differences):
        with raises(ValueError, "metrics"):
            fn(df, metrics=3)
    summary = rb.summary_table(df, metrics=("rmse_pct",))
    with raises(TypeError, "summary"):
        rb.formatted_summary("x")
    with raises(ValueError, "metrics"):
        rb.formatted_summary(summary, metrics=("food_g",))
    with raises(ValueError, "digits"):
        rb.formatted_summary(summary, metrics=("rmse_pct",), digits="2")
    assert rb.formatted_summary(summary, metrics=("rmse_pct",))["RMSE (%)"].tolist() == ["1.50 [1.05, 1.95]"]


# --- studies -------------------------------------------------------------------------------------

@pytest.mark.parametrize("n_days", [float("nan"), float("inf"), True, "3", 1.5, -1, 0])
def test_validation_inputs_refuses_a_bad_n_days(n_days):
    with raises(ValueError, "n_days"):
        studies.validation_inputs(n_days)


@pytest.mark.parametrize("populations", [(), (1, np.nan), "x", (1, 0)])
def test_validation_runs_refuses_bad_populations(populations):
    with raises(ValueError, "populations"):
        studies.validation_runs(populations)


@pytest.mark.parametrize("fn", [studies.validation_runs, studies.validation_agreement, studies.sensitivity_runs])
def test_open_loop_studies_refuse_params_that_are_not_params(fn):
    with raises(ValueError, "params"):
        fn(params="x")


def test_controller_sweep_checks_its_arguments():
    with raises(ValueError, "scenario"):
        studies.controller_sweep("x", {"a": BangBang})
    with raises(ValueError, "variants"):
        studies.controller_sweep(SHORT, {"a": "not a factory"})
    with raises(ValueError, "key"):
        studies.controller_sweep(SHORT, {"a": BangBang}, key="deaths")


# --- sweep ---------------------------------------------------------------------------------------

def test_run_cell_refuses_what_is_not_a_cell():
    good = dict(scenario=SHORT, plant=SHORT.params, setting=sweep.Setting(), controller=BangBang(),
                seed=np.random.SeedSequence(0))
    assert sweep.run_cell(**good)["deaths"] == 0
    for name, bad in (("scenario", "x"), ("plant", 3), ("setting", "x"), ("controller", "x"), ("seed", 0)):
        with raises(ValueError, name):
            sweep.run_cell(**{**good, name: bad})


def test_run_study_names_the_argument_that_is_not_a_sequence_or_a_controller():
    with raises(ValueError, "plants"):
        sweep.run_study(SHORT, 3, {"bb": BangBang()}, progress=False)
    with raises(ValueError, "settings"):
        sweep.run_study(SHORT, [SHORT.params], {"bb": BangBang()}, settings=3, progress=False)
    with raises(ValueError, r"controllers\['bb'\]"):
        sweep.run_study(SHORT, [SHORT.params], {"bb": 1}, progress=False)
    with raises(ValueError, "client"):
        sweep.run_study(SHORT, [SHORT.params], {"bb": BangBang()}, client="x", progress=False)


def test_study_files_refuse_a_path_that_is_not_a_path():
    with raises(TypeError, "path"):
        sweep.load_study(None)
    with raises(TypeError, "path"):
        sweep.study_info(3)
    with raises(TypeError, "path"):
        sweep.save_study(pd.DataFrame({"a": [1]}), None)


def test_save_study_into_a_missing_folder_names_it(tmp_path):
    target = tmp_path / "missing" / "s.parquet"
    with pytest.raises(FileNotFoundError, match=str(target.parent)):
        sweep.save_study(pd.DataFrame({"a": [1]}), target)


# --- style, plots, progress, regression -----------------------------------------------------------

@pytest.mark.parametrize("name", ["font_pt", "dpi", "figure_px", "displayed_px"])
@pytest.mark.parametrize("bad", [float("inf"), True, "10", float("nan"), 0])
def test_text_px_refuses_a_bad_size(name, bad):
    good = dict(font_pt=9, dpi=100, figure_px=750, displayed_px=730)
    assert round(style.text_px(**good), 1) == 12.2
    with raises(ValueError, name):
        style.text_px(**{**good, name: bad})


def test_style_functions_refuse_what_is_not_a_figure():
    for fn in (style.png_metadata, style.smallest_text_px):
        with raises(TypeError, "fig"):
            fn("x")
    with raises(TypeError, "index"):
        style.table(pd.DataFrame({"a": [1.0]}), "u", index="no")


def test_factor_plots_refuse_params_that_are_not_params():
    from fishlib import plots

    with raises(ValueError, "params"):
        plots.factor_limits("x")
    with raises(ValueError, "params"):
        plots.growth_factors(fl.Params())          # a Params, not a dict of them
    with raises(ValueError, "n"):
        plots.factor_limits(fl.Params(), n=True)


def test_tqdm_refuses_an_unknown_keyword_even_when_disabled(monkeypatch):
    monkeypatch.setenv(progress.PROGRESS_ENV, "off")
    with raises(TypeError, "bogus"):
        progress.tqdm(range(3), bogus=1)
    assert sum(progress.tqdm(range(4), desc="d", leave=False)) == 6


def test_regression_text_refuses_values_that_are_not_numbers():
    with raises(ValueError, "x must"):
        regression.above(float("nan"), 0.1)
    with raises(ValueError, "x must"):
        regression.above("3", 0.1)
    with raises(TypeError, "values"):
        regression.numbers(["a"], decimals=1)
    df = pd.DataFrame({"a": [1.25, 2.5]})
    with raises(TypeError, "columns"):
        regression.frame(df, decimals=1, rtol=0.0, columns="a")
    with raises(TypeError, "index"):
        regression.frame(df, decimals=1, rtol=0.0, index="no")


# --- cache ----------------------------------------------------------------------------------------

def test_cache_functions_refuse_bad_arguments_before_any_work():
    with raises(TypeError, "paths"):
        cache.fingerprint("fishlib")                      # one path, not a list: was hashed letter by letter
    with raises(TypeError, "config"):
        cache.key("x", "seed=0")
    with raises(TypeError, "compute"):
        cache.cached("x", {}, "not callable")
    with raises(TypeError, "configs"):
        cache.cached_many("x", 3, lambda idx: [])
    with raises(TypeError, "cache_folder"):
        cache.remove_stale_tmp(".", cache_folder="yes")
    with raises(ValueError, "max_age_s"):
        cache.remove_stale_tmp(".", max_age_s=float("nan"))


# --- explorer -------------------------------------------------------------------------------------

@pytest.mark.parametrize("name,bad", [("uia_level", float("nan")), ("uia_level", -1.0), ("spike_day", 1.5),
                                      ("spike_day", "3"), ("spike_height", True), ("n_fish", -1)])
def test_setting_title_refuses_a_setting_out_of_the_sliders_range(name, bad):
    good = dict(uia_level=0.035, spike_day=75, spike_height=0.654, n_fish=10)
    assert core.setting_title(**good) == "UIA mean 0.035 mg/L, spike 0.654 mg/L on day 75, 10 fish"
    with raises(ValueError, name):
        core.setting_title(**{**good, name: bad})


def test_survivor_functions_check_their_records():
    jump = dict(day=100, before=10, after=1, w_before=105.66, w_after=391.93)
    with raises(ValueError, "result"):
        core.survivor_jump("x")
    with raises(ValueError, "jump"):
        core.survivor_text("x", "PID")
    with raises(ValueError, "jump"):
        core.survivor_text({**jump, "extra": 1}, "PID")
    with raises(ValueError, "controller"):
        core.survivor_text(jump, 3)
    with raises(ValueError, "factory"):
        core.sets_water("MPC2")


@pytest.mark.parametrize("name,bad", [("height", float("nan")), ("height", 1.5), ("height", True), ("day", -1),
                                      ("day", 3), ("grid", "x")])
def test_spike_index_refuses_indices_off_the_grid(name, bad):
    good = dict(grid={"spike_days": [30, 75, 200]}, height=0, day=1)
    assert grid.spike_index(**good) == 2
    with raises(ValueError, name):
        grid.spike_index(**{**good, name: bad})


def test_grid_axes_are_checked():
    with raises(ValueError, "spike_heights"):
        grid.spike_axis((), (30,))
    with raises(ValueError, "spike_days"):
        grid.spike_axis((0.5,), "x")
    with raises(ValueError, "spike_heights"):
        grid.spike_axis((np.nan,), (30,))
    with raises(ValueError, "controllers"):
        grid.run_grid(controllers=3, progress=False)
    with raises(ValueError, "grid"):
        grid.default_indices("x")


@pytest.mark.parametrize("dpi", [float("nan"), True, 1.5, "100"])
def test_explorer_figure_refuses_a_bad_dpi(dpi):
    with raises(ValueError, "dpi"):
        figure.ExplorerFigure(dpi=dpi)


# --- one atomic writer ----------------------------------------------------------------------------

def test_cache_writes_through_fishlib_atomic(tmp_path):
    assert cache.write_atomic is atomic.write_atomic and cache.remove_stale_in is atomic.remove_stale_in
    p = cache.atomic_write(tmp_path / "e.bin", b"whole")
    assert p.read_bytes() == b"whole" and (p.stat().st_mode & 0o777) == 0o600   # entries stay private
    assert sorted(x.name for x in tmp_path.iterdir()) == ["e.bin"]


def test_one_stale_rule_for_every_writer(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    mine = atomic.temp_file(tmp_path / "a.csv")                               # a live writer's: kept
    left = tmp_path / f".a.csv.{atomic.HOST}.{dead.pid}.x1y2.tmp"              # a dead writer's: removed
    old_style = tmp_path / f".a.csv.{dead.pid}.x1y2.tmp"                       # atomic.py's former name
    elsewhere = tmp_path / f".a.csv.otherhost.{dead.pid}.x1y2.tmp"            # another host's: only by age
    for f in (left, old_style, elsewhere):
        f.write_bytes(b"half")
    removed = atomic.remove_stale_temps(tmp_path / "a.csv")
    assert sorted(p.name for p in removed) == sorted([left.name, old_style.name])
    assert mine.exists() and elsewhere.exists()
    left.write_bytes(b"half")
    assert [p.name for p in cache.remove_stale_tmp(tmp_path)] == [left.name]   # the cache's folder-wide clean
    assert mine.exists() and elsewhere.exists()


def test_cache_still_runs_as_a_script(tmp_path):
    src = tmp_path / "src.txt"
    src.write_text("one")
    args = [sys.executable, str(ROOT / "fishlib" / "cache.py"), "stamp", str(tmp_path / "stamp"), str(src),
            "--clear", str(tmp_path / "out")]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    first = subprocess.run(args, capture_output=True, text=True, env=env, cwd=tmp_path)
    second = subprocess.run(args, capture_output=True, text=True, env=env, cwd=tmp_path)
    assert first.returncode == second.returncode == 0, first.stderr
    assert "changed: cleared" in first.stdout and second.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["src.txt", "stamp"]
