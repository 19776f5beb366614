"""The branch a batch of samples is evaluated on: the nominal design's, as the sizing counts it."""

from __future__ import annotations

import numpy as np

from ..sizing.fe_rows import Branch, exclusion_bands


def design_branch(constraints, params, forward, intact, architecture, engine: int = 0) -> Branch:
    """The branch a design sits on: per band edge, how many forward criticals lie below it
    (a critical inside a band counts on the side of the band's centre it is on); ``engine``: the
    engine modes below the rotor's first critical on the coupled engine (they stay below the band)."""
    sides = constraints.windmill_sides()
    omega = float(architecture.rotor.operating_speed_rad_s)
    windmill = None
    if sides:
        mid = 0.5 * (params["windmill_low_rad_s"] + params["windmill_high_rad_s"]) / omega
        windmill = engine + (1 if sides == ("below",) else 0 if sides == ("above",) else int(forward[engine] < mid))
    bands = tuple(int(np.sum(forward < 0.5 * (lo + hi))) for lo, hi in exclusion_bands(constraints))
    it = None
    crit = constraints.critical_speed
    if intact is not None and "intact_margin" in crit and architecture.idle_speed_rad_s and "intact_low" in params:
        it = int(np.sum(intact < 0.5 * (params["intact_low"] + params["intact_high"])))
    return Branch(windmill, bands, it, None, engine)
