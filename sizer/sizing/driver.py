"""The driver of a sizing, written once for both models: check the inputs, resolve the bounds and
the starts, search the branches (:class:`~.branch.BranchSearch` runs), choose one, report the rows
of its optimum or of its diagnosis, and assemble the :class:`~.result.SizingResult`.

A model's :class:`Sizing` fills in the hooks, as its branch runs do those of
:class:`~.branch.BranchSearch`: :meth:`Sizing.check_inputs`, :meth:`Sizing.branches` and
:meth:`Sizing.branch_run` (its branches and a run of one), :meth:`Sizing.search` (the order the
branches and starts are searched in, a warm start's continuation), :meth:`Sizing.after_choice`
(FE: the optimum's blade-off transient), :meth:`Sizing.optimum` (the optimum's rows and analysis)
and the few fields of the result only one model reports. The reduced model's is
:class:`sizer.sizing.solve.ReducedSizing`, the FE model's :class:`sizer.sizing.fe_solve.FESizing`.
"""

from __future__ import annotations

import time

from .._counts import check_starts
from .assemble import sizing_result, solver_record
from .attempts import SizingSteps, StageTimes, choose_branch, solve_counts
from .check import FEASIBILITY_TOLERANCE
from .starts import start_designs
from .variables import resolve_bounds

#: starts per sizing unless told otherwise: the layout design plus three Halton points, because the
#: NLPs are nonconvex and a single start can stop at a worse local optimum
DEFAULT_STARTS = 4
#: seeds of the elastic (infeasibility) problem when no start converged anywhere, at least
DIAGNOSIS_STARTS = 4


