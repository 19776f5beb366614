"""``size(..., model="fe")``: search every branch of the FE sizing NLP, verify the answers
independently (:mod:`.fe_verify`), simulate the optimum through the set's blade-off event.

The branches and their starts are searched by :mod:`.fe_search`; an IPOPT ``Solve_Succeeded`` is
``optimal`` only when its design passes the verification, and when no start of any branch gives
one, the elastic problem names the limits that must move (``infeasible``) or the result says why
the search failed (``failed``).
"""

from __future__ import annotations

import time

from .._counts import check_starts
from ..constraints import ConstraintSet
from ..design import derived_geometry
from .assemble import sizing_result, solver_record
from .attempts import SizingSteps, StageTimes, choose_branch, solve_counts
from .fe_problem import (
    BACKOFF_PREFIX,
    FE_IPOPT_OPTIONS,
    branches_for,
    damped_structure,
    evaluate_design,
    solve_parameters,
)
from .fe_search import POLISH_CANDIDATES, BranchRun, FEProblemCache, search_architecture
from .fe_transient import (
    TRANSIENT_ITERATIONS,
    TRANSIENT_TOLERANCE,
    factor_change,
    simulate_design,
    transient_factors,
    transient_summary,
)
from .fe_verify import FEASIBILITY_TOLERANCE, constraint_results, verify
from .inputs import check_fe_inputs
from .objective import objective_value
from .result import SizingResult
from .starts import start_designs
from .variables import resolve_bounds


