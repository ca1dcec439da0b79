"""Feeding controllers, all under one contract (see :mod:`fishlib.controllers.base`)."""
from .base import Controller, Decision, Observation
from .classic import PID, BangBang, Constant

__all__ = ["Controller", "Decision", "Observation", "Constant", "BangBang", "PID"]
