"""``size()``: solve the sizing NLP for one layout and constraint set, honestly.

Only an IPOPT ``Solve_Succeeded`` whose design, re-evaluated with the numpy
model, meets every constraint is reported as ``optimal``. When no start
converges, an elastic problem (minimum total violation, relative to each limit)
decides between ``infeasible`` (and says which limits must move, and how far)
and ``failed``.
"""

from __future__ import annotations

import time

import numpy as np

from .._counts import check_starts
from ..analysis import analyze_parameters, with_design
from ..architecture import Architecture
from ..constraints import DESIGN_VARIABLES, ConstraintSet
from ..model import evaluate
from .assemble import sizing_result, solver_record
from .attempts import choose_branch, solve_counts
from .branch import BranchSearch
from .cache import NLPCache
from .check import Verdict
from .diagnosis import diagnosis_record, elastic_diagnosis, elastic_solutions
from .inputs import check_reduced_inputs
from .problem import IPOPT_OPTIONS, SizingNLP, extra_values, structure_key
from .result import ConstraintResult, SizingResult, limit_move
from .rows import ReducedContext, bounds_of, fe_only_keys, limit_of, margin_fraction, objective_value, reported_value
from .starts import start_designs

#: relative distance to a limit under which a constraint counts as active
ACTIVE_TOLERANCE = 1e-6
#: relative violation a verified optimum may have (IPOPT's tolerances are far tighter)
FEASIBILITY_TOLERANCE = 1e-6
#: starts per solve unless told otherwise: the layout design plus three Halton points,
#: because the NLP is nonconvex and a single start can stop at a worse local optimum
DEFAULT_STARTS = 4
#: seeds of the elastic (infeasibility) problem, at least
DIAGNOSIS_STARTS = 4


class ProblemCache(NLPCache):
    """Reduced-model NLPs by layout and constraint structure, so sweeps and repeated solves build each
    NLP once. The layout is part of the key because its design sets the NLP's scaling and therefore
    IPOPT's path: a case gives the same answer whatever else is cached."""

    def get(self, constraints: ConstraintSet, side, reference: Architecture) -> SizingNLP:
        return self.built((reference.name, reference.source, structure_key(constraints, side)),
                          lambda: SizingNLP(constraints, side, reference))


