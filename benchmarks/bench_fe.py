"""Benchmark: the FE rotor and its sizing NLP (IPOPT) against SciPy SLSQP on the numpy FE model.

Run from anywhere (needs the ``bench`` extra, i.e. scipy)::

    python benchmarks/bench_fe.py            # readable report
    python benchmarks/bench_fe.py --json     # the same numbers as JSON

Measured in one run, medians of repeated calls after warm-up:

1. the FE analysis of one layout: build the rotor, assemble, critical speeds up to 2 x
   redline, the response at redline (``sizer.analysis.analyze_fe``); aim <= 20 ms;
2. a cold FE sizing solve of NSA-1HPT and NSA-2HPT under constraints/baseline.toml, on the
   branch ``sizer size`` keeps, from the layout design (NLP and solver built beforehand;
   their build times reported apart); aim <= 50 ms median;
3. a warm-started what-if point: the limit of an active constraint moved by 0.2 %,
   re-solved from the neighbour's primal-dual solution; aim <= 5 ms median;
4. SciPy SLSQP with its own finite-difference gradients on the same problem evaluated by the
   project's numpy FE model (dense eigen-solve and response solve per evaluation), same
   scaled variables, bounds, rows and start; checked to reach the same optimum; aim IPOPT
   >= 30 x faster;
5. the default ``sizer trade`` end to end in a subprocess; aim <= 5 s.

It is a measurement, not a test: the exit code is 0 whichever way the aims go. Where an aim
is missed the report says where the time goes.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

try:
    import scipy
    from scipy.optimize import minimize
except ImportError:  # pragma: no cover
    sys.exit("bench_fe.py needs scipy: pip install '.[bench]'")

from sizer.analysis import analyze_fe
from sizer.architecture import load_architecture
from sizer.constraints import load_constraints
from sizer.sizing import fe_problem, fe_solve
from sizer.sizing.fe_rows import objective_residuals, objective_value
from sizer.sizing.variables import resolve_bounds

AIM_ANALYSIS_S = 20e-3
AIM_COLD_S = 50e-3
AIM_WARM_S = 5e-3
AIM_SPEEDUP = 30.0
AIM_TRADE_S = 5.0
ARCHITECTURES = {"NSA-1HPT": "architectures/nsa_1hpt.toml", "NSA-2HPT": "architectures/nsa_2hpt.toml"}
CONSTRAINTS = "constraints/baseline.toml"
STAT_KEYS = ("nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")


def ms(s):
    return 1e3 * s


def timed(fn, repeats, warmup=3):
    for _ in range(warmup):
        fn()
    gc.collect()
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return out


def chosen_branch(arch, cons):
    """The branch ``sizer size`` keeps, and its NLP."""
    res = fe_solve.size_fe(arch, cons)
    return res, res.nlp


def slsqp(nlp, arch, cons, params, bounds, x_start_design):
    """SLSQP on the numpy FE model: variables (scaled design, t), rows and epigraph as the NLP."""
    variables = nlp.variables
    nd = nlp.nd
    lbx, ubx, _, _ = nlp.numeric_bounds(bounds)
    evals = {"n": 0}
    cache = {}

    def state_of(z):
        key = z[:nd].tobytes()
        if key not in cache:
            design = {v.name: float(z[i]) * nlp.var_scale[i] for i, v in enumerate(variables)}
            evals["n"] += 1
            cache.clear()
            cache[key] = fe_problem.evaluate_design(arch, variables, design, params)
        return cache[key]

    scale = nlp.objective_scale

    def ineq(z):
        st = state_of(z)
        g = [float(r) for row in nlp.rows for r in row.residuals(st.ctx)]
        if nlp.peak:
            g += [float(r) for r in objective_residuals(nlp.objective, st.ctx, z[nd], scale)]
        return -np.array(g)            # SLSQP: >= 0

    def objective(z):
        if nlp.peak:
            return float(z[nd])
        return objective_value(nlp.objective, state_of(z).ctx) / scale

    st0 = fe_problem.evaluate_design(arch, variables, x_start_design, params)
    z0 = np.array([x_start_design[v.name] / nlp.var_scale[i] for i, v in enumerate(variables)]
                  + ([1.0001 * objective_value(nlp.objective, st0.ctx) / scale] if nlp.peak else []))
    zb = list(zip(lbx[:nd], ubx[:nd])) + ([(0.0, None)] if nlp.peak else [])
    zb = [(lo, hi) if lo != hi else (lo, lo) for lo, hi in zb]
    t = time.perf_counter()
    res = minimize(objective, z0, method="SLSQP", bounds=zb, constraints=[{"type": "ineq", "fun": ineq}],
                   options={"maxiter": 500, "ftol": 1e-10})
    wall = time.perf_counter() - t
    design = {v.name: float(res.x[i]) * nlp.var_scale[i] for i, v in enumerate(variables)}
    st = fe_problem.evaluate_design(arch, variables, design, params)
    worst = max(max(float(r) for r in row.residuals(st.ctx)) for row in nlp.rows if row.physical)
    return {"wall_s": wall, "success": bool(res.success), "message": str(res.message), "iterations": int(res.nit),
            "model_evaluations": evals["n"], "objective": objective_value(nlp.objective, st.ctx),
            "max_residual": worst}


def bench_layout(name, repeats):
    arch = load_architecture(ROOT / ARCHITECTURES[name])
    cons = load_constraints(ROOT / CONSTRAINTS)
    out = {}
    analysis = timed(lambda: analyze_fe(load_architecture(ROOT / ARCHITECTURES[name])), repeats)
    only_model = timed(lambda: analyze_fe(arch), repeats)
    out["analysis_with_file_s"] = float(np.median(analysis))
    out["analysis_s"] = float(np.median(only_model))
    res, nlp = chosen_branch(arch, cons)
    params = fe_problem.solve_parameters(arch, cons, None)
    bounds = resolve_bounds(arch.variables("fe"), arch.design("fe"), cons)
    t = time.perf_counter()
    fresh = fe_problem.FESizingNLP(arch, cons, nlp.branch, nlp.damped)
    build = time.perf_counter() - t
    t = time.perf_counter()
    fresh.solver(False)
    t_nlpsol = time.perf_counter() - t
    fresh.solver(True)
    lbx, ubx, lbg, ubg = fresh.numeric_bounds(bounds)
    p = fresh.parameter_vector(arch, cons)
    state = fe_problem.evaluate_design(arch, fresh.variables, arch.design("fe"), params)
    x0 = fresh.start_point(state)
    raws = []
    cold = timed(lambda: raws.append(fresh.solve(x0, lbx, ubx, lbg, ubg, p)), repeats)
    raw = raws[-1]
    ipopt_cold = [r.wall_time_s for r in raws[-repeats:]]
    stats = fresh.solver(False).stats()
    evals = {k: stats.get(f"t_wall_{k}", 0.0) for k in STAT_KEYS}
    out.update({"branch": nlp.branch.label(), "nlp_variables": fresh.nx, "nlp_constraints": int(fresh._g.shape[0]),
                "build_symbolic_s": build, "build_nlpsol_s": t_nlpsol,
                "cold_median_s": float(np.median(ipopt_cold)), "cold_with_wrapper_s": float(np.median(cold)),
                "cold_iterations": raw.iterations, "cold_status": raw.return_status,
                "cold_function_evaluations_s": float(sum(evals.values())),
                "cold_objective": float(raw.objective_scaled * fresh.objective_scale)})
    # warm: move the first active physical limit by 0.2 % and re-solve from the neighbour
    active = next(c for c in res.constraints if c.active and c.physical
                  and c.limit_key.split(".")[0] in ("limits", "strength"))
    i_p = fresh.p_names.index(active.limit_key.split(".")[1])
    warm = []
    for k in range(repeats + 3):
        q = p.copy()
        q[i_p] *= 1.0 + 0.002 * (1 if k % 2 else -1)
        r = fresh.solve(raw.x, lbx, ubx, lbg, ubg, q, raw.lam_x, raw.lam_g)
        warm.append((r.wall_time_s, r.iterations, r.success))
    warm = warm[3:]
    out.update({"warm_limit": active.limit_key, "warm_median_s": float(np.median([w[0] for w in warm])),
                "warm_median_iterations": float(np.median([w[1] for w in warm])),
                "warm_all_converged": all(w[2] for w in warm)})
    sl = slsqp(fresh, arch, cons, params, bounds, arch.design("fe"))
    out["slsqp"] = sl
    out["speedup"] = sl["wall_s"] / out["cold_median_s"]
    out["same_optimum"] = bool(sl["success"] and abs(sl["objective"] - out["cold_objective"])
                               <= 1e-3 * abs(out["cold_objective"]) and sl["max_residual"] <= 1e-4)
    return out


def bench_trade():
    t = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "sizer.cli", "trade", "-o", os.devnull + ".xlsx"
                           if os.name == "nt" else "/tmp/bench_trade.xlsx"], cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t
    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import sizer.cli"], cwd=ROOT, capture_output=True)
    start = time.perf_counter() - t
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "sizer.cli", "trade", "--no-reduced", "-o", "/tmp/bench_trade2.xlsx"],
                   cwd=ROOT, capture_output=True, text=True)
    fe_only = time.perf_counter() - t
    return {"wall_s": wall, "exit_code": proc.returncode, "python_and_import_s": start, "without_reduced_s": fe_only}


def report(data) -> str:
    lines = [f"FE benchmark on {data['machine']}", ""]
    for name, d in data["layouts"].items():
        sl = d["slsqp"]
        lines += [
            f"{name} (branch kept: {d['branch']}; NLP {d['nlp_variables']} variables, {d['nlp_constraints']} rows)",
            f"  FE analysis (rotor, criticals to 2x redline, response): {ms(d['analysis_s']):.2f} ms median "
            f"({ms(d['analysis_with_file_s']):.2f} ms with reading the layout file)   aim <= {ms(AIM_ANALYSIS_S):.0f} ms "
            f"{'PASS' if d['analysis_with_file_s'] <= AIM_ANALYSIS_S else 'MISS'}",
            f"  build: symbolic NLP {ms(d['build_symbolic_s']):.0f} ms, nlpsol {ms(d['build_nlpsol_s']):.0f} ms "
            "(once per constraint structure; cached across cases and sweep points)",
            f"  cold solve: {ms(d['cold_median_s']):.1f} ms median, {d['cold_iterations']} iterations, "
            f"{d['cold_status']}; CasADi function evaluations {ms(d['cold_function_evaluations_s']):.1f} ms of it   "
            f"aim <= {ms(AIM_COLD_S):.0f} ms {'PASS' if d['cold_median_s'] <= AIM_COLD_S else 'MISS'}",
            f"  warm what-if point ({d['warm_limit']} +-0.2 %): {ms(d['warm_median_s']):.2f} ms median, "
            f"{d['warm_median_iterations']:.0f} iterations   aim <= {ms(AIM_WARM_S):.0f} ms "
            f"{'PASS' if d['warm_median_s'] <= AIM_WARM_S else 'MISS'}",
            f"  SLSQP (finite differences, numpy FE): {ms(sl['wall_s']):.0f} ms, {sl['iterations']} iterations, "
            f"{sl['model_evaluations']} model evaluations, objective {sl['objective']:.6g} vs IPOPT "
            f"{d['cold_objective']:.6g} ({'same optimum' if d['same_optimum'] else 'NOT the same optimum'})",
            f"  speed-up IPOPT / SLSQP: {d['speedup']:.1f} x   aim >= {AIM_SPEEDUP:.0f} x "
            f"{'PASS' if d['speedup'] >= AIM_SPEEDUP else 'MISS'}",
            "",
        ]
    t = data["trade"]
    lines.append(f"default `sizer trade` end to end: {t['wall_s']:.2f} s (exit {t['exit_code']}; Python start and "
                 f"import {t['python_and_import_s']:.2f} s; without the reduced-model comparison "
                 f"{t['without_reduced_s']:.2f} s)   aim <= {AIM_TRADE_S:.0f} s "
                 f"{'PASS' if t['wall_s'] <= AIM_TRADE_S else 'MISS'}")
    if t["wall_s"] > AIM_TRADE_S:
        lines.append("  where the time goes: 6 FE cases x up to 2 windmill branches x 4 starts, each verified on a "
                     "twice-finer mesh, on 2 cores; the reduced model's answer to each case and its FE re-check; "
                     "about 2 s of workbook (openpyxl writes ~15,000 cells and 18 charts).")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--no-trade", action="store_true", help="skip the end-to-end trade run")
    args = ap.parse_args(argv)
    import casadi

    data = {"machine": f"{platform.node()} ({os.cpu_count()} cores), Python {platform.python_version()}, "
                       f"CasADi {casadi.__version__}, SciPy {scipy.__version__}",
            "layouts": {name: bench_layout(name, args.repeats) for name in ARCHITECTURES}}
    data["trade"] = bench_trade() if not args.no_trade else {"wall_s": float("nan"), "exit_code": None,
                                                             "python_and_import_s": float("nan"),
                                                             "without_reduced_s": float("nan")}
    if args.json:
        print(json.dumps(data, indent=2, default=float))
    else:
        print(report(data))


if __name__ == "__main__":
    main()
