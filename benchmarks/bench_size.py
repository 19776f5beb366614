"""Benchmark: IPOPT (CasADi, exact derivatives) against SciPy SLSQP (finite differences) on the sizing NLP.

Run from the repository root (needs the ``bench`` extra, i.e. scipy)::

    python benchmarks/bench_size.py            # readable report
    python benchmarks/bench_size.py --json     # the same numbers as JSON

It measures, in one run:

1. one cold solve of NSA-2HPT and NSA-1HPT under tests/data/reduced_sets/baseline.toml: IPOPT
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
from importlib.metadata import version

import casadi as ca
import numpy as np

from _size_case import (
    ACTIVE_TOL,
    AIM_SPEEDUP,
    AIM_WARM_MEDIAN_S,
    ARCHITECTURES,
    CONSTRAINTS,
    ISSUE_SLSQP_S,
    STAT_KEYS,
    Case,
    ipopt_stats,
    quantiles,
)
from _size_report import per_call_model, report, where_the_time_goes
from sizer.constraints import load_constraints
from sizer.sizing.problem import IPOPT_OPTIONS
from sizer.sizing.rows import ReducedContext, limit_of, margin_fraction, objective_value, reported_value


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
    # the same NLP (the oracle (x, p) -> (f, g) of the NLP's solver), stopped before its first iteration
    solver = ca.nlpsol("bench_zero_iter", "ipopt", case.nlp.solver(False).oracle(),
                       dict(IPOPT_OPTIONS, **{"ipopt.max_iter": 0}))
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
        objective.append(objective_value(case.cons, ReducedContext(out, d, case.extra)))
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
                         "scipy": version("scipy"), "numpy": np.__version__,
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
