"""The sweep engine: same table whatever the executor; tidy, seeded, paired, round-trips."""
import concurrent.futures as cf

import numpy as np
import pandas as pd
import pytest

import fishlib
from fishlib.controllers import MPC1, PID, BangBang
from fishlib.measurement import Sampling
from fishlib.plants import box_plants
from fishlib.sweep import TIMING_COLUMNS, Setting, load_study, run_study, save_study
from fishlib.water import WaterModel

SEASON = fishlib.case(1, n_fish=10)
SC = SEASON.first_days(120)  # the properties hold on any season; its first 120 days keep the tests quick
SETTINGS = [Setting(), Setting("weekly, AR(1) water", measurement=Sampling(),
                               water=WaterModel.pond(around="scenario")),
            Setting("fish", individual=True, measurement=Sampling(spread="plant"))]


def _controllers():
    return {"bang-bang": BangBang(), "PID": PID(anti_windup="clamping")}


def _results(df):
    return df.drop(columns=list(TIMING_COLUMNS))


@pytest.fixture(scope="module")
def reference():
    return run_study(SC, box_plants(3, 0.1, seed=1), _controllers(), SETTINGS, seed=7, progress=False)


def test_table_is_tidy_and_seeded(reference):
    df = reference
    assert len(df) == 3 * 3 * 2
    assert list(df.columns[:3]) == ["plant", "setting", "controller"]
    assert {"plant_h", "plant_T_opt", "rmse_pct", "food_g", "fcr", "deaths"} <= set(df.columns)
    assert "plant_b" not in df.columns                   # only the varied parameters
    again = run_study(SC, box_plants(3, 0.1, seed=1), _controllers(), SETTINGS, seed=7, progress=False)
    pd.testing.assert_frame_equal(reference, again, check_exact=True)
    other = run_study(SC, box_plants(3, 0.1, seed=1), _controllers(), SETTINGS, seed=8, progress=False)
    noisy = reference["setting"] != "exact"
    assert (other.loc[noisy, "rmse_pct"].to_numpy() != reference.loc[noisy, "rmse_pct"].to_numpy()).all()
    exact = ~noisy                                        # no noise: the seed plays no role
    assert np.array_equal(other.loc[exact, "rmse_pct"], reference.loc[exact, "rmse_pct"])


def test_common_random_numbers_pair_the_controllers():
    ctrls = {"a": BangBang(), "b": BangBang(), "c": PID()}
    df = run_study(SC, box_plants(2, 0.1, seed=2), ctrls, SETTINGS, seed=3, progress=False)
    a = df[df.controller == "a"].drop(columns="controller").reset_index(drop=True)
    b = df[df.controller == "b"].drop(columns="controller").reset_index(drop=True)
    pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_bit_identical_across_executors(reference):
    plants = box_plants(3, 0.1, seed=1)
    procs = run_study(SC, plants, _controllers(), SETTINGS, seed=7, workers=2, chunksize=2, progress=False)
    pd.testing.assert_frame_equal(_results(reference), _results(procs), check_exact=True)
    with cf.ThreadPoolExecutor(2) as ex:
        threads = run_study(SC, plants, _controllers(), SETTINGS, seed=7, executor=ex, chunksize=5, progress=False)
    pd.testing.assert_frame_equal(_results(reference), _results(threads), check_exact=True)
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
            distributed.Client(cl) as client:
        dask = run_study(SC, plants, _controllers(), SETTINGS, seed=7, client=client, progress=False)
        assert len(client.scheduler_info()["workers"]) == 2
        # a scheduler address instead of a client: run_study opens and closes its own client
        by_address = run_study(SC, plants, _controllers(), SETTINGS, seed=7, client=cl.scheduler_address,
                               progress=False)
    pd.testing.assert_frame_equal(_results(reference), _results(dask), check_exact=True)
    pd.testing.assert_frame_equal(_results(reference), _results(by_address), check_exact=True)


