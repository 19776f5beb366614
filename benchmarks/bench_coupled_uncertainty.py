"""Issue 19's speed aim for the Monte-Carlo study on the coupled engine: ``sizer uncertainty`` of a
layout with a ``[structure]`` within twice the rigid-ground study's time.

The whole user command, each run in a fresh process on a temporary copy of the inputs, the commands
taking turns so that they meet the same machine load:

* today, coupled: ``sizer uncertainty architectures/coupled/nsa_2hpt_on_pylon.toml -c
  constraints/baseline.toml -u uncertainty/nsa_on_pylon.toml --samples N`` (18 inputs);
* the baseline checkout (``--baseline-ref``, default 61fc869: the dense coupled batch, before the
  casing's DOFs became the border of the block-tridiagonal solves), the same command;
* today, rigid ground: ``sizer uncertainty architectures/nsa_2hpt.toml ... -u uncertainty/nsa.toml``
  (14 inputs), the reference the aim is relative to.

Prints every run, the medians, milliseconds a sample, today's coupled time against the baseline's
and against rigid ground (aim <= 2), and the 100,000-sample estimate. A measurement, not a test:
exit 0 whichever way the aim goes.

    python benchmarks/bench_coupled_uncertainty.py [--samples 20000] [--repeats 3] [--no-baseline]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import tempfile
from pathlib import Path

from _fe_commands import Checkout, baseline_checkout, inputs_copy

ROOT = Path(__file__).resolve().parents[1]
AIM_RATIO = 2.0
COUPLED = ["uncertainty", "architectures/coupled/nsa_2hpt_on_pylon.toml", "-c", "constraints/baseline.toml",
           "-u", "uncertainty/nsa_on_pylon.toml", "--quiet"]
RIGID = ["uncertainty", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml",
         "-u", "uncertainty/nsa.toml", "--quiet"]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--samples", type=int, default=20000, help="Monte-Carlo samples per run (default 20000)")
    p.add_argument("--repeats", type=int, default=3, help="runs of each command (default 3)")
    p.add_argument("--baseline-ref", default="61fc869", help="git ref of the baseline checkout")
    p.add_argument("--no-baseline", action="store_true", help="today's code only")
    args = p.parse_args(argv)
    print(f"load average at start: {os.getloadavg()[0]:.2f} (2-core machine); {args.samples:,} samples a run")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        today = Checkout("today", None)
        base = None if args.no_baseline else baseline_checkout(args.baseline_ref, tmp)
        try:
            commands = {"today coupled": (today, COUPLED), "today rigid ground": (today, RIGID)}
            if base is not None:
                commands[f"{base.name} coupled"] = (base, COUPLED)
            checkouts = {c.name: c for c, _ in commands.values()}
            cwd = {name: inputs_copy(tmp, c.source or ROOT) for name, c in checkouts.items()}
            times = {name: [] for name in commands}
            for _ in range(args.repeats):
                for name, (checkout, command) in commands.items():
                    wall, rc, _ = checkout.run(command + ["--samples", str(args.samples)], cwd[checkout.name])
                    if rc != 0:
                        raise SystemExit(f"{name}: sizer {' '.join(command)}: exit {rc}")
                    times[name].append(wall)
        finally:
            if base is not None:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base.source)],
                               capture_output=True)
    med = {name: statistics.median(v) for name, v in times.items()}
    for name, v in times.items():
        print(f"{name}: median {med[name]:.2f} s, {1e3 * med[name] / args.samples:.2f} ms a sample "
              f"(runs {', '.join(f'{t:.1f}' for t in v)} s)")
    ratio = med["today coupled"] / med["today rigid ground"]
    print(f"coupled / rigid ground: {ratio:.2f} (aim <= {AIM_RATIO:g}: {'met' if ratio <= AIM_RATIO else 'MISSED'})")
    for name in med:
        if name.endswith("coupled") and not name.startswith("today"):
            print(f"{name} / today coupled: {med[name] / med['today coupled']:.1f} x")
    per_sample = (med["today coupled"]) / args.samples
    print(f"100,000 coupled samples estimated at {1e5 * per_sample:.0f} s (start-up counted per sample: an upper "
          f"estimate); load average at end: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
