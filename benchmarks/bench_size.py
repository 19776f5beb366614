"""Benchmark: IPOPT (CasADi, exact derivatives) against SciPy SLSQP (finite differences) on the sizing NLP.

Run from the repository root (needs the ``bench`` extra, i.e. scipy)::

    python benchmarks/bench_size.py            # readable report
    python benchmarks/bench_size.py --json     # the same numbers as JSON

It measures, in one run:

1. one cold solve of NSA-2HPT and NSA-1HPT under constraints/baseline.toml: IPOPT
   (NLP already built; build time reported separately) and SLSQP on the same numpy
   model, the same scaled variables, bounds, rows, epigraph and start point;
2. a 100-point sweep of one limit, re-solved with warm starts by both solvers;
3. the ratios SLSQP / IPOPT and where IPOPT's time goes (CasADi function
   evaluations, iterations, fixed per-call set-up);
4. PASS / MISS against the performance aims of the issue.

It is a measurement, not a test: the exit code is 0 whichever way the aims go.
See benchmarks/README.md for what every number means.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

try:
    import scipy
except ImportError:  # pragma: no cover - the bench extra is missing
    sys.exit("bench_size.py needs scipy: pip install '.[bench]'")
from scipy.optimize import linprog, minimize

import casadi as ca

from sizer.analysis import with_design
from sizer.architecture import load_architecture
from sizer.constraints import DESIGN_VARIABLES, load_constraints
from sizer.model import evaluate
from sizer.sizing.problem import SizingNLP, extra_values
from sizer.sizing.rows import (ReducedContext, build_rows, limit_of, margin_fraction, objective_terms, objective_value,
                                reported_value)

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
CONSTRAINTS = "constraints/baseline.toml"


# --------------------------------------------------------------------------- helpers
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
        return objective_value(self.cons, self.outputs(d), d, self.extra)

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
        """max |SLSQP c(x0) - c from the NLP's own CasADi g(x0) and lbg/ubg| (None if not reachable)."""
        nlp_dict = getattr(self.nlp, "_nlp", None)
        if not isinstance(nlp_dict, dict):
            return None
        g_fn = ca.Function("g", [nlp_dict["x"], nlp_dict["p"]], [nlp_dict["g"]])
        g = np.array(g_fn(self.x0, self.p)).ravel()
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
        lp = linprog(np.ravel(grad), A_ub=-jac[act] if len(act) else None, b_ub=np.zeros(len(act)) if len(act) else None,
                     bounds=box)
        return float(lp.fun) if lp.success else float("nan")


# --------------------------------------------------------------------------- measurements
def bench_cold(case: Case, repeats: int, ftol: float) -> dict:
    """Median cold-solve times of both solvers from the layout start, and whether they agree."""
    for _ in range(3):  # warm-up: first calls pay for page faults, MUMPS allocation, caches
        case.ipopt(case.x0)
        case.slsqp(case.x0, ftol)
    gc.collect()
    ip_wall, ip_wrap, ip_stats = [], [], []
    raw = None
    for _ in range(repeats):
        raw, wrapper, st = case.ipopt(case.x0)
        ip_wall.append(raw.wall_time_s)
        ip_wrap.append(wrapper)
        ip_stats.append(st)
    gc.collect()
    sl_wall, sl_info = [], []
    res = None
    for _ in range(repeats):
        res, info = case.slsqp(case.x0, ftol)
        sl_wall.append(info["wall_s"])
        sl_info.append(info)
    cmp_ = case.compare(raw.x, res.x)
    out = {
        "build": case.build,
        "ipopt": {"wall_s": quantiles(ip_wall), "wrapper_wall_s": quantiles(ip_wrap),
                  "iterations": raw.iterations, "return_status": raw.return_status,
                  "objective": case.objective_si(raw.x), "design": case.design(np.clip(raw.x, case.lbx, case.ubx)),
                  "breakdown": breakdown(ip_wall, ip_stats)},
        "slsqp": {"wall_s": quantiles(sl_wall), "iterations": sl_info[-1]["iterations"],
                  "model_calls": sl_info[-1]["model_calls"], "nfev_objective": sl_info[-1]["nfev_objective"],
                  "model_time_s": float(np.median([i["model_time_s"] for i in sl_info])),
                  "message": sl_info[-1]["message"], "success": sl_info[-1]["success"],
                  "objective": case.objective_si(res.x), "max_violation": case.max_violation(res.x),
                  "design": case.design(np.clip(res.x, case.lbx, case.ubx))},
        "agreement": cmp_,
        "speedup": float(np.median(sl_wall) / np.median(ip_wall)),
        "slsqp_constraint_vector_vs_nlp_g": case.nlp_g_check(),
    }
    out["_raw"], out["_slsqp_x"] = raw, res.x
    if not cmp_["agree"]:
        # where did SLSQP stop? first-order check there, and each solver restarted from the other's end point
        restart_ip, _, _ = case.ipopt(res.x)
        res_from_ip, _ = case.slsqp(raw.x, ftol)
        out["disagreement"] = {
            "slsqp_endpoint_linearised_decrease": case.first_order_check(np.clip(res.x, case.lbx, case.ubx)),
            "ipopt_from_slsqp_endpoint_objective": case.objective_si(restart_ip.x),
            "ipopt_from_slsqp_endpoint_status": restart_ip.return_status,
            "slsqp_from_ipopt_optimum_objective": case.objective_si(res_from_ip.x),
        }
    return out


