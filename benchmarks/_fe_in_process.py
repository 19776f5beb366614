"""bench_fe_size.py's measurements in this process: the IPOPT solves of a sizing, a what-if
sweep's warm points, and IPOPT against SLSQP (finite differences) with ROSS estimated beside it."""

from __future__ import annotations

import contextlib
import io
import os
import statistics
import sys
import time
import warnings

import numpy as np
from scipy.optimize import minimize

from _fe_commands import LAYOUTS, ROOT, SWEEP_KEY
from sizer import load_architecture
from sizer.constraints import load_constraints
from sizer.sizing import fe_problem, size
from sizer.sizing.fe_rows import objective_residuals
from sizer.sizing.fe_search import BranchRun
from sizer.sizing.fe_verify import constraint_results
from sizer.sizing.objective import objective_value
from sizer.sizing.variables import resolve_bounds
from sizer.studies import parse_vary, whatif


def solves_of_sizing(arch, cons) -> tuple[list, object]:
    """Every IPOPT solve of one sizing: (variables, warm, converged, iterations, wall)."""
    record = []
    original = fe_problem.FESizingNLP.solve

    def solve(self, x0, lbx, ubx, lbg, ubg, p, lam_x0=None, lam_g0=None):
        raw = original(self, x0, lbx, ubx, lbg, ubg, p, lam_x0, lam_g0)
        record.append((self.nx, lam_x0 is not None, raw.success, raw.iterations, raw.wall_time_s))
        return raw

    fe_problem.FESizingNLP.solve = solve
    try:
        result = size(arch, cons)
    finally:
        fe_problem.FESizingNLP.solve = original
    return record, result


def bench_solves() -> dict:
    cold, per_case = [], {}
    for layout in LAYOUTS:
        for cset in ("baseline", "min_shaft_mass"):
            record, _ = solves_of_sizing(load_architecture(ROOT / f"architectures/{layout}.toml"),
                                         load_constraints(ROOT / f"constraints/{cset}.toml"))
            ok = [r for r in record if r[2] and not r[1]]
            cold += [r[4] for r in ok]
            per_case[f"{layout} {cset}"] = {"solves": len(record), "converged_cold": len(ok),
                                            "median_iterations": statistics.median(r[3] for r in ok) if ok else None}
    return {"cold_median_s": statistics.median(cold), "cold_max_s": max(cold), "cases": per_case}


def bench_warm_points(points: int = 24) -> dict:
    """A what-if sweep in this process: each point's whole ``size`` call and its warm IPOPT solve."""
    arch = load_architecture(ROOT / "architectures/nsa_2hpt.toml")
    cons = load_constraints(ROOT / "constraints/baseline.toml")
    calls, solves = [], []
    original_size, original_solve = whatif.size, fe_problem.FESizingNLP.solve

    def size(*a, **k):
        t0 = time.perf_counter()
        r = original_size(*a, **k)
        calls.append(time.perf_counter() - t0)
        return r

    def solve(self, x0, lbx, ubx, lbg, ubg, p, lam_x0=None, lam_g0=None):
        raw = original_solve(self, x0, lbx, ubx, lbg, ubg, p, lam_x0, lam_g0)
        if lam_x0 is not None:
            solves.append(raw.wall_time_s)
        return raw

    whatif.size, fe_problem.FESizingNLP.solve = size, solve
    try:
        study = whatif.whatif_study(arch, cons, [parse_vary(f"{SWEEP_KEY}=4.6e-3:5.0e-3:{points}", arch)])
    finally:
        whatif.size, fe_problem.FESizingNLP.solve = original_size, original_solve
    return {"points": points, "first_point_s": calls[0], "warm_point_median_s": statistics.median(calls[2:]),
            "warm_solve_median_s": statistics.median(solves), "optimal_points": sum(p.result.optimal
                                                                                     for p in study.points)}


