"""bench_size.py's report: the measurements as text, and where IPOPT's time goes."""

from __future__ import annotations

from _size_case import AIM_SPEEDUP, AIM_WARM_MEDIAN_S, CONSTRAINTS, DESIGN_ATOL, ISSUE_SLSQP_S, OBJ_RTOL, STAT_KEYS, ms
from sizer.constraints import DESIGN_VARIABLES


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
            L.append(f"    -> SLSQP LANDS ELSEWHERE: {sl['objective'] / 1e3:.4f} kN vs IPOPT's "
                     f"{ip['objective'] / 1e3:.4f} kN ({100 * (sl['objective'] / ip['objective'] - 1):+.2f} %).")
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
             f"Solve_Succeeded {ip['succeeded']}/{len(s['values'])}, SLSQP success "
             f"{sl['succeeded']}/{len(s['values'])}")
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
        L.append(f"      {c['index']:5d}  {c['value']:<12.5g} {c['objective_a'] / 1e3:11.4f}    "
                 f"{c['objective_b'] / 1e3:11.4f}   {c['objective_rel_diff']:11.1e}  "
                 f"{c['design_max_abs_diff']:11.1e}  {'yes' if c['agree'] else 'NO'}")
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
    L.append(f"    least-squares fit over {f['calls']} IPOPT calls (iterations {f['iteration_counts']}): "
             f"wall - fn evals = {ms(f['fixed_per_call_s']):.3f} ms fixed per call + "
             f"{1e3 * ms(f['ipopt_per_iteration_s']):.1f} us "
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
             f"-> {verdict(a['speedup']['pass_vs_issue_figure'])}; SLSQP here takes "
             f"{ms(a['speedup']['slsqp_s']):.1f} ms, not {ms(ISSUE_SLSQP_S):.0f}")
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
                      "ipopt_per_iteration_s": ((b["remainder_s"] - min(fixed, b["remainder_s"]))
                                                / max(b["iterations"], 1)),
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
        out.append(f"SLSQP's {ms(sl['wall_s']['median']):.1f} ms: {ms(sl['model_time_s']):.1f} ms in "
                   f"{sl['model_calls']} numpy model evaluations "
                   f"({1e6 * sl['model_time_s'] / max(sl['model_calls'], 1):.0f} us each, "
                   f"finite differences), the rest in SLSQP and SciPy.")
    warm = pc["warm"]
    if not r["aims"]["warm"]["pass"]:
        out.append(f"warm aim: median {ms(warm['wall_s']):.3f} ms > {ms(AIM_WARM_MEDIAN_S):g} ms: set-up "
                   f"{ms(warm['fixed_setup_s']):.3f} ms per call, {warm['iterations']:.0f} iterations at "
                   f"{1e3 * ms(warm['ipopt_per_iteration_s']):.0f} us of IPOPT work each")
    else:
        out.append(f"warm aim met with {ms(AIM_WARM_MEDIAN_S - warm['wall_s']):.2f} ms to spare; of the "
                   f"{ms(warm['wall_s']):.2f} ms, the fixed set-up is "
                   f"{100 * warm['fixed_setup_s'] / warm['wall_s']:.0f} %")
    return out
