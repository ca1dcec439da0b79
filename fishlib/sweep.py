"""The sweep engine: (plant, setting, controller) cells through any concurrent.futures Executor.

A study is a grid of cells: every plant (a ``Params`` the plant integrates, e.g. from
:func:`fishlib.plants.box_plants`) meets every noise :class:`Setting` (how the fish are
weighed, what water the pond has, whether the fish differ) under every controller. The
cells run

* in this process (the default, no executor at all);
* on local processes: ``workers=2`` (a ``ProcessPoolExecutor``), or any
  ``concurrent.futures.Executor`` you pass as ``executor=``;
* on Dask: ``client=`` a ``dask.distributed.Client`` or a scheduler address such as
  ``"tcp://10.0.0.5:8786"``; the cells then go through ``client.get_executor()``, so the
  same call scales from a ``LocalCluster`` to a cluster of many machines.

Determinism. Every (plant, setting) pair gets its own child of
``numpy.random.SeedSequence(seed).spawn(...)``, fixed by its position in the grid, never by
the executor; the water draw and the plant's and weighing's draws descend from it. All
controllers of a pair share it: common random numbers, so every controller meets the same
plant, the same water and the same weighing noise, and their differences are paired. A cell's
result depends on nothing else, so the table is bit-identical whatever the executor and the
number of workers (tests/test_sweep.py checks in-process, 2 processes and a 2-worker Dask
``LocalCluster`` against each other). Wall-clock columns (``solve_time_s``) are the only
exception; they are measurements of the machine, not results.

Cells are sent in chunks (``chunksize`` cells per task, default about four tasks per worker)
to keep the per-task overhead small. In a chunk, the MPC1 cells of one controller run in
lockstep with one solver call per day for all of them (:mod:`fishlib.batching`; identical
plans), the others one after the other; each controller is reused across its cells
(``setup`` resets a controller's season state, and MPC1 reuses its solver, see
:class:`fishlib.controllers.MPC1`).

The result is a tidy DataFrame, one row per cell: ``plant``, ``setting``, ``controller``,
the plant's varied parameters as ``plant_<name>``, and the season summary of
:func:`fishlib.simulate` (deaths, n_fish, rmse_pct, food_g, fcr, final_weight_g,
final_biomass_g, failed_solves, solve_time_s). :func:`save_study` writes it as Parquet
(pyarrow), atomically and with the run's information inside, and :func:`load_study` reads it
back exactly, or refuses a file that is not what was written.

On Dask, a cluster that has no worker left (all died, or were retired) cannot finish the
study: :func:`run_study` raises TimeoutError after ``timeout`` seconds without one. A
worker that dies while others live is Dask's to handle: its chunks are computed again
elsewhere, and no result is lost or counted twice.
"""
from __future__ import annotations

import concurrent.futures as cf
import copy
import hashlib
import io
import json
import math
import os
import time
from dataclasses import dataclass, fields
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd

from .atomic import write_atomic
from .checks import check_bool, check_choice, check_int, check_real
from .measurement import Sampling
from .params import Params
from .plants import IndividualFish, PopulationPlant
from .pond import Pond
from .simulate import SUMMARY_KEYS
from .water import WaterModel

#: A study's result columns: every key of a season's summary (:data:`fishlib.simulate.SUMMARY_KEYS`).
RESULT_KEYS = SUMMARY_KEYS
#: the extra summary keys of a setting with a pond (energy in kWh, exchanged water in m3)
POND_KEYS = ("energy_kwh", "heat_kwh", "aeration_kwh", "exchange_m3")
#: columns that are wall-clock measurements, not results (left out of determinism checks)
TIMING_COLUMNS = ("solve_time_s",)
#: Seconds :func:`run_study` waits while a Dask cluster has no worker before it gives up. Long
#: enough for a nanny to restart a killed worker, or a cluster to get its first one.
WORKER_TIMEOUT_S = 300.0
# the key of the run's info and the content digest in a saved study's Parquet metadata, and a
# second key that also holds it: a file with the marker somewhere but no readable entry is
# damaged, not a study from before the metadata (one flipped byte cannot remove both)
_META_KEY = b"fishlib.study"
_MARK_KEY = b"fishlib.study.format"
#: What the controllers know of a setting's disturbed water (:class:`Setting`'s ``forecast``).
SETTING_FORECASTS = ("seasonal", "perfect", "persistence")


