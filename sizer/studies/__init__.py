"""Studies built on ``size()``: layout trade studies and constraint what-if sweeps."""

from .trade import TradeStudy, default_inputs, trade_study
from .whatif import SweepAxis, WhatIfStudy, parse_vary, whatif_study

__all__ = ["SweepAxis", "TradeStudy", "WhatIfStudy", "default_inputs", "parse_vary", "trade_study",
           "whatif_study"]
