"""bench_size.py's shared part: the issue's aims, the agreement criteria, timing helpers and
:class:`Case`, one layout under one constraint set as the NLP and as an SLSQP copy of it."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

try:
    from scipy.optimize import linprog, minimize
except ImportError:  # pragma: no cover - the bench extra is missing
    sys.exit("bench_size.py needs scipy: pip install '.[bench]'")

from sizer.analysis import with_design
from sizer.architecture import load_architecture
from sizer.constraints import DESIGN_VARIABLES, load_constraints
from sizer.model import evaluate
from sizer.sizing.problem import SizingNLP, extra_values
from sizer.sizing.rows import ReducedContext, build_rows, limit_of, objective_terms, objective_value

ROOT = Path(__file__).resolve().parents[1]

#: the issue's aims
AIM_SPEEDUP = 30.0          # SLSQP time / IPOPT time per cold solve, at least
AIM_WARM_MEDIAN_S = 2e-3    # median wall time per warm-started re-solve, at most
ISSUE_SLSQP_S = 70e-3       # "it takes about 70 ms here" (the issue's SLSQP figure)

#: agreement criteria between the two solvers
OBJ_RTOL = 1e-4             # relative, on the numpy-evaluated objective
DESIGN_ATOL = 1e-3          # absolute, on the scaled design (design / layout value)
ACTIVE_TOL = 1e-6           # |margin| under which the swept row counts as active

STAT_KEYS = ("nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")

ARCHITECTURES = {"NSA-2HPT": "architectures/nsa_2hpt.toml", "NSA-1HPT": "architectures/nsa_1hpt.toml"}
CONSTRAINTS = "tests/data/reduced_sets/baseline.toml"


def ms(seconds: float) -> float:
    return 1e3 * seconds


def central_jacobian(fun, x, rel_step=1e-6) -> np.ndarray:
    """Central-difference Jacobian (rows: outputs), for the first-order check only."""
    x = np.asarray(x, dtype=float)
    cols = []
    for i in range(x.size):
        h = rel_step * max(1.0, abs(x[i]))
        up, down = x.copy(), x.copy()
        up[i] += h
        down[i] -= h
        cols.append((np.asarray(fun(up)) - np.asarray(fun(down))) / (2 * h))
    return np.column_stack(cols)


def quantiles(values) -> dict:
    a = np.asarray(values, dtype=float)
    return {"median": float(np.median(a)), "p10": float(np.percentile(a, 10)), "p90": float(np.percentile(a, 90)),
            "min": float(a.min()), "max": float(a.max()), "n": int(a.size)}


def ipopt_stats(solver) -> dict:
    """Function-evaluation wall times and call counts of the solver's last call (CasADi stats)."""
    st = solver.stats()
    out = {"t_" + k: float(st.get("t_wall_" + k, 0.0)) for k in STAT_KEYS}
    out.update({"n_" + k: int(st.get("n_call_" + k, 0)) for k in STAT_KEYS})
    out["t_fn_evals"] = sum(out["t_" + k] for k in STAT_KEYS)
    out["iterations"] = int(st.get("iter_count", -1))
    out["return_status"] = str(st.get("return_status", "unknown"))
    return out