# ------------------------------------------------------------------------------ size
def size_fe(architecture, constraints: ConstraintSet, starts: int = 4, cache: FEProblemCache | None = None,
            warm_start: SizingResult | None = None, transient: bool = True,
            backoffs: dict | None = None, analysis: bool = True, progress=None) -> SizingResult:
    """Size one layout against one constraint set on the FE rotor (see :func:`sizer.sizing.size`).

    backoffs : row name -> b [row units]: the NLP holds that row to U - b (upper limits) or L + b
        (lower limits) instead of its limit (robust sizing, :mod:`sizer.uncertainty.robust`); the
        reported margins stay against the set's own limits"""
    from ..analysis.fe import analyze_fe

    check_starts(starts)
    check_fe_inputs(architecture, constraints)
    variables = architecture.variables("fe")
    cache = cache or FEProblemCache()
    if warm_start is not None:
        cache.adopt(getattr(warm_start, "nlp", None))
    baseline = architecture.design("fe")
    bounds = resolve_bounds(variables, baseline, constraints)
    params = solve_parameters(architecture, constraints, None)
    for name, b in (backoffs or {}).items():
        params[BACKOFF_PREFIX + name] = float(b)
    damped = damped_structure(architecture, bounds)
    t_start = time.perf_counter()
    clock = StageTimes()
    state0 = evaluate_design(architecture, variables, baseline, params)
    designs = start_designs(variables, baseline, bounds, starts)
    candidates = branches_for(architecture, constraints, params)
    search = search_architecture(architecture)
    step = SizingSteps(progress, len(candidates) * (len(designs) + 1) + 2)

    def runs_on(arch):
        out = []
        for branch in candidates:
            # the transient surrogate's factors start at 1 (peak = largest steady response): a
            # layout design's own factor says little of a sized one's (undamped, it rings for the
            # whole run-down); the optimum's simulation sets them (see _transient_of_optimum)
            nlp = cache.get(arch, constraints, branch, damped)
            run = BranchRun(nlp, arch, constraints, params, bounds, report_architecture=architecture)
            run.branch = branch
            # the layout design's rows, on the layout's own mesh
            run.baseline_rows = constraint_results(nlp, evaluate_design(architecture, variables, baseline, params,
                                                                        spec=nlp.eval_spec), run.params,
                                                   objective_unit=constraints.objective_unit)
            run.search_attempts, run.search_passed, run.search_objectives = [], [], []
            run.on_step = step
            out.append(run)
        return out

    clock.stop("inputs_s")
    runs = None
    if warm_start is not None and getattr(warm_start, "raw", None) is not None:
        runs = _warm(runs_on(architecture), warm_start)
        clock.stop("warm_start_s")
    if runs is None:
        runs = _search(runs_on(search or architecture), designs, variables, baseline, bounds, starts)
        clock.stop("search_s")
        if search is not None:
            runs = [_polish(run, architecture, constraints, cache, damped, params, bounds) for run in runs]
            clock.stop("polish_s")
    step.reach(1)
    if constraints.transient_limits and not any(r.verified for r in runs):
        for run in runs:
            _note_transient_diagnosis(run)
    chosen = choose_branch(runs, lambda r: r.status, lambda r: r.objectives,
                           lambda r: r.diagnosis["total_relative_violation"])
    branches = runs
    transient_report, transient_reason = None, None
    if chosen.verified and (transient or constraints.transient_limits):
        transient_report, transient_reason = _transient_of_optimum(chosen, architecture, constraints, designs)
        clock.stop("transient_s")
    step.reach(2)
    branches = runs
    nlp = chosen.nlp
    status = chosen.status
    baseline_rows = chosen.baseline_rows

    def solves(run):
        """The run's solves, the search mesh's first: (attempts, passed)."""
        return run.search_attempts + run.attempts, run.search_passed + run.passed

    attempts = chosen.attempts
    raw = chosen.best[0] if chosen.best else (attempts[-1][1] if attempts else None)
    # the multistart agreement is the search's: its verified optima (on the search mesh)
    spread = chosen.search_objectives or chosen.objectives
    solver = solver_record(
        "ipopt (CasADi nlpsol, exact Hessian), FE rotor: eigenpairs and response as NLP variables", raw,
        time.perf_counter() - t_start, *solves(chosen), spread, [solves(b)[0] for b in branches], FE_IPOPT_OPTIONS,
        counted={"rejected_by_verification": len(chosen.rejected)},
        described={"search_mesh": ({s_.name: s_.elements for s_ in search.rotor.segments}
                                   if search is not None else None),
                   "branch": chosen.branch.label(),
                   "tracked_modes": {"forward": nlp.n_fwd, "intact": nlp.n_intact},
                   "nlp_size": {"variables": nlp.nx, "constraints": int(nlp._g.shape[0])}},
        warm_attempts=attempts)
    design = metrics = verification = None
    objective = None
    if status == "optimal":
        raw, design, verification, state, objective = chosen.best
        sens = nlp.parameter_sensitivity(raw, chosen.p)
        rows = constraint_results(nlp, state, chosen.params, sens, constraints.objective_unit)
        metrics = analyze_fe(architecture, rotor=state.rotor) if analysis else None
        design = dict(design, **{k: float(v) for k, v in derived_geometry(state.rotor).items()})
    else:
        if chosen.diagnosis:
            d = chosen.diagnosis["closest_design"]
            rows = constraint_results(nlp, evaluate_design(architecture, variables, d, chosen.params,
                                                         spec=nlp.eval_spec), chosen.params,
                                      objective_unit=constraints.objective_unit)
        else:
            rows = baseline_rows
        # an infeasible case claims no design: a rejected candidate's check is no verdict on it
        if chosen.rejected and status == "failed":
            verification = chosen.rejected[-1][2]
    reasons = []
    if transient_reason:
        reasons.append(transient_reason)
    if status == "failed":
        if chosen.rejected:
            reasons.append("IPOPT converged, but the answer failed the independent check: "
                           + "; ".join(chosen.rejected[-1][2]["failures"]))
        elif raw is not None:
            reasons.append(f"no start converged (last IPOPT status {raw.return_status}) and the elastic problem "
                           "found no design either")
    branch_summary = None
    if len(branches) > 1:
        branch_summary = [{"branch": b.branch.label(), "windmill_side": b.branch.side, "status": b.status,
                           "converged_starts": solve_counts(*solves(b))["converged_starts"],
                           "objective_value": min(b.objectives) if b.objectives else None,
                           "note": b.note, "chosen": b is chosen} for b in branches]
    clock.stop("results_s")
    nlps = {id(n): n for r in runs for n in (r.nlp, *getattr(r, "search_nlps", ()))}
    solver["timings"] = dict(clock.seconds, nlp_builds_s=sum(n.build_time_s for n in nlps.values()),
                             total_s=time.perf_counter() - t_start)
    result = sizing_result(
        architecture, constraints, status=status, branch_baseline_rows=[b.baseline_rows for b in branches],
        feasibility_tolerance=FEASIBILITY_TOLERANCE, raw=raw,
        objective_value=objective, baseline_objective=objective_value(constraints.objective, state0.ctx),
        design=design, baseline_design=baseline, bounds=bounds, constraints=rows, baseline_constraints=baseline_rows,
        metrics=metrics, baseline_metrics=cache.layout_analysis(architecture), solver=solver,
        windmill_side=chosen.branch.side, branches=branch_summary, diagnosis=chosen.diagnosis,
        nlp=nlp, model="fe", verification=verification, failure_reasons=reasons, transient=transient_report)
    return result


