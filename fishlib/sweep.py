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
(pyarrow) and :func:`load_study` reads it back exactly.
"""
from __future__ import annotations

import concurrent.futures as cf
import copy
import math
from dataclasses import dataclass, fields
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd

from .checks import check_int
from .measurement import Sampling
from .params import Params
from .plants import IndividualFish, PopulationPlant
from .water import WaterModel

RESULT_KEYS = ("deaths", "n_fish", "rmse_pct", "food_g", "fcr", "final_weight_g", "final_biomass_g",
               "failed_solves", "solve_time_s")
#: columns that are wall-clock measurements, not results (left out of determinism checks)
TIMING_COLUMNS = ("solve_time_s",)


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
        the plant's ``growth`` is then set to ``"per_capita"``.
    cv0 : float or None
        Spread of the stocked weights for ``individual`` (None: the data's day-0 spread).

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

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"Setting.name must be a non-empty string, got {self.name!r}")
        if self.measurement is not None and not isinstance(self.measurement, Sampling):
            raise ValueError(f"Setting.measurement must be None or a Sampling, got {self.measurement!r}")
        if self.water is not None and not isinstance(self.water, WaterModel):
            raise ValueError(f"Setting.water must be None or a WaterModel, got {self.water!r}")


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
    from .simulate import children, simulate

    water_ss, sim_ss = children(seed, 2)
    water = None
    ctrl_scenario = scenario
    if setting.water is not None:
        water = setting.water.sample(scenario, np.random.default_rng(water_ss))
        ctrl_scenario = scenario.replace(**setting.water.seasonal_mean(scenario))
    if setting.individual:
        plant_obj = IndividualFish(plant.replace(growth="per_capita"), cv0=setting.cv0)
    else:
        plant_obj = PopulationPlant(plant)
    r = simulate(ctrl_scenario, controller, scenario.params, plant=plant_obj, measurement=setting.measurement,
                 water=water, seed=sim_ss)
    return r.row(RESULT_KEYS)


def _job(scenario, cell, controller):
    _, plant, setting, _, ss = cell
    return run_cell(scenario, plant, setting, controller, ss)


def _run_chunk(scenario, cells, lockstep=True):
    """Run a list of (key, plant, setting, controller, seed) cells; return [(key, summary)].

    MPC1 cells of the same controller run in lockstep (:func:`fishlib.batching.run_lockstep`),
    one mapped solver call per day for all of them; the others one after the other.
    """
    from .batching import run_lockstep
    from .controllers import MPC1

    # each chunk works on its own (shallow) copies: chunks may run at once in threads, and a
    # controller's season state is created by its setup()
    own = {}
    for cell in cells:
        own.setdefault(id(cell[3]), copy.copy(cell[3]))
    out, groups = [], {}
    for cell in cells:
        ctrl = own[id(cell[3])]
        if lockstep and isinstance(ctrl, MPC1):   # MPC1 and its subclasses (AdaptiveMPC1)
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
            return Client(client).get_executor(), True
        if not isinstance(client, Client):
            raise ValueError(f"client must be a dask.distributed Client or a scheduler address, got {client!r}")
        return client.get_executor(), False
    return None, False


def _n_workers(executor) -> int:
    n = getattr(executor, "_max_workers", None)
    if n is None and hasattr(executor, "_client"):
        n = len(executor._client.scheduler_info().get("workers", {})) or None
    return int(n or 1)


def run_study(scenario, plants, controllers: dict, settings=(Setting(),), seed: int = 0, *, executor=None,
              client=None, workers: int | None = None, chunksize: int | None = None,
              lockstep: bool = True, progress: bool = True) -> pd.DataFrame:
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
        Cells per task (default: about four tasks per worker, at most 64 cells; in
        process, 64).
    lockstep : bool
        Run a chunk's MPC1 cells in lockstep, their daily NLPs in one solver call
        (:mod:`fishlib.batching`); False runs them one by one. Same table either way.
    progress : bool
        Show a progress bar over the cells.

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
    plants = list(plants)
    if not plants or not all(isinstance(p, Params) for p in plants):
        raise ValueError("plants must be a non-empty sequence of fishlib Params")
    if not isinstance(controllers, dict) or not controllers:
        raise ValueError("controllers must be a non-empty dict of label -> Controller")
    settings = list(settings)
    if not settings or not all(isinstance(s, Setting) for s in settings):
        raise ValueError("settings must be a non-empty sequence of fishlib.sweep.Setting")
    if len({s.name for s in settings}) != len(settings):
        raise ValueError(f"settings must have distinct names, got {[s.name for s in settings]}")
    seed = check_int("seed", seed, 0)

    n_s = len(settings)
    pair_seeds = np.random.SeedSequence(seed).spawn(len(plants) * n_s)
    labels = list(controllers)
    # controller-major, so that a chunk holds many cells of one controller (lockstep batches)
    cells = [((i, s, c), plants[i], settings[s], controllers[labels[c]], pair_seeds[i * n_s + s])
             for c in range(len(labels)) for i in range(len(plants)) for s in range(n_s)]

    ex, owned = _executor(executor, client, workers)
    results = {}
    bar = tqdm(total=len(cells), desc="study", unit="season", disable=not progress, leave=False)
    try:
        if ex is None:
            size = check_int("chunksize", chunksize or 64, 1)
            for k in range(0, len(cells), size):
                for key, summary in _run_chunk(scenario, cells[k:k + size], lockstep):
                    results[key] = summary
                bar.update(min(size, len(cells) - k))
        else:
            size = chunksize or max(1, min(64, math.ceil(len(cells) / (4 * _n_workers(ex)))))
            size = check_int("chunksize", size, 1)
            futures = {ex.submit(_run_chunk, scenario, cells[k:k + size], lockstep): min(size, len(cells) - k)
                       for k in range(0, len(cells), size)}
            for fut in cf.as_completed(futures):
                for key, summary in fut.result():
                    results[key] = summary
                bar.update(futures[fut])
    finally:
        bar.close()
        if owned:
            ex.shutdown(wait=True)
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


def save_study(df: pd.DataFrame, path) -> Path:
    """Write a study table as Parquet (pyarrow); :func:`load_study` reads it back exactly.

    Examples
    --------
    >>> import tempfile
    >>> df = pd.DataFrame({"controller": ["bang-bang", "PID"], "rmse_pct": [16.34, 26.02]})
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = save_study(df, Path(folder) / "study.parquet")
    ...     same = load_study(path).equals(df)
    >>> path.name, same
    ('study.parquet', True)
    """
    path = Path(path)
    df.to_parquet(path, engine="pyarrow", index=False)
    return path


def load_study(path) -> pd.DataFrame:
    """Read a table written by :func:`save_study`.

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
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"study file not found: {path}")
    return pd.read_parquet(path, engine="pyarrow")


__all__ = ["Setting", "run_cell", "run_study", "save_study", "load_study", "RESULT_KEYS", "TIMING_COLUMNS"]
