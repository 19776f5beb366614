"""The branches of an FE sizing: which side of each band edge the tracked criticals take, chosen
from the layout design's own criticals, and whether the response needs an imaginary part."""

from __future__ import annotations

import itertools

import numpy as np

from ..constraints import ConstraintSet
from ..model.fe.casing import engine_modes_first
from .fe_params import intact_stiffness
from .fe_rows import Branch, exclusion_bands
from .fe_state import evaluate_design


def branches_for(architecture, constraints: ConstraintSet, params: dict) -> list[Branch]:
    """The branches to solve, from the layout design's criticals (dense, on the NLP mesh).

    Windmill side "below" keeps forward 1 below the band (forward 2 above), "above" all
    above, "either" both. For an exclusion band, the number of criticals below its low edge
    at the layout, or, if some lie inside it, both ways out. The intact state likewise
    against the idle-to-redline range.
    """
    crit = constraints.critical_speed
    baseline = architecture.design("fe")
    state = evaluate_design(architecture, architecture.variables("fe"), baseline, params)
    # on the coupled engine the engine modes below the rotor's first critical stay there (their
    # mounts' bounds move them by at most sqrt 2): the rotor's side of the band is the branch
    engine = engine_modes_first(state.mats, state.forward_modes)
    sides = constraints.windmill_sides()
    windmill = [None] if not sides else [engine + (1 if s == "below" else 0) for s in sides]
    band_choices = []
    for lo, hi in exclusion_bands(constraints):
        below = int(np.sum(state.forward < lo))
        inside = int(np.sum((state.forward >= lo) & (state.forward <= hi)))
        band_choices.append(sorted({below, below + inside}))
    intact_choices = [None]
    if "intact_margin" in crit and intact_stiffness(architecture.rotor) and architecture.idle_speed_rad_s:
        lo, hi = params["intact_low"], params["intact_high"]
        below = int(np.sum(state.intact < lo))
        inside = int(np.sum((state.intact >= lo) & (state.intact <= hi)))
        intact_choices = sorted({below, below + inside})
    out = []
    frac = crit.get("max_fraction_of_redline")
    for w in windmill:
        # forward 1 above the band is crossed in the run-down: API 617's margin is a min() of its
        # formula and a cap, and each branch holds one of them
        api = ("formula", "cap") if crit.get("api684_margin") and w == engine and frac is not None else (None,)
        for bands in itertools.product(*band_choices) if band_choices else [()]:
            for it in intact_choices:
                for a in api:
                    b = Branch(w, tuple(bands), it, a, engine)
                    # prune what contradicts the first-critical limit: forward 1 above a band edge beyond it
                    if frac is not None and any(k == engine and lo_hi[0] > frac for k, lo_hi in
                                                zip(bands, exclusion_bands(constraints))):
                        continue
                    out.append(b)
    return out or [Branch(None, (), None, None, engine)]


def damped_structure(architecture, bounds: dict) -> bool:
    """The response needs an imaginary part when some damper is non-zero or free."""
    rotor = architecture.rotor
    if any(float(b.damping_Ns_per_m) != 0.0 for b in rotor.bearings):
        return True
    return any(v.kind == "damping" and not bounds[v.name].frozen for v in architecture.variables("fe"))