def breakdown(walls, stats) -> dict:
    """Median per-solve split: CasADi function evaluations vs the rest (IPOPT itself)."""
    fn = np.array([s["t_fn_evals"] for s in stats])
    it = np.array([s["iterations"] for s in stats])
    w = np.asarray(walls)
    out = {"wall_s": float(np.median(w)), "iterations": float(np.median(it)),
           "fn_evals_s": float(np.median(fn)), "remainder_s": float(np.median(w - fn))}
    for k in STAT_KEYS:
        out["t_" + k] = float(np.median([s["t_" + k] for s in stats]))
        out["n_" + k] = float(np.median([s["n_" + k] for s in stats]))
    out["remainder_per_iteration_s"] = out["remainder_s"] / max(out["iterations"], 1)
    return out


def bench_setup_cost(case: Case, raw, repeats: int) -> dict:
    """Fixed per-call cost: warm solves started at the optimum, and (if reachable) max_iter = 0 calls."""
    walls, stats = [], []
    for _ in range(repeats + 3):
        r, _, st = case.ipopt(raw.x, warm_from=raw)
        walls.append(r.wall_time_s)
        stats.append(st)
    walls, stats = walls[3:], stats[3:]
    out = {"warm_at_optimum": breakdown(walls, stats), "_samples": list(zip(walls, stats))}
    nlp_dict = getattr(case.nlp, "_nlp", None)
    if isinstance(nlp_dict, dict):
        from sizer.sizing.problem import IPOPT_OPTIONS

        solver = ca.nlpsol("bench_zero_iter", "ipopt", nlp_dict, dict(IPOPT_OPTIONS, **{"ipopt.max_iter": 0}))
        zw, zs = [], []
        for i in range(repeats + 3):
            t0 = time.perf_counter()
            solver(x0=case.x0, lbx=case.lbx, ubx=case.ubx, lbg=case.lbg, ubg=case.ubg, p=case.p)
            if i >= 3:
                zw.append(time.perf_counter() - t0)
                zs.append(ipopt_stats(solver))
        out["zero_iterations"] = breakdown(zw, zs)
    return out


