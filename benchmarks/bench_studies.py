"""End-to-end timing of the study commands, as a user runs them.

Measures, in one run and on this machine:

1. ``sizer trade`` (the README's main job: both NSA layouts under every shipped
   constraint set, workbook written), wall time including Python start-up;
2. a 200-point ``sizer whatif`` sweep with a workbook, wall time including start-up;
3. one ``sizer size`` end to end, and the start-up alone (``python -c "import sizer.cli"``),
   so the sweep's cost per point is printed as a ratio to one ``sizer size``.

Aims (issue 4): the default trade study under 5 s and a 200-point sweep under 3 s,
end to end. The exit code is 0 either way: this is a measurement, not a test.

    python benchmarks/bench_studies.py [--repeats N] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SWEEP = "limits.bearing_front_deflection_m=4.6e-3:3.0e-3:200"


def _run(args, cwd=ROOT) -> float:
    env = dict(os.environ, SIZER_PROGRESS="0")
    t0 = time.perf_counter()
    proc = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if proc.returncode not in (0,):
        raise SystemExit(f"command failed ({proc.returncode}): {' '.join(args)}\n{proc.stderr}")
    return elapsed


def _median(fn, repeats):
    times = [fn() for _ in range(repeats)]
    return statistics.median(times), min(times), max(times)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=3, help="runs per command (median reported)")
    ap.add_argument("--json", action="store_true", help="print the numbers as JSON")
    args = ap.parse_args(argv)
    py = sys.executable
    sizer = [py, "-m", "sizer.cli"]
    with tempfile.TemporaryDirectory() as tmp:
        startup = _median(lambda: _run([py, "-c", "import sizer.cli"]), args.repeats)
        size_one = _median(lambda: _run(sizer + ["size", "architectures/nsa_2hpt.toml", "-c",
                                                 "constraints/baseline.toml"]), args.repeats)
        trade = _median(lambda: _run(sizer + ["trade", "-o", str(Path(tmp) / "trade.xlsx")]), args.repeats)
        sweep = _median(lambda: _run(sizer + ["whatif", "architectures/nsa_2hpt.toml", "-c",
                                              "constraints/baseline.toml", "--vary", SWEEP, "-o",
                                              str(Path(tmp) / "whatif.xlsx")]), args.repeats)
        sweep_json = _median(lambda: _run(sizer + ["whatif", "architectures/nsa_2hpt.toml", "-c",
                                                   "constraints/baseline.toml", "--vary", SWEEP, "--json"]),
                             args.repeats)

    per_point = (sweep[0] - startup[0]) / 200.0
    one_size_work = size_one[0] - startup[0]
    result = {
        "startup_s": startup[0],
        "size_one_end_to_end_s": size_one[0],
        "trade_end_to_end_s": trade[0],
        "whatif_200_end_to_end_s": sweep[0],
        "whatif_200_json_only_end_to_end_s": sweep_json[0],
        "whatif_per_point_s": per_point,
        "whatif_point_to_size_ratio": per_point / one_size_work if one_size_work > 0 else None,
        "aims": {"trade_under_5_s": trade[0] < 5.0, "whatif_200_under_3_s": sweep[0] < 3.0},
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print("fbo-sizer study benchmark (end to end, subprocesses, medians of "
          f"{args.repeats} runs; this machine: {os.cpu_count()} CPUs)")
    print(f"  Python start-up + import sizer.cli         {startup[0]:6.2f} s  (min {startup[1]:.2f}, max {startup[2]:.2f})")
    print(f"  sizer size (NSA-2HPT, baseline, 4 starts)  {size_one[0]:6.2f} s  (work after start-up "
          f"{one_size_work * 1e3:.0f} ms)")
    print(f"  sizer trade (default, 6 cases, workbook)   {trade[0]:6.2f} s  (min {trade[1]:.2f}, max {trade[2]:.2f})")
    print(f"  sizer whatif, 200 points + workbook        {sweep[0]:6.2f} s  (min {sweep[1]:.2f}, max {sweep[2]:.2f})")
    print(f"  sizer whatif, 200 points, --json only      {sweep_json[0]:6.2f} s")
    print(f"  per sweep point (after start-up)           {per_point * 1e3:6.2f} ms = "
          f"{result['whatif_point_to_size_ratio']:.3f} x one sizer size's work "
          f"(warm starts: one IPOPT call per point instead of four cold starts)")
    print()
    print(f"  [{'PASS' if result['aims']['trade_under_5_s'] else 'MISS'}] default trade study under 5 s: "
          f"{trade[0]:.2f} s")
    print(f"  [{'PASS' if result['aims']['whatif_200_under_3_s'] else 'MISS'}] 200-point sweep under 3 s: "
          f"{sweep[0]:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