@dataclass(frozen=True)
class Setting:
    """A noise setting of a study: weighing, water and whether the fish differ.

    Parameters
    ----------
    name : str
        Label in the output's ``setting`` column.
    measurement : Sampling or None
        How the controllers see the weight (None: the true mean every morning).
    water : WaterModel or None
        The pond's water, drawn per plant (None: the scenario's profiles, known exactly).
        When given, controllers know only its seasonal mean (their scenario's profiles).
    individual : bool
        Simulate every fish (:class:`fishlib.plants.IndividualFish`, per-capita growth);
        the plant's ``growth`` is then set to ``"per_capita"``. True or False only.
    cv0 : float or None
        Spread of the stocked weights for ``individual``, in [0, 1/3) (None: the data's
        day-0 spread).
    pond : fishlib.pond.Pond or None
        None: the paper's loop (MPC2 sets the water). A Pond: the water is the pond's answer
        to every controller's actions and to the disturbance (the setting's ``water`` or the
        scenario's), see :func:`fishlib.simulate`.
    forecast : str
        What the controllers know of the disturbed ``water`` (issue 20: forecast error in its
        own column): ``"seasonal"`` (default: the seasonal mean, MPC1's profile forecast and
        the pond's actuators), ``"perfect"`` (the controllers' scenario holds the drawn water
        itself), ``"persistence"`` (MPC1 holds today's measured water over its horizon,
        ``forecast="persistence"``; the pond's actuators expect yesterday's disturbance).
        Controllers without a water forecast (bang-bang, PID, Q-learning) see the same in all
        three.
    growth_cv : float
        For ``individual``: the spread of the fish's own growth multipliers, in [0, 1/3)
        (:class:`fishlib.plants.IndividualFish`; 0, the default: fish that converge).

    Examples
    --------
    >>> Setting().name
    'exact'
    """

    name: str = "exact"
    measurement: Sampling | None = None
    water: WaterModel | None = None
    individual: bool = False
    cv0: float | None = None
    pond: object = None
    forecast: str = "seasonal"
    growth_cv: float = 0.0

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"Setting.name must be a non-empty string, got {self.name!r}")
        if self.measurement is not None and not isinstance(self.measurement, Sampling):
            raise ValueError(f"Setting.measurement must be None or a Sampling, got {self.measurement!r}")
        if self.water is not None and not isinstance(self.water, WaterModel):
            raise ValueError(f"Setting.water must be None or a WaterModel, got {self.water!r}")
        # 'no' or 1 would be truthy: only a real bool chooses the plant
        object.__setattr__(self, "individual", check_bool("Setting.individual", self.individual))
        if self.cv0 is not None:
            object.__setattr__(self, "cv0", check_real("Setting.cv0", self.cv0, 0.0, 1.0 / 3.0, hi_open=True))
        if self.pond is not None and not isinstance(self.pond, Pond):
            raise ValueError(f"Setting.pond must be None or a fishlib.pond.Pond, got {self.pond!r:.80}")
        check_choice("Setting.forecast", self.forecast, SETTING_FORECASTS)
        object.__setattr__(self, "growth_cv", check_real("Setting.growth_cv", self.growth_cv, 0.0, 1.0 / 3.0,
                                                         hi_open=True))
        if self.growth_cv and not self.individual:
            raise ValueError("Setting.growth_cv needs individual=True (a population plant has no fish of its own)")