def bench_sweep(case: Case, base_raw, key: str, values, passes: int, ftol: float) -> dict:
    """Warm-started re-solves along a limit sweep: IPOPT (x, lam_x, lam_g) and SLSQP (x)."""
    t0 = time.perf_counter()
    sets = [load_constraints(case.cons_path, {key: float(v)}) for v in values]
    t_load = time.perf_counter() - t0
    bounds = []
    t0 = time.perf_counter()
    for c in sets:
        case.set_constraints(c)
        bounds.append((case.lbx, case.ubx, case.lbg, case.ubg, case.p, case.limits))
    t_bounds = time.perf_counter() - t0

    def use(i):
        case.lbx, case.ubx, case.lbg, case.ubg, case.p, case.limits = bounds[i]
        case.slsqp_bounds = [(lo, hi if np.isfinite(hi) else None) for lo, hi in zip(case.lbx, case.ubx)]

    swept = [i for i, r in enumerate(case.rows) if r.limit_key == key]
    gc.collect()
    ip_wall, ip_wrap, ip_stats, ip_x, ip_ok = [], [], [], [], []
    for k in range(passes):
        prev = base_raw
        for i in range(len(values)):
            use(i)
            prev, wrapper, st = case.ipopt(prev.x, warm_from=prev)
            ip_wall.append(prev.wall_time_s)
            ip_wrap.append(wrapper)
            ip_stats.append(st)
            if k == 0:
                ip_x.append(prev.x.copy())
                ip_ok.append(prev.success)
    # the swept row active at the IPOPT optimum? (numpy re-evaluation)
    active = 0
    objective = []
    for i, x in enumerate(ip_x):
        use(i)
        d = case.design(np.clip(x, case.lbx, case.ubx))
        out = case.outputs(d)
        margins = [margin_fraction(case.rows[j], reported_value(case.rows[j], out, d, case.extra),
                                   limit_of(case.rows[j], sets[i])) for j in swept]
        active += any(abs(m) <= ACTIVE_TOL for m in margins)
        objective.append(objective_value(case.cons, out, d, case.extra))
    gc.collect()
    sl_wall, sl_info, sl_x = [], [], []
    x = np.clip(base_raw.x, bounds[0][0], bounds[0][1])
    for i in range(len(values)):
        use(i)
        res, info = case.slsqp(x, ftol)
        x = res.x
        sl_wall.append(info["wall_s"])
        sl_info.append(info)
        sl_x.append(res.x.copy())
    compares = []
    for i in range(len(values)):
        use(i)
        compares.append(case.compare(ip_x[i], sl_x[i]))
    spot = [int(round(j)) for j in np.linspace(0, len(values) - 1, 6)]
    case.set_constraints(case.cons)
    return {
        "key": key, "values": [float(v) for v in values], "passes": passes,
        "setup": {"load_constraints_per_point_s": t_load / len(values),
                  "numeric_bounds_per_point_s": t_bounds / len(values)},
        "ipopt": {"wall_s": quantiles(ip_wall), "wrapper_wall_s": quantiles(ip_wrap),
                  "iterations": quantiles([s["iterations"] for s in ip_stats]),
                  "succeeded": int(sum(ip_ok)), "swept_row_active": int(active),
                  "objective_first": objective[0], "objective_last": objective[-1],
                  "breakdown": breakdown(ip_wall, ip_stats)},
        "slsqp": {"wall_s": quantiles(sl_wall), "iterations": quantiles([i["iterations"] for i in sl_info]),
                  "model_calls": quantiles([i["model_calls"] for i in sl_info]),
                  "succeeded": int(sum(i["success"] for i in sl_info))},
        "agree_points": int(sum(c["agree"] for c in compares)),
        "spot_checks": [dict(compares[i], index=i, value=float(values[i])) for i in spot],
        "worst": max(compares, key=lambda c: c["objective_rel_diff"]),
        "speedup": float(np.median(sl_wall) / np.median(ip_wall)),
        "_samples": list(zip(ip_wall, ip_stats)),
    }


def fit_per_call(samples) -> dict:
    """Least squares remainder = a + b * iterations over all IPOPT calls (remainder = wall - fn evals)."""
    it = np.array([s["iterations"] for _, s in samples], dtype=float)
    rem = np.array([w - s["t_fn_evals"] for w, s in samples])
    fn = np.array([s["t_fn_evals"] for _, s in samples])
    b, a = np.polyfit(it, rem, 1)
    bf, af = np.polyfit(it, fn, 1)
    resid = rem - (a + b * it)
    return {"fixed_per_call_s": float(a), "ipopt_per_iteration_s": float(b),
            "fn_evals_per_iteration_s": float(bf), "fn_evals_fixed_s": float(af),
            "median_abs_residual_s": float(np.median(np.abs(resid))), "calls": int(it.size),
            "iteration_counts": sorted({int(i) for i in it})}


