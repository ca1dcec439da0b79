"""Parameters of the bioenergetic population growth model.

Every value is the paper's (Aljehani, N'Doye, Laleg-Kirati, Table "Nomenclature" and the
appendix) unless a field says otherwise. Units are grams and days throughout: the measured
data and the paper's tables are in grams, although the paper's nomenclature says kcal.

Readings chosen where the paper is ambiguous (each is discussed, with its measured effect,
in the book's "Assumptions and deviations" chapter):

* ``DO_crit = 1.0`` and ``DO_min = 0.3`` mg/L. The paper's table prints them swapped
  (``DO_crit = 0.3``, ``DO_min = 1``), but sigma(DO) needs ``DO_min < DO_crit`` and the
  Case 1 text calls 1 mg/L the critical value.
* ``T_min = 24``, ``T_max = 40`` degC as printed (Yang 1998 has 15 and 41). ``T_opt = 33``
  degC as printed is the default, used by the sensitivity chapter; Cases 1-3 use the pond's
  measured mean 29.7 degC, the paper's Case 1 value: ``Params.for_cases()`` or
  ``Params(T_opt=29.7)``.
* ``rho = 1`` (photoperiod). The paper gives no value; the authors' earlier code made it
  depend on the calendar date the script runs, which is not reproducible.
* ``mortality_term = "continuous"``: the printed biomass equation removes p (k1/100) xi_a =
  (k1/100) xi every day, while whole fish die once a day; ``"deaths"`` removes only
  the biomass of the fish that die.
* ``deaths_rule = "floor"``: the paper's INT(p k1) as printed, floor(p k1/100) fish die each
  day; it reproduces the paper's deaths (none in Cases 1-2, 1 of 10 and 4 of 25 in Case 3,
  Table 1's one survivor under time-varying UIA). ``"accumulate"`` (the measured
  alternative) adds the fractional deaths p k1/100 up from day to day and kills the whole
  fish of the sum. Under either rule a population whose biomass reaches 0 g is dead (the
  starvation rule): since Z = 99.41 < 100, floor alone could never kill the last fish. See
  ``fishlib.model.daily_deaths`` and ``fishlib.model.step_day``.
* ``growth = "printed"``: anabolism and catabolism act on total biomass (xi**m, xi**n) as the
  paper prints; ``"per_capita"`` sums them over individual fish instead.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

from .checks import check_choice, check_real

GROWTH_FORMS = ("printed", "per_capita")
MORTALITY_TERMS = ("continuous", "deaths")
DEATHS_RULES = ("floor", "accumulate")
_CHOICES = {"growth": GROWTH_FORMS, "mortality_term": MORTALITY_TERMS, "deaths_rule": DEATHS_RULES}
#: The parameters the calibration fits (``fishlib.estimation.ESTIMATED``), one row each in
#: ``data/calibrated_parameters.csv``.
CALIBRATED = ("h", "k_min")
# The calibration file's columns (fishlib.estimation.to_frame), the cov_<name> ones in between.
_CALIBRATION_HEAD = ("parameter", "paper", "estimate", "se_gn", "gn_lo", "gn_hi", "profile_lo", "profile_hi",
                     "boot_lo", "boot_hi", "boot_mean", "boot_sd", "boot_refits")
_CALIBRATION_TAIL = ("s2", "rss", "bootstrap_seed", "holdout_in_rmse_pct", "holdout_out_rmse_pct")
# a profile that does not cross the chi2 threshold inside its grid has no bound (profile_interval)
_CALIBRATION_MAY_BE_NAN = ("profile_lo", "profile_hi")

# Sources of the values, for the book's parameter table (Params.table).
_TABLE = "paper's parameter table (Yang 1998)"
_APPENDIX = "paper's appendix (Yang 1998)"
_SINK = "paper's appendix: logistic fit to Sink 2010"
_READING = "our reading of the printed model (Assumptions)"


@dataclass(frozen=True)
class Params:
    """Model parameters (grams, days, degC, mg/L). Frozen: use ``replace`` to vary one.

    Examples
    --------
    >>> p = Params()
    >>> p.T_opt, p.R
    (33.0, 0.1)
    >>> Params(R=0.0)
    Traceback (most recent call last):
    ...
    ValueError: Params.R must be a finite number in (0.0, 1.0], got 0.0
    """

    h: float = field(default=0.8, metadata={
        "symbol": "h", "source": _TABLE,
        "unit": "g^(1-m)/day", "doc": "coefficient of food consumption"})
    b: float = field(default=0.62, metadata={
        "symbol": "b", "source": _TABLE,
        "unit": "-", "doc": "efficiency of food assimilation"})
    a: float = field(default=0.53, metadata={
        "symbol": "a", "source": _TABLE,
        "unit": "-", "doc": "fraction of assimilated food lost to feeding catabolism"})
    m: float = field(default=0.67, metadata={
        "symbol": "m", "source": _TABLE,
        "unit": "-", "doc": "exponent of body weight for net anabolism"})
    n: float = field(default=0.81, metadata={
        "symbol": "n", "source": _TABLE,
        "unit": "-", "doc": "exponent of body weight for fasting catabolism"})
    k_min: float = field(default=0.00133, metadata={
        "symbol": r"k_{\min}", "source": _TABLE,
        "unit": "g^(1-n)/day", "doc": "fasting catabolism at T_min"})
    j: float = field(default=0.0132, metadata={
        "symbol": "j", "source": _TABLE,
        "unit": "1/degC", "doc": "temperature coefficient of fasting catabolism"})
    rho: float = field(default=1.0, metadata={
        "symbol": r"\rho", "source": "our choice; the paper gives only 0 < rho < 2 (Assumptions)",
        "unit": "-", "doc": "photoperiod factor (paper gives none; 1 = neutral)"})
    kappa: float = field(default=4.6, metadata={
        "symbol": r"\kappa", "source": _APPENDIX,
        "unit": "-", "doc": "shape of the temperature factor"})
    T_min: float = field(default=24.0, metadata={
        "symbol": r"T_{\min}", "source": _TABLE,
        "unit": "degC", "doc": "lower temperature limit"})
    T_opt: float = field(default=33.0, metadata={
        "symbol": r"T_{\mathrm{opt}}", "source": _TABLE + "; Cases 1-3: 29.7, the pond's mean (Dampin 2012)",
        "unit": "degC", "doc": "optimal temperature (29.7 for Cases 1-3)"})
    T_max: float = field(default=40.0, metadata={
        "symbol": r"T_{\max}", "source": _TABLE,
        "unit": "degC", "doc": "upper temperature limit"})
    DO_min: float = field(default=0.3, metadata={
        "symbol": r"DO_{\min}", "source": _TABLE + ", swapped back (Assumptions)",
        "unit": "mg/L", "doc": "oxygen below which feeding stops"})
    DO_crit: float = field(default=1.0, metadata={
        "symbol": r"DO_{\mathrm{crit}}", "source": _TABLE + ", swapped back (Assumptions)",
        "unit": "mg/L", "doc": "oxygen above which feeding is unaffected"})
    UIA_crit: float = field(default=0.06, metadata={
        "symbol": r"UIA_{\mathrm{crit}}", "source": _TABLE,
        "unit": "mg/L", "doc": "unionized ammonia below which feeding is unaffected"})
    UIA_max: float = field(default=1.4, metadata={
        "symbol": r"UIA_{\max}", "source": _TABLE,
        "unit": "mg/L", "doc": "unionized ammonia above which feeding stops"})
    Z: float = field(default=99.41, metadata={
        "symbol": r"\mathcal{Z}", "source": _SINK,
        "unit": "%/day", "doc": "mortality logistic: plateau"})
    beta: float = field(default=10.36, metadata={
        "symbol": r"\beta", "source": _SINK,
        "unit": "L/mg", "doc": "mortality logistic: slope"})
    eta: float = field(default=0.80, metadata={
        "symbol": r"\eta", "source": _SINK,
        "unit": "mg/L", "doc": "mortality logistic: midpoint"})
    R: float = field(default=0.10, metadata={
        "symbol": "R", "source": _TABLE,
        "unit": "1/day", "doc": "maximal daily ration, fraction of body weight"})
    feed_conversion: float = field(default=0.62 * (1.0 - 0.53), metadata={
        "symbol": r"c_{\mathrm{feed}}", "source": "the paper's reading b (1 - a): h f w^m is the feed (issue 18); "
        "the calibrated preset's is fitted (fishlib.joint_fit)",
        "unit": "g/g", "doc": "tissue (before catabolism) per g of feed eaten: food in g of feed = b (1 - a) x anabolism / c_feed"})
    growth: str = field(default="printed", metadata={
        "symbol": "", "source": _READING,
        "unit": "-", "doc": "'printed' (xi**m on total biomass) or 'per_capita'"})
    mortality_term: str = field(default="continuous", metadata={
        "symbol": "", "source": _READING,
        "unit": "-", "doc": "'continuous': biomass loses (k1/100) xi all day as printed; 'deaths': only dead fish remove biomass"})
    deaths_rule: str = field(default="floor", metadata={
        "symbol": "", "source": _READING,
        "unit": "-", "doc": "'floor': floor(p k1/100) fish die a day as printed; 'accumulate': fractional deaths p k1/100 add up day to day, whole fish die"})

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name in _CHOICES:
                continue
            # numpy scalars are accepted and stored as Python floats; booleans are refused
            object.__setattr__(self, f.name, check_real(f"Params.{f.name}", getattr(self, f.name)))
        for name in ("h", "m", "n", "k_min", "rho", "kappa", "Z", "beta"):
            check_real(f"Params.{name}", getattr(self, name), 0.0, lo_open=True)
        for name in ("j", "DO_min", "UIA_crit", "eta"):
            check_real(f"Params.{name}", getattr(self, name), 0.0)
        check_real("Params.a", self.a, 0.0, 1.0, hi_open=True)
        check_real("Params.b", self.b, 0.0, 1.0, lo_open=True)
        if not (self.T_min < self.T_opt < self.T_max):
            raise ValueError(
                f"Params needs T_min < T_opt < T_max, got T_min={self.T_min}, T_opt={self.T_opt}, T_max={self.T_max}"
            )
        if not (self.DO_min < self.DO_crit):
            raise ValueError(f"Params needs DO_min < DO_crit, got DO_min={self.DO_min}, DO_crit={self.DO_crit}")
        if not (self.UIA_crit < self.UIA_max):
            raise ValueError(f"Params needs UIA_crit < UIA_max, got UIA_crit={self.UIA_crit}, UIA_max={self.UIA_max}")
        check_real("Params.R", self.R, 0.0, 1.0, lo_open=True)
        check_real("Params.feed_conversion", self.feed_conversion, 0.0, 10.0, lo_open=True)
        for name, choices in _CHOICES.items():
            check_choice(f"Params.{name}", getattr(self, name), choices)

    @classmethod
    def for_cases(cls, **overrides) -> "Params":
        """Parameters of the paper's Cases 1-3: T_opt = 29.7 degC (the pond's measured mean).

        Parameters
        ----------
        **overrides
            Fields to change from the Cases' preset.

        Examples
        --------
        >>> Params.for_cases().T_opt
        29.7
        """
        overrides.setdefault("T_opt", 29.7)
        return cls(**overrides)

    def replace(self, **changes) -> "Params":
        """A copy with some fields changed, validated again (:func:`dataclasses.replace`).

        Parameters
        ----------
        **changes
            Fields to change, by name.

        Examples
        --------
        >>> Params().replace(h=1.0).h
        1.0
        """
        return replace(self, **changes)

    def table(self):
        """The parameters as a DataFrame for the book, one row per field.

        Columns: ``name`` (the field), ``symbol`` (LaTeX, without dollars; empty for the
        model-reading switches), ``value``, ``unit``, ``meaning`` and ``source``, all taken
        from the fields' metadata, so the table cannot drift from the code.

        Examples
        --------
        >>> Params().table().columns.tolist()
        ['name', 'symbol', 'value', 'unit', 'meaning', 'source']
        """
        import pandas as pd

        return pd.DataFrame(
            [(f.name, f.metadata["symbol"], getattr(self, f.name), f.metadata["unit"], f.metadata["doc"],
              f.metadata["source"]) for f in fields(self)],
            columns=["name", "symbol", "value", "unit", "meaning", "source"],
        )

    # --- the calibrated preset: the joint fit (fishlib.joint_fit; data/joint_parameters.csv) ---
    @classmethod
    def calibrated(cls, growth: str = "per_capita", path=None, dataset: str = "dampin2012",
                   **overrides) -> "Params":
        """The calibrated preset: Eq. 1 fitted jointly to Dampin and three published trials.

        One physiology shared by four datasets (the intake coefficient and exponent m, the
        catabolism k_min and n, the temperature response T_min and T_opt) and a growth level
        per dataset, with literature facts (feeding tables, the thermal optimum, a 28-day
        fast) as weighted residuals: :mod:`fishlib.joint_fit`, stored in
        ``data/joint_parameters.csv`` (``make calibrate``). ``dataset`` picks the growth level
        (default Dampin's pond, the book's Cases). The fish holds from 22 to 32 degC, fasts
        as tilapia do and converts a feeding-table ration at a farm's FCR
        (:func:`fishlib.physiology.physiology_checks`). ``feed_conversion`` carries the fit's
        feed accounting, so food in grams of feed is defined (:meth:`fishlib.physiology.Feed.of`).

        Readings as in :meth:`single_fit`: ``growth="per_capita"`` (the fit is to the mean
        fish of a pond, valid for any number of fish) and ``mortality_term="deaths"``. T_max,
        kappa, j and the water limits keep the paper's values. The file is checked whole
        (:func:`fishlib.joint_fit.read_joint`): a missing, repeated or unknown row raises
        ValueError naming the file and the line.

        Parameters
        ----------
        growth : str
            The reading: ``"per_capita"`` (the fit's) or ``"printed"``.
        path : str or Path, optional
            The file; None: the committed one under data/.
        dataset : str
            Whose growth level (default Dampin's pond).
        **overrides
            Fields to change afterwards.

        Examples
        --------
        >>> p = Params.calibrated()
        >>> p.mortality_term, p.growth, 17.0 < p.T_min < 19.0, 30.0 < p.T_opt < 32.5
        ('deaths', 'per_capita', True, True)
        """
        from .data import FEED_ENERGY_KCAL_G, FISH_ENERGY_KCAL_G, JOINT_DATASETS, JOINT_FILE, read_joint

        check_choice("dataset", dataset, JOINT_DATASETS)
        df = read_joint(path)
        if df["form"].iloc[0] != "paper":
            raise ValueError(f"joint fit file {JOINT_FILE if path is None else path}: only the 'paper' form maps "
                             f"onto Params (the {df['form'].iloc[0]!r} form changes Eq. 1)")
        v = dict(zip(df["parameter"], df["estimate"].astype(float)))
        paper = cls()
        # growth sees level * CONVERSION * h_feed, CONVERSION = b (1 - a) feed energy / fish energy
        conversion = v[f"level_{dataset}"] * paper.b * (1.0 - paper.a) * FEED_ENERGY_KCAL_G / FISH_ENERGY_KCAL_G
        overrides.setdefault("mortality_term", "deaths")
        return cls.for_cases(**{"h": conversion * v["h_feed"] / (paper.b * (1.0 - paper.a)), "m": v["m"],
                                "n": v["n"], "k_min": v["k_min"], "T_min": v["T_min"], "T_opt": v["T_opt"],
                                "feed_conversion": conversion, "growth": growth, **overrides})

    # --- the single-dataset fit (fishlib.estimation; data/calibrated_parameters.csv) ---------
    @classmethod
    def single_fit(cls, growth: str = "per_capita", path=None, **overrides) -> "Params":
        """The first calibration: the Cases' parameters with h and k_min fitted to Dampin alone.

        Kept for comparison (the calibration chapter's cautionary first attempt, and the
        robustness study's plants until its redesign): it grows like the measured fish at
        29.7 degC and nowhere else (it wastes away below 26 degC and loses three quarters of
        its weight in a month of fasting). The preset is :meth:`calibrated`, the joint fit.

        Reads the estimates from ``data/calibrated_parameters.csv`` (written by
        ``make calibrate``, see :mod:`fishlib.estimation`); every other parameter keeps the
        paper's value, with T_opt = 29.7 degC as in :meth:`for_cases`.

        ``growth="per_capita"`` (the default) is the reading under which the fitted
        individual model is also the mean fish of a stocked population, whatever the
        number of fish: the fit is to the measured mean of a pond of many fish, so only
        that reading keeps the fit valid for 10 or 25 fish. ``growth="printed"`` applies
        the calibrated parameters to the printed xi**m on total biomass (ten fish then each
        grow as if their anabolism were multiplied by 10**(m-1)).

        ``mortality_term="deaths"`` by default: the fit is to the individual model, which has
        no continuous mortality term, and only with this reading does the mean surviving fish
        of the population grow exactly as the fitted fish (the printed term would remove
        about 0.04 % of the biomass a day at the Cases' UIA, and the fish would end a season a
        few percent lighter than the fitted one). Pass
        ``mortality_term="continuous"`` for the printed term.

        The file is checked whole (:func:`read_checked_calibration`): a cut-off file, a missing,
        repeated or unknown row, a missing or extra column or a non-finite number raises
        ValueError naming the file and the line, never a silent fallback to the paper's values.

        Parameters
        ----------
        growth : str
            The reading: ``"per_capita"`` (the fit's) or ``"printed"``.
        path : str or Path, optional
            The file; None: the committed one under data/.
        **overrides
            Fields to change afterwards.

        Examples
        --------
        >>> p = Params.single_fit()
        >>> p.T_opt, p.mortality_term, p.growth, p.T_min
        (29.7, 'deaths', 'per_capita', 24.0)
        """
        values = {str(r.parameter): float(r.estimate) for r in read_checked_calibration(path).itertuples()}
        overrides.setdefault("mortality_term", "deaths")
        return cls.for_cases(**{**values, "growth": growth, **overrides})


def _document_fields(cls):
    """``cls.__doc__`` with a numpydoc Parameters section built from its fields' metadata.

    The fields' ``doc`` and ``unit`` are the one description of each parameter (``table``
    shows them too); the section is inserted before the docstring's Examples.
    """
    lines = ["Parameters", "----------"]
    for f in fields(cls):
        kind = "str" if f.type in (str, "str") else "float"
        lines += [f"{f.name} : {kind}", f"    {f.metadata['doc']} ({f.metadata['unit']}; default {f.default!r})."]
    head, sep, tail = cls.__doc__.partition("    Examples\n")
    cls.__doc__ = head + "\n".join("    " + ln for ln in lines) + "\n\n" + sep + tail
    return cls


_document_fields(Params)


def read_checked_calibration(path=None):
    """The calibration file (default ``data/calibrated_parameters.csv``), refused unless whole.

    The file must be what :func:`fishlib.estimation.save_calibration` writes: one row for
    each of :data:`CALIBRATED`, each once and none other; exactly the columns of
    :func:`fishlib.estimation.to_frame`; finite numbers (a profile bound may be empty); a
    symmetric covariance with a positive diagonal; estimates that make valid
    :meth:`Params.for_cases`; and a last line that ends (a file cut off mid-line does not).
    Anything else raises ValueError naming the file and the line.

    Parameters
    ----------
    path : str or Path, optional
        The file; None: the committed one under data/.

    Examples
    --------
    >>> read_checked_calibration()["parameter"].tolist()
    ['h', 'k_min']
    >>> import tempfile
    >>> from pathlib import Path
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     cut = Path(folder, "cal.csv")
    ...     _ = cut.write_text(read_checked_calibration().to_csv(index=False)[:300])
    ...     read_checked_calibration(cut)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: calibration file .../cal.csv is cut off: its last line does not end (an interrupted write?)
    """
    import math
    from pathlib import Path

    import numpy as np
    import pandas as pd

    from .data import CALIBRATED_FILE, read_calibration

    path = Path(CALIBRATED_FILE if path is None else path)
    if path.is_file():
        with open(path, "rb") as f:
            f.seek(0, 2)
            if f.tell() > 0:
                f.seek(-1, 2)
                if f.read(1) != b"\n":
                    raise ValueError(f"calibration file {path} is cut off: its last line does not end "
                                     "(an interrupted write?)")
    table = read_calibration(path)   # a readable CSV with parameter and estimate columns, >= 1 row
    where = f"calibration file {path}"
    seen = {}
    for k, name in enumerate(table["parameter"]):
        line = k + 2   # the header is line 1
        if not isinstance(name, str) or name not in CALIBRATED:
            raise ValueError(f"{where}, line {line}: unknown parameter {name!r}; the calibration fits {CALIBRATED}")
        if name in seen:
            raise ValueError(f"{where}, line {line}: parameter {name!r} more than once (also line {seen[name]})")
        seen[name] = line
    missing = [n for n in CALIBRATED if n not in seen]
    if missing:
        raise ValueError(f"{where} has no row for {missing} (rows: {list(seen)}); cut off?")
    expected = _CALIBRATION_HEAD + tuple(f"cov_{n}" for n in CALIBRATED) + _CALIBRATION_TAIL
    lacking = [c for c in expected if c not in table.columns]
    extra = [c for c in table.columns if c not in expected]
    if lacking or extra:
        raise ValueError(f"{where} must have the columns {list(expected)}; "
                         f"lacking {lacking}, unexpected {extra}")
    for col in expected[1:]:
        values = pd.to_numeric(table[col], errors="coerce").to_numpy(float)
        for k, v in enumerate(values):
            if not (math.isfinite(v) or (col in _CALIBRATION_MAY_BE_NAN and math.isnan(v))):
                raise ValueError(f"{where}, line {k + 2} ({table['parameter'].iloc[k]}): {col} must be a finite "
                                 f"number, got {table[col].iloc[k]!r}")
        table[col] = values
    order = [seen[n] - 2 for n in CALIBRATED]
    cov = table[[f"cov_{n}" for n in CALIBRATED]].to_numpy(float)[order]
    if not (np.allclose(cov, cov.T, rtol=1e-8, atol=0.0) and (np.diag(cov) > 0).all()):
        raise ValueError(f"{where}: the covariance columns {[f'cov_{n}' for n in CALIBRATED]} must form a "
                         f"symmetric matrix with a positive diagonal, got {cov.tolist()}")
    try:
        Params.for_cases(**{str(r.parameter): float(r.estimate) for r in table.itertuples()})
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None
    return table