class Case:
    """One layout under one constraint set: the NLP and an SLSQP copy of it on the numpy model."""

    def __init__(self, name: str, arch_path: str, cons_path: str):
        self.name = name
        self.arch = load_architecture(ROOT / arch_path)
        self.cons_path = ROOT / cons_path
        self.cons = load_constraints(self.cons_path)
        sides = self.cons.windmill_sides()
        if len(sides) > 1:
            raise SystemExit(f"{cons_path}: windmill_side = 'either' has two NLPs; the benchmark times one")
        self.side = sides[0] if sides else None

        t0 = time.perf_counter()
        self.nlp = SizingNLP(self.cons, self.side, self.arch)
        t1 = time.perf_counter()
        self.nlp.solver(False)
        t2 = time.perf_counter()
        self.nlp.solver(True)
        t3 = time.perf_counter()
        self.build = {"symbolic_nlp_s": t1 - t0, "nlpsol_cold_s": t2 - t1, "nlpsol_warm_s": t3 - t2}

        self.nd = len(DESIGN_VARIABLES)
        self.nx = self.nd + (1 if self.nlp.peak else 0)
        # the rows, rebuilt from sizer.sizing.rows: must be the NLP's rows, in the NLP's order
        self.rows = build_rows(self.cons, "reduced", windmill_side=self.side)
        assert [r.name for r in self.rows] == [r.name for r in self.nlp.rows], "rows differ from the NLP's"
        self.terms = objective_terms(self.cons)
        self.extra = extra_values(self.arch, self.cons)
        self.set_constraints(self.cons)
        self.x0 = np.clip(self.nlp.start_point(self.arch.design(), self.arch, self.cons), self.lbx, self.ubx)
        self.model_calls = 0
        self.model_time = 0.0

    # --------------------------------------------------------------- bounds
    def set_constraints(self, cons):
        """Bounds for the IPOPT solve (numeric_bounds) and the SLSQP row limits, from one constraint set."""
        lbx, ubx, lbg, ubg, p, _ = self.nlp.numeric_bounds(self.arch, cons)
        self.lbx, self.ubx, self.lbg, self.ubg, self.p = lbx, ubx, lbg, ubg, p
        self.slsqp_bounds = [(lo, hi if np.isfinite(hi) else None) for lo, hi in zip(lbx, ubx)]
        self.limits = np.array([limit_of(r, cons) for r in self.rows])

    # --------------------------------------------------------------- numpy model
    def design(self, x) -> dict:
        return self.nlp.design_of(x)

    def outputs(self, design: dict) -> dict:
        return evaluate(with_design(self.arch.parameters, design))

    def objective_si(self, x) -> float:
        """Peak |mount load| (or shaft mass) evaluated with numpy at x clipped to the bounds [SI]."""
        d = self.design(np.clip(x, self.lbx, self.ubx))
        return objective_value(self.cons, ReducedContext(self.outputs(d), d, self.extra))

    def slsqp_f(self, x):
        """The NLP's objective: the epigraph variable t, or shaft mass / scale."""
        if self.nlp.peak:
            return x[self.nx - 1]
        d = self.design(x)
        return float(self.outputs(d)["shaft_mass_kg"]) / self.nlp.objective_scale

    def slsqp_ineq(self, x) -> np.ndarray:
        """Every NLP constraint as c(x) >= 0, from the rows' value functions on the numpy model.

        A row is v / s with s the NLP's row scale; abs_upper: -U/s <= v/s <= U/s (two
        inequalities), upper: v/s <= U/s, squared_upper: v/s <= U^2/s, lower: v/s >= L/s.
        Epigraph: t -+ load / objective_scale >= 0 for every signed load of the objective.
        """
        t0 = time.perf_counter()
        d = self.design(x)
        out = self.outputs(d)
        c = []
        for row, s, limit in zip(self.rows, self.nlp.row_scale, self.limits):
            v = float(np.asarray(row.value(ReducedContext(out, d, self.extra)))) / s
            if row.kind == "abs_upper":
                c += [limit / s - v, v + limit / s]
            elif row.kind == "upper":
                c.append(limit / s - v)
            elif row.kind == "squared_upper":
                c.append(limit**2 / s - v)
            else:
                c.append(v - limit / s)
        if self.nlp.peak:
            t = x[self.nx - 1]
            for term in self.terms:
                load = float(np.asarray(term(out, d, self.extra))) / self.nlp.objective_scale
                c += [t - load, t + load]
        self.model_calls += 1
        self.model_time += time.perf_counter() - t0
        return np.array(c)

    def max_violation(self, x) -> float:
        """Largest violation of the scaled rows and bounds at x (0 when feasible)."""
        viol = max(0.0, -float(np.min(self.slsqp_ineq(x))))
        viol = max(viol, float(np.max(self.lbx - x)), float(np.max(np.where(np.isfinite(self.ubx), x - self.ubx, 0))))
        return max(viol, 0.0)

    def nlp_g_check(self):
        """max |SLSQP c(x0) - c from the NLP's own CasADi g(x0) and lbg/ubg|: g from the oracle
        (x, p) -> (f, g) of the NLP's solver."""
        g = np.array(self.nlp.solver(False).oracle()(self.x0, self.p)[1]).ravel()
        c = []
        for i, (lo, hi) in enumerate(zip(self.lbg, self.ubg)):
            if np.isfinite(hi):
                c.append(hi - g[i])
            if np.isfinite(lo):
                c.append(g[i] - lo)
        ours = self.slsqp_ineq(self.x0)
        # same order: per row (upper side, lower side), then the epigraph pairs
        return float(np.max(np.abs(ours - np.array(c)))) if len(c) == len(ours) else float("inf")

    # --------------------------------------------------------------- solvers
    def ipopt(self, x0, warm_from=None):
        """One IPOPT call via SizingNLP.solve; returns (RawSolution, call wall time incl. wrapper, stats)."""
        t0 = time.perf_counter()
        if warm_from is None:
            raw = self.nlp.solve(x0, self.lbx, self.ubx, self.lbg, self.ubg, self.p)
        else:
            raw = self.nlp.solve(warm_from.x, self.lbx, self.ubx, self.lbg, self.ubg, self.p,
                                 lam_x0=warm_from.lam_x, lam_g0=warm_from.lam_g)
        wrapper = time.perf_counter() - t0
        return raw, wrapper, ipopt_stats(self.nlp.solver(warm_from is not None))

    def slsqp(self, x0, ftol: float, maxiter: int = 500):
        """SLSQP with SciPy's default 2-point finite-difference gradients (no jac given)."""
        self.model_calls, self.model_time = 0, 0.0
        t0 = time.perf_counter()
        res = minimize(self.slsqp_f, np.clip(x0, self.lbx, self.ubx), method="SLSQP", bounds=self.slsqp_bounds,
                       constraints=[{"type": "ineq", "fun": self.slsqp_ineq}],
                       options={"ftol": ftol, "maxiter": maxiter})
        wall = time.perf_counter() - t0
        info = {"wall_s": wall, "iterations": int(res.nit), "nfev_objective": int(res.nfev),
                "model_calls": self.model_calls, "model_time_s": self.model_time,
                "success": bool(res.success), "message": str(res.message)}
        return res, info

    def compare(self, x_a, x_b) -> dict:
        xa, xb = np.clip(x_a, self.lbx, self.ubx)[:self.nd], np.clip(x_b, self.lbx, self.ubx)[:self.nd]
        fa, fb = self.objective_si(x_a), self.objective_si(x_b)
        rel = abs(fa - fb) / max(abs(fa), 1e-300)
        dx = float(np.max(np.abs(xa - xb)))
        return {"objective_a": fa, "objective_b": fb, "objective_rel_diff": rel, "design_max_abs_diff": dx,
                "worst_variable": DESIGN_VARIABLES[int(np.argmax(np.abs(xa - xb)))],
                "agree": bool(rel <= OBJ_RTOL and dx <= DESIGN_ATOL)}

    def first_order_check(self, x) -> float:
        """Best decrease of the objective over the linearised constraints in a 1e-2 box around x.

        About 0 means x is a first-order (KKT) stationary point of the NLP; clearly
        negative means a descent direction exists (x is not a local optimum).
        """
        c = self.slsqp_ineq(x)
        jac = central_jacobian(self.slsqp_ineq, x)
        grad = central_jacobian(lambda z: np.atleast_1d(self.slsqp_f(z)), x)
        act = np.where(c < 1e-7)[0]
        box = [(max(lo - xi, -1e-2), min((hi if hi is not None else np.inf) - xi, 1e-2))
               for (lo, hi), xi in zip(self.slsqp_bounds, x)]
        lp = linprog(np.ravel(grad), A_ub=-jac[act] if len(act) else None,
                     b_ub=np.zeros(len(act)) if len(act) else None, bounds=box)
        return float(lp.fun) if lp.success else float("nan")