# --------------------------------------------------------------------------- report
def verdict(ok: bool) -> str:
    return "PASS" if ok else "MISS"


def report(r: dict) -> str:
    L = []
    env = r["environment"]
    L.append("fbo-sizer benchmark: IPOPT (CasADi, exact derivatives) vs SciPy SLSQP (finite differences)")
    L.append(f"  {env['platform']}, {env['cpu_count']} CPUs, Python {env['python']}, casadi {env['casadi']}, "
             f"scipy {env['scipy']}, numpy {env['numpy']}")
    L.append(f"  constraints: {CONSTRAINTS}; SLSQP ftol = {r['settings']['slsqp_ftol']:g}, FD gradients; "
             f"{r['settings']['cold_repeats']} timed cold solves each; times are wall clock (perf_counter)")
    L.append("")
    L.append("1. One cold solve from the layout design (NLP built beforehand)")
    for name, c in r["cold"].items():
        b, ip, sl, ag = c["build"], c["ipopt"], c["slsqp"], c["agreement"]
        L.append(f"  {name}")
        L.append(f"    build (once): symbolic NLP {ms(b['symbolic_nlp_s']):.1f} ms, nlpsol cold "
                 f"{ms(b['nlpsol_cold_s']):.1f} ms, nlpsol warm {ms(b['nlpsol_warm_s']):.1f} ms")
        L.append(f"    IPOPT  median {ms(ip['wall_s']['median']):7.2f} ms  (p10 {ms(ip['wall_s']['p10']):.2f}, p90 "
                 f"{ms(ip['wall_s']['p90']):.2f}; with the Python wrapper {ms(ip['wrapper_wall_s']['median']):.2f})"
                 f"  {ip['iterations']} iterations, {ip['return_status']}")
        L.append(f"    SLSQP  median {ms(sl['wall_s']['median']):7.2f} ms  (p10 {ms(sl['wall_s']['p10']):.2f}, p90 "
                 f"{ms(sl['wall_s']['p90']):.2f})  {sl['iterations']} iterations, {sl['model_calls']} model "
                 f"evaluations ({ms(sl['model_time_s']):.1f} ms of it in the numpy model), '{sl['message']}'")
        chk = c["slsqp_constraint_vector_vs_nlp_g"]
        if chk is not None:
            L.append(f"    same constraints: SLSQP c(x0) vs the NLP's CasADi g(x0) with lbg/ubg: max |diff| {chk:.1e}")
        L.append(f"    objective  IPOPT {ip['objective'] / 1e3:.4f} kN   SLSQP {sl['objective'] / 1e3:.4f} kN   "
                 f"rel diff {ag['objective_rel_diff']:.1e} (tol {OBJ_RTOL:g}); scaled design max |diff| "
                 f"{ag['design_max_abs_diff']:.1e} (tol {DESIGN_ATOL:g}, worst {ag['worst_variable']}); "
                 f"SLSQP max violation {sl['max_violation']:.1e}")
        if ag["agree"]:
            L.append("    -> both reach the same optimum")
        else:
            d = c["disagreement"]
            L.append(f"    -> SLSQP LANDS ELSEWHERE: {sl['objective'] / 1e3:.4f} kN vs IPOPT's {ip['objective'] / 1e3:.4f} kN "
                     f"({100 * (sl['objective'] / ip['objective'] - 1):+.2f} %).")
            L.append(f"       At SLSQP's end point the best linearised decrease of the objective is "
                     f"{d['slsqp_endpoint_linearised_decrease']:.1e} (about 0: a first-order KKT point, not a "
                     f"premature stop);")
            L.append(f"       IPOPT cold-started there reaches {d['ipopt_from_slsqp_endpoint_objective'] / 1e3:.4f} kN "
                     f"({d['ipopt_from_slsqp_endpoint_status']}); SLSQP started at IPOPT's optimum stays at "
                     f"{d['slsqp_from_ipopt_optimum_objective'] / 1e3:.4f} kN.")
            L.append("       The NLP has more than one KKT point and SLSQP stops at a worse one from this start;")
            L.append("       its time below is the time to ITS answer, not to IPOPT's.")
        L.append("    design at the IPOPT optimum: " + ", ".join(
            f"{v} {ip['design'][v]:.5g}" for v in DESIGN_VARIABLES))
        L.append(f"    speed-up SLSQP / IPOPT per cold solve: {c['speedup']:.1f}x")
        L.append("")

    s = r["sweep"]
    v0, v1 = s["values"][0], s["values"][-1]
    ip, sl = s["ipopt"], s["slsqp"]
    L.append(f"2. {len(s['values'])} warm-started re-solves of NSA-2HPT, {s['key']} swept {v0:g} -> {v1:g} "
             f"({s['passes']} IPOPT passes, 1 SLSQP pass)")
    L.append(f"    the swept limit is active at {ip['swept_row_active']} of {len(s['values'])} IPOPT optima; "
             f"objective {ip['objective_first'] / 1e3:.3f} -> {ip['objective_last'] / 1e3:.3f} kN; IPOPT "
             f"Solve_Succeeded {ip['succeeded']}/{len(s['values'])}, SLSQP success {sl['succeeded']}/{len(s['values'])}")
    L.append(f"    IPOPT warm (x, lam_x, lam_g)  median {ms(ip['wall_s']['median']):.3f} ms, p90 "
             f"{ms(ip['wall_s']['p90']):.3f} ms, max {ms(ip['wall_s']['max']):.3f} ms (with the Python wrapper: "
             f"median {ms(ip['wrapper_wall_s']['median']):.3f} ms); iterations median "
             f"{ip['iterations']['median']:.0f}, max {ip['iterations']['max']:.0f}")
    L.append(f"    SLSQP warm (x)                median {ms(sl['wall_s']['median']):.3f} ms, p90 "
             f"{ms(sl['wall_s']['p90']):.3f} ms, max {ms(sl['wall_s']['max']):.3f} ms; iterations median "
             f"{sl['iterations']['median']:.0f}, model evaluations median {sl['model_calls']['median']:.0f}")
    L.append(f"    not timed, per point: load_constraints {ms(s['setup']['load_constraints_per_point_s']):.3f} ms, "
             f"numeric_bounds {ms(s['setup']['numeric_bounds_per_point_s']):.3f} ms")
    L.append(f"    agreement (objective rel {OBJ_RTOL:g}, scaled design {DESIGN_ATOL:g}): {s['agree_points']} of "
             f"{len(s['values'])} points; worst objective rel diff {s['worst']['objective_rel_diff']:.1e}")
    L.append("      point  limit         IPOPT [kN]     SLSQP [kN]   obj rel diff  design diff  agree")
    for c in s["spot_checks"]:
        L.append(f"      {c['index']:5d}  {c['value']:<12.5g} {c['objective_a'] / 1e3:11.4f}    {c['objective_b'] / 1e3:11.4f}"
                 f"   {c['objective_rel_diff']:11.1e}  {c['design_max_abs_diff']:11.1e}  {'yes' if c['agree'] else 'NO'}")
    L.append(f"    speed-up SLSQP / IPOPT per warm re-solve: {s['speedup']:.1f}x")
    L.append("")

    L.append("3. Where IPOPT's time goes (medians per call; function evaluations from CasADi's t_wall_nlp_* stats)")
    L.append("    call                        wall ms  iters  f/g/grad_f/jac_g/hess_l calls   fn evals ms  "
             "rest ms  rest/iter us")
    rows = [(f"cold {n}", c["ipopt"]["breakdown"]) for n, c in r["cold"].items()]
    rows.append(("warm sweep NSA-2HPT", s["ipopt"]["breakdown"]))
    rows.append(("warm at the optimum", r["setup"]["warm_at_optimum"]))
    if "zero_iterations" in r["setup"]:
        rows.append(("max_iter = 0 (set-up only)", r["setup"]["zero_iterations"]))
    for label, b in rows:
        calls = "/".join(f"{b['n_' + k]:.0f}" for k in STAT_KEYS)
        per_iter = f"{1e6 * b['remainder_s'] / b['iterations']:11.1f}" if b["iterations"] >= 2 else f"{'-':>11}"
        L.append(f"    {label:<27} {ms(b['wall_s']):7.3f}  {b['iterations']:5.0f}  {calls:<29}  "
                 f"{ms(b['fn_evals_s']):11.3f}  {ms(b['remainder_s']):7.3f}  {per_iter}")
    cb = r["cold"]["NSA-2HPT"]["ipopt"]["breakdown"]
    L.append("    cold NSA-2HPT function evaluations, ms: " + ", ".join(
        f"{k[4:]} {ms(cb['t_' + k]):.3f}" for k in STAT_KEYS))
    f = r["fit"]
    L.append(f"    least-squares fit over {f['calls']} IPOPT calls (iterations {f['iteration_counts']}): wall - fn evals = "
             f"{ms(f['fixed_per_call_s']):.3f} ms fixed per call + {1e3 * ms(f['ipopt_per_iteration_s']):.1f} us "
             f"per iteration (median |residual| {1e3 * ms(f['median_abs_residual_s']):.0f} us); function "
             f"evaluations add {1e3 * ms(f['fn_evals_per_iteration_s']):.1f} us per iteration")
    L.append("")

    a = r["aims"]
    L.append("4. Aims (issue)")
    L.append(f"  [{verdict(a['speedup']['pass'])}] at least {AIM_SPEEDUP:g}x faster per solve than SLSQP: measured "
             f"{a['speedup']['measured']:.1f}x on NSA-2HPT (SLSQP {ms(a['speedup']['slsqp_s']):.2f} ms / IPOPT "
             f"{ms(a['speedup']['ipopt_s']):.2f} ms; NSA-1HPT {a['speedup']['measured_1hpt']:.1f}x)")
    L.append(f"         against the issue's SLSQP figure ({ms(ISSUE_SLSQP_S):.0f} ms): IPOPT would need <= "
             f"{ms(ISSUE_SLSQP_S / AIM_SPEEDUP):.2f} ms per cold solve, measured {ms(a['speedup']['ipopt_s']):.2f} ms "
             f"-> {verdict(a['speedup']['pass_vs_issue_figure'])}; SLSQP here takes {ms(a['speedup']['slsqp_s']):.1f} ms, "
             f"not {ms(ISSUE_SLSQP_S):.0f}")
    L.append(f"  [{verdict(a['warm']['pass'])}] at most {ms(AIM_WARM_MEDIAN_S):g} ms median per warm-started solve: "
             f"measured median {ms(a['warm']['median_s']):.3f} ms, p90 {ms(a['warm']['p90_s']):.3f} ms")
    L.append("")
    L.append("  Where the time goes:")
    for line in a["where"]:
        L.append("    " + line)
    L.append("")
    L.append(f"total benchmark time {r['total_s']:.1f} s")
    return "\n".join(L)


