"""Issue 19's speed aim: ``sizer size`` on the coupled engine takes at most twice its rigid-ground time.

For each layout with a ``[structure]`` in architectures/coupled/ and each constraint set asked, the
whole user command ``sizer size LAYOUT -c SET`` (the coupled sizing, its verification, the optimum's
transient and the real-coordinate re-check) and the same command with ``--engine rigid`` (rigid ground
and the coupled check of its optimum), each in a fresh process on a temporary copy of the inputs, the
two taking turns so that both meet the same machine load. Prints every run, the medians, their ratio
and the aim (ratio <= 2).

    python benchmarks/bench_coupled_size.py [--repeats 5] [--sets baseline,windmill_below]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
from pathlib import Path

from _fe_commands import Checkout, inputs_copy

ROOT = Path(__file__).resolve().parents[1]
AIM_RATIO = 2.0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5, help="runs of each command (default 5)")
    p.add_argument("--sets", default="baseline", help="comma-separated constraint sets (default baseline)")
    p.add_argument("--layouts", default="nsa_1hpt_on_pylon,nsa_2hpt_on_pylon", help="coupled layouts")
    args = p.parse_args(argv)
    today = Checkout("today", None)
    print(f"load average at start: {os.getloadavg()[0]:.2f} (2-core machine)")
    worst = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        cwd = inputs_copy(Path(tmp), ROOT)
        for layout in args.layouts.split(","):
            for cons in args.sets.split(","):
                base = ["size", f"architectures/coupled/{layout}.toml", "-c", f"constraints/{cons}.toml", "--quiet"]
                times = {"coupled": [], "rigid": []}
                for _ in range(args.repeats):
                    for engine in ("coupled", "rigid"):
                        wall, rc, _ = today.run(base + ["--engine", engine], cwd)
                        if rc not in (0, 3):
                            raise SystemExit(f"sizer size {' '.join(base)} --engine {engine}: exit {rc}")
                        times[engine].append(wall)
                med = {k: statistics.median(v) for k, v in times.items()}
                ratio = med["coupled"] / med["rigid"]
                worst = max(worst, ratio)
                runs = "; ".join(f"{k} " + ", ".join(f"{t:.1f}" for t in v) for k, v in times.items())
                print(f"{layout} x {cons}: coupled {med['coupled']:.2f} s, rigid ground {med['rigid']:.2f} s "
                      f"(medians of {args.repeats}), ratio {ratio:.2f} (aim <= {AIM_RATIO:g}: "
                      f"{'met' if ratio <= AIM_RATIO else 'MISSED'}); runs [s]: {runs}")
    print(f"load average at end: {os.getloadavg()[0]:.2f}; largest ratio {worst:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
