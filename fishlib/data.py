"""Measured data shipped in the repository's ``data/`` folder (see data/README.md)."""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pandas as pd

from .checks import check_int

DATA_DIR = Path(__file__).resolve().parent.parent / "data"
GROWTH_FILE = "tilapia_growth_dampin2012.csv"
POND_FILE = "tilapia_pond_conditions_dampin2012.csv"
SEASON_DAYS = 336
#: Stocking weight, g per fish: the paper's initial weight (Sec. 4.1, the validation: "The initial
#: weight ... is selected to be 6.24 g/fish"), used for every case; the reference starts at 6.245 g.
STOCKING_WEIGHT_G = 6.24
#: The stored calibration (written by ``make calibrate``, see :mod:`fishlib.estimation`).
CALIBRATED_FILE = DATA_DIR / "calibrated_parameters.csv"
#: The joint fit (fishlib.joint_fit), the book's calibrated preset (Params.calibrated).
JOINT_FILE = DATA_DIR / "joint_parameters.csv"
#: The datasets the joint fit shares its physiology across, and each form's shared parameters.
JOINT_DATASETS = ("dampin2012", "workagegn2012", "actasci_strains", "bhujel2007")
JOINT_SHARED = {"paper": ("h_feed", "m", "n", "k_min", "T_min", "T_opt"),
                "fasting": ("h_feed", "m", "n", "k_min", "T_min", "T_opt", "phi"),
                "sda": ("h_feed", "m", "n", "k_min", "T_min", "T_opt", "phi")}
#: Energy of a gram of juvenile Nile tilapia (wet weight), kcal: E = 4.478 kJ/g at the start of
#: the starvation series of "Effects of starvation on body chemical composition and energy density in
#: juvenile Nile tilapia" (oalib 2775350, abstract), / 4.184 kJ/kcal.
FISH_ENERGY_KCAL_G = 4.4781 / 4.184
#: Gross energy of a gram of feed as fed, kcal: a stated assumption (the low end of the usual 4-5 kcal/g
#: of a grow-out pellet; not sourced). Only the ratio to the fish's enters, and a dataset's growth level
#: absorbs it (fishlib.joint_fit).
FEED_ENERGY_KCAL_G = 4.0


def _read(path: Path, columns: list[str]) -> pd.DataFrame:
    if not path.is_file():
        raise FileNotFoundError(f"data file not found: {path}")
    st = path.stat()
    # every Scenario reads the growth file: parse a file once per version of its bytes
    return _parse(str(path.resolve()), st.st_mtime_ns, st.st_size, tuple(columns)).copy()


@functools.lru_cache(maxsize=32)
def _parse(path: str, mtime_ns: int, size: int, columns: tuple[str, ...]) -> pd.DataFrame:
    try:
        df = pd.read_csv(path)
    except Exception as exc:  # pandas raises several types for garbage
        raise ValueError(f"data file {path} is not a readable CSV: {exc}") from exc
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ValueError(f"data file {path} lacks the columns {missing}; it has {list(df.columns)}")
    if df.empty:
        raise ValueError(f"data file {path} has no data rows (only a header)")
    return df


def load_growth(path: str | Path | None = None) -> pd.DataFrame:
    """The 4-weekly measured mean weights (Dampin et al. 2012): day, mean_weight_g, std_weight_g.

    Parameters
    ----------
    path : str or Path, optional
        The file; None: the committed one under data/.

    Examples
    --------
    >>> g = load_growth()
    >>> len(g), bool(g["day"].iloc[-1] >= SEASON_DAYS)
    (13, True)
    """
    path = Path(path) if path is not None else DATA_DIR / GROWTH_FILE
    df = _read(path, ["day", "mean_weight_g", "std_weight_g"])
    values = df[["day", "mean_weight_g", "std_weight_g"]].to_numpy(dtype=float, na_value=np.nan)
    if not np.isfinite(values).all():
        raise ValueError(f"data file {path} has missing or non-numeric values")
    if (np.diff(values[:, 0]) <= 0).any() or (values[:, 1] <= 0).any():
        raise ValueError(f"data file {path} must have increasing days and positive weights")
    return df


def load_reference(path: str | Path | None = None, days: int = SEASON_DAYS) -> pd.DataFrame:
    """Reference trajectory, one row per day 1..``days``: ``day``, ``weight_g``, ``std_g``.

    Linear interpolation of the 4-weekly means and standard deviations; day 1 is 6.24 g.

    Parameters
    ----------
    path : str or Path, optional
        The file; None: the committed one under data/.
    days : int
        Days of the reference, in [1, the last measured day].

    Examples
    --------
    >>> ref = load_reference()
    >>> len(ref), round(float(ref["weight_g"].iloc[0]), 2)
    (336, 6.24)
    """
    g = load_growth(path)
    last = int(g["day"].iloc[-1])
    days = check_int("days", days, 1, last)  # the reference ends at the last measurement
    day = np.arange(1, days + 1)
    return pd.DataFrame(
        {
            "day": day,
            "weight_g": np.interp(day, g["day"], g["mean_weight_g"]),
            "std_g": np.interp(day, g["day"], g["std_weight_g"]),
        }
    )