def per_call_model(r: dict) -> dict:
    """wall = function evaluations + fixed set-up per call + IPOPT's own work per iteration x iterations.

    The fixed set-up is measured directly: the non-evaluation time of a max_iter = 0
    call (set-up, initial point, one KKT check, return), else of a warm call at the
    optimum (an upper bound: it includes one iteration).
    """
    zero = r["setup"].get("zero_iterations")
    ref = zero if zero is not None else r["setup"]["warm_at_optimum"]
    fixed = ref["remainder_s"]
    out = {"fixed_setup_s": fixed, "fixed_setup_source": "max_iter = 0 call" if zero is not None
           else "warm call at the optimum (upper bound)", "reference_call_wall_s": ref["wall_s"]}
    for label, b in (("cold", r["cold"]["NSA-2HPT"]["ipopt"]["breakdown"]), ("warm", r["sweep"]["ipopt"]["breakdown"])):
        n = max(b["iterations"] - ref["iterations"], 1)
        out[label] = {"wall_s": b["wall_s"], "iterations": b["iterations"], "fn_evals_s": b["fn_evals_s"],
                      "fixed_setup_s": min(fixed, b["remainder_s"]),
                      "ipopt_iterations_s": b["remainder_s"] - min(fixed, b["remainder_s"]),
                      "ipopt_per_iteration_s": (b["remainder_s"] - min(fixed, b["remainder_s"])) / max(b["iterations"], 1),
                      "all_per_iteration_s": (b["wall_s"] - ref["wall_s"]) / n}
    return out


