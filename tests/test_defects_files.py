"""Issue 17, defects 1, 3, 4, 8 (study part) and 9: files that are checked and written atomically,
estimation inputs that are checked, and a study that cannot wait forever."""
from __future__ import annotations

import json
import multiprocessing as mp
import os
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import fishlib
from fishlib import estimation as E
from fishlib import robustness as rb
from fishlib.controllers import BangBang
from fishlib.params import Params
from fishlib.plants import box_plants
from fishlib.sweep import Setting, load_study, run_study, save_study, study_info

STORED = E.CALIBRATED_FILE.read_text()
SHORT = fishlib.case(1, n_fish=10).first_days(20)


def _temps(folder: Path) -> list[str]:
    return sorted(p.name for p in Path(folder).iterdir() if p.name.endswith(".tmp"))


# --- defect 1: the calibration file ---------------------------------------------------------------

def _lines():
    return STORED.splitlines(keepends=True)


def _frame():
    return pd.read_csv(E.CALIBRATED_FILE)


def _csv(df):
    return df.to_csv(index=False, float_format="%.12g")


BAD_FILES = {
    "cut in half": (lambda: STORED[:len(STORED) // 2], "cut off"),
    "only the h row": (lambda: "".join(_lines()[:2]), "k_min"),
    "cut after the header": (lambda: _lines()[0], "no data rows"),
    "cut in the header": (lambda: _lines()[0][:40], "cut off"),
    "last number cut": (lambda: STORED.rstrip("\n")[:-3], "cut off"),
    "duplicated row": (lambda: "".join(_lines() + _lines()[1:2]), "line 4.*more than once"),
    "unknown row": (lambda: "".join(_lines()) + _lines()[1].replace("h,", "b,", 1), "line 4.*'b'"),
    "missing column": (lambda: _csv(_frame().drop(columns="se_gn")), "se_gn"),
    "extra column": (lambda: _csv(_frame().assign(note=1.0)), "note"),
    "nan estimate": (lambda: _csv(_frame().assign(estimate=[1.2, np.nan])), "line 3.*estimate"),
    "inf covariance": (lambda: _csv(_frame().assign(cov_h=[np.inf, 0.0])), "line 2.*cov_h"),
    "negative estimate": (lambda: _csv(_frame().assign(estimate=[-1.2, 0.13])), "Params.h"),
    "asymmetric covariance": (lambda: _csv(_frame().assign(cov_k_min=[0.5, 3.3e-5])), "symmetric"),
    "empty": (lambda: "", "readable"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_calibrated_refuses_a_bad_calibration_file(tmp_path, case):
    text, match = BAD_FILES[case]
    bad = tmp_path / "calibrated_parameters.csv"
    bad.write_text(text())
    with pytest.raises(ValueError, match=match) as err:
        Params.single_fit(path=bad)
    assert str(bad) in str(err.value)


def test_the_studys_moments_refuse_a_bad_joint_file(tmp_path):
    from fishlib.data import JOINT_FILE

    lines = JOINT_FILE.read_text().splitlines()
    bad = tmp_path / "joint.csv"
    bad.write_text("\n".join(ln for ln in lines if not ln.startswith("T_opt,")) + "\n")   # a row missing
    with pytest.raises(ValueError, match="T_opt") as err:
        rb.calibration_moments(bad)
    assert str(bad) in str(err.value)


def test_calibrated_reads_a_copy_of_the_stored_file(tmp_path):
    copy = tmp_path / "cal.csv"
    copy.write_text(STORED)
    p = Params.single_fit(path=copy)
    assert p == Params.single_fit()
    assert (p.h, p.k_min) == tuple(_frame()["estimate"])
    assert p.k_min != Params().k_min


def test_save_calibration_validates_and_leaves_no_temp(tmp_path):
    target = tmp_path / "cal.csv"
    E.save_calibration(_frame(), target)
    assert Params.single_fit(path=target) == Params.single_fit()
    before = target.read_bytes()
    with pytest.raises(ValueError, match="estimate"):
        E.save_calibration(_frame().assign(estimate=[np.nan, 0.1]), target)
    assert target.read_bytes() == before and _temps(tmp_path) == []


def test_write_calibration_writes_through_save_calibration(tmp_path, monkeypatch):
    monkeypatch.setattr(E, "calibrate", lambda **kw: "calibration")
    monkeypatch.setattr(E, "to_frame", lambda cal, seed: _frame())
    target = tmp_path / "cal.csv"
    (tmp_path / f".cal.csv.{2 ** 22 + 7}.stale.tmp").write_text("left by a killed run")
    E.write_calibration(target, progress=False)
    assert Params.single_fit(path=target) == Params.single_fit()
    assert _temps(tmp_path) == []


def _slow_to_csv():
    """Make DataFrame.to_csv write in two halves 50 ms apart, so that a kill lands mid-write."""
    original = pd.DataFrame.to_csv

    def slow(self, path_or_buf=None, *args, **kwargs):
        text = original(self, None, *args, **kwargs)
        if path_or_buf is None:
            return text
        f = open(path_or_buf, "w") if isinstance(path_or_buf, (str, os.PathLike)) else path_or_buf
        f.write(text[:len(text) // 2])
        f.flush()
        time.sleep(0.05)
        f.write(text[len(text) // 2:])
        if f is not path_or_buf:
            f.close()

    pd.DataFrame.to_csv = slow


def _calibration_writer(path, versions):
    _slow_to_csv()
    k = 0
    while True:
        E.save_calibration(versions[k % 2], path)
        k += 1


def _study_writer(path, versions):
    k = 0
    while True:
        save_study(versions[k % 2], path, info={"version": k % 2})
        k += 1


def _kill_mid_write(target, writer, versions, kills=6, seed=0):
    """Run ``writer`` in a child, SIGKILL it at random moments; yield after each kill."""
    rng = np.random.default_rng(seed)
    ctx = mp.get_context("fork")
    for _ in range(kills):
        p = ctx.Process(target=writer, args=(target, versions))
        p.start()
        deadline = time.time() + 20
        while not target.exists() and time.time() < deadline:
            time.sleep(0.005)
        time.sleep(rng.uniform(0.0, 0.3))
        p.kill()
        p.join()
        yield


def test_save_calibration_survives_kill_9(tmp_path):
    target = tmp_path / "calibrated_parameters.csv"
    base = _frame()
    versions = [base, base.assign(estimate=base["estimate"] * 1.01)]
    wanted = [Params.single_fit(path=_write(tmp_path / f"v{k}.csv", v)) for k, v in enumerate(versions)]
    temps_seen = 0
    for _ in _kill_mid_write(target, _calibration_writer, versions):
        assert Params.single_fit(path=target) in wanted  # old whole file or new whole file
        temps_seen += bool(_temps(tmp_path))
    assert temps_seen  # some kills did land mid-write
    E.save_calibration(base, target)  # the next run cleans up after the killed ones
    assert _temps(tmp_path) == []


def _write(path, df):
    df.to_csv(path, index=False, float_format="%.12g")
    return path


# --- defect 3: the study's parquet and json -------------------------------------------------------

def _study(n=3):
    return pd.DataFrame({"distribution": "box", "plant": np.arange(n) % 3, "setting": "model error",
                         "controller": ["bang-bang", "PID", "MPC1"] * (n // 3) + ["PID"] * (n % 3),
                         "rmse_pct": np.linspace(10.0, 20.0, n), "deaths": np.zeros(n, np.int64)})


def test_save_study_writes_parquet_and_json_as_one(tmp_path):
    df = _study()
    path = save_study(df, tmp_path / "s.parquet", info={"seed": 0, "train_s": 1.5})
    pd.testing.assert_frame_equal(load_study(path), df, check_exact=True)
    manifest = json.loads(path.with_suffix(".json").read_text())
    assert manifest["seed"] == 0 and manifest["train_s"] == 1.5   # the book reads these keys
    import hashlib
    assert manifest["parquet_sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
    assert study_info(path) == {"seed": 0, "train_s": 1.5}        # from the parquet itself
    assert _temps(tmp_path) == []
    with pytest.raises(ValueError, match="json"):
        save_study(df, tmp_path / "s.json")


def test_load_study_refuses_a_json_of_another_parquet(tmp_path):
    path = save_study(_study(), tmp_path / "s.parquet", info={"run": 1})
    old = path.with_suffix(".json").read_text()
    save_study(_study(6), path, info={"run": 2})
    path.with_suffix(".json").write_text(old)   # as if killed between the two renames
    with pytest.raises(ValueError, match="s.json") as err:
        load_study(path)
    assert "s.parquet" in str(err.value)
    assert study_info(path) == {"run": 2}       # the parquet still knows its own run


def test_load_study_reads_the_committed_study():
    df = load_study(rb.STUDY_PATH)
    assert len(df) == 15825
    assert study_info(rb.STUDY_PATH)["rows"] == 15825


@pytest.mark.parametrize("manifest", [True, False])
def test_load_study_detects_every_flipped_byte(tmp_path, manifest):
    df = _study(6)
    path = save_study(df, tmp_path / "s.parquet", info={"seed": 0})
    if not manifest:
        path.with_suffix(".json").unlink()
    good = path.read_bytes()
    silent = []
    # every third byte here; every byte and three bits of each, by hand: none silent
    for pos in range(int(manifest), len(good), 9 if manifest else 3):
        bad = bytearray(good)
        bad[pos] ^= 0x10
        path.write_bytes(bytes(bad))
        try:
            back = load_study(path)
            info = study_info(path)
        except ValueError as err:
            assert str(path) in str(err)
            continue
        if not (back.equals(df) and info == {"seed": 0}):
            silent.append(pos)
    assert silent == []


@pytest.mark.parametrize("content", [b"", b"PAR1", b"not a parquet file at all"])
def test_load_study_on_garbage_names_the_file(tmp_path, content):
    path = tmp_path / "s.parquet"
    path.write_bytes(content)
    with pytest.raises(ValueError, match="s.parquet"):
        load_study(path)


def test_save_study_survives_kill_9(tmp_path):
    target = tmp_path / "study.parquet"
    n = 400_000  # ~0.1 s a write: the kills land inside writes
    versions = [pd.DataFrame({"plant": np.arange(n), "rmse_pct": np.full(n, float(k))}) for k in (0, 1)]
    temps_seen = 0
    for _ in _kill_mid_write(target, _study_writer, versions, kills=8):
        raw = pd.read_parquet(target)          # the parquet is always one whole version
        k = int(raw["rmse_pct"].iloc[0])
        pd.testing.assert_frame_equal(raw, versions[k], check_exact=True)
        assert study_info(target) == {"version": k}
        try:
            pd.testing.assert_frame_equal(load_study(target), versions[k], check_exact=True)
        except ValueError as err:              # killed between the parquet and its json: detected
            assert "does not belong" in str(err)
        temps_seen += bool(_temps(tmp_path))
    assert temps_seen
    save_study(versions[0], target, info={"version": 0})
    assert _temps(tmp_path) == []
    assert load_study(target).equals(versions[0])


# --- defect 3: the robustness CLI ---------------------------------------------------------------

def _fake_run(calls):
    def run(n_plants, mpc2_plants, seed, episodes, **kw):
        calls.append((n_plants, mpc2_plants))
        return _study(), {"n_plants": n_plants, "mpc2_plants": mpc2_plants}
    return run


def test_cli_refuses_to_overwrite_without_the_flag(tmp_path, monkeypatch, capsys):
    calls = []
    monkeypatch.setattr(rb, "run_robustness", _fake_run(calls))
    # the default --out is the committed study; a copy stands in for it, should the guard fail
    original = rb.STUDY_PATH.read_bytes()
    committed = tmp_path / "committed.parquet"
    committed.write_bytes(original)
    monkeypatch.setattr(rb, "STUDY_PATH", committed)
    with pytest.raises(SystemExit):
        rb.main(["--plants", "3"])
    assert "--overwrite" in capsys.readouterr().err and calls == []
    assert committed.read_bytes() == original
    out = tmp_path / "s.parquet"
    assert rb.main(["--plants", "3", "--out", str(out)]) == 0
    assert calls == [(3, 3)]                            # the default MPC2 subset fits 3 plants
    with pytest.raises(SystemExit):
        rb.main(["--plants", "3", "--out", str(out)])
    assert rb.main(["--plants", "4", "--out", str(out), "--overwrite"]) == 0
    assert calls[-1] == (4, 4) and study_info(out)["n_plants"] == 4
    assert json.loads(out.with_suffix(".json").read_text())["n_plants"] == 4


@pytest.mark.parametrize("args, match", [(["--plants", "3", "--mpc2-plants", "5"], "--mpc2-plants"),
                                         (["--plants", "0"], "--plants"), (["--mpc2-plants", "-1"], "--mpc2-plants"),
                                         (["--episodes", "0"], "--episodes"), (["--dask", "-1"], "--dask"),
                                         (["--workers", "0"], "--workers"), (["--seed", "-2"], "--seed")])
def test_cli_bad_values_are_clear_errors(tmp_path, monkeypatch, capsys, args, match):
    calls = []
    monkeypatch.setattr(rb, "run_robustness", _fake_run(calls))
    monkeypatch.setattr(rb, "STUDY_PATH", tmp_path / "committed.parquet")
    with pytest.raises(SystemExit):
        rb.main(args + ["--out", str(tmp_path / "s.parquet")])
    assert match in capsys.readouterr().err and calls == []


def test_run_robustness_default_mpc2_plants_fit_any_n_plants(monkeypatch):
    seen = []

    def fake_study(sc, plants, controllers, settings, seed, **kw):
        seen.append((list(controllers), len(plants)))
        return pd.DataFrame({"plant": range(len(plants)), "setting": "model error", "controller": list(controllers)[0]})

    monkeypatch.setattr(rb, "train_agents", lambda *a, **kw: {})
    monkeypatch.setattr(rb, "run_study", fake_study)
    rb.run_robustness(n_plants=3, days=5, progress=False)     # MPC2 on min(MPC2_PLANTS, 3) plants
    assert (["MPC2"], 3) in seen and (["MPC2"], 1) in seen
    with pytest.raises(ValueError, match="mpc2_plants"):
        rb.run_robustness(n_plants=3, mpc2_plants=5)


# --- defect 4: GrowthFit ------------------------------------------------------------------------

@pytest.fixture(scope="module")
def small_fit():
    return E.GrowthFit(data=E.growth_data().upto(84))


@pytest.mark.parametrize("theta, match", [([np.nan, np.nan], "finite"), ([1.0], "2 values"),
                                          ([1.0, 0.1, 3.0], "2 values"), ([-1.0, 0.05], "h"),
                                          ([0.8, 0.0], "k_min"), ([[0.8, 0.05]], "2 values"), ("ab", "numbers")])
def test_growthfit_checks_theta(small_fit, theta, match):
    for method in (small_fit.predict, small_fit.season, small_fit.jacobian, small_fit.residuals):
        with pytest.raises(ValueError, match=match):
            method(theta)


def test_growthfit_predict_unchanged_for_valid_theta(small_fit):
    assert small_fit.predict([0.7585, 0.0574]).round(2).tolist() == [25.33, 62.08, 115.98]


@pytest.mark.parametrize("kw, match", [(dict(y=[1.0, 2.0]), "y must"), (dict(y=[np.nan] * 3), "y must"),
                                       (dict(y=[[1.0, 2.0, 3.0]]), "y must"), (dict(x0=[1.0]), "x0"),
                                       (dict(x0=[np.nan, 0.1]), "x0"), (dict(fixed={"b": 1.0}), "fixed"),
                                       (dict(fixed={"h": -1.0}), "fixed"), (dict(fixed=[1.0]), "fixed")])
def test_growthfit_fit_checks_its_inputs(small_fit, kw, match):
    with pytest.raises(ValueError, match=match):
        small_fit.fit(**kw)


@pytest.mark.parametrize("kw, match", [(dict(s2=0.0), "s2"), (dict(s2=np.nan), "s2"), (dict(s2=-1.0), "s2"),
                                       (dict(name="b"), "name"), (dict(span=0.0), "span"), (dict(se=0.0), "se")])
def test_profile_checks_its_inputs(small_fit, kw, match):
    args = dict(theta=np.array([0.7585, 0.0574]), s2=0.1, name="h", points=3, se=0.2) | kw
    with pytest.raises(ValueError, match=match):
        E.profile(small_fit, **args)


# --- defect 8: the study's entry points -----------------------------------------------------------

def test_settings_of_an_unknown_distribution():
    with pytest.raises(ValueError, match="distribution"):
        rb.settings("bogus")


@pytest.mark.parametrize("kw", [dict(individual="no"), dict(individual=1), dict(cv0=-0.1), dict(cv0="x")])
def test_setting_needs_real_values(kw):
    with pytest.raises(ValueError, match="Setting"):
        Setting("x", **kw)


@pytest.mark.parametrize("chunksize", [0, -1, 1.5, True])
def test_run_study_checks_chunksize(chunksize):
    import concurrent.futures as cf

    with pytest.raises(ValueError, match="chunksize"):
        run_study(SHORT, box_plants(1, 0.1), {"bb": BangBang()}, chunksize=chunksize, progress=False)
    with cf.ThreadPoolExecutor(1) as ex, pytest.raises(ValueError, match="chunksize"):
        run_study(SHORT, box_plants(1, 0.1), {"bb": BangBang()}, chunksize=chunksize, executor=ex, progress=False)


@pytest.mark.parametrize("kw, match", [(dict(timeout=0), "timeout"), (dict(timeout=np.nan), "timeout"),
                                       (dict(lockstep="yes"), "lockstep")])
def test_run_study_checks_its_flags(kw, match):
    with pytest.raises(ValueError, match=match):
        run_study(SHORT, box_plants(1, 0.1), {"bb": BangBang()}, progress=False, **kw)


def _pairs():
    return pd.DataFrame({"distribution": "box", "plant": [0, 1, 2, 0, 1, 2], "setting": "model error",
                         "controller": ["bang-bang"] * 3 + ["PID"] * 3,
                         "rmse_pct": [10.0, 12.0, 14.0, 11.0, 15.0, 16.0]})


def test_paired_differences_refuses_duplicated_rows():
    df = _pairs()
    with pytest.raises(ValueError, match="more than once.*'PID'"):
        rb.paired_differences(pd.concat([df, df.iloc[[4]]]), metrics=("rmse_pct",), n_boot=100)
    with pytest.raises(ValueError, match="more than once.*'bang-bang'"):
        rb.paired_differences(pd.concat([df, df.iloc[[0]]]), metrics=("rmse_pct",), n_boot=100)
    with pytest.raises(ValueError, match="more than once"):
        rb.summary_table(pd.concat([df, df.iloc[[0]]]), metrics=("rmse_pct",))


@pytest.mark.parametrize("fn", [rb.summary_table, rb.paired_differences])
def test_study_tables_name_a_missing_column(fn):
    with pytest.raises(ValueError, match="food_g"):
        fn(_pairs(), metrics=("rmse_pct", "food_g"))
    with pytest.raises(ValueError, match="setting"):
        fn(_pairs().drop(columns="setting"), metrics=("rmse_pct",))
    with pytest.raises(TypeError, match="DataFrame"):
        fn(_pairs().to_dict(), metrics=("rmse_pct",))


@pytest.mark.parametrize("fn", [rb.summary_table, rb.paired_differences])
def test_study_tables_refuse_nan_metrics(fn):
    df = _pairs()
    df.loc[4, "rmse_pct"] = np.nan
    with pytest.raises(ValueError, match=r"rmse_pct.*1 row.*plant 1.*'PID'"):
        fn(df, metrics=("rmse_pct",))


# --- defect 9: a Dask cluster without workers -----------------------------------------------------

def test_run_study_gives_up_on_a_cluster_without_workers():
    distributed = pytest.importorskip("distributed")
    plants = box_plants(2, 0.1, seed=1)
    ctrls = {"bb": BangBang()}
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cl, \
            distributed.Client(cl) as client:
        ok = run_study(SHORT, plants, ctrls, seed=1, client=client, timeout=5, progress=False)
        assert len(ok) == 2
        # the only worker goes away: the chunks can never run
        cl.scale(0)
        deadline = time.time() + 10
        while client.scheduler_info()["workers"] and time.time() < deadline:
            time.sleep(0.05)
        t0 = time.perf_counter()
        with pytest.raises(TimeoutError, match="no worker for 1 s"):
            run_study(SHORT, plants, ctrls, seed=1, client=client, chunksize=1, timeout=1.0, progress=False)
        assert time.perf_counter() - t0 < 10


def test_run_study_survives_one_killed_worker():
    """A killed worker (of two) is Dask's to handle: its chunks run again, the table is whole and the same."""
    import signal

    distributed = pytest.importorskip("distributed")
    season = fishlib.case(1, n_fish=10)
    plants = box_plants(16, 0.1, seed=1)
    ctrls = {"bb": BangBang()}
    ref = run_study(season, plants, ctrls, seed=3, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
            distributed.Client(cl) as client:
        victim = next(iter(client.run(os.getpid).values()))
        threading.Timer(0.5, os.kill, (victim, signal.SIGKILL)).start()
        t0 = time.perf_counter()
        df = run_study(season, plants, ctrls, seed=3, client=client, chunksize=1, timeout=5, progress=False)
        assert time.perf_counter() - t0 > 0.5   # the kill landed during the run
    pd.testing.assert_frame_equal(ref.drop(columns="solve_time_s"), df.drop(columns="solve_time_s"), check_exact=True)
