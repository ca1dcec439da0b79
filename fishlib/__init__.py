"""fishlib: the computations of the feeding-control book (Aljehani, N'Doye, Laleg-Kirati)."""
from . import controllers, metrics, model, rl, scenarios  # rl registers "fishlib/FishFeeding-v0"
from .data import load_reference
from .params import Params
from .scenarios import Scenario, case
from .simulate import Result, simulate

__all__ = ["Params", "Scenario", "Result", "case", "simulate", "load_reference", "model", "scenarios",
           "controllers", "metrics", "rl"]
__version__ = "0.2.0"
