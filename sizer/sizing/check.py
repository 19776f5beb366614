"""One interface for the independent check of an IPOPT answer, whichever model sized it.

A check is a callable ``check(nlp, raw, design) -> Verdict``: ``raw`` is IPOPT's answer, ``design``
its design block put on its bounds (:func:`answer_design`). The branch runs (:mod:`.branch`) call
it without knowing which model they run; the two implementations are
:class:`sizer.sizing.solve.ReducedCheck` (the reduced rows re-evaluated with numpy) and
:class:`sizer.sizing.fe_verify.FECheck` (dense solves, mode identity, the twice-finer mesh, the
windmill band and the damped critical).
"""

from __future__ import annotations

from typing import NamedTuple, Protocol

import numpy as np

#: relative violation of a limit a verified answer may have (IPOPT's tolerances are far tighter)
FEASIBILITY_TOLERANCE = 1e-6


class Verdict(NamedTuple):
    """What a check says of one answer.

    passed : every limit holds (and, FE, every tracked mode is the intended one)
    rows : the reduced model's rows (ConstraintResult); the FE check's record (its ``info`` dict)
    failures : why it did not pass, one line each (empty when it passed)
    objective : the objective at the design when it passed, else None
    state : the model's evaluation of the design (FE: its dense state; reduced: None)
    """

    passed: bool
    rows: object
    failures: list
    objective: float | None
    state: object = None


class AnswerCheck(Protocol):
    def __call__(self, nlp, raw, design: dict) -> Verdict: ...


def answer_design(nlp, raw, lbx, ubx) -> dict:
    """The design of IPOPT's answer, put on its bounds (IPOPT relaxes them by bound_relax_factor)."""
    return nlp.design_of(np.clip(raw.x, lbx, ubx))