def load_pond_conditions(path: str | Path | None = None) -> pd.DataFrame:
    """Measured pond water quality, indexed by quantity: ``mean``, ``std`` (floats), ``unit``.

    Every quantity must be named once, with a finite mean and a finite std >= 0; an empty
    unit (pH) is read as ``""``. Anything else raises ValueError naming the file and the row.

    Parameters
    ----------
    path : str or Path, optional
        The file; None: the committed one under data/.

    Examples
    --------
    >>> "ammonia" in load_pond_conditions().index
    True
    """
    path = Path(path) if path is not None else DATA_DIR / POND_FILE
    df = _read(path, ["quantity", "mean", "std", "unit"])
    names = df["quantity"]
    if names.isna().any() or (names.astype(str).str.strip() == "").any():
        raise ValueError(f"data file {path} has a row without a quantity name")
    if names.duplicated().any():
        raise ValueError(f"data file {path} names {sorted(set(names[names.duplicated()]))} more than once")
    out = pd.DataFrame({"quantity": names.astype(str)})
    for col in ("mean", "std"):
        values = pd.to_numeric(df[col], errors="coerce").to_numpy(dtype=float)
        bad = ~np.isfinite(values)
        if col == "std":
            bad |= values < 0
        if bad.any():
            rows = {n: v for n, v in zip(names[bad], df[col][bad])}
            raise ValueError(f"data file {path}: {col} must be a finite number{' >= 0' if col == 'std' else ''}, "
                             f"got {rows}")
        out[col] = values
    out["unit"] = df["unit"].fillna("").astype(str)
    return out.set_index("quantity")


def read_calibration(path=None) -> pd.DataFrame:
    """The stored calibration table (data/calibrated_parameters.csv): parameter, estimate, ...

    Lives here, not in :mod:`fishlib.estimation` (which re-exports it), so that
    ``Params.calibrated`` reads it without importing the estimator that imports ``Params``.

    Parameters
    ----------
    path : str or Path, optional
        The file; None: the committed one under data/.

    Examples
    --------
    >>> read_calibration()["parameter"].tolist()
    ['h', 'k_min']
    """
    return _read(CALIBRATED_FILE if path is None else Path(path), ["parameter", "estimate"])


def read_checked_csv(path, columns) -> pd.DataFrame:
    """A data file read as every data file here is: it must exist, parse, hold ``columns`` and a row.

    ``columns`` is a list or tuple of column names. Raises FileNotFoundError for a missing
    file and ValueError naming the file otherwise.
    Parsed once per version of the file's bytes; the caller gets its own copy.

    Parameters
    ----------
    path : str or Path
        The file.
    columns : list or tuple of str
        Columns it must hold.

    Examples
    --------
    >>> read_checked_csv(DATA_DIR / "tilapia_growth_dampin2012.csv", ["day"]).shape[0] > 0
    True
    """
    if isinstance(columns, (str, bytes)) or not isinstance(columns, (list, tuple)) \
            or not all(isinstance(c, str) for c in columns):
        raise ValueError(f"columns must be a list or tuple of column names (strings), got {columns!r:.80}")
    return _read(Path(path), list(columns))


def read_joint(path=None) -> pd.DataFrame:
    """The stored joint fit, checked: every parameter of its form once, finite estimates.

    Parameters
    ----------
    path : str or Path, optional
        The file; None: the committed one under data/.

    Examples
    --------
    >>> read_joint()["parameter"].tolist()[:3]
    ['h_feed', 'm', 'n']
    """
    path = Path(JOINT_FILE if path is None else path)
    if not path.is_file():
        raise FileNotFoundError(f"joint fit file not found: {path} (run make calibrate: fishlib.joint_fit.write_joint)")
    df = read_checked_csv(path, ("parameter", "form", "estimate"))  # garbage, missing columns, no rows
    forms = df["form"].unique()
    if len(forms) != 1 or forms[0] not in JOINT_SHARED:
        raise ValueError(f"joint fit file {path}: form must be one of {tuple(JOINT_SHARED)} on every row, got {list(forms)}")
    want = list(JOINT_SHARED[forms[0]] + tuple(f"level_{d}" for d in JOINT_DATASETS))
    for i, p in enumerate(df["parameter"]):
        if p not in want:
            raise ValueError(f"joint fit file {path}, line {i + 2}: unknown parameter {p!r}")
    dup = df["parameter"].duplicated()
    if dup.any():
        raise ValueError(f"joint fit file {path}, line {int(np.flatnonzero(dup)[0]) + 2}: parameter "
                         f"{df['parameter'][dup].iloc[0]!r} repeated")
    missing = [p for p in want if p not in set(df["parameter"])]
    if missing:
        raise ValueError(f"joint fit file {path} lacks the parameters {missing}")
    est = pd.to_numeric(df["estimate"], errors="coerce")
    if not np.isfinite(est).all():
        i = int(np.flatnonzero(~np.isfinite(est))[0])
        raise ValueError(f"joint fit file {path}, line {i + 2}: estimate must be a finite number")
    return df