def bench_slsqp(layout="nsa_2hpt", with_ross=True) -> dict:
    """IPOPT (the kept branch's NLP on the layout's mesh, cold from the layout design, as a start
    of ``sizer size`` runs it) against SLSQP on the same rows evaluated by numpy."""
    arch = load_architecture(ROOT / f"architectures/{layout}.toml")
    cons = load_constraints(ROOT / "constraints/baseline.toml")
    kept = size(arch, cons, transient=False)
    params = fe_problem.solve_parameters(arch, cons, None)
    bounds = resolve_bounds(arch.variables("fe"), arch.design("fe"), cons)
    nlp = fe_problem.FESizingNLP(arch, cons, kept.nlp.branch, kept.nlp.damped)
    nlp.solver(False)
    run = BranchRun(nlp, arch, cons, params, bounds)
    state = run._state(arch.design("fe"))
    t0 = time.perf_counter()
    run.cold(nlp.start_point(state), state=state)
    ipopt_s = time.perf_counter() - t0
    ipopt_design = run.best[1] if run.verified else None

    variables, nd, scale = nlp.variables, nlp.nd, nlp.objective_scale
    lbx, ubx, _, _ = nlp.numeric_bounds(bounds)
    count = {"evaluations": 0}
    kept_state = {}

    def state_of(z):
        key = z[:nd].tobytes()
        if key not in kept_state:
            count["evaluations"] += 1
            kept_state.clear()
            design = {v.name: float(z[i]) * nlp.var_scale[i] for i, v in enumerate(variables)}
            kept_state[key] = fe_problem.evaluate_design(arch, variables, design, params, spec=nlp.eval_spec)
        return kept_state[key]

    def ineq(z):
        st = state_of(z)
        g = [float(r) for row in nlp.rows for r in row.residuals(st.ctx)]
        if nlp.peak:
            g += [float(r) for r in objective_residuals(nlp.objective, st.ctx, z[nd], scale)]
        return -np.array(g)

    def objective(z):
        return float(z[nd]) if nlp.peak else objective_value(nlp.objective, state_of(z).ctx) / scale

    start = arch.design("fe")
    z0 = np.array([start[v.name] / nlp.var_scale[i] for i, v in enumerate(variables)]
                  + ([1.0001 * objective_value(nlp.objective, state.ctx) / scale] if nlp.peak else []))
    zb = list(zip(lbx[:nd], ubx[:nd])) + ([(0.0, None)] if nlp.peak else [])
    t0 = time.perf_counter()
    res = minimize(objective, z0, method="SLSQP", bounds=zb, constraints=[{"type": "ineq", "fun": ineq}],
                   options={"maxiter": 500, "ftol": 1e-10})
    slsqp_s = time.perf_counter() - t0
    slsqp_design = {v.name: float(res.x[i]) * nlp.var_scale[i] for i, v in enumerate(variables)}

    def recheck(design):
        """(objective, worst relative violation) on the layout's mesh and on the 2x mesh."""
        if design is None:
            return None
        out = []
        for rotor in (None, arch.rotor.refined(2)):
            st = fe_problem.evaluate_design(arch, variables, design, params, rotor=rotor, spec=nlp.eval_spec)
            rows = constraint_results(nlp, st, params)
            out.append({"objective": objective_value(nlp.objective, st.ctx),
                        "worst_violation_percent": max(0.0, max(-c.margin_percent for c in rows if c.physical))})
        return {"layout_mesh": out[0], "fine_mesh": out[1]}

    out = {"layout": layout, "branch": nlp.branch.label(), "ipopt_s": ipopt_s, "ipopt_verified": bool(run.verified),
           "ipopt_check": recheck(ipopt_design), "slsqp_s": slsqp_s, "slsqp_success": bool(res.success),
           "slsqp_message": str(res.message), "slsqp_iterations": int(res.nit),
           "slsqp_evaluations": count["evaluations"], "slsqp_check": recheck(slsqp_design),
           "ratio": slsqp_s / ipopt_s}
    if with_ross:
        out["ross"] = ross_estimate(arch, count["evaluations"], len(fe_problem.windmill_grid(params)))
    return out


def ross_estimate(arch, evaluations: int, windmill_speeds: int) -> dict:
    """One evaluation in ROSS: the layout's rotor built from ShaftElement/DiskElement/
    BearingElement (the same mesh), its whirl frequencies over 0 .. 2 x redline at 11 speeds
    (``run_campbell``: the critical speeds are where they cross the 1x line) and the unbalance
    response at the windmill grid's speeds and at redline; the time per evaluation, after an
    untimed first one, times SLSQP's count. ``run_critical_speed`` is not used: its Newton search
    ran 266 s on NSA-2HPT and did not converge."""
    try:
        # ROSS's ccp dependency prints its REFPROP notice from C, past sys.stdout: silence the
        # file descriptors too, or --json's stdout is no longer JSON
        sys.stdout.flush()
        saved = os.dup(1), os.dup(2)
        null = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(null, 1)
            os.dup2(null, 2)
            with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()), \
                    warnings.catch_warnings():
                warnings.simplefilter("ignore")
                import ross as rs
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in (null, *saved):
                os.close(fd)
    except Exception as exc:             # noqa: BLE001 - ROSS is optional here
        return {"available": False, "reason": f"ross not importable ({type(exc).__name__}); "
                                              "pip install ross-rotordynamics 'plotly<6'"}
    rotor = arch.rotor
    nodes = rotor.station_nodes()
    omega = float(rotor.operating_speed_rad_s)

    def evaluate():
        shafts = []
        for s in rotor.segments:
            material = rs.Material(name=f"m_{s.name}", rho=float(s.density_kg_per_m3), E=float(s.youngs_modulus_Pa),
                                   Poisson=float(s.poisson_ratio))
            for _ in range(s.elements):
                shafts.append(rs.ShaftElement(L=float(s.length_m) / s.elements, idl=2 * float(s.inner_radius_m),
                                              odl=2 * float(s.outer_radius_m), material=material))
        disks = [rs.DiskElement(n=nodes[d.station], m=float(d.mass_kg), Id=float(d.transverse_inertia_kg_m2),
                                Ip=float(d.polar_inertia_kg_m2)) for d in rotor.disks]
        bearings = [rs.BearingElement(n=nodes[b.station], kxx=float(b.stiffness_N_per_m),
                                      cxx=float(b.damping_Ns_per_m)) for b in rotor.bearings]
        r = rs.Rotor(shafts, disks, bearings)
        r.run_campbell(np.linspace(1.0, 2.0 * omega, 11), frequencies=12)
        r.run_unbalance_response(nodes[rotor.disks[0].station], 1.0, 0.0,
                                 frequency=np.linspace(0.3 * omega, omega, windmill_speeds + 1))

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        evaluate()
        first = time.perf_counter() - t0
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            evaluate()
            times.append(time.perf_counter() - t0)
    per = statistics.median(times)
    return {"available": True, "version": rs.__version__, "first_evaluation_s": first, "per_evaluation_s": per,
            "evaluations": evaluations, "estimate_s": per * evaluations,
            "per_evaluation": f"Rotor build, run_campbell at 11 speeds, run_unbalance_response at "
                              f"{windmill_speeds + 1} speeds"}
