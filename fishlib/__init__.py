"""fishlib: the computations of the feeding-control book (Aljehani, N'Doye, Laleg-Kirati).

``import fishlib`` does not import gymnasium: the environment lives in :mod:`fishlib.rl`,
imported on first use of ``fishlib.rl`` (or ``from fishlib import rl``), which registers
``"fishlib/FishFeeding-v0"``. With gymnasium alone, ``gym.make("fishlib.rl:fishlib/FishFeeding-v0")``
imports it (Gymnasium's ``module:id`` form; Gymnasium 1.x reads no plug-in entry points).
"""
import importlib

from . import controllers, metrics, model, scenarios
from .data import load_reference
from .params import Params
from .scenarios import Scenario, case
from .simulate import Result, simulate

__all__ = ["Params", "Scenario", "Result", "case", "simulate", "load_reference", "model", "scenarios",
           "controllers", "metrics", "rl"]
__version__ = "0.2.0"


def __getattr__(name):  # the environment (and gymnasium) only when asked for
    if name == "rl":
        return importlib.import_module(".rl", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
