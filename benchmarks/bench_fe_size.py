"""Benchmark: the FE sizing at the speed of a design meeting (issue 17), as a user runs it.

Run from the repository (needs the ``bench`` extra, i.e. scipy; ROSS for its estimate)::

    python benchmarks/bench_fe_size.py                    # the report, ~10 minutes with the baseline
    python benchmarks/bench_fe_size.py --no-baseline      # today's code only, ~4 minutes
    python benchmarks/bench_fe_size.py --repeats 1 --json # quicker; the numbers as JSON on stdout

Every figure of the issue, each against its aim and, where it is a command, against the same
command of the baseline checkout (``--baseline-ref``, default 8e4f38e: the last commit before
the speed work, with the same physics), measured in the same run on the same inputs:

1. ``sizer size`` of each shipped layout x set, the whole command in a fresh process
   (verification and the optimum's transient check included): median <= 2 s, none over 5 s, an
   infeasible case's diagnosis <= 3 s;
2. one converging FE NLP solve (IPOPT only, from the solves a sizing makes): cold <= 150 ms,
   warm <= 30 ms;
3. ``sizer whatif`` on the FE rotor: a warm point <= 100 ms (in-process, every point after the
   first); a 200-point sweep <= 30 s (the whole command), its peak memory against a 50-point one;
4. the default ``sizer trade``: <= 15 s;
5. start-up: ``sizer --help`` and ``sizer analyze`` import nothing they do not use, <= 0.3 s
   to the first solve;
6. ``sizer uncertainty ... --samples 100000 -o u.xlsx``, cluster start and workbook included:
   <= 30 s;
7. IPOPT against SciPy SLSQP with finite-difference gradients on the project's own numpy FE
   evaluation (same rows, bounds, parameters and start, both answers re-checked on the layout's
   mesh and the 2x mesh): >= 20 x; and ROSS in SLSQP's loop estimated beside it (one ROSS
   rotor build + critical speeds + unbalance responses per evaluation, times SLSQP's evaluation
   count).

It is a measurement, not a test: the exit code is 0 whichever way the aims go. The commands
run in a temporary copy of the inputs, so nothing is written into the checkout.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BASELINE_REF = "8e4f38e"
LAYOUTS = ("nsa_1hpt", "nsa_2hpt")
SETS = ("baseline", "min_shaft_mass", "transient", "windmill_below")
SWEEP_KEY = "limits.bearing_front_deflection_m"
AIMS = {"size_median_s": 2.0, "size_max_s": 5.0, "infeasible_max_s": 3.0, "cold_solve_s": 0.150,
        "warm_solve_s": 0.030, "warm_point_s": 0.100, "sweep_200_s": 30.0, "trade_s": 15.0, "startup_s": 0.3,
        "uncertainty_s": 30.0, "slsqp_ratio": 20.0}
INPUTS = ("architectures", "constraints", "uncertainty")


# ------------------------------------------------------------------------------ running commands
class Checkout:
    """A sizer to run commands with: today's (this checkout) or the baseline's (a git worktree)."""

    def __init__(self, name: str, source: Path | None):
        self.name, self.source = name, source

    def env(self) -> dict:
        env = dict(os.environ, SIZER_PROGRESS="0", PYTHONDONTWRITEBYTECODE="1")
        env["PYTHONPATH"] = str(self.source or ROOT)
        return env

    def run(self, args, cwd, timeout=1800) -> tuple[float, int, str]:
        """Wall time of ``python -m sizer ARGS`` in a fresh process, its exit code and stdout."""
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "sizer", *args], cwd=cwd, env=self.env(), capture_output=True,
                              text=True, timeout=timeout)
        return time.perf_counter() - t0, proc.returncode, proc.stdout

    def peak_memory_mb(self, args, cwd) -> float:
        """Peak resident memory of ``sizer ARGS`` [MB]."""
        code = ("import resource, sys\nfrom sizer.cli import main\ntry:\n    main(sys.argv[1:])\nexcept SystemExit:\n"
                "    pass\nprint(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, file=sys.stderr)")
        proc = subprocess.run([sys.executable, "-c", code, *args], cwd=cwd, env=self.env(), capture_output=True,
                              text=True)
        return float(proc.stderr.strip().splitlines()[-1])


def baseline_checkout(ref: str, where: Path) -> Checkout | None:
    path = where / "baseline"
    proc = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(path), ref],
                          capture_output=True, text=True)
    if proc.returncode:
        print(f"no baseline: git worktree add {ref} failed: {proc.stderr.strip()}", file=sys.stderr)
        return None
    return Checkout(f"baseline {ref}", path)


def inputs_copy(where: Path, source: Path) -> Path:
    out = where / ("inputs-" + source.name)
    out.mkdir()
    for name in INPUTS:
        shutil.copytree(source / name, out / name)
    return out


def case_args(layout, cset):
    return ["size", f"architectures/{layout}.toml", "-c", f"constraints/{cset}.toml", "--json"]


def bench_size(checkout: Checkout, cwd: Path, repeats: int) -> dict:
    cases = {}
    for cset in SETS:
        for layout in LAYOUTS:
            times, status, objective = [], None, None
            for _ in range(repeats):
                wall, rc, out = checkout.run(case_args(layout, cset), cwd)
                times.append(wall)
                data = json.loads(out)
                status, objective = data["status"], data["objective"]["value"]
            cases[f"{layout} {cset}"] = {"median_s": statistics.median(times), "runs_s": times, "status": status,
                                         "objective": objective}
    medians = [c["median_s"] for c in cases.values()]
    infeasible = [c["median_s"] for c in cases.values() if c["status"] != "optimal"]
    return {"cases": cases, "median_s": statistics.median(medians), "max_s": max(medians),
            "infeasible_max_s": max(infeasible) if infeasible else None}


def bench_commands(checkout: Checkout, cwd: Path, repeats: int, sweep_points: int, samples: int) -> dict:
    out = {"size": bench_size(checkout, cwd, repeats)}
    wall, rc, _ = checkout.run(["trade", "-o", "trade.xlsx"], cwd)
    out["trade_s"] = wall
    out["help_s"] = statistics.median(checkout.run(["--help"], cwd)[0] for _ in range(5))
    out["analyze_s"] = statistics.median(checkout.run(["analyze", "architectures/nsa_2hpt.toml"], cwd)[0]
                                         for _ in range(5))
    sweep = ["whatif", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml", "--vary",
             f"{SWEEP_KEY}=4.6e-3:5.0e-3:{sweep_points}", "-o", "sweep.xlsx"]
    wall, rc, _ = checkout.run(sweep, cwd)
    out["sweep_points"], out["sweep_s"] = sweep_points, wall
    unc = ["uncertainty", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml", "-u", "uncertainty/nsa.toml",
           "--samples", str(samples), "-o", "u.xlsx"]
    wall, rc, _ = checkout.run(unc, cwd)
    out["uncertainty_samples"], out["uncertainty_s"], out["uncertainty_rc"] = samples, wall, rc
    return out


def imports_of(checkout: Checkout, cwd: Path) -> dict:
    """The heavy packages ``sizer --help`` (its parser) and ``sizer analyze`` load."""
    heavy = ("numpy", "casadi", "scipy", "dask", "distributed", "matplotlib", "pandas", "openpyxl", "SALib")
    code = ("import sys\nfrom sizer import cli\n{body}\nprint(','.join(sorted({{m.split('.')[0] for m in sys.modules}}"
            f" & set({heavy!r}))))")
    found = {}
    for name, body in (("help", "cli.build_parser()"),
                       ("analyze", "import io, contextlib\nwith contextlib.redirect_stdout(io.StringIO()):\n"
                                   "    cli.main(['analyze', 'architectures/nsa_2hpt.toml'])")):
        proc = subprocess.run([sys.executable, "-c", code.format(body=body)], cwd=cwd, env=checkout.env(),
                              capture_output=True, text=True)
        found[name] = proc.stdout.strip().splitlines()[-1].split(",") if proc.stdout.strip() else []
    return found


# ------------------------------------------------------------------------------ in this process
def solves_of_sizing(arch, cons) -> tuple[list, object]:
    """Every IPOPT solve of one sizing: (variables, warm, converged, iterations, wall)."""
    from sizer.sizing import fe_problem, size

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
    from sizer import load_architecture
    from sizer.constraints import load_constraints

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
    from sizer import load_architecture
    from sizer.constraints import load_constraints
    from sizer.sizing import fe_problem
    from sizer.studies import parse_vary, whatif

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
    from scipy.optimize import minimize

    from sizer import load_architecture
    from sizer.constraints import load_constraints
    from sizer.sizing import fe_problem, size
    from sizer.sizing.fe_rows import objective_residuals, objective_value
    from sizer.sizing.fe_search import BranchRun
    from sizer.sizing.fe_verify import constraint_results
    from sizer.sizing.variables import resolve_bounds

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
        import contextlib
        import io
        import warnings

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

    import warnings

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


# ------------------------------------------------------------------------------ report
def verdict(value, aim, lower_is_better=True) -> str:
    if value is None:
        return "-"
    return "PASS" if (value <= aim if lower_is_better else value >= aim) else "MISS"


def ratio(now, then) -> str:
    return f"{then / now:6.1f} x quicker than the baseline" if now and then else ""


def report(data) -> str:
    now, base = data["commands"]["today"], data["commands"].get("baseline")
    lines = [f"fbo-sizer FE sizing benchmark, {data['machine']}", ""]
    lines.append("1. sizer size, whole command (median of the runs per case):")
    for name, c in now["size"]["cases"].items():
        b = base["size"]["cases"][name] if base else None
        lines.append(f"   {name:<28} {c['median_s']:6.2f} s  {c['status']:<10}"
                     + (f"  baseline {b['median_s']:6.2f} s ({b['status']})  {ratio(c['median_s'], b['median_s'])}"
                        if b else ""))
    s = now["size"]
    lines.append(f"   median {s['median_s']:.2f} s (aim <= {AIMS['size_median_s']} s) {verdict(s['median_s'], AIMS['size_median_s'])};"
                 f" slowest {s['max_s']:.2f} s (aim <= {AIMS['size_max_s']} s) {verdict(s['max_s'], AIMS['size_max_s'])};"
                 f" slowest infeasible {s['infeasible_max_s']:.2f} s (aim <= {AIMS['infeasible_max_s']} s) "
                 f"{verdict(s['infeasible_max_s'], AIMS['infeasible_max_s'])}"
                 + (f"; baseline median {base['size']['median_s']:.2f} s" if base else ""))
    sv = data["solves"]
    w = data["warm"]
    lines += ["", "2. one converging FE NLP solve (IPOPT's own time):",
              f"   cold: median {1e3 * sv['cold_median_s']:.0f} ms, slowest {1e3 * sv['cold_max_s']:.0f} ms "
              f"(aim <= {1e3 * AIMS['cold_solve_s']:.0f} ms) {verdict(sv['cold_median_s'], AIMS['cold_solve_s'])}",
              f"   warm: median {1e3 * w['warm_solve_median_s']:.1f} ms (aim <= {1e3 * AIMS['warm_solve_s']:.0f} ms) "
              f"{verdict(w['warm_solve_median_s'], AIMS['warm_solve_s'])}",
              "", "3. sizer whatif on the FE rotor:",
              f"   a warm point (the whole size call): median {1e3 * w['warm_point_median_s']:.0f} ms over {w['points']} "
              f"points, the first (cold) {w['first_point_s']:.2f} s (aim <= {1e3 * AIMS['warm_point_s']:.0f} ms) "
              f"{verdict(w['warm_point_median_s'], AIMS['warm_point_s'])}",
              f"   {now['sweep_points']}-point sweep, whole command with its workbook: {now['sweep_s']:.1f} s "
              f"(aim <= {AIMS['sweep_200_s']:.0f} s) {verdict(now['sweep_s'], AIMS['sweep_200_s'])}"
              + (f"; baseline {base['sweep_points']} points {base['sweep_s']:.1f} s, "
                 f"{base['sweep_s'] / base['sweep_points']:.2f} s a point against "
                 f"{now['sweep_s'] / now['sweep_points']:.3f} s" if base else ""),
              f"   peak memory: {data['memory']['points_50_mb']:.0f} MB for 50 points, "
              f"{data['memory']['points_200_mb']:.0f} MB for 200",
              "", f"4. sizer trade (default, workbook written): {now['trade_s']:.1f} s (aim <= {AIMS['trade_s']:.0f} s) "
              f"{verdict(now['trade_s'], AIMS['trade_s'])}" + (f"; baseline {base['trade_s']:.1f} s, "
                                                                 f"{ratio(now['trade_s'], base['trade_s'])}" if base else ""),
              "", f"5. start-up: sizer --help {now['help_s']:.2f} s, sizer analyze {now['analyze_s']:.2f} s in all "
              f"(aim <= {AIMS['startup_s']} s to the first solve) {verdict(now['help_s'], AIMS['startup_s'])}"
              + (f"; baseline --help {base['help_s']:.2f} s, analyze {base['analyze_s']:.2f} s" if base else ""),
              f"   loaded by --help: {', '.join(data['imports']['help']) or 'nothing heavy'}; by analyze: "
              f"{', '.join(data['imports']['analyze'])}",
              "", f"6. sizer uncertainty --samples {now['uncertainty_samples']} -o u.xlsx: {now['uncertainty_s']:.1f} s "
              f"(aim <= {AIMS['uncertainty_s']:.0f} s) {verdict(now['uncertainty_s'], AIMS['uncertainty_s'])}"
              + (f"; baseline {base['uncertainty_s']:.1f} s" if base else "")]
    sl = data["slsqp"]
    lines += ["", f"7. {sl['layout']} under baseline, branch {sl['branch']}, from the layout design:",
              f"   IPOPT (a start as sizer size runs it, verification included): {sl['ipopt_s']:.2f} s, verified "
              f"{sl['ipopt_verified']}; re-checked {json.dumps(sl['ipopt_check'])}",
              f"   SLSQP, finite differences, numpy FE rows: {sl['slsqp_s']:.1f} s, {sl['slsqp_evaluations']} "
              f"evaluations, {sl['slsqp_message']}; re-checked {json.dumps(sl['slsqp_check'])}",
              f"   SLSQP / IPOPT = {sl['ratio']:.1f} x (aim >= {AIMS['slsqp_ratio']:.0f} x) "
              f"{verdict(sl['ratio'], AIMS['slsqp_ratio'], lower_is_better=False)}"]
    ross = sl.get("ross")
    if ross and ross.get("available"):
        lines.append(f"   ROSS {ross['version']} in SLSQP's loop, estimated: {1e3 * ross['per_evaluation_s']:.0f} ms an "
                     f"evaluation ({ross['per_evaluation']}) x {ross['evaluations']} = {ross['estimate_s']:.0f} s, "
                     f"{ross['estimate_s'] / sl['ipopt_s']:.0f} x IPOPT")
    elif ross:
        lines.append(f"   ROSS estimate: {ross['reason']}")
    return "\n".join(lines)


def stage(name, fn, *a, **k):
    """fn(*a, **k), its wall time on stderr (the benchmark takes minutes)."""
    t0 = time.perf_counter()
    out = fn(*a, **k)
    print(f"bench: {name} took {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5, help="runs of each sizer size case (medians reported)")
    ap.add_argument("--baseline-ref", default=BASELINE_REF, help="the git commit the commands are compared with")
    ap.add_argument("--no-baseline", action="store_true", help="today's code only")
    ap.add_argument("--baseline-repeats", type=int, default=1)
    ap.add_argument("--samples", type=int, default=100_000)
    ap.add_argument("--no-ross", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="bench_fe_size_"))
    try:
        today = Checkout("today", None)
        data = {"machine": f"{platform.node()}, {os.cpu_count()} cores, {platform.python_version()}, load "
                           f"{os.getloadavg()[0]:.1f} at the start", "aims": AIMS, "commands": {}}
        cwd = inputs_copy(work, ROOT)
        data["commands"]["today"] = stage("today's commands", bench_commands, today, cwd, args.repeats, 200,
                                          args.samples)
        data["imports"] = imports_of(today, cwd)
        data["memory"] = stage("memory", lambda: {f"points_{n}_mb": today.peak_memory_mb(
            ["whatif", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml", "--vary",
             f"{SWEEP_KEY}=4.6e-3:5.0e-3:{n}", "--json"], cwd) for n in (50, 200)})
        data["solves"] = stage("solves", bench_solves)
        data["warm"] = stage("warm points", bench_warm_points)
        data["slsqp"] = stage("SLSQP and ROSS", bench_slsqp, with_ross=not args.no_ross)
        if not args.no_baseline:
            base = baseline_checkout(args.baseline_ref, work)
            if base is not None:
                data["commands"]["baseline"] = stage("the baseline's commands", bench_commands, base,
                                                     inputs_copy(work, base.source), args.baseline_repeats, 12,
                                                     args.samples)
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base.source)],
                               capture_output=True)
        data["machine"] += f", {os.getloadavg()[0]:.1f} at the end"
        print(json.dumps(data, indent=2, default=float) if args.json else report(data))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
