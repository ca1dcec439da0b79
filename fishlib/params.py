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
* ``deaths_rule = "accumulate"``: the paper's INT(p k1) read as whole fish of the
  accumulated fractional deaths (p k1/100 a day, the remainder carried to the next day);
  ``"floor"`` takes floor(p k1/100) each day, with which the last fish can never die
  (Z = 99.41 < 100). See ``fishlib.model.daily_deaths``.
* ``growth = "printed"``: anabolism and catabolism act on total biomass (xi**m, xi**n) as the
  paper prints; ``"per_capita"`` sums them over individual fish instead.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np

GROWTH_FORMS = ("printed", "per_capita")
MORTALITY_TERMS = ("continuous", "deaths")
DEATHS_RULES = ("accumulate", "floor")
_CHOICES = {"growth": GROWTH_FORMS, "mortality_term": MORTALITY_TERMS, "deaths_rule": DEATHS_RULES}


@dataclass(frozen=True)
class Params:
    """Model parameters (grams, days, degC, mg/L). Frozen: use ``replace`` to vary one."""

    h: float = field(default=0.8, metadata={"unit": "g^(1-m)/day", "doc": "coefficient of food consumption"})
    b: float = field(default=0.62, metadata={"unit": "-", "doc": "efficiency of food assimilation"})
    a: float = field(default=0.53, metadata={"unit": "-", "doc": "fraction of assimilated food lost to feeding catabolism"})
    m: float = field(default=0.67, metadata={"unit": "-", "doc": "exponent of body weight for net anabolism"})
    n: float = field(default=0.81, metadata={"unit": "-", "doc": "exponent of body weight for fasting catabolism"})
    k_min: float = field(default=0.00133, metadata={"unit": "g^(1-n)/day", "doc": "fasting catabolism at T_min"})
    j: float = field(default=0.0132, metadata={"unit": "1/degC", "doc": "temperature coefficient of fasting catabolism"})
    rho: float = field(default=1.0, metadata={"unit": "-", "doc": "photoperiod factor (paper gives none; 1 = neutral)"})
    kappa: float = field(default=4.6, metadata={"unit": "-", "doc": "shape of the temperature factor"})
    T_min: float = field(default=24.0, metadata={"unit": "degC", "doc": "lower temperature limit"})
    T_opt: float = field(default=33.0, metadata={"unit": "degC", "doc": "optimal temperature (29.7 for Cases 1-3)"})
    T_max: float = field(default=40.0, metadata={"unit": "degC", "doc": "upper temperature limit"})
    DO_min: float = field(default=0.3, metadata={"unit": "mg/L", "doc": "oxygen below which feeding stops"})
    DO_crit: float = field(default=1.0, metadata={"unit": "mg/L", "doc": "oxygen above which feeding is unaffected"})
    UIA_crit: float = field(default=0.06, metadata={"unit": "mg/L", "doc": "unionized ammonia below which feeding is unaffected"})
    UIA_max: float = field(default=1.4, metadata={"unit": "mg/L", "doc": "unionized ammonia above which feeding stops"})
    Z: float = field(default=99.41, metadata={"unit": "%/day", "doc": "mortality logistic: plateau"})
    beta: float = field(default=10.36, metadata={"unit": "L/mg", "doc": "mortality logistic: slope"})
    eta: float = field(default=0.80, metadata={"unit": "mg/L", "doc": "mortality logistic: midpoint"})
    R: float = field(default=0.10, metadata={"unit": "1/day", "doc": "maximal daily ration, fraction of body weight"})
    growth: str = field(default="printed", metadata={"unit": "-", "doc": "'printed' (xi**m on total biomass) or 'per_capita'"})
    mortality_term: str = field(default="continuous", metadata={
        "unit": "-", "doc": "'continuous': biomass loses (k1/100) xi all day as printed; 'deaths': only dead fish remove biomass"})
    deaths_rule: str = field(default="accumulate", metadata={
        "unit": "-", "doc": "'accumulate': fractional deaths p k1/100 add up day to day, whole fish die; 'floor': floor(p k1/100) a day"})

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name in _CHOICES:
                continue
            value = getattr(self, f.name)
            # numpy scalars are accepted and stored as Python floats; booleans are not numbers here
            ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
            if not (ok and math.isfinite(value)):
                raise ValueError(f"Params.{f.name} must be a finite number, got {value!r}")
            object.__setattr__(self, f.name, float(value))
        positive = ("h", "b", "m", "n", "k_min", "rho", "kappa", "Z", "beta")
        for name in positive:
            if getattr(self, name) <= 0:
                raise ValueError(f"Params.{name} must be > 0, got {getattr(self, name)!r}")
        for name in ("a", "j", "DO_min", "UIA_crit", "eta"):
            if getattr(self, name) < 0:
                raise ValueError(f"Params.{name} must be >= 0, got {getattr(self, name)!r}")
        if not (0 <= self.a < 1):
            raise ValueError(f"Params.a must be in [0, 1), got {self.a!r}")
        if not (0 < self.b <= 1):
            raise ValueError(f"Params.b must be in (0, 1], got {self.b!r}")
        if not (self.T_min < self.T_opt < self.T_max):
            raise ValueError(
                f"Params needs T_min < T_opt < T_max, got T_min={self.T_min}, T_opt={self.T_opt}, T_max={self.T_max}"
            )
        if not (self.DO_min < self.DO_crit):
            raise ValueError(f"Params needs DO_min < DO_crit, got DO_min={self.DO_min}, DO_crit={self.DO_crit}")
        if not (self.UIA_crit < self.UIA_max):
            raise ValueError(f"Params needs UIA_crit < UIA_max, got UIA_crit={self.UIA_crit}, UIA_max={self.UIA_max}")
        if not (0 < self.R <= 1):
            raise ValueError(f"Params.R must be in (0, 1], got {self.R!r}")
        for name, choices in _CHOICES.items():
            if not isinstance(getattr(self, name), str) or getattr(self, name) not in choices:
                raise ValueError(f"Params.{name} must be one of {choices}, got {getattr(self, name)!r}")

    @classmethod
    def for_cases(cls, **overrides) -> "Params":
        """Parameters of the paper's Cases 1-3: T_opt = 29.7 degC (the pond's measured mean)."""
        overrides.setdefault("T_opt", 29.7)
        return cls(**overrides)

    def replace(self, **changes) -> "Params":
        return replace(self, **changes)

    def table(self):
        """The parameters as a DataFrame (symbol, value, unit, meaning) for the book."""
        import pandas as pd

        return pd.DataFrame(
            [(f.name, getattr(self, f.name), f.metadata["unit"], f.metadata["doc"]) for f in fields(self)],
            columns=["symbol", "value", "unit", "meaning"],
        )
