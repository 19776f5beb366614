"""Benchmark: the FE sizing at the speed of a design meeting (issue 17), as a user runs it.

Run from the repository (needs the ``bench`` extra, i.e. scipy; ROSS for its estimate)::

    python benchmarks/bench_fe_size.py                    # the report, ~10 minutes with the baseline
    python benchmarks/bench_fe_size.py --no-baseline      # today's code only, ~4 minutes
    python benchmarks/bench_fe_size.py --repeats 1 --json # quicker; the numbers as JSON on stdout
    python benchmarks/bench_fe_size.py --only trade,uncertainty --command-repeats 3 --baseline-ref main
        # two aims only, A/B against another commit: today's and its runs take turns (same load)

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
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _fe_commands import (
    COMMAND_AIMS,
    IN_PROCESS_AIMS,
    ROOT,
    SWEEP_KEY,
    Checkout,
    baseline_checkout,
    bench_commands,
    imports_of,
    inputs_copy,
    merge_runs,
)
from _fe_in_process import bench_slsqp, bench_solves, bench_warm_points

BASELINE_REF = "8e4f38e"
AIMS = {"size_median_s": 2.0, "size_max_s": 5.0, "infeasible_max_s": 3.0, "cold_solve_s": 0.150,
        "warm_solve_s": 0.030, "warm_point_s": 0.100, "sweep_200_s": 30.0, "trade_s": 15.0, "startup_s": 0.3,
        "uncertainty_s": 30.0, "slsqp_ratio": 20.0}


#: the aims --only picks from
AIM_NAMES = COMMAND_AIMS + IN_PROCESS_AIMS


def verdict(value, aim, lower_is_better=True) -> str:
    if value is None:
        return "-"
    return "PASS" if (value <= aim if lower_is_better else value >= aim) else "MISS"


def ratio(now, then) -> str:
    return f"{then / now:6.1f} x quicker than the baseline" if now and then else ""


def _runs(c, key) -> str:
    runs = c.get(f"{key}_runs_s") or []
    return f" (median of {len(runs)}: {', '.join(f'{w:.1f}' for w in runs)})" if len(runs) > 1 else ""


def _cpu_runs(c) -> str:
    runs, loads = c.get("trade_cpu_runs_s") or [], c.get("trade_loads") or []
    shown = ", ".join(f"{x:.1f}" + (f" at load {load:.1f}" if load is not None else "")
                      for x, load in zip(runs, loads or [None] * len(runs)))
    return f" (median of {len(runs)}: {shown})" if len(runs) > 1 else (f" (load {loads[0]:.1f})" if loads else "")


def report(data) -> str:
    now, base = data["commands"]["today"], data["commands"].get("baseline")
    lines = [f"fbo-sizer FE sizing benchmark, {data['machine']}"]
    if "size" in now:
        lines += ["", "1. sizer size, whole command (median of the runs per case):"]
        for name, c in now["size"]["cases"].items():
            b = base["size"]["cases"][name] if base else None
            lines.append(f"   {name:<28} {c['median_s']:6.2f} s  CPU {c['cpu_median_s']:6.2f} s  {c['status']:<10}"
                         + (f"  baseline {b['median_s']:6.2f} s ({b['status']})  {ratio(c['median_s'], b['median_s'])}"
                            if b else ""))
        s = now["size"]
        lines.append(f"   median {s['median_s']:.2f} s (aim <= {AIMS['size_median_s']} s) "
                     f"{verdict(s['median_s'], AIMS['size_median_s'])};"
                     f" slowest {s['max_s']:.2f} s (aim <= {AIMS['size_max_s']} s) "
                     f"{verdict(s['max_s'], AIMS['size_max_s'])};"
                     f" slowest infeasible {s['infeasible_max_s']:.2f} s (aim <= {AIMS['infeasible_max_s']} s) "
                     f"{verdict(s['infeasible_max_s'], AIMS['infeasible_max_s'])}"
                     + (f"; baseline median {base['size']['median_s']:.2f} s" if base else ""))
        lines.append(f"   CPU (user + system): median {s['cpu_median_s']:.2f} s a case, {s['cpu_total_s']:.1f} s for "
                     "the 8" + (f"; baseline median {base['size']['cpu_median_s']:.2f} s, "
                                f"{base['size']['cpu_total_s']:.1f} s" if base else ""))
    if "solves" in data:
        sv = data["solves"]
        w = data["warm"]
        lines += ["", "2. one converging FE NLP solve (IPOPT's own time):",
                  f"   cold: median {1e3 * sv['cold_median_s']:.0f} ms, slowest {1e3 * sv['cold_max_s']:.0f} ms "
                  f"(aim <= {1e3 * AIMS['cold_solve_s']:.0f} ms) {verdict(sv['cold_median_s'], AIMS['cold_solve_s'])}",
                  f"   warm: median {1e3 * w['warm_solve_median_s']:.1f} ms "
                  f"(aim <= {1e3 * AIMS['warm_solve_s']:.0f} ms) "
                  f"{verdict(w['warm_solve_median_s'], AIMS['warm_solve_s'])}",
                  "", "3. sizer whatif on the FE rotor:",
                  f"   a warm point (the whole size call): median {1e3 * w['warm_point_median_s']:.0f} ms over "
                  f"{w['points']} points, the first (cold) {w['first_point_s']:.2f} s "
                  f"(aim <= {1e3 * AIMS['warm_point_s']:.0f} ms) "
                  f"{verdict(w['warm_point_median_s'], AIMS['warm_point_s'])}"]
    if "sweep_s" in now:
        lines += [f"   {now['sweep_points']}-point sweep, whole command with its workbook: {now['sweep_s']:.1f} s "
                  f"(aim <= {AIMS['sweep_200_s']:.0f} s) {verdict(now['sweep_s'], AIMS['sweep_200_s'])}"
                  + (f"; baseline {base['sweep_points']} points {base['sweep_s']:.1f} s, "
                     f"{base['sweep_s'] / base['sweep_points']:.2f} s a point against "
                     f"{now['sweep_s'] / now['sweep_points']:.3f} s" if base else "")]
    if "memory" in data:
        lines += [f"   peak memory: {data['memory']['points_50_mb']:.0f} MB for 50 points, "
                  f"{data['memory']['points_200_mb']:.0f} MB for 200"]
    if "trade_s" in now:
        lines += ["", f"4. sizer trade (default, workbook written): {now['trade_s']:.1f} s{_runs(now, 'trade')} "
                  f"(aim <= {AIMS['trade_s']:.0f} s) {verdict(now['trade_s'], AIMS['trade_s'])}"
                  + (f"; baseline {base['trade_s']:.1f} s{_runs(base, 'trade')}, "
                     f"{ratio(now['trade_s'], base['trade_s'])}" if base else ""),
                  f"   CPU (user + system, its worker processes included): {now['trade_cpu_s']:.1f} s"
                  f"{_cpu_runs(now)}" + (f"; baseline {base['trade_cpu_s']:.1f} s{_cpu_runs(base)}" if base else "")]
    if "help_s" in now:
        lines += ["", f"5. start-up: sizer --help {now['help_s']:.2f} s, sizer analyze {now['analyze_s']:.2f} s in all "
                  f"(aim <= {AIMS['startup_s']} s to the first solve) {verdict(now['help_s'], AIMS['startup_s'])}"
                  + (f"; baseline --help {base['help_s']:.2f} s, analyze {base['analyze_s']:.2f} s" if base else ""),
                  f"   loaded by --help: {', '.join(data['imports']['help']) or 'nothing heavy'}; by analyze: "
                  f"{', '.join(data['imports']['analyze'])}"]
    if "uncertainty_s" in now:
        lines += ["", f"6. sizer uncertainty --samples {now['uncertainty_samples']} -o u.xlsx: "
                  f"{now['uncertainty_s']:.1f} s{_runs(now, 'uncertainty')} (aim <= {AIMS['uncertainty_s']:.0f} s) "
                  f"{verdict(now['uncertainty_s'], AIMS['uncertainty_s'])}"
                  + (f"; baseline {base['uncertainty_s']:.1f} s{_runs(base, 'uncertainty')}" if base else "")]
    if "slsqp" in data:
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
            lines.append(f"   ROSS {ross['version']} in SLSQP's loop, estimated: "
                         f"{1e3 * ross['per_evaluation_s']:.0f} ms an evaluation ({ross['per_evaluation']}) x "
                         f"{ross['evaluations']} = {ross['estimate_s']:.0f} s, "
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
    ap.add_argument("--only", default=",".join(AIM_NAMES),
                    help=f"the aims to measure, comma-separated, of {','.join(AIM_NAMES)} (default all); e.g. "
                         "--only trade,uncertainty")
    ap.add_argument("--command-repeats", type=int, default=1,
                    help="runs of the trade and uncertainty commands, today's and the baseline's taking turns, so "
                         "that both meet the same load (medians reported)")
    ap.add_argument("--baseline-ref", default=BASELINE_REF, help="the git commit the commands are compared with")
    ap.add_argument("--no-baseline", action="store_true", help="today's code only")
    ap.add_argument("--baseline-repeats", type=int, default=1)
    ap.add_argument("--samples", type=int, default=100_000)
    ap.add_argument("--no-ross", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    only = [a.strip() for a in args.only.split(",") if a.strip()]
    unknown = sorted(set(only) - set(AIM_NAMES))
    if unknown:
        ap.error(f"--only: unknown aim(s) {', '.join(unknown)}; choose from {', '.join(AIM_NAMES)}")
    commands = [a for a in COMMAND_AIMS if a in only]
    turns = [a for a in commands if a in ("trade", "uncertainty")]
    once = [a for a in commands if a not in turns]
    work = Path(tempfile.mkdtemp(prefix="bench_fe_size_"))
    try:
        pycache = work / "pycache"
        today = Checkout("today", None, pycache)
        today.compile()
        data = {"machine": f"{platform.node()}, {os.cpu_count()} cores, {platform.python_version()}, load "
                           f"{os.getloadavg()[0]:.1f} at the start", "aims": AIMS, "commands": {}}
        cwd = inputs_copy(work, ROOT)
        base = base_cwd = None
        if not args.no_baseline and commands:
            base = baseline_checkout(args.baseline_ref, work, pycache)
            if base is not None:
                base.compile()
            base_cwd = inputs_copy(work, base.source) if base is not None else None
        runs = {"today": [], "baseline": []}
        if once:
            runs["today"].append(stage("today's commands", bench_commands, today, cwd, args.repeats, 200,
                                       args.samples, once))
            if base is not None:
                runs["baseline"].append(stage("the baseline's commands", bench_commands, base, base_cwd,
                                              args.baseline_repeats, 12, args.samples, once))
        for turn in range(args.command_repeats if turns else 0):
            for name, checkout, where in (("today", today, cwd), ("baseline", base, base_cwd)):
                if checkout is not None:
                    loads = f"load {os.getloadavg()[0]:.1f}"
                    runs[name].append(stage(f"{name}'s {'/'.join(turns)}, run {turn + 1} ({loads})", bench_commands,
                                            checkout, where, 1, 12, args.samples, turns))
        for name, got in runs.items():
            if got:
                data["commands"][name] = merge_runs(got)
        data["commands"].setdefault("today", {})
        if "startup" in only:
            data["imports"] = imports_of(today, cwd)
        if "whatif" in only:
            data["memory"] = stage("memory", lambda: {f"points_{n}_mb": today.peak_memory_mb(
                ["whatif", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml", "--vary",
                 f"{SWEEP_KEY}=4.6e-3:5.0e-3:{n}", "--json"], cwd) for n in (50, 200)})
        if "solves" in only:
            data["solves"] = stage("solves", bench_solves)
            data["warm"] = stage("warm points", bench_warm_points)
        if "slsqp" in only:
            data["slsqp"] = stage("SLSQP and ROSS", bench_slsqp, with_ross=not args.no_ross)
        if base is not None:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base.source)],
                           capture_output=True)
        data["machine"] += f", {os.getloadavg()[0]:.1f} at the end"
        print(json.dumps(data, indent=2, default=float) if args.json else report(data))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
