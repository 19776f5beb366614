"""``size(..., model="reduced")``: the reduced (thesis) model's part of a sizing, run by the shared
driver (:mod:`.driver`).

Only an IPOPT ``Solve_Succeeded`` whose design, re-evaluated with the numpy model, meets every
constraint is reported as ``optimal`` (:class:`ReducedCheck`). When no start converges, an elastic
problem (minimum total violation, relative to each limit) decides between ``infeasible`` (and says
which limits must move, and how far) and ``failed``. Here: the reduced branch run's hooks
(:class:`ReducedBranchRun`), the driver's (:class:`ReducedSizing`: one branch per windmill side)
and the rows of a design (:func:`evaluate_constraints`).
"""

from __future__ import annotations

import numpy as np

from ..analysis import analyze_parameters, with_design
from ..architecture import Architecture
from ..constraints import ConstraintSet
from ..model import evaluate
from .branch import BranchSearch
from .cache import NLPCache
from .check import FEASIBILITY_TOLERANCE, Verdict
from .constraint_rows import ACTIVE_TOLERANCE, constraint_rows
from .diagnosis import ElasticProblem, diagnosis_record
from .driver import DEFAULT_STARTS, DIAGNOSIS_STARTS, Sizing
from .inputs import check_reduced_inputs
from .problem import IPOPT_OPTIONS, SizingNLP, extra_values, structure_key
from .result import SizingResult, limit_move
from .rows import ReducedContext, fe_only_keys, limit_of, objective_value

__all__ = ["ACTIVE_TOLERANCE", "DEFAULT_STARTS", "DIAGNOSIS_STARTS", "FEASIBILITY_TOLERANCE", "ProblemCache",
           "ReducedBranchRun", "ReducedCheck", "ReducedSizing", "check_reduced_inputs", "evaluate_constraints", "size"]


class ProblemCache(NLPCache):
    """Reduced-model NLPs by layout and constraint structure, so sweeps and repeated solves build each
    NLP once. The layout is part of the key because its design sets the NLP's scaling and therefore
    IPOPT's path: a case gives the same answer whatever else is cached."""

    def get(self, constraints: ConstraintSet, side, reference: Architecture) -> SizingNLP:
        return self.built((reference.name, reference.source, structure_key(constraints, side)),
                          lambda: SizingNLP(constraints, side, reference))


def evaluate_constraints(nlp: SizingNLP, architecture, constraints, design, lam_g=None, outputs=None) -> list:
    """Every row at ``design`` with the numpy model (``outputs``: its evaluation, if already
    made); multipliers from ``lam_g`` if given (:func:`~.constraint_rows.constraint_rows`)."""
    out = outputs if outputs is not None else evaluate(with_design(architecture.parameters, design))
    ctx = ReducedContext(out, design, extra_values(architecture, constraints))
    multiplier = None if lam_g is None else (lambda i, row, limit: nlp.multiplier(i, lam_g[i], limit))
    return constraint_rows(nlp.rows, ctx, [limit_of(row, constraints) for row in nlp.rows],
                           constraints.objective_unit, multiplier)


def _verified(nlp, architecture, constraints, raw, lbx, ubx):
    """(ok, rows, design, objective) of an IPOPT answer, re-evaluated with the numpy model."""
    # IPOPT relaxes bounds by 1e-8 (bound_relax_factor); report the design on its bounds
    design = nlp.design_of(np.clip(raw.x, lbx, ubx))
    out = evaluate(with_design(architecture.parameters, design))
    rows = evaluate_constraints(nlp, architecture, constraints, design, raw.lam_g, outputs=out)
    ok = all(c.margin_percent / 100.0 >= -FEASIBILITY_TOLERANCE for c in rows)
    objective = objective_value(constraints, ReducedContext(out, design, extra_values(architecture, constraints)))
    return ok, rows, design, objective


class ReducedCheck:
    """The reduced model's :class:`~.check.AnswerCheck`: its rows re-evaluated with numpy at the
    answer's design (:func:`_verified`); ``rows`` are the ConstraintResults."""

    def __init__(self, architecture, constraints, lbx, ubx):
        self.architecture, self.constraints, self.lbx, self.ubx = architecture, constraints, lbx, ubx

    def __call__(self, nlp, raw, design=None) -> Verdict:
        ok, rows, _, objective = _verified(nlp, self.architecture, self.constraints, raw, self.lbx, self.ubx)
        failures = [] if ok else [f"numpy re-check: {c.name} misses its limit by {-c.margin_percent:.3g} %"
                                  for c in rows if c.margin_percent / 100.0 < -FEASIBILITY_TOLERANCE]
        return Verdict(ok, rows, failures, objective if ok else None)


