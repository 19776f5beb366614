"""The blade-off event in time: release, fuse break, run-down to windmilling (``sizer transient``)."""

from .event import SpeedProfile, TransientEvent, event_from_constraints
from .simulation import TransientResult, simulate

__all__ = ["SpeedProfile", "TransientEvent", "TransientResult", "event_from_constraints", "simulate"]
