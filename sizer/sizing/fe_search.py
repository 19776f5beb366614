"""The search of one FE sizing branch: its starts, the re-tracked and re-gridded solves that carry a
start on, and the elastic problem that tells an infeasible branch from a failed one.

A :class:`BranchRun` holds one NLP (one branch: how many criticals lie below each band edge) with
the run's solve-time parameters; every solve it makes is recorded as ``(kind, raw)`` (counted by
:mod:`.attempts`), every answer that passes its check (:class:`~.fe_verify.FECheck`) is kept.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..analysis.fe import analyze_fe
from .branch import BranchSearch
from .cache import NLPCache
from .diagnosis import ElasticProblem
from .fe_problem import BACKOFF_PREFIX, FESizingNLP, evaluate_design, structure_key
from .fe_verify import MESH_TOLERANCE, FECheck, _move_windmill_grid, constraint_results

RETRACK_LIMIT = 2
GRID_MOVE_LIMIT = 3
#: cold starts with windmill limits: a first solve with the limits this many times larger
WINDMILL_RELAXATION = 1e3
#: ... unless the start's windmill loads are within this factor of their limits already
WINDMILL_FAR = 2.0
#: the elastic problem starts from at most this many seeds: those of least violation among the
#: layout design, the starts and where the branch's solves stopped (each elastic solve of an
#: infeasible branch takes as long as a failed start)
DIAGNOSIS_SEEDS = 3
#: ... and an elastic answer with at most this total relative violation is a cold start as well
CLOSE_VIOLATION = 0.05


#: the search mesh has half the layout's elements per segment, at least this many
SEARCH_MESH_MINIMUM = 2
#: the best distinct optima of the search mesh that are polished on the layout's mesh
POLISH_CANDIDATES = 2


def search_architecture(architecture):
    """The layout on a mesh half as fine (at least SEARCH_MESH_MINIMUM elements a segment), where
    the branches and starts are searched: a solve there costs a fraction of one on the layout's
    mesh, and the optimum it finds is polished on the layout's mesh (:func:`_polish`). None when
    halving changes no segment."""
    rotor = architecture.rotor
    coarse = {s.name: max(SEARCH_MESH_MINIMUM, s.elements // 2) for s in rotor.segments}
    if all(coarse[s.name] >= s.elements for s in rotor.segments):
        return None
    return replace(architecture, rotor=rotor.with_mesh(coarse))



class FEProblemCache(NLPCache):
    """The FE NLPs of one process's sizings, by structure (a sweep over limits reuses them), and the
    layouts' own analyses."""

    def __init__(self):
        super().__init__()
        self._analyses: dict = {}

    def layout_analysis(self, architecture):
        """:func:`sizer.analysis.fe.analyze_fe` of the layout design, once per layout."""
        kept = self._analyses.get(id(architecture))
        if kept is None or kept[0] is not architecture:
            kept = self._analyses[id(architecture)] = (architecture, analyze_fe(architecture))
        return kept[1]

    def get(self, architecture, constraints, branch, damped) -> FESizingNLP:
        return self.built(structure_key(architecture, constraints, branch, damped),
                          lambda: FESizingNLP(architecture, constraints, branch, damped))