class ReducedBranchRun(BranchSearch):
    """The solves of one reduced branch (:class:`~.branch.BranchSearch`): an answer that misses a
    limit once put back on its bounds is solved again with the bounds not relaxed; the elastic
    problem weighs each slack by its limit and moves the limits by the slacks; when it does not
    converge, the least-violation point IPOPT stopped at is the diagnosis (:meth:`settle`)."""

    def __init__(self, nlp, architecture, constraints):
        lbx, ubx, lbg, ubg, p, self.bounds = nlp.numeric_bounds(architecture, constraints)
        super().__init__(nlp, ReducedCheck(architecture, constraints, lbx, ubx), lbx, ubx, lbg, ubg, p)
        self.architecture, self.constraints = architecture, constraints

    def start_of(self, design):
        return self.nlp.start_point(design, self.architecture, self.constraints), None

    def rows_at(self, design):
        return evaluate_constraints(self.nlp, self.architecture, self.constraints, design)

    def retry(self, raw, design, verdict, tries):
        if tries:
            return None
        # IPOPT's answer misses a limit once put back on its bounds: again, bounds not relaxed
        tries["strict"] = 1
        return "strict bounds", raw.x, None, True

    def elastic_problem(self, seeds):
        """On the design block, each slack weighted by ``scale / |limit|`` (the objective is the sum
        of violations relative to each limit), the epigraph rows dropped; a point that holds is taken
        although IPOPT says otherwise (:func:`_elastic_point_holds`); the limits move by the slacks
        (:meth:`_moves`)."""
        nlp = self.nlp
        solver, phys, n = nlp.elastic_solver()
        weights = []
        for i in phys:
            limit = limit_of(nlp.rows[i], self.constraints)
            if nlp.rows[i].kind == "squared_upper":
                # a slack on sigma^2 / U^2 is twice the relative stress violation (to first order)
                weights.append(0.5 * nlp.row_scale[i] / limit**2)
            else:
                weights.append(nlp.row_scale[i] / abs(limit) if limit != 0 else 1.0)
        nx, m = len(nlp.names), len(nlp.rows)
        return ElasticProblem(solver, self.lbx[:nx], self.ubx[:nx], self.lbg[:m], self.ubg[:m],
                              np.concatenate([self.p, weights]), 2 * n, accept=_elastic_point_holds,
                              moves_of=lambda x: self._moves(x, phys, n))

    def elastic_start(self, seed):
        return self.start_of(seed)[0][:len(self.nlp.names)]

    def _moves(self, x, phys, n):
        """The limit moves of the elastic answer ``x``: exact where the row is the limited quantity
        itself; on sigma^2 the square root is taken."""
        nx = len(self.nlp.names)
        up, down = x[nx:nx + n], x[nx + n:]
        moves = []
        for j, i in enumerate(phys):
            row = self.nlp.rows[i]
            slack = max(up[j], down[j])
            if slack <= 1e-8:
                continue
            limit = limit_of(row, self.constraints)
            s = self.nlp.row_scale[i]
            if row.kind == "squared_upper":
                exact = float(np.sqrt(limit**2 + up[j] * s))
            elif row.kind == "lower":
                exact = limit - down[j] * s
            else:
                exact = limit + slack * s
            moves.append(limit_move(row.name, row.limit_key, row.unit, row.kind, limit, exact))
        return moves

    def settle(self, diagnosis, feasible):
        if diagnosis is None and not feasible and self.attempts and all(
                r.return_status == "Infeasible_Problem_Detected" for _, r in self.attempts):
            return self._local_infeasibility()
        return diagnosis

    def _local_infeasibility(self):
        """The diagnosis when the elastic problem itself did not converge (a limit many orders of
        magnitude below the loads that make it up) but IPOPT found every start locally
        infeasible: the limits missed at the least-violation point IPOPT stopped at."""
        best = None
        for _, raw in self.attempts:
            design = self.nlp.design_of(np.clip(raw.x, self.lbx, self.ubx))
            rows = self.rows_at(design)
            total = sum(-c.margin_percent / 100.0 for c in rows if c.physical and c.margin_percent < 0)
            if best is None or total < best[0]:
                best = (total, design, rows)
        total, design, rows = best
        return diagnosis_record(total, 0, design, rows, method_last=True,
                                method="IPOPT found every start locally infeasible (the elastic problem did not "
                                       "converge): the limits missed at the least-violation point it stopped at")


