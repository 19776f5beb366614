"""Sizing: the CasADi/IPOPT NLP over shaft radii, bearing stiffnesses and bearing span."""

from .result import ConstraintResult, SizingResult
from .solve import ProblemCache, size

__all__ = ["ConstraintResult", "ProblemCache", "SizingResult", "size"]