def where_the_time_goes(r: dict) -> list[str]:
    pc = r["per_call"]
    fixed = pc["fixed_setup_s"]
    target = r["aims"]["speedup"]["slsqp_s"] / AIM_SPEEDUP
    out = [f"fixed IPOPT set-up per call: {ms(fixed):.3f} ms (from a {pc['fixed_setup_source']}, whole call "
           f"{ms(pc['reference_call_wall_s']):.3f} ms)"]
    for label, key in (("cold NSA-2HPT", "cold"), ("warm re-solve", "warm")):
        b = pc[key]
        out.append(f"{label}: {ms(b['wall_s']):.3f} ms = {ms(b['fn_evals_s']):.3f} ms CasADi function evaluations "
                   f"({100 * b['fn_evals_s'] / b['wall_s']:.0f} %) + {ms(b['fixed_setup_s']):.3f} ms IPOPT set-up "
                   f"({100 * b['fixed_setup_s'] / b['wall_s']:.0f} %) + {ms(b['ipopt_iterations_s']):.3f} ms IPOPT's "
                   f"own work in {b['iterations']:.0f} iterations, {1e3 * ms(b['ipopt_per_iteration_s']):.0f} us each "
                   f"({100 * b['ipopt_iterations_s'] / b['wall_s']:.0f} %)")
    cold = pc["cold"]
    if not r["aims"]["speedup"]["pass"]:
        per_it = cold["all_per_iteration_s"]
        n_max = (target - pc["reference_call_wall_s"]) / per_it if per_it > 0 else float("inf")
        out.append(f"speed-up aim: a cold solve would have to take <= {ms(target):.2f} ms (SLSQP / {AIM_SPEEDUP:g}). "
                   f"At {ms(pc['reference_call_wall_s']):.2f} ms per call plus {1e3 * ms(per_it):.0f} us per iteration "
                   f"(evaluations included) that leaves room for {max(n_max, 0):.1f} iterations"
                   f"{' (the set-up call alone exceeds it)' if n_max <= 0 else ''}; IPOPT takes "
                   f"{cold['iterations']:.0f} from the layout start. The function evaluations are "
                   f"{100 * cold['fn_evals_s'] / cold['wall_s']:.0f} % of the time: the iteration count and IPOPT's "
                   f"per-iteration work are where it goes.")
        sl = r["cold"]["NSA-2HPT"]["slsqp"]
        out.append(f"SLSQP's {ms(sl['wall_s']['median']):.1f} ms: {ms(sl['model_time_s']):.1f} ms in {sl['model_calls']} "
                   f"numpy model evaluations ({1e6 * sl['model_time_s'] / max(sl['model_calls'], 1):.0f} us each, "
                   f"finite differences), the rest in SLSQP and SciPy.")
    warm = pc["warm"]
    if not r["aims"]["warm"]["pass"]:
        out.append(f"warm aim: median {ms(warm['wall_s']):.3f} ms > {ms(AIM_WARM_MEDIAN_S):g} ms: set-up "
                   f"{ms(warm['fixed_setup_s']):.3f} ms per call, {warm['iterations']:.0f} iterations at "
                   f"{1e3 * ms(warm['ipopt_per_iteration_s']):.0f} us of IPOPT work each")
    else:
        out.append(f"warm aim met with {ms(AIM_WARM_MEDIAN_S - warm['wall_s']):.2f} ms to spare; of the "
                   f"{ms(warm['wall_s']):.2f} ms, the fixed set-up is {100 * warm['fixed_setup_s'] / warm['wall_s']:.0f} %")
    return out