def run_cell(scenario, plant: Params, setting: Setting, controller, seed: np.random.SeedSequence) -> dict:
    """One season of one cell: the summary dict of :func:`fishlib.simulate`.

    ``seed`` is the (plant, setting) pair's SeedSequence; its first child draws the water,
    its second seeds ``simulate`` (stocked weights, deaths, weighing noise).

    Examples
    --------
    >>> from fishlib import case
    >>> from fishlib.controllers import BangBang
    >>> sc = case(1)
    >>> sc = sc.first_days(30)  # a month
    >>> exact = run_cell(sc, sc.params, Setting(), BangBang(), np.random.SeedSequence(0))
    >>> weighed = run_cell(sc, sc.params, Setting(measurement=Sampling()), BangBang(), np.random.SeedSequence(0))
    >>> round(exact["rmse_pct"], 3), round(weighed["rmse_pct"], 3)  # weekly samples of 5 fish track worse
    (17.017, 20.313)
    """
    from .scenarios import Scenario
    from .simulate import children, simulate

    # once a season, not a day: cheap next to the season itself
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a fishlib Scenario, got {type(scenario).__name__}")
    if not isinstance(plant, Params):
        raise ValueError(f"plant must be a fishlib Params, got {type(plant).__name__}")
    if not isinstance(setting, Setting):
        raise ValueError(f"setting must be a fishlib.sweep.Setting, got {type(setting).__name__}")
    _check_controller("controller", controller)
    if not isinstance(seed, np.random.SeedSequence):
        raise ValueError(f"seed must be a numpy SeedSequence (the (plant, setting) pair's), got {type(seed).__name__}")
    water_ss, sim_ss = children(seed, 2)
    water = None
    ctrl_scenario = scenario
    if setting.water is not None:
        water = setting.water.sample(scenario, np.random.default_rng(water_ss))
        known = water if setting.forecast == "perfect" else setting.water.seasonal_mean(scenario)
        ctrl_scenario = scenario.replace(**known)
    if setting.individual:
        plant_obj = IndividualFish(plant.replace(growth="per_capita"), cv0=setting.cv0, growth_cv=setting.growth_cv)
    else:
        plant_obj = PopulationPlant(plant)
    pond = setting.pond
    persist = setting.forecast == "persistence"
    if persist and pond is not None:
        pond = pond.replace(forecast="persistence")
    # MPC1's forecast switched for this season only (the controller may serve other cells)
    saved = getattr(controller, "forecast", None) if persist else None
    if saved is not None:
        controller.forecast = "persistence"
    try:
        r = simulate(ctrl_scenario, controller, scenario.params, plant=plant_obj, measurement=setting.measurement,
                     water=water, seed=sim_ss, pond=pond)
    finally:
        if saved is not None:
            controller.forecast = saved
    out = r.row(RESULT_KEYS)
    if pond is not None:
        out.update({k: r.summary[k] for k in POND_KEYS})
    return out


def _check_controller(name: str, controller) -> None:
    if not (callable(getattr(controller, "setup", None)) and callable(getattr(controller, "make_step", None))):
        raise ValueError(f"{name} must be a fishlib Controller (with setup and make_step), got {controller!r:.80}")


def _sequence(name: str, values, what: str) -> list:
    if isinstance(values, (str, bytes, dict)) or not hasattr(values, "__iter__"):
        raise ValueError(f"{name} must be a non-empty sequence of {what}, got {values!r:.80}")
    return list(values)


def _job(scenario, cell, controller):
    _, plant, setting, _, ss = cell
    return run_cell(scenario, plant, setting, controller, ss)


def _run_chunk(scenario, cells, lockstep=True):
    """Run a list of (key, plant, setting, controller, seed) cells; return [(key, summary)].

    MPC1 cells of the same controller run in lockstep (:func:`fishlib.batching.run_lockstep`),
    one mapped solver call per day for all of them; the others one after the other.
    """
    from .batching import run_lockstep

    # each chunk works on its own (shallow) copies: chunks may run at once in threads, and a
    # controller's season state is created by its setup()
    own = {}
    for cell in cells:
        own.setdefault(id(cell[3]), copy.copy(cell[3]))
    out, groups = [], {}
    for cell in cells:
        ctrl = own[id(cell[3])]
        # a capability of the controller (MPC1 and AdaptiveMPC1; not MPC1(solver="newton"), whose
        # solve is cheaper than the lockstep threads' handoffs: Controller.runs_in_lockstep)
        if lockstep and getattr(ctrl, "runs_in_lockstep", False):
            groups.setdefault(id(ctrl), []).append(cell)
        else:
            out.append((cell[0], _job(scenario, cell, ctrl)))
    for group in groups.values():
        res = run_lockstep([partial(_job, scenario, c) for c in group], own[id(group[0][3])], scenario.params)
        out.extend((c[0], r) for c, r in zip(group, res))
    return out


def _varied(plants, nominal: Params) -> list[str]:
    names = [f.name for f in fields(Params) if f.name not in ("growth", "mortality_term")]
    return [n for n in names if any(getattr(p, n) != getattr(nominal, n) for p in plants)]


