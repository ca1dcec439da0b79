"""The published growth trials beyond the Dampin pond (data/tilapia_growth_trials.csv), validated.

Three small datasets (see data/README.md), one row per (dataset, treatment, day):

* ``workagegn2012``: 4.19 g fish, 90 days at 24, 30 and 32 degC, 10 % of body weight a day
  (two points per treatment: start and end, from the abstract);
* ``actasci_strains``: about 1.4 g fish, 60 days at 22, 28 and 30 degC, ration not stated
  (two points per treatment, from the abstract; read here as fed to satiation);
* ``bhujel2007``: 33-43 g broodfish at 25 degC (the AmP entry's value) fed 1, 2 or 3 % of
  biomass a day for 112 days (33-45 digitised figure points per treatment, several replicate
  groups per date).

:func:`load_trials` checks every row and raises ValueError naming the file and its line for a
missing, duplicated or unknown row or a value in the wrong unit. :func:`trial_groups` turns the
table into one :class:`Trial` per treatment, the start being its first (earliest) point.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .checks import check_choice, check_real
from .data import DATA_DIR, read_checked_csv

TRIALS_FILE = "tilapia_growth_trials.csv"
COLUMNS = ("dataset", "treatment", "temperature_c", "ration", "day", "mean_weight_g", "source")
#: The treatments of each dataset (the file must hold all of them, and nothing else).
TREATMENTS = {
    "workagegn2012": ("24C", "30C", "32C"),
    "actasci_strains": ("22C", "28C", "30C"),
    "bhujel2007": ("1%BW", "2%BW", "3%BW"),
}
#: Plausible ranges, to catch a value in the wrong unit (degF, kg, weeks...).
T_RANGE = (10.0, 40.0)     # degC: tilapia stop feeding well above 10 and die above ~42
W_RANGE = (0.1, 5000.0)    # g
DAY_RANGE = (0.0, 400.0)   # days
_RATION = re.compile(r"^\s*(\d+(?:\.\d+)?)\s*%\s*(?:BW|of biomass)\s*/\s*day")
_NOT_STATED = "not stated"


@dataclass(frozen=True)
class Trial:
    """One treatment of a trial: constant water, a ration, and the measured mean weights.

    ``ration`` is the daily ration as a fraction of body weight (None: read as satiation);
    ``days`` count from the first point (``day0`` in the source), whose weight is ``w0``.

    Parameters
    ----------
    dataset : str
        The source's key (:data:`TREATMENTS`).
    treatment : str
        The treatment's name.
    T : float
        Water temperature, degC.
    ration : float, optional
        Daily ration, fraction of body weight (None: satiation).
    day0 : float
        Day of the first point in the source.
    w0 : float
        Weight at the first point, g.
    days : ndarray
        Days since the first point.
    weights : ndarray
        Measured mean weights, g.

    Examples
    --------
    >>> t = trial_groups()[0]
    >>> t.dataset, t.treatment, t.T, t.ration, t.w0, t.days.tolist(), t.weights.tolist()
    ('workagegn2012', '24C', 24.0, 0.1, 4.19, [90.0], [29.32])
    """

    dataset: str
    treatment: str
    T: float
    ration: float | None
    day0: float
    w0: float
    days: np.ndarray
    weights: np.ndarray

    def __post_init__(self):
        check_choice("Trial.dataset", self.dataset, tuple(TREATMENTS))
        check_choice("Trial.treatment", self.treatment, TREATMENTS[self.dataset])
        check_real("Trial.T", self.T, *T_RANGE)
        if self.ration is not None:
            check_real("Trial.ration", self.ration, 0.0, 0.3, lo_open=True)
        check_real("Trial.day0", self.day0, *DAY_RANGE)
        check_real("Trial.w0", self.w0, *W_RANGE)
        for name, values, (lo, hi) in (("days", self.days, DAY_RANGE), ("weights", self.weights, W_RANGE)):
            arr = None if isinstance(values, str) else np.asarray(values)
            if (arr is None or arr.dtype.kind not in "iuf" or arr.ndim != 1 or arr.size == 0
                    or not np.isfinite(arr).all() or (arr < lo).any() or (arr > hi).any()):
                raise ValueError(f"Trial.{name} must be a 1-D array of finite numbers in [{lo:g}, {hi:g}], "
                                 f"got {values!r}")
        if np.shape(self.days) != np.shape(self.weights):
            raise ValueError(f"Trial.days and Trial.weights must have one value each per point, got shapes "
                             f"{np.shape(self.days)} and {np.shape(self.weights)}")


def _bad(path, line, msg):
    return ValueError(f"data file {path}, line {line}: {msg}")


def parse_ration(text) -> float | None:
    """A ration string of the file as a fraction of body weight a day (None if not stated).

    Parameters
    ----------
    text : str
        The file's ration entry (e.g. ``"3%"`` or ``"satiation"``).

    Examples
    --------
    >>> parse_ration("10% BW/day, 3 meals"), parse_ration("3% of biomass/day"), parse_ration("not stated in abstract")
    (0.1, 0.03, None)
    """
    if not isinstance(text, str):
        raise ValueError(f"ration must be a text such as '3% BW/day' or 'not stated', got {text!r}")
    if text.strip().lower().startswith(_NOT_STATED):
        return None
    m = _RATION.match(text)
    if not m:
        raise ValueError(f"ration must read '<number>% BW/day' or '<number>% of biomass/day' or 'not stated', "
                         f"got the text {text!r}")
    value = float(m.group(1)) / 100.0
    if not (0.0 < value <= 0.3):
        raise ValueError(f"ration must be in (0, 30] % of body weight a day, got the text {text!r}")
    return value


def load_trials(path: str | Path | None = None) -> pd.DataFrame:
    """The trials table, every row checked (ValueError naming the file and line otherwise).

    Checks: the columns of :data:`COLUMNS`; every dataset and treatment known
    (:data:`TREATMENTS`) and each present; temperature (degC), day and weight (g) finite and
    within :data:`T_RANGE`, :data:`DAY_RANGE`, :data:`W_RANGE`; a treatment's temperature and
    ration the same on all its rows, a ``..C`` treatment at its own temperature; the ration
    readable by :func:`parse_ration`; no row repeated (same dataset, treatment, day and weight).

    Parameters
    ----------
    path : str or Path, optional
        The file; None: the committed one under data/.

    Examples
    --------
    >>> t = load_trials()
    >>> len(t), sorted(t["dataset"].unique())
    (126, ['actasci_strains', 'bhujel2007', 'workagegn2012'])
    """
    path = Path(path) if path is not None else DATA_DIR / TRIALS_FILE
    df = read_checked_csv(path, COLUMNS)  # the data files' one reader: missing file, garbage, columns, empty
    out = df.copy()
    for i, row in df.iterrows():
        line = i + 2  # the header is line 1
        ds, trt = row["dataset"], row["treatment"]
        if ds not in TREATMENTS:
            raise _bad(path, line, f"unknown dataset {ds!r}; known: {sorted(TREATMENTS)}")
        if trt not in TREATMENTS[ds]:
            raise _bad(path, line, f"unknown treatment {trt!r} of {ds}; known: {list(TREATMENTS[ds])}")
        for col, (lo, hi), unit in (("temperature_c", T_RANGE, "degC"), ("day", DAY_RANGE, "days"),
                                    ("mean_weight_g", W_RANGE, "g")):
            val = pd.to_numeric(pd.Series([row[col]]), errors="coerce").iloc[0]
            if not np.isfinite(val) or not (lo <= val <= hi):
                raise _bad(path, line, f"{col} must be a number in [{lo:g}, {hi:g}] {unit} (wrong unit?), "
                                       f"got {row[col]!r}")
            out.at[i, col] = float(val)
        if trt.endswith("C") and float(trt[:-1]) != float(out.at[i, "temperature_c"]):
            raise _bad(path, line, f"treatment {trt} has temperature_c {row['temperature_c']!r} (degC expected "
                                   f"to match)")
        try:
            parse_ration(row["ration"])
        except ValueError as exc:
            raise _bad(path, line, str(exc)) from None
    for col in ("temperature_c", "day", "mean_weight_g"):
        out[col] = out[col].astype(float)
    dup = out.duplicated(["dataset", "treatment", "day", "mean_weight_g"], keep="first")
    if dup.any():
        i = int(np.flatnonzero(dup.to_numpy())[0])
        raise _bad(path, i + 2, f"repeats an earlier row ({out.at[i, 'dataset']}, {out.at[i, 'treatment']}, day "
                                f"{out.at[i, 'day']:g}, {out.at[i, 'mean_weight_g']:g} g)")
    for ds, trts in TREATMENTS.items():
        for trt in trts:
            rows = out[(out["dataset"] == ds) & (out["treatment"] == trt)]
            if len(rows) < 2:
                raise ValueError(f"data file {path}: {ds} treatment {trt} needs at least 2 rows (a start and a "
                                 f"later weight), found {len(rows)}")
            for col in ("temperature_c", "ration"):
                if rows[col].nunique() != 1:
                    line = int(rows.index[list(rows[col]).index(rows[col].iloc[-1])]) + 2
                    raise _bad(path, line, f"{ds} {trt} has more than one {col}: {sorted(map(str, rows[col].unique()))}")
            if (rows["day"] == rows["day"].min()).sum() != 1:
                raise _bad(path, int(rows.index[0]) + 2, f"{ds} {trt} has more than one starting row")
    return out


def trial_groups(path: str | Path | None = None) -> list[Trial]:
    """One :class:`Trial` per treatment, in the file's order; the earliest point is the start.

    Parameters
    ----------
    path : str or Path, optional
        The file; None: the committed one under data/.

    Examples
    --------
    >>> [(t.dataset, t.treatment, len(t.days)) for t in trial_groups()][-3:]
    [('bhujel2007', '3%BW', 33), ('bhujel2007', '2%BW', 44), ('bhujel2007', '1%BW', 34)]
    """
    df = load_trials(path)
    groups = []
    for (ds, trt), g in df.groupby(["dataset", "treatment"], sort=False):
        g = g.sort_values("day", kind="stable")
        day0, w0 = float(g["day"].iloc[0]), float(g["mean_weight_g"].iloc[0])
        groups.append(Trial(ds, trt, float(g["temperature_c"].iloc[0]), parse_ration(g["ration"].iloc[0]), day0, w0,
                            g["day"].to_numpy(float)[1:] - day0, g["mean_weight_g"].to_numpy(float)[1:]))
    return groups
