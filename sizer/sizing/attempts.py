"""How the IPOPT solves of one branch of a sizing add up: each kind of solve counted once, under
its own name (the ``solver`` dict of a result and its reports).

A branch records every solve as ``(kind, raw solution)``. A *start* is a solve from a starting
point of its own: the layout design or a space-filling point (``cold``), a previous answer
(``warm``), or a feasible point the elastic problem found (``elastic start``). The solves that
carry a start on belong to it: its tracked modes re-seeded after they crossed others
(``re-tracked``), a windmill grid speed moved onto a maximum that escaped the grid, the bounds made
strict (reduced model), the search mesh's optimum polished on the layout's mesh (``polish``). A solve
with the windmill limits relaxed prepares the start that follows it. A start *converged* when the
last solve of its chain did, and is *verified* when one of its answers passed the independent check.
Re-solves from the optimum with the transient surrogate's factors updated from a simulation are
counted apart: they are not starts.
"""

from __future__ import annotations

import time

STARTS = ("cold", "warm", "elastic start")
#: solves that carry the current start on -> their count's key
CONTINUATIONS = {"re-tracked": "retracked_solves", "windmill grid moved": "windmill_grid_moves",
                 "strict bounds": "strict_bound_solves", "polish": "polish_solves"}
#: solves that prepare the start after them
PREPARATIONS = {"windmill limits relaxed": "relaxed_presolves"}
#: chains of solves that are not starts
RESOLVES = {"transient factors updated": "transient_resolves"}


def solve_counts(attempts, verified=()) -> dict:
    """``{starts, converged_starts, verified_starts, retracked_solves, windmill_grid_moves,
    strict_bound_solves, polish_solves, relaxed_presolves, transient_resolves, solves}`` of a branch's
    ``attempts`` [(kind, raw)]; ``verified`` holds the raw solutions that passed the check."""
    passed = {id(raw) for raw in verified}
    counts = dict.fromkeys(["starts", "converged_starts", "verified_starts", *CONTINUATIONS.values(),
                            *PREPARATIONS.values(), *RESOLVES.values()], 0)
    chains = []
    for kind, raw in attempts:
        if kind in STARTS or kind in RESOLVES:
            chains.append((kind, [raw]))
        elif kind in CONTINUATIONS:
            counts[CONTINUATIONS[kind]] += 1
            if chains:
                chains[-1][1].append(raw)
        elif kind in PREPARATIONS:
            counts[PREPARATIONS[kind]] += 1
        else:
            raise ValueError(f"a solve of a kind nobody counts: {kind!r}")
    for kind, raws in chains:
        if kind in RESOLVES:
            counts[RESOLVES[kind]] += 1
            continue
        counts["starts"] += 1
        counts["converged_starts"] += int(bool(raws[-1].success))
        counts["verified_starts"] += int(any(id(raw) in passed for raw in raws))
    counts["solves"] = len(attempts)
    return counts


class SizingSteps:
    """The progress of one sizing, 0 .. 1, to ``progress(fraction)``: the search's planned steps
    (every branch's starts and an elastic diagnosis) and then the polish and the transient, the
    last two steps. A search that runs more steps than planned stays below the polish's share."""

    def __init__(self, progress, planned: int):
        self.progress, self.planned, self.done = progress, max(planned, 3), 0

    def __call__(self):
        self.done = min(self.done + 1, self.planned - 3)
        self._report()

    def reach(self, last: int) -> None:
        """The search done (1) or the transient too (2)."""
        self.done = max(self.done, self.planned - 3 + last)
        self._report()

    def _report(self):
        if self.progress is not None:
            self.progress(self.done / (self.planned - 1))


class StageTimes:
    """Wall time per stage of a sizing, for ``solver.timings`` [s]."""

    def __init__(self):
        self.seconds: dict = {}
        self._last = time.perf_counter()

    def stop(self, name: str) -> None:
        now = time.perf_counter()
        self.seconds[name] = self.seconds.get(name, 0.0) + now - self._last
        self._last = now


# ------------------------------------------------------------------------------ the branches of a sizing
def choose_branch(branches, status_of, objectives_of, violation_of):
    """The branch a sizing reports, for either model: the optimal one of least objective; else, when
    every branch is infeasible, the one of least total violation; else the first failed one.
    ``status_of``, ``objectives_of`` and ``violation_of`` read a branch's status, its verified
    objectives and its diagnosis's total relative violation."""
    optimal = [b for b in branches if status_of(b) == "optimal"]
    if optimal:
        return min(optimal, key=lambda b: min(objectives_of(b)))
    infeasible = [b for b in branches if status_of(b) == "infeasible"]
    if infeasible and len(infeasible) == len(branches):
        return min(infeasible, key=violation_of)
    return next((b for b in branches if status_of(b) == "failed"), branches[0])


def any_feasible(rows_per_branch, tolerance: float) -> bool:
    """Whether some branch's rows all hold within ``tolerance`` (relative): a design is feasible
    under a set if it meets one branch's rows (e.g. either side of the windmill band)."""
    return any(all(c.margin_percent / 100.0 >= -tolerance for c in rows) for rows in rows_per_branch)


def multistart_fields(chosen_attempts, objectives, attempts_per_branch) -> dict:
    """The ``solver`` fields of a multistart over branches: the branch count, the solves of every
    branch, the spread of the chosen branch's verified optima (its multistart agreement), the
    iterations of every solve, and whether the chosen branch was warm-started."""
    spread = (max(objectives) - min(objectives)) if objectives else None
    return {"branches": len(attempts_per_branch),
            "solves_all_branches": sum(len(a) for a in attempts_per_branch),
            "objective_spread": spread,
            "objective_spread_relative": spread / abs(min(objectives)) if objectives and min(objectives) else None,
            "total_iterations": sum(raw.iterations for attempts in attempts_per_branch for _, raw in attempts),
            "warm_started": any(kind == "warm" for kind, _ in chosen_attempts)}