def _executor(executor, client, workers):
    """(executor, owned): the Executor to use and whether run_study must shut it down."""
    given = sum(x is not None for x in (executor, client, workers))
    if given > 1:
        raise ValueError("give at most one of executor=, client= and workers=")
    if executor is not None:
        if not isinstance(executor, cf.Executor):
            raise ValueError(f"executor must be a concurrent.futures.Executor, got {type(executor).__name__}")
        return executor, False
    if workers is not None:
        return cf.ProcessPoolExecutor(check_int("workers", workers, 1)), True
    if client is not None:
        from distributed import Client

        if isinstance(client, str):
            try:
                return Client(client).get_executor(), True
            except (ValueError, TypeError) as exc:   # a malformed address
                raise ValueError(f"client must be a Dask Client or a scheduler address such as "
                                 f"'tcp://10.0.0.5:8786', got {client!r} ({exc})") from None
        if not isinstance(client, Client):
            raise ValueError(f"client must be a dask.distributed Client or a scheduler address, got {client!r}")
        return client.get_executor(), False
    return None, False


def _alive_workers(executor) -> int | None:
    """Workers a Dask executor's cluster has now (0 when its scheduler cannot be reached); None: not Dask."""
    client = getattr(executor, "_client", None)
    if client is None:
        return None
    try:
        return len(client.scheduler_info().get("workers", {}))
    except Exception:   # the scheduler is gone: nothing will run the chunks
        return 0


def _n_workers(executor) -> int:
    n = getattr(executor, "_max_workers", None)
    if n is None and hasattr(executor, "_client"):
        n = len(executor._client.scheduler_info().get("workers", {})) or None
    return int(n or 1)


def _collect(futures: dict, results: dict, bar, ex, timeout: float | None) -> None:
    """Gather the chunks' results as they finish; TimeoutError once the cluster has had no worker for ``timeout`` s."""
    pending = set(futures)
    poll = None if timeout is None else min(1.0, timeout)
    alone_since = None
    while pending:
        done, pending = cf.wait(pending, timeout=poll, return_when=cf.FIRST_COMPLETED)
        for fut in done:
            for key, summary in fut.result():
                results[key] = summary
            bar.update(futures[fut])
        if done or timeout is None or _alive_workers(ex) != 0:
            alone_since = None
            continue
        alone_since = time.monotonic() if alone_since is None else alone_since
        if time.monotonic() - alone_since >= timeout:
            for fut in pending:
                fut.cancel()
            raise TimeoutError(f"run_study: the Dask cluster has had no worker for {timeout:g} s, with "
                               f"{len(pending)} of {len(futures)} chunks not done; start workers and run again "
                               "(timeout= sets the wait, None waits forever)")