def test_mpc1_cells_identical_in_process_and_on_processes():
    plants = box_plants(1, 0.1, seed=5)
    settings = SETTINGS[:2]
    ctrls = {"MPC1": MPC1(), "MPC1 persistence": MPC1(forecast="persistence")}
    a = run_study(SC, plants, ctrls, settings, seed=1, progress=False)
    b = run_study(SC, plants, ctrls, settings, seed=1, workers=2, chunksize=1, progress=False)
    pd.testing.assert_frame_equal(_results(a), _results(b), check_exact=True)
    assert (a["failed_solves"] == 0).all()


def test_parquet_round_trip_is_exact(reference, tmp_path):
    path = save_study(reference, tmp_path / "study.parquet")
    back = load_study(path)
    pd.testing.assert_frame_equal(reference, back, check_exact=True)
    with pytest.raises(FileNotFoundError):
        load_study(tmp_path / "missing.parquet")


def test_bad_arguments():
    plants = box_plants(1, 0.1)
    with pytest.raises(ValueError, match="at most one"):
        run_study(SC, plants, _controllers(), workers=2, executor=cf.ThreadPoolExecutor(1))
    with pytest.raises(ValueError, match="distinct"):
        run_study(SC, plants, _controllers(), [Setting(), Setting()])
    with pytest.raises(ValueError, match="plants"):
        run_study(SC, [], _controllers())
    with pytest.raises(ValueError, match="controllers"):
        run_study(SC, plants, {})
    with pytest.raises(ValueError, match="executor"):
        run_study(SC, plants, _controllers(), executor="dask")
    with pytest.raises(ValueError, match="Setting.measurement"):
        Setting("x", measurement=5)


def test_lockstep_mpc1_matches_one_by_one_including_failures():
    # max_iter=1 makes the SQP fail on the days that need two iterations: those go through the
    # ordinary path and its fallback in both runs
    plants = box_plants(2, 0.1, seed=6)
    ctrls = {"MPC1": MPC1(), "MPC1 max_iter=1": MPC1(solver_options={"max_iter": 1})}
    settings = SETTINGS[:2]
    # the whole season: the days that need a second SQP iteration come after day 120
    a = run_study(SEASON, plants, ctrls, settings, seed=2, lockstep=False, progress=False)
    b = run_study(SEASON, plants, ctrls, settings, seed=2, progress=False)
    pd.testing.assert_frame_equal(_results(a), _results(b), check_exact=True)
    assert (b.loc[b.controller == "MPC1", "failed_solves"] == 0).all()
    assert (b.loc[b.controller == "MPC1 max_iter=1", "failed_solves"] > 0).all()


def test_compiled_mpc1_gives_the_same_table():
    import shutil

    if shutil.which("cc") is None and shutil.which("gcc") is None:
        pytest.skip("no C compiler")
    plants = box_plants(2, 0.1, seed=9)
    a = run_study(SC, plants, {"MPC1": MPC1()}, SETTINGS[:2], seed=4, progress=False)
    b = run_study(SC, plants, {"MPC1": MPC1(compiled=True)}, SETTINGS[:2], seed=4, progress=False)
    pd.testing.assert_frame_equal(_results(a), _results(b), check_exact=True)
    with pytest.raises(ValueError, match="compiled"):
        MPC1(compiled=1)


def test_mpc1_on_a_thread_pool_shares_its_solver_safely():
    plants = box_plants(2, 0.1, seed=3)
    ctrls = {"MPC1": MPC1(), "MPC1 persistence": MPC1(forecast="persistence")}
    a = run_study(SC, plants, ctrls, SETTINGS[:2], seed=5, progress=False)
    with cf.ThreadPoolExecutor(2) as ex:
        b = run_study(SC, plants, ctrls, SETTINGS[:2], seed=5, executor=ex, chunksize=2, progress=False)
        c = run_study(SC, plants, ctrls, SETTINGS[:2], seed=5, executor=ex, chunksize=1, lockstep=False,
                      progress=False)
    pd.testing.assert_frame_equal(_results(a), _results(b), check_exact=True)
    pd.testing.assert_frame_equal(_results(a), _results(c), check_exact=True)
