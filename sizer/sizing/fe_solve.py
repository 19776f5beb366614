"""``size(..., model="fe")``: the FE model's part of a sizing, run by the shared driver
(:mod:`.driver`): search every branch of the FE sizing NLP, verify the answers independently
(:mod:`.fe_verify`), simulate the optimum through the set's blade-off event.

:class:`FESizing` holds the FE hooks: the branches' search order on a coarser mesh and the polish
of its optima on the layout's, a warm start's continuation, and the transient factor loop. A branch
is run by :mod:`.fe_search`; an IPOPT ``Solve_Succeeded`` is ``optimal`` only when its design passes
the verification, and when no start of any branch gives one, the elastic problem names the limits
that must move (``infeasible``) or the result says why the search failed (``failed``).
"""

from __future__ import annotations

from ..analysis.fe import analyze_fe
from ..constraints import ConstraintSet
from ..design import derived_geometry
from .driver import DEFAULT_STARTS, Sizing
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
from .fe_verify import constraint_results, verify
from .inputs import check_fe_inputs
from .objective import objective_value
from .result import SizingResult

__all__ = ["FESizing", "check_fe_inputs", "size_fe"]


# ------------------------------------------------------------------------------ size
def size_fe(architecture, constraints: ConstraintSet, starts: int = DEFAULT_STARTS, cache: FEProblemCache | None = None,
            warm_start: SizingResult | None = None, transient: bool = True,
            backoffs: dict | None = None, analysis: bool = True, progress=None) -> SizingResult:
    """Size one layout against one constraint set on the FE rotor (see :func:`sizer.sizing.size`).

    backoffs : row name -> b [row units]: the NLP holds that row to U - b (upper limits) or L + b
        (lower limits) instead of its limit (robust sizing, :mod:`sizer.uncertainty.robust`); the
        reported margins stay against the set's own limits"""
    return FESizing(architecture, constraints, starts, cache or FEProblemCache(), warm_start, progress,
                    transient=transient, backoffs=backoffs, analysis=analysis).run()


