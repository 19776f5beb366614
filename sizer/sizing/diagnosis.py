"""The diagnosis of an infeasible sizing, for both models: the elastic (minimum-violation) problem
from several seeds, and its answer turned into "limits to move" and "limits in conflict".

Each model's NLP builds its elastic problem (:meth:`~.nlp.BlockNLP.elastic_solver`); its branch
run says which bounds and parameters it is solved with (an :class:`ElasticProblem`) and gives the
start of a seed. :func:`diagnose` sets it up: :func:`elastic_solutions` solves it from each seed and
:func:`elastic_diagnosis` reads the result: designs that meet every limit (the NLP restarts from
them), or the least-violation design with the limits it misses and how far each must move.
"""

from __future__ import annotations

from typing import Callable, NamedTuple

import numpy as np

from .. import _interrupt
from .result import limit_moves

#: an elastic answer with at most this total relative violation meets every limit
FEASIBLE_VIOLATION = 1e-7


class ElasticProblem(NamedTuple):
    """One model's elastic problem, as one diagnosis solves it.

    solver : the elastic solver (:meth:`~.nlp.BlockNLP.elastic_solver`); lbx, ubx : the bounds of
    its x without the slacks (which are >= 0, appended); lbg, ubg, p : of its rows and parameters;
    slacks : how many; accept : ``(sol, args) -> bool``, an answer taken although IPOPT did not
    report success; moves_of : ``x -> the limit moves`` (by default each missed row moved to its
    value); method : how the diagnosis was made, for the report
    """

    solver: object
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    p: np.ndarray
    slacks: int
    accept: Callable | None = None
    moves_of: Callable | None = None
    method: str | None = None


def diagnose(nlp, problem: ElasticProblem, seeds, start_of, rows_at, lbx, ubx) -> tuple:
    """(diagnosis or None, feasible designs) of ``problem`` from each design of ``seeds``:
    ``start_of(seed)`` is the start of its x (clipped to the bounds, the slacks from zero),
    ``rows_at(design)`` the rows of the least-violation design, ``lbx``, ``ubx`` the bounds of the
    NLP's design block (:func:`elastic_diagnosis`)."""
    n = problem.slacks
    args = dict(lbx=np.concatenate([problem.lbx, np.zeros(n)]), ubx=np.concatenate([problem.ubx, np.full(n, np.inf)]),
                lbg=problem.lbg, ubg=problem.ubg, p=problem.p)
    starts = (np.concatenate([np.clip(start_of(seed), problem.lbx, problem.ubx), np.zeros(n)]) for seed in seeds)
    solutions = elastic_solutions(problem.solver, args, starts, accept=problem.accept)
    return elastic_diagnosis(nlp, solutions, len(seeds), lbx, ubx, rows_at, problem.moves_of, problem.method)


def elastic_solutions(solver, args: dict, starts, accept=None) -> list:
    """(total relative violation, x) of the elastic problem from each start (an iterable of x0), least
    first: the converged ones, and those ``accept(sol, args)`` takes although IPOPT did not report success."""
    solutions = []
    for x0 in starts:
        sol = solver(x0=x0, **args)
        _interrupt.check()
        if solver.stats().get("success", False) or (accept is not None and accept(sol, args)):
            solutions.append((float(sol["f"]), np.array(sol["x"]).ravel()))
    solutions.sort(key=lambda t: t[0])
    return solutions


def diagnosis_record(total, starts, design, rows, moves=None, method=None, method_last=False) -> dict:
    """The diagnosis as results carry it: the total violation, the limits to move (``moves``, or
    each missed limit of ``rows`` moved to the design's value), the limits binding at the
    least-violation ``design`` (those in conflict) and every row there."""
    out = {"total_relative_violation": total, "elastic_starts": starts}
    if method is not None and not method_last:
        out["method"] = method
    out.update({"limits_to_move": limit_moves(rows) if moves is None else moves,
                "binding_at_closest_design": [c.name for c in rows if c.physical and c.active],
                "closest_design": design, "closest_constraints": [c.__dict__ for c in rows]})
    if method is not None and method_last:
        out["method"] = method
    return out


def elastic_diagnosis(nlp, solutions, n_starts, lbx, ubx, rows_at, moves_of=None, method=None):
    """(diagnosis or None, feasible designs) from :func:`elastic_solutions`.

    The designs come from the design block of each answer, on its bounds. When some answer meets
    every limit, those designs are returned (least violation first) and no diagnosis; otherwise the
    least-violation one is: ``rows_at(design)`` gives its rows, ``moves_of(x)`` the limit moves (by
    default each missed row moved to its value there).
    """
    if not solutions:
        return None, []
    feasible = [nlp.elastic_design(x, lbx, ubx) for total, x in solutions if total <= FEASIBLE_VIOLATION]
    if feasible:
        return None, feasible
    total, x = solutions[0]
    design = nlp.elastic_design(x, lbx, ubx)
    rows = rows_at(design)
    moves = moves_of(x) if moves_of is not None else None
    return diagnosis_record(total, n_starts, design, rows, moves, method), []