def _warm(runs, warm_start):
    """A continuation step (a sweep's neighbour): the warm start on its own NLP. When it gives a
    verified optimum the warm-started branch is followed and the other branches are not searched
    again; otherwise None (the point is searched as a cold one)."""
    for run in runs:
        if getattr(warm_start, "nlp", None) is run.nlp:
            ws = warm_start.raw
            run.attempt("warm", ws.x, (ws.lam_x, ws.lam_g))
    if not any(r.verified for r in runs):
        return None
    for run in runs:
        if not run.verified:
            run.note = "not searched: the warm start from the neighbouring point converged in another branch"
    return runs


def _search(runs, designs, variables, baseline, bounds, starts):
    """Every branch's starts: the layout design first in the branches whose mode assignment the
    layout already has (in the others only if none of those converged), the other starts where a
    first converged, and the elastic problem for every other branch."""
    def consistent(run):
        return all(c.margin_percent >= 0 for c in run.baseline_rows if c.load_case is None and c.unit == "-")

    first = [r for r in runs if consistent(r)] or runs
    for run in first:
        run.run_starts(designs[:1])
    if not any(r.verified for r in runs):
        for run in runs:
            if run not in first:
                run.run_starts(designs[:1])
    for run in runs:
        if run.verified:
            run.run_starts(designs[1:])
    found = any(r.verified for r in runs)
    # every other branch: the elastic problem (minimum total violation, equations hard) from the
    # layout design, or from the starts when nothing converged anywhere. A feasible point it finds
    # becomes a start (and then the other starts run too); otherwise its least violation is the
    # diagnosis. This tells an infeasible branch far quicker than IPOPT's restoration phase does.
    for run in runs:
        if run.verified:
            continue
        run.diagnose(designs[:1] if found else start_designs(variables, baseline, bounds, max(starts, 4)))
        if run.verified:
            run.run_starts(designs[1:])
        elif found:
            run.note = "an elastic probe from the layout design found no feasible design in this branch"
    return runs


def _polish(run, architecture, constraints, cache, damped, params, bounds):
    """The branch on the layout's mesh, from the search mesh's verified optima: each of the best
    POLISH_CANDIDATES distinct ones is the start of a solve on the layout's NLP (its eigenpairs and
    responses from dense solves at that design), verified as every answer is. A branch without an
    optimum on the search mesh keeps its search (its diagnosis is reported on the layout's mesh)."""
    if not run.verified:
        return run
    fine = BranchRun(cache.get(architecture, constraints, run.branch, damped), architecture, constraints,
                     run.params, bounds)
    fine.branch, fine.baseline_rows, fine.note = run.branch, run.baseline_rows, run.note
    fine.search_attempts, fine.search_passed, fine.search_objectives = run.attempts, run.passed, run.objectives
    fine.search_nlps = (run.nlp,)
    candidates = []
    for _, design, _, _, objective in sorted(run.verified, key=lambda v: v[4]):
        if not any(abs(objective - o) <= 1e-6 * abs(o) for o in candidates):
            candidates.append(objective)
            fine.attempt("polish", fine.nlp.start_point(fine._state(design)))
        if len(candidates) >= POLISH_CANDIDATES:
            break
    if not fine.verified:
        # no polished answer passed: the search's optimum as a cold start on the layout's mesh
        design = run.best[1]
        state = fine._state(design)
        fine.cold(fine.nlp.start_point(state), "polish", state=state)
    return fine if fine.verified else run


def _note_transient_diagnosis(run: BranchRun):
    """An infeasible branch under [transient.limits] was judged by the surrogate at the factors
    it had (1 at the start: the peak taken as the largest steady response at redline and at the
    crossed criticals). Re-simulating a least-violation design and re-diagnosing does not settle
    (such a design is far from any optimum, its factors say little of one), so the diagnosis
    says which factors it was judged with."""
    if run.diagnosis is not None:
        run.diagnosis["transient_factors"] = {k.split(".", 1)[1]: v for k, v in run.params.items()
                                              if k.startswith("transient_beta.")}