def run_study(scenario, plants, controllers: dict, settings=(Setting(),), seed: int = 0, *, executor=None,
              client=None, workers: int | None = None, chunksize: int | None = None,
              lockstep: bool = True, progress: bool = True, timeout: float | None = WORKER_TIMEOUT_S) -> pd.DataFrame:
    """Run every (plant, setting, controller) cell and return the tidy table.

    Parameters
    ----------
    scenario : Scenario
        The season: reference, stock, the water profiles and the controllers' model
        (``scenario.params``).
    plants : sequence of Params
        The plants integrated (e.g. :func:`fishlib.plants.box_plants`).
    controllers : dict
        Label -> Controller instance (configured, picklable for process or Dask executors).
    settings : sequence of Setting
        The noise settings (names must be distinct).
    seed : int
        Root of the SeedSequence tree (see the module docstring).
    executor : concurrent.futures.Executor, optional
        Any executor (left running).
    client : dask.distributed.Client or str, optional
        A Dask client (left running) or a scheduler address (a client is opened and closed).
    workers : int, optional
        Run on a ``ProcessPoolExecutor`` with this many local processes.
    chunksize : int, optional
        Cells per task, >= 1 (default: about four tasks per worker, at most 64 cells; in
        process, 64).
    lockstep : bool
        Run a chunk's MPC1 cells in lockstep, their daily NLPs in one solver call
        (:mod:`fishlib.batching`); False runs them one by one. Same table either way.
    progress : bool
        Show a progress bar over the cells.
    timeout : float or None
        On Dask, seconds to wait while the cluster has no worker at all (every one died or
        was retired, or the scheduler is gone) before raising TimeoutError; the waiting
        chunks are cancelled. Default :data:`WORKER_TIMEOUT_S` (300 s). A cluster that
        still has a worker, or gets one back (a nanny restarts a killed worker), keeps
        running: a killed worker's chunks are computed again on the others. None waits
        forever. Local processes need none (a dead process breaks the pool, which raises),
        nor threads or the in-process run.

    Returns
    -------
    pandas.DataFrame
        One row per cell, sorted by plant, setting and controller (in the order given).

    Examples
    --------
    >>> import fishlib as fl
    >>> from fishlib.controllers import BangBang
    >>> from fishlib.plants import box_plants
    >>> sc = fl.case(1)
    >>> short = sc.first_days(20)
    >>> df = run_study(short, box_plants(2, seed=0), {"Bang-bang": BangBang()}, progress=False)
    >>> df[["plant", "setting", "controller", "deaths"]].values.tolist()
    [[0, 'exact', 'Bang-bang', 0], [1, 'exact', 'Bang-bang', 0]]
    """
    from .progress import tqdm
    from .scenarios import Scenario

    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a fishlib Scenario, got {type(scenario).__name__}")
    plants = _sequence("plants", plants, "fishlib Params")
    if not plants or not all(isinstance(p, Params) for p in plants):
        raise ValueError("plants must be a non-empty sequence of fishlib Params")
    if not isinstance(controllers, dict) or not controllers:
        raise ValueError("controllers must be a non-empty dict of label -> Controller")
    for label, ctrl in controllers.items():
        _check_controller(f"controllers[{label!r}]", ctrl)
    settings = _sequence("settings", settings, "fishlib.sweep.Setting")
    if not settings or not all(isinstance(s, Setting) for s in settings):
        raise ValueError("settings must be a non-empty sequence of fishlib.sweep.Setting")
    if len({s.name for s in settings}) != len(settings):
        raise ValueError(f"settings must have distinct names, got {[s.name for s in settings]}")
    seed = check_int("seed", seed, 0)
    if chunksize is not None:
        chunksize = check_int("chunksize", chunksize, 1)
    lockstep = check_bool("lockstep", lockstep)
    progress = check_bool("progress", progress)
    if timeout is not None:
        timeout = check_real("timeout", timeout, 0.0, lo_open=True)

    n_s = len(settings)
    pair_seeds = np.random.SeedSequence(seed).spawn(len(plants) * n_s)
    labels = list(controllers)
    # controller-major, so that a chunk holds many cells of one controller (lockstep batches)
    cells = [((i, s, c), plants[i], settings[s], controllers[labels[c]], pair_seeds[i * n_s + s])
             for c in range(len(labels)) for i in range(len(plants)) for s in range(n_s)]

    ex, owned = _executor(executor, client, workers)
    results = {}
    bar = tqdm(total=len(cells), desc="study", unit="season", disable=not progress, leave=False)
    finished = False
    try:
        if ex is None:
            size = chunksize or 64
            for k in range(0, len(cells), size):
                for key, summary in _run_chunk(scenario, cells[k:k + size], lockstep):
                    results[key] = summary
                bar.update(min(size, len(cells) - k))
        else:
            size = chunksize or max(1, min(64, math.ceil(len(cells) / (4 * _n_workers(ex)))))
            futures = {ex.submit(_run_chunk, scenario, cells[k:k + size], lockstep): min(size, len(cells) - k)
                       for k in range(0, len(cells), size)}
            _collect(futures, results, bar, ex, timeout)
        finished = True
    finally:
        bar.close()
        if owned:
            ex.shutdown(wait=finished)   # after an error, do not wait on the chunks left
            if client is not None and isinstance(client, str):
                ex._client.close()

    varied = _varied(plants, scenario.params)
    rows = []
    for (i, s, c) in sorted(results):
        row = {"plant": i, "setting": settings[s].name, "controller": labels[c]}
        row.update({f"plant_{n}": float(getattr(plants[i], n)) for n in varied})
        row.update(results[(i, s, c)])
        rows.append(row)
    df = pd.DataFrame(rows)
    df["plant"] = df["plant"].astype(np.int64)
    for k in ("deaths", "n_fish", "failed_solves"):
        df[k] = df[k].astype(np.int64)
    return df