class BranchRun(BranchSearch):
    """The solves of one FE branch (:class:`~.branch.BranchSearch`): a cold start with windmill
    limits first solved with them out of the way; a rejected answer re-solved after re-seeding
    crossed modes or moving a windmill grid speed; the elastic seeds the least violating.

    report_architecture : the layout whose mesh a diagnosis is reported on (the run's own by
        default; a search on a coarser mesh reports on the layout's)
    """

    def __init__(self, nlp, architecture, constraints, params, bounds, report_architecture=None):
        self.architecture, self.constraints = architecture, constraints
        self.report_architecture = report_architecture or architecture
        self.bounds = bounds
        lbx, ubx, lbg, ubg = nlp.numeric_bounds(bounds)
        super().__init__(nlp, FECheck(architecture, lambda: self.params), lbx, ubx, lbg, ubg,
                         nlp.parameter_vector(architecture, constraints))
        self.params = dict(params)
        self.p = self._parameter_vector()
        self.note = ""

    def _state(self, design):
        return evaluate_design(self.architecture, self.nlp.variables, design, self.params,
                               spec=self.nlp.eval_spec)

    def _parameter_vector(self):
        """The NLP's parameter vector with this run's solve-time entries (windmill grid, factors)."""
        p = self.p.copy()
        for i, name in enumerate(self.nlp.p_names):
            if name.startswith("windmill_") or name.startswith("transient_beta."):
                p[i] = self.params[name]
            elif name.startswith(BACKOFF_PREFIX):
                p[i] = self.params.get(name, 0.0)
        return p

    def _relaxed_p(self):
        p = self.p.copy()
        for i, name in enumerate(self.nlp.p_names):
            if name.startswith("windmill."):
                p[i] = p[i] * WINDMILL_RELAXATION
            elif name == "min_damping_ratio":
                p[i] = p[i] / WINDMILL_RELAXATION
        return p

    def start_of(self, design):
        state = self._state(design)
        return self.nlp.start_point(state), state

    def retry(self, raw, design, verdict, tries):
        """Move a windmill grid speed onto a maximum that escaped the grid, or re-seed crossed
        modes, and re-solve."""
        info, state = verdict.rows, verdict.state
        escaped = [w for w in info.get("windmill_check", []) if w["fine_max"] > w["limit"] * (1 + MESH_TOLERANCE)]
        if escaped and tries.get("moves", 0) < GRID_MOVE_LIMIT:
            # a windmill maximum escaped the NLP's speed grid: move a grid point onto it and
            # start again from this design's dense evaluation on the new grid
            worst = max(escaped, key=lambda w: w["fine_max"] / w["limit"])
            self.params = _move_windmill_grid(self.params, worst["speed_rad_s"])
            self.p = self._parameter_vector()
            tries["moves"] = tries.get("moves", 0) + 1
            return "windmill grid moved", self.nlp.start_point(self._state(design)), None, False
        if tries.get("retracks", 0) < RETRACK_LIMIT and any(not m.get("ok", True) for m in info["modes_checked"]):
            # the tracked modes crossed others: re-seed them from a dense solve here and re-solve
            tries["retracks"] = tries.get("retracks", 0) + 1
            return "re-tracked", self.nlp.start_point(state), None, False
        return None

    def _windmill_far(self, state) -> bool:
        """Does the start miss a windmill limit by more than WINDMILL_FAR times?"""
        for row in self.nlp.rows:
            if row.load_case == "windmill" and row.value(state.ctx) > WINDMILL_FAR * self.params[row.param]:
                return True
        return False

    def prepare(self, x0, state):
        """With windmill limits, a start with a critical in the band reaches the branch's side
        only through resonance at the grid speeds it passes: first a solve with the windmill
        limits out of the way, then from there with them (skipped when the start's windmill loads
        are already within WINDMILL_FAR of their limits)."""
        if self.nlp.n_windmill and (state is None or self._windmill_far(state)):
            t0 = time.perf_counter()
            raw = self.nlp.solve(x0, self.lbx, self.ubx, self.lbg, self.ubg, self._relaxed_p())
            self.attempts.append(("windmill limits relaxed", raw))
            self.wall_time_s += time.perf_counter() - t0
            if raw.success:
                x0 = raw.x
        return x0

    def violation(self, design) -> float:
        """The total relative violation of the physical rows at ``design`` (numpy)."""
        state = self._state(design)
        return sum(max(0.0, -c.margin_percent / 100.0) for c in constraint_results(self.nlp, state, self.params)
                   if c.physical)

    def diagnosis_seeds(self, seeds) -> list:
        """The DIAGNOSIS_SEEDS designs of least violation among ``seeds`` and where this branch's
        solves stopped (duplicates dropped)."""
        unique = []
        for d in super().diagnosis_seeds(seeds):
            if not any(all(abs(d[k] - u[k]) <= 1e-9 * max(abs(u[k]), 1e-12) for k in u) for u in unique):
                unique.append(d)
        return sorted(unique, key=self.violation)[:DIAGNOSIS_SEEDS]

    @property
    def side(self):
        return self.branch.side

    def rows_at(self, design):
        """The rows of ``design`` on the report architecture's mesh."""
        state = evaluate_design(self.report_architecture, self.nlp.variables, design, self.params,
                                spec=self.nlp.eval_spec)
        return constraint_results(self.nlp, state, self.params, objective_unit=self.constraints.objective_unit)

    def elastic_problem(self, seeds):
        """The whole of x (every equation held), one slack a physical residual, the objective's
        epigraph rows dropped; no limit move of its own (each missed row to its value)."""
        nlp = self.nlp
        solver, _, n_sl = nlp.elastic_solver()
        rows, rest = slice(0, nlp.n_row_g), slice(nlp.n_row_g + nlp.n_obj_g, None)
        method = (f"the least total violation of the elastic problem (every equation held, each limit's excess a "
                  f"slack) from {len(seeds)} starting design{'s' if len(seeds) != 1 else ''}: a local minimum, "
                  "so another start could find less")
        return ElasticProblem(solver, self.lbx, self.ubx, np.concatenate([self.lbg[rows], self.lbg[rest]]),
                              np.concatenate([self.ubg[rows], self.ubg[rest]]), self.p, n_sl, method=method)

    def elastic_start(self, seed):
        return self.start_of(seed)[0]

    def settle(self, diagnosis, feasible):
        if diagnosis is not None and diagnosis["total_relative_violation"] <= CLOSE_VIOLATION:
            # the elastic problem has local minima too: a start from a design this close to
            # feasible is the cheapest second opinion before the branch is called infeasible
            x0, state = self.start_of(diagnosis["closest_design"])
            self.cold(x0, "elastic start", state=state)
        return diagnosis