def evaluate_constraints(nlp: SizingNLP, architecture, constraints, design, lam_g=None, outputs=None) -> list:
    """Every row at ``design`` with the numpy model (``outputs``: its evaluation, if already
    made); multipliers from ``lam_g`` if given."""
    out = outputs if outputs is not None else evaluate(with_design(architecture.parameters, design))
    extra = extra_values(architecture, constraints)
    results = []
    obj_unit = constraints.objective_unit
    for i, row in enumerate(nlp.rows):
        limit = limit_of(row, constraints)
        value = reported_value(row, out, design, extra)
        margin = margin_fraction(row, value, limit)
        active = abs(margin) <= ACTIVE_TOLERANCE
        mult = nlp.multiplier(i, lam_g[i], limit) if (lam_g is not None and active) else 0.0
        lower, upper = bounds_of(row, limit)
        results.append(ConstraintResult(
            name=row.name, value=value, lower=lower, upper=upper, unit=row.unit, active=active,
            multiplier=float(mult), multiplier_unit=f"{obj_unit}/{row.unit}", margin_percent=100.0 * margin,
            limit=limit, limit_key=row.limit_key, load_case=row.load_case, kind=row.kind,
            description=row.description, physical=row.physical))
    return results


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
    limit once put back on its bounds is solved again with the bounds not relaxed; when the
    elastic problem itself does not converge, the least-violation point IPOPT stopped at is the
    diagnosis (:func:`_local_infeasibility`)."""

    def __init__(self, nlp, architecture, constraints):
        lbx, ubx, lbg, ubg, p, self.bounds = nlp.numeric_bounds(architecture, constraints)
        super().__init__(nlp, ReducedCheck(architecture, constraints, lbx, ubx), lbx, ubx, lbg, ubg, p)
        self.architecture, self.constraints = architecture, constraints

    def start_of(self, design):
        return self.nlp.start_point(design, self.architecture, self.constraints), None

    def retry(self, raw, design, verdict, tries):
        if tries:
            return None
        # IPOPT's answer misses a limit once put back on its bounds: again, bounds not relaxed
        tries["strict"] = 1
        return "strict bounds", raw.x, None, True

    def elastic(self, seeds):
        return _diagnose(self.nlp, self.architecture, self.constraints, self.lbx, self.ubx, self.lbg, self.ubg,
                         self.p, seeds)

    def settle(self, diagnosis, feasible):
        if diagnosis is None and not feasible and self.attempts and all(
                r.return_status == "Infeasible_Problem_Detected" for _, r in self.attempts):
            return _local_infeasibility(self.nlp, self.architecture, self.constraints, self.attempts,
                                        self.lbx, self.ubx)
        return diagnosis


def _solve_branch(nlp: SizingNLP, architecture, constraints, starts, warm_start=None):
    """Solve one windmill branch; returns a dict summarising it.

    With a warm start, one warm solve; if it does not give a verified optimum, the
    cold starts follow. When nothing converges, the elastic problem decides between
    infeasible and a restart from a feasible point it found.
    """
    t0 = time.perf_counter()
    run = ReducedBranchRun(nlp, architecture, constraints)
    baseline = architecture.design()
    if warm_start is not None and warm_start.nlp is nlp and warm_start.raw is not None:
        raw = warm_start.raw
        run.attempt("warm", raw.x, (raw.lam_x, raw.lam_g))
    if not run.verified:
        run.run_starts(start_designs(architecture.variables("reduced"), baseline, run.bounds, starts))
    if not run.verified:
        # start the elastic problem from every start and from where IPOPT stopped
        run.diagnose(start_designs(architecture.variables("reduced"), baseline, run.bounds,
                                   max(starts, DIAGNOSIS_STARTS)))
    best = run.best
    return {
        "status": run.status, "best": (best[0], best[2], best[1], best[4]) if best else None,
        "attempts": run.attempts, "objectives": run.objectives, "diagnosis": run.diagnosis,
        "bounds": run.bounds, "wall_time_s": time.perf_counter() - t0,
        "chosen": best[0] if best else run.attempts[-1][1],
        "passed": run.passed, "rejected": [r[2] for r in run.rejected],
    }


def _local_infeasibility(nlp, architecture, constraints, attempts, lbx, ubx):
    """The diagnosis when the elastic problem itself did not converge (a limit many orders of
    magnitude below the loads that make it up) but IPOPT found every start locally
    infeasible: the limits missed at the least-violation point IPOPT stopped at."""
    best = None
    for _, raw in attempts:
        design = nlp.design_of(np.clip(raw.x, lbx, ubx))
        rows = evaluate_constraints(nlp, architecture, constraints, design)
        total = sum(-c.margin_percent / 100.0 for c in rows if c.physical and c.margin_percent < 0)
        if best is None or total < best[0]:
            best = (total, design, rows)
    total, design, rows = best
    return diagnosis_record(total, 0, design, rows, method_last=True,
                            method="IPOPT found every start locally infeasible (the elastic problem did not converge): "
                                   "the limits missed at the least-violation point it stopped at")


def _elastic_point_holds(sol, args, tol=1e-7) -> bool:
    """The elastic problem always has a feasible point (the slacks absorb any violation), yet
    with a limit orders of magnitude below its row's terms IPOPT may stop "infeasible" at a
    point that holds. Check the point's rows ourselves, relative to their size."""
    g = np.array(sol["g"]).ravel()
    if not np.all(np.isfinite(g)) or not np.isfinite(float(sol["f"])):
        return False
    slack = tol * (1.0 + np.abs(g))
    return bool(np.all(g >= np.asarray(args["lbg"]) - slack) and np.all(g <= np.asarray(args["ubg"]) + slack))