def _frame_digest(df: pd.DataFrame, info: dict) -> str:
    """sha256 of a table's columns, numeric dtypes, values and ``info``: what load_study must get back."""
    h = hashlib.sha256()
    h.update(json.dumps(info, sort_keys=True).encode())
    h.update(str(len(df)).encode())
    for name in df.columns:
        col = df[name]
        kind = col.dtype.kind if isinstance(col.dtype, np.dtype) else ""
        h.update(json.dumps([str(name), col.dtype.str if kind in "biufcmM" and kind else "values"]).encode())
        if kind and kind in "biufcmM":
            h.update(np.ascontiguousarray(col.to_numpy()).tobytes())
        else:   # strings (object or str dtype alike), categoricals, nullable types: their text
            h.update(json.dumps([None if pd.isna(x) else str(x) for x in col]).encode())
    return h.hexdigest()


def _manifest_path(path: Path) -> Path:
    return path.with_suffix(".json")


def save_study(df: pd.DataFrame, path, info: dict | None = None) -> Path:
    """Write a study table as Parquet (pyarrow) and its manifest ``.json``; :func:`load_study` reads it back exactly.

    ``info`` (a JSON-serialisable dict: the run's configuration and timings) is stored in
    the Parquet file's own metadata, with a sha256 digest of the table and ``info``, so the
    table and its information are written in one step. The file is written atomically
    (:func:`fishlib.atomic.write_atomic`: a temporary file beside it, then one rename), so a
    writer killed mid-write leaves the old whole file or the new one, and the next write
    removes the killed one's temporary file. Then, last, ``path.with_suffix(".json")``:
    ``info`` plus ``parquet_sha256``, the hash of the Parquet file it belongs to. Killed
    between the two renames, the pair disagrees, and :func:`load_study` says so rather than
    pair the table with another run's information (:func:`study_info` still reads the
    run's own from the Parquet file). A file already at ``path`` is replaced (the CLI
    guards the committed study with ``--overwrite``). ``info`` is free metadata: any keys.

    Examples
    --------
    >>> import tempfile
    >>> df = pd.DataFrame({"controller": ["bang-bang", "PID"], "rmse_pct": [16.34, 26.02]})
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = save_study(df, Path(folder) / "study.parquet", info={"seed": 0})
    ...     same, info = load_study(path).equals(df), study_info(path)
    ...     files = sorted(p.name for p in Path(folder).iterdir())
    >>> path.name, same, info, files
    ('study.parquet', True, {'seed': 0}, ['study.json', 'study.parquet'])
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"df must be a pandas DataFrame, got {type(df).__name__}")
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a path (str or path-like), got {type(path).__name__}")
    path = Path(path)
    manifest = _manifest_path(path)
    if manifest == path:
        raise ValueError(f"path must not end in .json (its manifest is the .json beside it), got {path}")
    info = {} if info is None else info
    if not isinstance(info, dict) or "parquet_sha256" in info:
        raise ValueError(f"info must be a dict without the key 'parquet_sha256', got {info!r}")
    try:
        info = json.loads(json.dumps(info))   # what a reader gets back
    except (TypeError, ValueError) as exc:
        raise ValueError(f"info must be JSON-serialisable: {exc}") from None
    if not all(isinstance(k, str) for k in info):
        raise ValueError(f"info's keys must be strings, got {list(info)}")
    table = pa.Table.from_pandas(df, preserve_index=False)
    back = table.to_pandas()   # the digest is of what load_study will read (dtypes as Arrow gives them)
    meta = {**(table.schema.metadata or {}), _MARK_KEY: b"1",
            _META_KEY: json.dumps({"format": 1, "info": info, "digest": _frame_digest(back, info)}).encode()}
    table = table.replace_schema_metadata(meta)
    sha = {}

    def write_parquet(tmp: Path) -> None:
        pq.write_table(table, tmp)
        sha["parquet"] = hashlib.sha256(tmp.read_bytes()).hexdigest()

    write_atomic(path, write_parquet)
    text = json.dumps({**info, "parquet_sha256": sha["parquet"]}, indent=1) + "\n"
    write_atomic(manifest, lambda tmp: tmp.write_text(text))
    return path


def _read_study(path, pair: bool = True) -> tuple[pd.DataFrame, dict, dict | None]:
    """(table, the info stored in the Parquet file or None, the manifest or None), every check done.

    ``pair=False`` skips the checks that the manifest belongs to the Parquet file.
    """
    import pyarrow.parquet as pq

    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a path (str or path-like) to a study file, got {type(path).__name__}")
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"study file not found: {path}")
    raw = path.read_bytes()
    manifest_path = _manifest_path(path)
    manifest = None
    if manifest_path.is_file():
        try:
            manifest = json.loads(manifest_path.read_text())
        except (ValueError, UnicodeDecodeError) as exc:
            raise ValueError(f"study manifest {manifest_path} is not valid JSON: {exc}") from None
        if not isinstance(manifest, dict):
            raise ValueError(f"study manifest {manifest_path} must hold a JSON object, got {type(manifest).__name__}")
        sha = manifest.get("parquet_sha256")
        if pair and sha is not None and sha != hashlib.sha256(raw).hexdigest():
            raise ValueError(f"study manifest {manifest_path} does not belong to {path}: it names a Parquet file "
                             f"of sha256 {str(sha)[:16]}..., not this one (a write of the pair was interrupted, "
                             "or one file was changed or replaced); save the study again. "
                             "study_info reads the run's information from the Parquet file itself")
    try:
        stored = (pq.read_schema(io.BytesIO(raw)).metadata or {}).get(_META_KEY)
        df = pd.read_parquet(io.BytesIO(raw), engine="pyarrow")
    except Exception as exc:   # pyarrow raises several types (OSError, ArrowInvalid, ...) for a damaged file
        raise ValueError(f"study file {path} is not a readable Parquet file: {type(exc).__name__}: {exc}") from None
    if stored is None and _META_KEY in raw:
        raise ValueError(f"study file {path} is damaged: it was written by save_study, but its metadata "
                         "cannot be read")
    info = None
    if stored is not None:
        try:
            meta = json.loads(stored)
            info, digest = meta["info"], meta["digest"]
            if not isinstance(info, dict):
                raise TypeError("info is not an object")
        except (ValueError, KeyError, TypeError, UnicodeDecodeError) as exc:
            raise ValueError(f"study file {path} is damaged: its metadata cannot be read ({exc})") from None
        if not isinstance(df.index, pd.RangeIndex) or df.index.start != 0 or df.index.step != 1 \
                or digest != _frame_digest(df, info):
            raise ValueError(f"study file {path} is damaged: its table does not match the digest written with it")
        if pair and manifest is not None and "parquet_sha256" in manifest and \
                {k: v for k, v in manifest.items() if k != "parquet_sha256"} != info:
            raise ValueError(f"study manifest {manifest_path} is damaged: its information differs from the copy "
                             f"inside {path}")
    return df, info, manifest


def load_study(path) -> pd.DataFrame:
    """Read a table written by :func:`save_study`, checked: anything damaged raises ValueError naming the file.

    A file that cannot be decoded, a table that does not match the digest stored with it,
    or a manifest ``.json`` that belongs to another Parquet file (its ``parquet_sha256``)
    or differs from the information inside it is refused. A study written before the
    digest existed (no fishlib metadata, a manifest without a hash) is read as it is.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = save_study(pd.DataFrame({"deaths": [0, 1]}), Path(folder) / "study.parquet")
    ...     load_study(path)["deaths"].tolist()
    [0, 1]
    >>> load_study("no-such-study.parquet")
    Traceback (most recent call last):
    ...
    FileNotFoundError: study file not found: no-such-study.parquet
    """
    return _read_study(path)[0]


def study_info(path) -> dict:
    """The run's information stored with a study (:func:`save_study`'s ``info``), checked as :func:`load_study`.

    Read from the Parquet file itself, so it always belongs to the table there, even when a
    write was interrupted before the manifest ``.json``; a study written before the
    information was stored inside gives its ``.json`` (or ``{}``).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = save_study(pd.DataFrame({"deaths": [0, 1]}), Path(folder) / "study.parquet", info={"seed": 3})
    ...     study_info(path)
    {'seed': 3}
    """
    _, info, manifest = _read_study(path, pair=False)
    if info is not None:
        return info
    return {k: v for k, v in (manifest or {}).items() if k != "parquet_sha256"}


__all__ = ["Setting", "run_cell", "run_study", "save_study", "load_study", "study_info", "RESULT_KEYS",
           "TIMING_COLUMNS", "WORKER_TIMEOUT_S"]