class FESizing(Sizing):
    """The FE model's hooks of the driver (:class:`~.driver.Sizing`): the branches of the layout
    design's criticals (:func:`~.fe_problem.branches_for`), searched on a coarser mesh and the
    optima polished on the layout's (:meth:`search`), or a warm start's continuation; the optimum
    simulated through the set's blade-off event (:meth:`after_choice`) and analysed on the FE rotor.

    transient, backoffs, analysis : as :func:`size_fe` takes them
    """

    MODEL = "fe"
    SOLVER_NAME = "ipopt (CasADi nlpsol, exact Hessian), FE rotor: eigenpairs and response as NLP variables"
    OPTIONS = FE_IPOPT_OPTIONS
    TIMINGS = True

    def __init__(self, architecture, constraints, starts, cache, warm_start=None, progress=None, *,
                 transient=True, backoffs=None, analysis=True):
        super().__init__(architecture, constraints, starts, cache, warm_start, progress)
        self.transient, self.backoffs, self.analysis = transient, backoffs, analysis
        self.transient_report = None

    def check_inputs(self):
        check_fe_inputs(self.architecture, self.constraints)

    def prepare(self):
        arch = self.architecture
        self.params = solve_parameters(arch, self.constraints, None)
        for name, b in (self.backoffs or {}).items():
            self.params[BACKOFF_PREFIX + name] = float(b)
        self.damped = damped_structure(arch, self.bounds)
        self.state0 = evaluate_design(arch, self.variables, self.baseline, self.params)
        self.search_mesh = search_architecture(arch)

    def branches(self):
        return branches_for(self.architecture, self.constraints, self.params)

    def branch_run(self, branch, architecture):
        # the transient surrogate's factors start at 1 (peak = largest steady response): a layout
        # design's own factor says little of a sized one's (undamped, it rings for the whole
        # run-down); the optimum's simulation sets them (see _transient_of_optimum). The layout
        # design's rows are on the layout's own mesh (report_architecture)
        nlp = self.cache.get(architecture, self.constraints, branch, self.damped)
        run = BranchRun(nlp, architecture, self.constraints, self.params, self.bounds,
                        report_architecture=self.architecture)
        run.branch = branch
        return run

    def search(self, branches, designs):
        """A warm start's continuation (:func:`_warm`); else every branch searched on the search mesh
        (:meth:`_search`) and its optima polished on the layout's (:meth:`_polish`)."""
        runs = None
        if self.warm_start is not None and getattr(self.warm_start, "raw", None) is not None:
            runs = _warm([self.new_run(b) for b in branches], self.warm_start)
            self.clock.stop("warm_start_s")
        if runs is None:
            runs = self._search([self.new_run(b, self.search_mesh or self.architecture) for b in branches], designs)
            self.clock.stop("search_s")
            if self.search_mesh is not None:
                runs = [self._polish(run) for run in runs]
                self.clock.stop("polish_s")
        if self.constraints.transient_limits and not any(r.verified for r in runs):
            for run in runs:
                _note_transient_diagnosis(run)
        return runs

    def _search(self, runs, designs):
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
            run.diagnose(designs[:1] if found else self.diagnosis_designs())
            if run.verified:
                run.run_starts(designs[1:])
            elif found:
                run.note = "an elastic probe from the layout design found no feasible design in this branch"
        return runs

    def _polish(self, run):
        """The branch on the layout's mesh, from the search mesh's verified optima: each of the best
        POLISH_CANDIDATES distinct ones is the start of a solve on the layout's NLP (its eigenpairs and
        responses from dense solves at that design), verified as every answer is. A branch without an
        optimum on the search mesh keeps its search (its diagnosis is reported on the layout's mesh)."""
        if not run.verified:
            return run
        fine = BranchRun(self.cache.get(self.architecture, self.constraints, run.branch, self.damped),
                         self.architecture, self.constraints, run.params, self.bounds)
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

    def after_choice(self, chosen, runs):
        """The chosen optimum through the set's blade-off event (:func:`_transient_of_optimum`)."""
        if not (chosen.verified and (self.transient or self.constraints.transient_limits)):
            return []
        if chosen.best[3].rotor.forward_backward and not self.constraints.transient_limits:
            return []       # the transient takes isotropic supports only: no simulation of this optimum
        self.transient_report, reason = _transient_of_optimum(chosen, self.architecture, self.constraints,
                                                              self.designs)
        self.clock.stop("transient_s")
        return [reason] if reason else []

    def baseline_objective(self):
        return objective_value(self.constraints.objective, self.state0.ctx)

    def baseline_metrics(self):
        return self.cache.layout_analysis(self.architecture)

    def optimum(self, chosen):
        raw, design, verification, state, _ = chosen.best
        sens = chosen.nlp.parameter_sensitivity(raw, chosen.p)
        rows = constraint_results(chosen.nlp, state, chosen.params, sens, self.constraints.objective_unit)
        metrics = analyze_fe(self.architecture, rotor=state.rotor) if self.analysis else None
        design = dict(design, **{k: float(v) for k, v in derived_geometry(state.rotor).items()})
        return design, rows, metrics, verification

    def failed_verification(self, chosen):
        return chosen.rejected[-1][2] if chosen.rejected else None

    def rejected_reason(self, chosen):
        return "IPOPT converged, but the answer failed the independent check: " + "; ".join(
            chosen.rejected[-1][2]["failures"])

    def unconverged_reason(self, chosen, raw):
        if raw is None:
            return None
        return (f"no start converged (last IPOPT status {raw.return_status}) and the elastic problem "
                "found no design either")

    def solver_fields(self, chosen):
        nlp, search = chosen.nlp, self.search_mesh
        return ({"rejected_by_verification": len(chosen.rejected)},
                {"search_mesh": {s.name: s.elements for s in search.rotor.segments} if search is not None else None,
                 "branch": chosen.branch.label(),
                 "tracked_modes": {"forward": nlp.n_fwd, "intact": nlp.n_intact},
                 "nlp_size": {"variables": nlp.nx, "constraints": int(nlp._g.shape[0])}})

    def branch_fields(self, run):
        return {"branch": run.branch.label()}, {"note": run.note}

    def result_fields(self):
        return {"transient": self.transient_report}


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

