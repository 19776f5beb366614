"""The physics of the thesis: plain functions on numpy floats and CasADi symbols."""

from .metrics import CONVENTIONS, LOAD_CASES, evaluate
from .parameters import MountGeometry, RotorParameters

__all__ = ["CONVENTIONS", "LOAD_CASES", "evaluate", "MountGeometry", "RotorParameters"]