# --------------------------------------------------------------------------- main
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="print the numbers as JSON instead of the report")
    ap.add_argument("--cold-repeats", type=int, default=20, help="timed cold solves per solver and layout")
    ap.add_argument("--sweep-key", default="limits.bearing_front_deflection_m", help="dotted constraint key to sweep")
    ap.add_argument("--sweep-from", type=float, default=4.6e-3, help="first value (baseline.toml's)")
    ap.add_argument("--sweep-to", type=float, default=3.0e-3, help="last value")
    ap.add_argument("--sweep-points", type=int, default=100)
    ap.add_argument("--sweep-passes", type=int, default=3, help="IPOPT passes over the sweep (pooled)")
    ap.add_argument("--slsqp-ftol", type=float, default=1e-9, help="SLSQP ftol (SciPy default 1e-6)")
    args = ap.parse_args(argv)

    start = time.perf_counter()
    r = {"environment": {"platform": platform.platform(), "cpu_count": os.cpu_count(),
                         "python": platform.python_version(), "casadi": ca.__version__,
                         "scipy": scipy.__version__, "numpy": np.__version__,
                         "threads_env": {k: os.environ.get(k) for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")}},
         "settings": {"cold_repeats": args.cold_repeats, "slsqp_ftol": args.slsqp_ftol,
                      "sweep_key": args.sweep_key, "sweep_points": args.sweep_points,
                      "sweep_passes": args.sweep_passes}}
    cases = {name: Case(name, path, CONSTRAINTS) for name, path in ARCHITECTURES.items()}
    r["cold"] = {name: bench_cold(c, args.cold_repeats, args.slsqp_ftol) for name, c in cases.items()}
    main_case = cases["NSA-2HPT"]
    base_raw = r["cold"]["NSA-2HPT"]["_raw"]
    setup = bench_setup_cost(main_case, base_raw, args.cold_repeats)
    values = np.linspace(args.sweep_from, args.sweep_to, args.sweep_points)
    sweep = bench_sweep(main_case, base_raw, args.sweep_key, values, args.sweep_passes, args.slsqp_ftol)

    samples = list(setup["_samples"]) + list(sweep["_samples"])
    # the cold 2HPT solves, re-timed with their stats for the fit
    for _ in range(args.cold_repeats):
        raw, _, st = main_case.ipopt(main_case.x0)
        samples.append((raw.wall_time_s, st))
    r["fit"] = fit_per_call(samples)
    r["setup"] = {k: v for k, v in setup.items() if not k.startswith("_")}
    r["sweep"] = {k: v for k, v in sweep.items() if not k.startswith("_")}
    for c in r["cold"].values():
        c.pop("_raw")
        c.pop("_slsqp_x")

    ip2, sl2 = r["cold"]["NSA-2HPT"]["ipopt"]["wall_s"]["median"], r["cold"]["NSA-2HPT"]["slsqp"]["wall_s"]["median"]
    speed = r["cold"]["NSA-2HPT"]["speedup"]
    r["aims"] = {
        "speedup": {"target": AIM_SPEEDUP, "measured": speed, "measured_1hpt": r["cold"]["NSA-1HPT"]["speedup"],
                    "ipopt_s": ip2, "slsqp_s": sl2, "pass": bool(speed >= AIM_SPEEDUP),
                    "pass_vs_issue_figure": bool(ip2 <= ISSUE_SLSQP_S / AIM_SPEEDUP),
                    "same_optimum": r["cold"]["NSA-2HPT"]["agreement"]["agree"]},
        "warm": {"target_s": AIM_WARM_MEDIAN_S, "median_s": r["sweep"]["ipopt"]["wall_s"]["median"],
                 "p90_s": r["sweep"]["ipopt"]["wall_s"]["p90"],
                 "pass": bool(r["sweep"]["ipopt"]["wall_s"]["median"] <= AIM_WARM_MEDIAN_S),
                 "slsqp_over_ipopt": r["sweep"]["speedup"]},
    }
    r["per_call"] = per_call_model(r)
    r["total_s"] = time.perf_counter() - start
    r["aims"]["where"] = where_the_time_goes(r)
    if args.json:
        print(json.dumps(r, indent=2, default=float))
    else:
        print(report(r))
    return 0


if __name__ == "__main__":
    sys.exit(main())
