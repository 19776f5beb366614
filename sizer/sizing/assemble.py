"""The :class:`~.result.SizingResult` of a sizing, assembled once for both models.

The driver (:mod:`.driver`) searches the branches (:mod:`.branch`), picks one
(:func:`~.attempts.choose_branch`) and hands what it found here: :func:`solver_record` writes the
``solver`` fields both models report, :func:`sizing_result` the result (the layout's and the set's
names and sources, whether the layout design is feasible under the set in some branch, the IPOPT
answer kept for a warm start only when optimal).
"""

from __future__ import annotations

from ..errors import describe_source
from .attempts import any_feasible, multistart_fields, solve_counts
from .result import SizingResult


def solver_record(name, raw, wall_time_s, attempts, passed, spread, branch_attempts, options,
                  counted=None, described=None, warm_attempts=None) -> dict:
    """The ``solver`` fields of a sizing: the chosen answer's IPOPT status, iterations and solve
    time (``raw``; None when nothing ran), the run's wall time, the chosen branch's solve counts
    (its ``attempts`` and the answers ``passed``), the multistart fields (``spread``: the objectives
    whose spread is the agreement; ``branch_attempts``: every branch's solves) and the IPOPT
    ``options``; a model's own fields after the counts (``counted``) and before the options
    (``described``). ``warm_attempts``: the solves that say whether the branch was warm-started
    (by default ``attempts``)."""
    return {
        "name": name,
        "return_status": raw.return_status if raw else "not run",
        "iterations": raw.iterations if raw else 0,
        "wall_time_s": wall_time_s,
        "solve_wall_time_s": raw.wall_time_s if raw else 0.0,
        **solve_counts(attempts, passed),
        **(counted or {}),
        **multistart_fields(attempts if warm_attempts is None else warm_attempts, spread, branch_attempts),
        **(described or {}),
        "options": dict(options),
    }


def sizing_result(architecture, constraint_set, /, *, status, branch_baseline_rows, feasibility_tolerance, raw,
                  **fields) -> SizingResult:
    """The result of sizing ``architecture`` under ``constraint_set`` (its rows are the field
    ``constraints``): ``status``; the layout design feasible when every row of some branch's
    ``branch_baseline_rows`` holds (to ``feasibility_tolerance``); ``raw`` kept only when optimal;
    every other field as given."""
    return SizingResult(
        architecture=architecture.name,
        architecture_source=describe_source(architecture.source, architecture.overrides),
        constraint_set=constraint_set.name,
        constraint_source=describe_source(constraint_set.source, constraint_set.overrides),
        status=status, objective_name=constraint_set.objective, objective_unit=constraint_set.objective_unit,
        baseline_feasible=any_feasible(branch_baseline_rows, feasibility_tolerance),
        raw=raw if status == "optimal" else None, **fields)
