"""The search of one sizing branch, for either model: its solves, the check of each answer, the
answers kept, and the elastic problem when none passes.

:class:`BranchSearch` is the loop written once. Every solve is recorded as ``(kind, raw)`` (counted
by :mod:`.attempts`); a converged answer goes to the branch's check (:mod:`.check`); one that passes
is kept in ``verified`` as ``(raw, design, rows, state, objective)``, one that does not in
``rejected`` as ``(raw, design, rows)``. When no start gives a verified answer, :meth:`diagnose`
solves the elastic problem; a feasible point it finds is a start, otherwise its least violation is
the branch's diagnosis.

A model's run fills in the hooks: :meth:`start_of` (its start point from a design), :meth:`prepare`
(a first solve before a cold start), :meth:`retry` (what to solve after a rejected answer),
:meth:`rows_at` (the rows of a design as reports show them), :meth:`elastic_problem` and
:meth:`elastic_start` (its elastic problem and the start of a seed; :meth:`elastic` solves it, once
for both models, through :func:`~.diagnosis.diagnose`), :meth:`diagnosis_seeds` and :meth:`settle`
(a second opinion before the branch is called infeasible).
"""

from __future__ import annotations

import time

import numpy as np

from .check import answer_design
from .diagnosis import ElasticProblem, diagnose

#: cold starts from the feasible points the elastic problem finds, at most
ELASTIC_RESTARTS = 3


class BranchSearch:
    """The solves of one branch: attempts, verified answers, rejected answers, diagnosis.

    nlp : the branch's NLP; check : its :class:`~.check.AnswerCheck`; (lbx, ubx, lbg, ubg, p) : the
    numeric bounds and parameters of its solves (``p`` may be replaced between solves)
    """

    #: the windmill side this branch holds ("below", "above" or None); the layout design's rows
    side = None
    baseline_rows = None

    def __init__(self, nlp, check, lbx, ubx, lbg, ubg, p):
        self.nlp, self.check = nlp, check
        self.lbx, self.ubx, self.lbg, self.ubg, self.p = lbx, ubx, lbg, ubg, p
        self.attempts, self.verified, self.rejected = [], [], []
        self.passed = []            # every answer that passed the check, for the solve counts
        self.diagnosis = None
        self.wall_time_s = 0.0
        #: called after each start and each elastic diagnosis (the progress of a sizing)
        self.on_step = None
        #: the solves of this branch on a coarser search mesh before these (FE: a polished branch),
        #: the answers of those that passed, their objectives, and the NLPs they ran on
        self.search_attempts, self.search_passed, self.search_objectives = [], [], []
        self.search_nlps: tuple = ()

    # ------------------------------------------------------------------ hooks
    def start_of(self, design) -> tuple:
        """(x0, the model's evaluation of ``design`` or None): the NLP's start from a design."""
        raise NotImplementedError

    def prepare(self, x0, state):
        """The x0 of a cold start from ``x0`` (``state``: its design's evaluation, if made)."""
        return x0

    def retry(self, raw, design, verdict, tries: dict):
        """After a rejected answer: (kind, x0, lam, strict) of the next solve, or None to stop.
        ``tries`` is this attempt's own record of the retries made."""
        return None

    def rows_at(self, design) -> list:
        """The rows (ConstraintResult) of ``design`` as the reports show them."""
        raise NotImplementedError

    def elastic_problem(self, seeds) -> ElasticProblem:
        """This branch's elastic problem for a diagnosis from ``seeds``."""
        raise NotImplementedError

    def elastic_start(self, seed):
        """The start of the elastic problem's x (without its slacks) from the design ``seed``."""
        raise NotImplementedError

    def elastic(self, seeds) -> tuple:
        """(diagnosis or None, feasible designs) of the elastic problem from ``seeds``."""
        return diagnose(self.nlp, self.elastic_problem(seeds), seeds, self.elastic_start, self.rows_at,
                        self.lbx, self.ubx)

    def diagnosis_seeds(self, seeds) -> list:
        """The seeds of the elastic problem: ``seeds`` and where this branch's solves stopped."""
        return list(seeds) + [answer_design(self.nlp, r, self.lbx, self.ubx) for _, r in self.attempts]

    def settle(self, diagnosis, feasible):
        """The diagnosis when no feasible point the elastic problem found gave a verified answer
        (a model may try once more first)."""
        return diagnosis

    # ------------------------------------------------------------------ the loop
    def _stepped(self):
        if self.on_step is not None:
            self.on_step()

    def attempt(self, kind, x0, lam=None, strict: bool = False):
        """One start: solve, then check; after a rejected answer, whatever :meth:`retry` says.
        Every solve is recorded."""
        nlp = self.nlp
        tries: dict = {}
        while True:
            t0 = time.perf_counter()
            args = (x0, self.lbx, self.ubx, self.lbg, self.ubg, self.p, *(lam or (None, None)))
            raw = nlp.solve(*args, strict=True) if strict else nlp.solve(*args)
            self.attempts.append((kind, raw))
            if not raw.success:
                self.wall_time_s += time.perf_counter() - t0
                return
            design = answer_design(nlp, raw, self.lbx, self.ubx)
            verdict = self.check(nlp, raw, design)
            self.wall_time_s += time.perf_counter() - t0
            if verdict.passed:
                self.verified.append((raw, design, verdict.rows, verdict.state, verdict.objective))
                self.passed.append(raw)
                return
            self.rejected.append((raw, design, verdict.rows))
            again = self.retry(raw, design, verdict, tries)
            if again is None:
                return
            kind, x0, lam, strict = again

    def cold(self, x0, kind="cold", state=None):
        """A cold start from ``x0`` (:meth:`prepare` first)."""
        self.attempt(kind, self.prepare(x0, state))
        self._stepped()

    def run_starts(self, designs):
        """A cold start from each design."""
        for d in designs:
            t0 = time.perf_counter()
            x0, state = self.start_of(d)
            self.wall_time_s += time.perf_counter() - t0
            self.cold(x0, state=state)

    def diagnose(self, seeds):
        """The elastic problem from :meth:`diagnosis_seeds`; a feasible point it finds is a cold
        start, and when none gives a verified answer the branch has a diagnosis (:meth:`settle`)."""
        t0 = time.perf_counter()
        diagnosis, feasible = self.elastic(self.diagnosis_seeds(seeds))
        self.wall_time_s += time.perf_counter() - t0
        self._stepped()
        for design in feasible[:ELASTIC_RESTARTS]:
            x0, state = self.start_of(design)
            self.cold(x0, "elastic start", state=state)
            if self.verified:
                return
        diagnosis = self.settle(diagnosis, feasible)
        if not self.verified:
            self.diagnosis = diagnosis

    # ------------------------------------------------------------------ outcome
    @property
    def status(self) -> str:
        if self.verified:
            return "optimal"
        return "infeasible" if self.diagnosis else "failed"

    @property
    def objectives(self) -> list:
        return [v[4] for v in self.verified]

    @property
    def best(self):
        return self.verified[int(np.argmin(self.objectives))] if self.verified else None

    @property
    def answer(self):
        """The raw answer a result reports: the best verified one's, else the last solve's (None
        when nothing ran)."""
        return self.best[0] if self.verified else (self.attempts[-1][1] if self.attempts else None)

    def solves(self) -> tuple:
        """(every solve, every answer that passed), the search mesh's first."""
        return self.search_attempts + self.attempts, self.search_passed + self.passed
