"""Sizing: CasADi/IPOPT NLPs over shaft radii, bearing stiffnesses, dampers and spans.

``size(architecture, constraints, model="fe")`` sizes on the finite-element rotor (the
default; every optimum verified by dense solves on a twice-finer mesh), ``model="reduced"``
on the 4-DoF model of the thesis.
"""

from .driver import DEFAULT_STARTS
from .fe_search import FEProblemCache
from .fe_solve import size_fe
from .inputs import check_fe_inputs, check_reduced_inputs
from .result import ConstraintResult, SizingResult
from .solve import ProblemCache as ReducedProblemCache
from .solve import size as size_reduced

MODELS = ("fe", "reduced")


class ProblemCache:
    """NLPs of both models, built once per layout and constraint structure (sweeps reuse them)."""

    def __init__(self):
        self.reduced = ReducedProblemCache()
        self.fe = FEProblemCache()

    def get(self, constraints, side, reference):     # the reduced model's interface
        return self.reduced.get(constraints, side, reference)


def check_inputs(architecture, constraints, model: str = "fe") -> None:
    """Every input error a sizing of ``architecture`` under ``constraints`` would meet, raised
    before any solve (InputError, exit 2): the layout's form and the model's own rules, the design
    keys and their bounds, the names of bearings and segments, the event of the set."""
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}")
    if model == "reduced":
        check_reduced_inputs(architecture, constraints)
    else:
        check_fe_inputs(architecture, constraints)


def size(architecture, constraints, starts: int = DEFAULT_STARTS, cache: ProblemCache | None = None, warm_start=None,
         model: str = "fe", transient: bool = True, backoffs: dict | None = None,
         analysis: bool = True, progress=None) -> SizingResult:
    """Size one layout against one constraint set.

    Parameters
    ----------
    architecture : validated layout; its design is the first start
    constraints : validated constraint set
    starts : the layout design plus ``starts - 1`` space-filling points (default 4)
    cache : reuse NLPs across calls (sweeps)
    warm_start : a previous result on the same NLP structure
    model : "fe" (default) or "reduced"
    transient : FE: simulate the optimum through the set's blade-off event and report its peaks
        (``SizingResult.transient``); with ``[transient.limits]`` always (they are constraints)
    backoffs : FE only: row name -> how far that row's limit is moved inward (robust sizing)
    analysis : FE: analyse the optimum for the reports (``SizingResult.metrics``: damped criticals,
        API 684 margins, windmill maxima, flags); a what-if point leaves it out (metrics None)
    progress : FE: callable(fraction of the sizing done, 0 .. 1), after each start, diagnosis,
        the polish and the transient

    Returns
    -------
    SizingResult with status "optimal", "infeasible" or "failed"
    """
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}")
    cache = cache or ProblemCache()
    if model == "reduced":
        return size_reduced(architecture, constraints, starts=starts, cache=cache.reduced, warm_start=warm_start)
    return size_fe(architecture, constraints, starts=starts, cache=cache.fe, warm_start=warm_start,
                   transient=transient, backoffs=backoffs, analysis=analysis,
                   progress=progress)


__all__ = ["ConstraintResult", "MODELS", "ProblemCache", "SizingResult", "check_inputs", "size", "size_fe",
           "size_reduced"]
