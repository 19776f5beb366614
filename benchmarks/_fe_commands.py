"""bench_fe_size.py's commands: ``python -m sizer ...`` of this checkout or of the baseline's (a
git worktree), each in a fresh process on a temporary copy of the inputs."""

from __future__ import annotations

import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LAYOUTS = ("nsa_1hpt", "nsa_2hpt")
SETS = ("baseline", "min_shaft_mass", "transient", "windmill_below")
SWEEP_KEY = "limits.bearing_front_deflection_m"
INPUTS = ("architectures", "constraints", "uncertainty")


class Checkout:
    """A sizer to run commands with: today's (this checkout) or the baseline's (a git worktree)."""

    def __init__(self, name: str, source: Path | None, pycache: Path | None = None):
        self.name, self.source = name, source
        #: where Python keeps this checkout's bytecode (outside the checkout), as an installed sizer
        #: has it; None: none kept, every run compiles the modules it loads (about 0.15 s a process)
        self.pycache = pycache
        #: the CPU time (user + system) of the last :meth:`run`, its worker processes included [s]
        self.last_cpu_s = None

    def env(self) -> dict:
        env = dict(os.environ, SIZER_PROGRESS="0")
        if self.pycache is None:
            env["PYTHONDONTWRITEBYTECODE"] = "1"
        else:
            env.pop("PYTHONDONTWRITEBYTECODE", None)
            env["PYTHONPYCACHEPREFIX"] = str(self.pycache)
        env["PYTHONPATH"] = str(self.source or ROOT)
        return env

    def compile(self) -> None:
        """The checkout's modules compiled into :attr:`pycache` before any timed run."""
        if self.pycache is not None:
            subprocess.run([sys.executable, "-m", "compileall", "-q", str((self.source or ROOT) / "sizer")],
                           env=self.env(), capture_output=True)

    def run(self, args, cwd, timeout=1800) -> tuple[float, int, str]:
        """Wall time of ``python -m sizer ARGS`` in a fresh process, its exit code and stdout; its CPU
        time in :attr:`last_cpu_s` (on a shared machine the CPU time tells two codes apart better
        than the wall time)."""
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "sizer", *args], cwd=cwd, env=self.env(), capture_output=True,
                              text=True, timeout=timeout)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        self.last_cpu_s = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        return wall, proc.returncode, proc.stdout

    def peak_memory_mb(self, args, cwd) -> float:
        """Peak resident memory of ``sizer ARGS`` [MB]."""
        code = ("import resource, sys\nfrom sizer.cli import main\ntry:\n    main(sys.argv[1:])\nexcept SystemExit:\n"
                "    pass\nprint(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, file=sys.stderr)")
        proc = subprocess.run([sys.executable, "-c", code, *args], cwd=cwd, env=self.env(), capture_output=True,
                              text=True)
        return float(proc.stderr.strip().splitlines()[-1])


def baseline_checkout(ref: str, where: Path, pycache: Path | None = None) -> Checkout | None:
    path = where / "baseline"
    proc = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(path), ref],
                          capture_output=True, text=True)
    if proc.returncode:
        print(f"no baseline: git worktree add {ref} failed: {proc.stderr.strip()}", file=sys.stderr)
        return None
    return Checkout(f"baseline {ref}", path, pycache)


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
            times, cpu, status, objective = [], [], None, None
            for _ in range(repeats):
                wall, rc, out = checkout.run(case_args(layout, cset), cwd)
                times.append(wall)
                cpu.append(checkout.last_cpu_s)
                data = json.loads(out)
                status, objective = data["status"], data["objective"]["value"]
            cases[f"{layout} {cset}"] = {"median_s": statistics.median(times), "runs_s": times,
                                         "cpu_median_s": statistics.median(cpu), "cpu_runs_s": cpu, "status": status,
                                         "objective": objective}
    medians = [c["median_s"] for c in cases.values()]
    infeasible = [c["median_s"] for c in cases.values() if c["status"] != "optimal"]
    return {"cases": cases, "median_s": statistics.median(medians), "max_s": max(medians),
            "infeasible_max_s": max(infeasible) if infeasible else None,
            "cpu_median_s": statistics.median(c["cpu_median_s"] for c in cases.values()),
            "cpu_total_s": sum(c["cpu_median_s"] for c in cases.values())}


#: the aims bench_fe_size.py --only can pick; the first four are commands of both checkouts
COMMAND_AIMS = ("size", "trade", "startup", "whatif", "uncertainty")
IN_PROCESS_AIMS = ("solves", "slsqp")


def bench_commands(checkout: Checkout, cwd: Path, repeats: int, sweep_points: int, samples: int,
                   only=COMMAND_AIMS) -> dict:
    """The user commands of ``only`` (see COMMAND_AIMS), each in a fresh process."""
    out = {}
    if "size" in only:
        out["size"] = bench_size(checkout, cwd, repeats)
    if "trade" in only:
        load = os.getloadavg()[0]
        wall, rc, _ = checkout.run(["trade", "-o", "trade.xlsx"], cwd)
        out["trade_s"], out["trade_runs_s"] = wall, [wall]
        cpu = checkout.last_cpu_s
        out["trade_cpu_s"], out["trade_cpu_runs_s"], out["trade_loads"] = cpu, [cpu], [load]
    if "startup" in only:
        out["help_s"] = statistics.median(checkout.run(["--help"], cwd)[0] for _ in range(5))
        out["analyze_s"] = statistics.median(checkout.run(["analyze", "architectures/nsa_2hpt.toml"], cwd)[0]
                                             for _ in range(5))
    if "whatif" in only:
        sweep = ["whatif", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml", "--vary",
                 f"{SWEEP_KEY}=4.6e-3:5.0e-3:{sweep_points}", "-o", "sweep.xlsx"]
        wall, rc, _ = checkout.run(sweep, cwd)
        out["sweep_points"], out["sweep_s"] = sweep_points, wall
    if "uncertainty" in only:
        unc = ["uncertainty", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml", "-u",
               "uncertainty/nsa.toml", "--samples", str(samples), "-o", "u.xlsx"]
        wall, rc, _ = checkout.run(unc, cwd)
        out["uncertainty_samples"], out["uncertainty_s"], out["uncertainty_rc"] = samples, wall, rc
        out["uncertainty_runs_s"] = [wall]
    return out


def merge_runs(runs: list[dict]) -> dict:
    """One checkout's runs of bench_commands as one: each figure from the first run that measured it;
    the trade and uncertainty commands' wall times of every run listed, their median reported."""
    out = {}
    for r in runs:
        out.update({k: v for k, v in r.items() if k not in out})
    for key in ("trade", "uncertainty"):
        walls = [w for r in runs for w in r.get(f"{key}_runs_s", ())]
        if walls:
            out[f"{key}_runs_s"], out[f"{key}_s"] = walls, statistics.median(walls)
    cpus = [c for r in runs for c in r.get("trade_cpu_runs_s", ())]
    if cpus:
        out["trade_cpu_runs_s"], out["trade_cpu_s"] = cpus, statistics.median(cpus)
        out["trade_loads"] = [x for r in runs for x in r.get("trade_loads", ())]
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