def _transient_of_optimum(run: BranchRun, architecture, constraints: ConstraintSet, designs):
    """Simulate the event on the run's best optimum. With [transient.limits]: update the
    surrogate's factors from the simulation and re-solve until they settle; then the design's
    simulation with its convergence run (twice the modes, half the step) checks the limits. Where
    the convergence run's peak is the larger, the factors take it and the loop goes on.

    Returns (the transient summary, a failure reason or None); a run whose last re-solve is not
    verified, or whose limits the final simulation does not confirm, loses its optimum."""
    limits = constraints.transient_limits
    if not limits:
        raw, design, info, state, _ = run.best
        sim = simulate_design(architecture, constraints, state.rotor)
        return transient_summary(sim, {}, "the optimum simulated through the set's event (convergence of the "
                                          "peaks not checked here: sizer transient --design checks it)"), None
    nlp = run.nlp
    ratio = {}                  # convergence run's peak / base peak, where above 1
    checked = False
    for iteration in range(1, TRANSIENT_ITERATIONS + 1):
        raw, design, info, state, _ = run.best
        sim = simulate_design(architecture, constraints, state.rotor, check_convergence=checked)
        if checked:
            fine = sim.convergence["fine_peaks"]
            ratio = {k: max(ratio.get(k, 1.0), fine[k] / sim.peaks[k]["value"]) for k in limits}
        peaks = {k: {"value": v["value"] * ratio.get(k, 1.0)} for k, v in sim.peaks.items()}
        factors = transient_factors(nlp.rows, state, peaks)
        change = factor_change(factors, run.params)
        run.params.update(factors)
        run.p = run._parameter_vector()
        if change <= TRANSIENT_TOLERANCE:
            if checked:
                break
            checked = True          # settled on the base simulation: the next pass checks convergence
            continue
        checked = False
        run.verified = []
        # the factors move a few per cent: first warm from the old optimum and its multipliers,
        # then cold from it, then the elastic problem from the least violating of the old optimum,
        # the starts and where those solves stopped, whose feasible points are cold starts (every
        # start cold took 20 s on NSA-1HPT's transient set and found nothing the elastic seeds
        # did not)
        run.attempt("transient factors updated", raw.x, lam=(raw.lam_x, raw.lam_g))
        if not run.verified:
            run.attempt("transient factors updated", raw.x)
        if not run.verified:
            run.diagnose([design, *designs])
        if not run.verified:
            return None, (f"with the transient surrogate's factors from the simulation of pass {iteration} "
                          + ", ".join(f"{k.split('.', 1)[1]} {v:.3g}" for k, v in factors.items())
                          + ", no start gave a verified optimum" + (" (the diagnosis names the limits in conflict)"
                                                                    if run.diagnosis else ""))
    else:
        run.verified = []
        return None, (f"the transient surrogate's factors did not settle in {TRANSIENT_ITERATIONS} passes "
                      f"(last change {100 * change:.2g} %)")
    # the rows re-verified with the factors exact at this design
    ok, info, state = verify(nlp, architecture, raw, design, run.params)
    info["transient_passes"] = iteration
    how = (f"peaks of the simulated event are limits of the sizing through a surrogate (factor x the largest steady "
           f"response at redline and the crossed criticals), the factors updated from the simulation over "
           f"{iteration} passes; checked by the design's simulation and its convergence run (tolerance "
           f"{100 * TRANSIENT_TOLERANCE:g} %)")
    summary = transient_summary(sim, limits, how)
    if not ok or not all(c["holds"] for c in summary["limits"]):
        run.verified = []
        run.rejected.append((raw, design, info))
        worst = min(summary["limits"], key=lambda c: c["margin_percent"])
        if not worst["holds"]:
            return summary, (f"the final simulation does not confirm the transient limits: {worst['key']} misses "
                             f"its limit {worst['limit']:.6g} by {-worst['margin_percent']:.3g} %")
        return summary, "after the transient factors' last update the check failed: " + "; ".join(info["failures"])
    run.verified = [(raw, design, info, state, objective_value(nlp.objective, state.ctx))]
    return summary, None