def _diagnose(nlp, architecture, constraints, lbx, ubx, lbg, ubg, p, seeds):
    """Elastic problem from several seeds: which limits conflict and by how much.

    Returns (diagnosis or None, feasible designs) (:func:`~.diagnosis.elastic_diagnosis`). The limits
    move by the slacks of the least-violation answer: those are exact where the row is the limited
    quantity itself, and on sigma^2 the square root is taken.
    """
    solver, phys, n = nlp.elastic_solver()
    nx = len(DESIGN_VARIABLES)
    weights = []
    for i in phys:
        limit = limit_of(nlp.rows[i], constraints)
        if nlp.rows[i].kind == "squared_upper":
            # a slack on sigma^2 / U^2 is twice the relative stress violation (to first order)
            weights.append(0.5 * nlp.row_scale[i] / limit**2)
        else:
            weights.append(nlp.row_scale[i] / abs(limit) if limit != 0 else 1.0)
    m = len(nlp.rows)
    args = dict(lbx=np.concatenate([lbx[:nx], np.zeros(2 * n)]), ubx=np.concatenate([ubx[:nx], np.full(2 * n, np.inf)]),
                lbg=lbg[:m], ubg=ubg[:m], p=np.concatenate([p, weights]))
    starts = (np.concatenate([np.clip(nlp.start_point(seed, architecture, constraints)[:nx], lbx[:nx], ubx[:nx]),
                              np.zeros(2 * n)]) for seed in seeds)
    solutions = elastic_solutions(solver, args, starts, accept=_elastic_point_holds)

    def moves_of(x):
        up, down = x[nx:nx + n], x[nx + n:]
        moves = []
        for j, i in enumerate(phys):
            row = nlp.rows[i]
            slack = max(up[j], down[j])
            if slack <= 1e-8:
                continue
            limit = limit_of(row, constraints)
            s = nlp.row_scale[i]
            if row.kind == "squared_upper":
                exact = float(np.sqrt(limit**2 + up[j] * s))
            elif row.kind == "lower":
                exact = limit - down[j] * s
            else:
                exact = limit + slack * s
            moves.append(limit_move(row.name, row.limit_key, row.unit, row.kind, limit, exact))
        return moves

    return elastic_diagnosis(nlp, solutions, len(seeds), lbx, ubx,
                             lambda design: evaluate_constraints(nlp, architecture, constraints, design), moves_of)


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
    check_starts(starts)
    check_reduced_inputs(architecture, constraints)
    notes = [f"ignored by the reduced model: {k}" for k in fe_only_keys(constraints)]
    cache = cache or ProblemCache()
    if warm_start is not None:
        cache.adopt(getattr(warm_start, "nlp", None))
    sides = constraints.windmill_sides() or (None,)
    baseline = architecture.design()
    base_params = architecture.parameters
    base_out = evaluate(base_params)
    extra = extra_values(architecture, constraints)
    baseline_objective = objective_value(constraints, ReducedContext(base_out, baseline, extra))

    branches = []
    for side in sides:
        nlp = cache.get(constraints, side, architecture)
        ws = warm_start if (warm_start is not None and warm_start.windmill_side == side) else None
        branch = _solve_branch(nlp, architecture, constraints, starts, ws)
        branch["side"], branch["nlp"] = side, nlp
        branch["baseline_rows"] = evaluate_constraints(nlp, architecture, constraints, baseline, outputs=base_out)
        branches.append(branch)

    chosen = choose_branch(branches, lambda b: b["status"], lambda b: b["objectives"],
                           lambda b: b["diagnosis"]["total_relative_violation"])
    nlp = chosen["nlp"]
    status = chosen["status"]
    baseline_rows = chosen["baseline_rows"]
    attempts = chosen["attempts"]
    raw = chosen["best"][0] if chosen["best"] else chosen["chosen"]
    solver = solver_record("ipopt (CasADi nlpsol, exact Hessian)", raw, sum(b["wall_time_s"] for b in branches),
                           attempts, chosen["passed"], chosen["objectives"], [b["attempts"] for b in branches],
                           IPOPT_OPTIONS)
    design = rows = metrics = None
    objective = None
    if status == "optimal":
        raw, rows, design, objective = chosen["best"]
        metrics = analyze_parameters(with_design(base_params, design), architecture.name)
    else:
        rows = (evaluate_constraints(nlp, architecture, constraints, chosen["diagnosis"]["closest_design"])
                if chosen["diagnosis"] else baseline_rows)
    branch_summary = None
    if len(branches) > 1:
        branch_summary = [{"windmill_side": b["side"], "status": b["status"],
                           "converged_starts": solve_counts(b["attempts"], b["passed"])["converged_starts"],
                           "objective_value": min(b["objectives"]) if b["objectives"] else None,
                           "return_status": (b["best"][0] if b["best"] else b["chosen"]).return_status,
                           "chosen": b is chosen} for b in branches]
    return sizing_result(
        architecture, constraints, status=status, branch_baseline_rows=[b["baseline_rows"] for b in branches],
        feasibility_tolerance=FEASIBILITY_TOLERANCE, raw=raw,
        objective_value=objective, baseline_objective=baseline_objective,
        design=design, baseline_design=baseline, bounds=chosen["bounds"], constraints=rows,
        baseline_constraints=baseline_rows, metrics=metrics,
        baseline_metrics=analyze_parameters(base_params, architecture.name), solver=solver,
        windmill_side=chosen["side"], branches=branch_summary, diagnosis=chosen["diagnosis"],
        nlp=nlp, notes=notes, failure_reasons=_failure_reasons(chosen) if status == "failed" else [],
    )


def _failure_reasons(branch) -> list[str]:
    """Why a branch has no verified optimum, for the report: never a bare "failed"."""
    attempts = branch["attempts"]
    converged = sum(1 for _, r in attempts if r.success)
    if branch["rejected"]:
        rows = branch["rejected"][-1]
        worst = min(rows, key=lambda c: c.margin_percent)
        return [f"IPOPT converged (Solve_Succeeded) in {converged} of {len(attempts)} solves, but no answer passed "
                f"the numpy re-check: {worst.name} is {worst.value:.6g} {worst.unit} against its limit "
                f"{worst.limit:.6g} {worst.unit} ({worst.margin_percent:+.3g} %)"]
    last = attempts[-1][1].return_status if attempts else "not run"
    return [f"no start converged (last IPOPT status {last}) and the elastic (least-violation) problem converged "
            "from none of its seeds, so there is no diagnosis either"]