def _elastic_point_holds(sol, args, tol=1e-7) -> bool:
    """The elastic problem always has a feasible point (the slacks absorb any violation), yet
    with a limit orders of magnitude below its row's terms IPOPT may stop "infeasible" at a
    point that holds. Check the point's rows ourselves, relative to their size."""
    g = np.array(sol["g"]).ravel()
    if not np.all(np.isfinite(g)) or not np.isfinite(float(sol["f"])):
        return False
    slack = tol * (1.0 + np.abs(g))
    return bool(np.all(g >= np.asarray(args["lbg"]) - slack) and np.all(g <= np.asarray(args["ubg"]) + slack))


class ReducedSizing(Sizing):
    """The reduced model's hooks of the driver (:class:`~.driver.Sizing`): one branch per windmill
    side (:meth:`search`); the optimum analysed by :func:`sizer.analysis.analyze_parameters`."""

    MODEL = "reduced"
    SOLVER_NAME = "ipopt (CasADi nlpsol, exact Hessian)"
    OPTIONS = IPOPT_OPTIONS

    def check_inputs(self):
        check_reduced_inputs(self.architecture, self.constraints)

    def branches(self):
        return list(self.constraints.windmill_sides() or (None,))

    def branch_run(self, side, architecture):
        run = ReducedBranchRun(self.cache.get(self.constraints, side, architecture), architecture, self.constraints)
        run.side = side
        return run

    def search(self, branches, designs):
        """Each side's branch: one warm solve where the warm start is on its side and NLP; if that
        gives no verified optimum, every start; when nothing converges, the elastic problem decides
        between infeasible and a restart from a feasible point it found."""
        runs = []
        ws = self.warm_start
        for side in branches:
            run = self.new_run(side)
            if ws is not None and ws.windmill_side == side and ws.nlp is run.nlp and ws.raw is not None:
                run.attempt("warm", ws.raw.x, (ws.raw.lam_x, ws.raw.lam_g))
            if not run.verified:
                run.run_starts(designs)
            if not run.verified:
                # start the elastic problem from every start and from where IPOPT stopped
                run.diagnose(self.diagnosis_designs())
            runs.append(run)
        return runs

    def baseline_objective(self):
        arch = self.architecture
        return objective_value(self.constraints, ReducedContext(evaluate(arch.parameters), self.baseline,
                                                                extra_values(arch, self.constraints)))

    def baseline_metrics(self):
        return analyze_parameters(self.architecture.parameters, self.architecture.name)

    def optimum(self, chosen):
        _, design, rows, _, _ = chosen.best
        metrics = analyze_parameters(with_design(self.architecture.parameters, design), self.architecture.name)
        return design, rows, metrics, None

    def rejected_reason(self, chosen):
        attempts = chosen.attempts
        converged = sum(1 for _, r in attempts if r.success)
        worst = min(chosen.rejected[-1][2], key=lambda c: c.margin_percent)
        return (f"IPOPT converged (Solve_Succeeded) in {converged} of {len(attempts)} solves, but no answer passed "
                f"the numpy re-check: {worst.name} is {worst.value:.6g} {worst.unit} against its limit "
                f"{worst.limit:.6g} {worst.unit} ({worst.margin_percent:+.3g} %)")

    def unconverged_reason(self, chosen, raw):
        last = raw.return_status if raw is not None else "not run"
        return (f"no start converged (last IPOPT status {last}) and the elastic (least-violation) problem converged "
                "from none of its seeds, so there is no diagnosis either")

    def branch_fields(self, run):
        return {}, {"return_status": run.answer.return_status}

    def result_fields(self):
        return {"notes": [f"ignored by the reduced model: {k}" for k in fe_only_keys(self.constraints)]}


def size(architecture: Architecture, constraints: ConstraintSet, starts: int = DEFAULT_STARTS,
         cache: ProblemCache | None = None, warm_start: SizingResult | None = None) -> SizingResult:
    """Size one layout against one constraint set.

    Parameters
    ----------
    architecture : validated layout; its design is the starting point
    constraints : validated constraint set
    starts : 1 = the layout design only; N = plus N-1 Halton points within bounds (default 4)
    cache : reuse NLPs across calls (sweeps)
    warm_start : a previous result on the same NLP structure to warm-start from

    Returns
    -------
    SizingResult (status "optimal", "infeasible" or "failed")
    """
    return ReducedSizing(architecture, constraints, starts, cache or ProblemCache(), warm_start).run()