class Sizing:
    """One sizing of ``architecture`` under ``constraints``: :meth:`run` is the driver, the other
    methods are the model's hooks.

    starts : the layout design plus ``starts - 1`` Halton points; cache : the model's NLP cache;
    warm_start : a previous result whose NLP and answer a continuation starts from; progress :
    callable(fraction done) or None
    """

    #: the model's name, as results and ``Architecture.variables`` spell it
    MODEL = ""
    #: the ``solver.name`` of a result; the IPOPT options it records
    SOLVER_NAME = ""
    OPTIONS: dict = {}
    #: whether the result's ``solver`` carries ``timings`` (the wall time per stage)
    TIMINGS = False

    def __init__(self, architecture, constraints, starts, cache, warm_start=None, progress=None):
        self.architecture, self.constraints, self.starts = architecture, constraints, starts
        self.cache, self.warm_start, self.progress = cache, warm_start, progress

    # ------------------------------------------------------------------ hooks
    def check_inputs(self) -> None:
        """Every input error of this sizing (InputError), before any solve."""
        raise NotImplementedError

    def prepare(self) -> None:
        """What the model computes once before the search (after the bounds: ``self.bounds``)."""

    def branches(self) -> list:
        """The branches to search (the reduced model: one a windmill side)."""
        raise NotImplementedError

    def branch_run(self, branch, architecture):
        """A :class:`~.branch.BranchSearch` of ``branch`` with ``architecture``'s NLP."""
        raise NotImplementedError

    def search(self, branches: list, designs: list) -> list:
        """Search every branch from the starting ``designs``; the runs (see :meth:`new_run`)."""
        raise NotImplementedError

    def after_choice(self, chosen, runs) -> list[str]:
        """What follows the choice of a branch (FE: its optimum through the blade-off transient);
        the reasons a verified optimum was lost on the way."""
        return []

    def baseline_objective(self) -> float:
        raise NotImplementedError

    def baseline_metrics(self):
        raise NotImplementedError

    def optimum(self, chosen) -> tuple:
        """(design, rows, metrics, verification) of the chosen run's best verified answer."""
        raise NotImplementedError

    def rejected_reason(self, chosen) -> str:
        """Why a branch whose answers all failed the check has no optimum."""
        raise NotImplementedError

    def unconverged_reason(self, chosen, raw) -> str | None:
        """Why a branch where no start converged has no optimum (``raw``: its last solve)."""
        raise NotImplementedError

    def failed_verification(self, chosen):
        """The ``verification`` a failed result carries (FE: its rejected answer's check)."""
        return None

    def solver_fields(self, chosen) -> tuple:
        """(counted, described): the model's own ``solver`` fields after the counts and before the
        options (:func:`~.assemble.solver_record`)."""
        return None, None

    def branch_fields(self, run) -> tuple:
        """(leading, trailing): a branch summary's fields of this model before and after the shared ones."""
        return {}, {}

    def result_fields(self) -> dict:
        """The result's fields only this model reports."""
        return {}

    # ------------------------------------------------------------------ shared
    def new_run(self, branch, architecture=None):
        """A run of ``branch`` (:meth:`branch_run`) with the layout design's rows and the progress."""
        run = self.branch_run(branch, architecture or self.architecture)
        run.baseline_rows = run.rows_at(self.baseline)
        run.on_step = self.step
        return run

    def diagnosis_designs(self) -> list:
        """The elastic problem's starts when nothing converged anywhere: at least DIAGNOSIS_STARTS."""
        return start_designs(self.variables, self.baseline, self.bounds, max(self.starts, DIAGNOSIS_STARTS))

    def run(self):
        """The sizing: its :class:`~.result.SizingResult`, status "optimal", "infeasible" or "failed"."""
        check_starts(self.starts)
        self.check_inputs()
        if self.warm_start is not None:
            self.cache.adopt(getattr(self.warm_start, "nlp", None))
        self.variables = self.architecture.variables(self.MODEL)
        self.baseline = self.architecture.design(self.MODEL)
        self.bounds = resolve_bounds(self.variables, self.baseline, self.constraints)
        t_start = time.perf_counter()
        self.clock = StageTimes()
        self.prepare()
        designs = self.designs = start_designs(self.variables, self.baseline, self.bounds, self.starts)
        branches = self.branches()
        self.step = SizingSteps(self.progress, len(branches) * (len(designs) + 1) + 2)
        self.clock.stop("inputs_s")
        runs = self.search(branches, designs)
        self.step.reach(1)
        chosen = choose_branch(runs, lambda r: r.status, lambda r: r.objectives,
                               lambda r: r.diagnosis["total_relative_violation"])
        reasons = self.after_choice(chosen, runs)
        self.step.reach(2)
        status, raw = chosen.status, chosen.answer
        counted, described = self.solver_fields(chosen)
        # the multistart agreement is the search's: its verified optima (FE: on the search mesh)
        solver = solver_record(self.SOLVER_NAME, raw, time.perf_counter() - t_start, *chosen.solves(),
                               chosen.search_objectives or chosen.objectives, [b.solves()[0] for b in runs],
                               self.OPTIONS, counted=counted, described=described, warm_attempts=chosen.attempts)
        design = metrics = verification = objective = None
        if status == "optimal":
            raw, _, _, _, objective = chosen.best
            design, rows, metrics, verification = self.optimum(chosen)
        else:
            rows = (chosen.rows_at(chosen.diagnosis["closest_design"]) if chosen.diagnosis
                    else chosen.baseline_rows)
            if status == "failed":
                # an infeasible case claims no design: a rejected candidate's check is no verdict on it
                verification = self.failed_verification(chosen)
                reason = self.rejected_reason(chosen) if chosen.rejected else self.unconverged_reason(chosen, raw)
                reasons += [reason] if reason else []
        summary = [self._branch_summary(b, chosen) for b in runs] if len(runs) > 1 else None
        self.clock.stop("results_s")
        if self.TIMINGS:
            nlps = {id(n): n for r in runs for n in (r.nlp, *r.search_nlps)}
            solver["timings"] = dict(self.clock.seconds, nlp_builds_s=sum(n.build_time_s for n in nlps.values()),
                                     total_s=time.perf_counter() - t_start)
        return sizing_result(
            self.architecture, self.constraints, status=status,
            branch_baseline_rows=[b.baseline_rows for b in runs], feasibility_tolerance=FEASIBILITY_TOLERANCE,
            raw=raw, objective_value=objective, baseline_objective=self.baseline_objective(), design=design,
            baseline_design=self.baseline, bounds=self.bounds, constraints=rows,
            baseline_constraints=chosen.baseline_rows, metrics=metrics, baseline_metrics=self.baseline_metrics(),
            solver=solver, windmill_side=chosen.side, branches=summary, diagnosis=chosen.diagnosis, nlp=chosen.nlp,
            model=self.MODEL, verification=verification, failure_reasons=reasons, **self.result_fields())

    def _branch_summary(self, run, chosen) -> dict:
        leading, trailing = self.branch_fields(run)
        return {**leading, "windmill_side": run.side, "status": run.status,
                "converged_starts": solve_counts(*run.solves())["converged_starts"],
                "objective_value": min(run.objectives) if run.objectives else None,
                **trailing, "chosen": run is chosen}
