"""Benchmark: the blade-off transient (``sizer transient``) on the FE rotor.

Run from the repository's root::

    python benchmarks/bench_transient.py            # readable report
    python benchmarks/bench_transient.py --json     # the same numbers as JSON

Measured in one run (medians of 3 after a warm-up):

1. the 15 s release-to-windmill event of NSA-1HPT and NSA-2HPT (layout damping, the layout's
   fuse, exponential run-down with tau = 3 s to the windmill speed) with the exponential
   integrator; aim <= 2 s each; reported also with the convergence run that ``sizer transient``
   adds by default (twice the modes, half the step: about 3 x the event's own time);
2. the baseline, measured in the same run: CasADi's CVODES on the same reduced equations over
   the first 2 s of a fuse-free run-down, against the exponential integrator on the same 2 s;
   the ratio is the speed-up of the exponential scheme.

It is a measurement, not a test: the exit code is 0 whichever way the aims go.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sizer import load_architecture  # noqa: E402
from sizer.transient import event_from_constraints, simulate  # noqa: E402
from sizer.transient.event import SpeedProfile, TransientEvent  # noqa: E402

AIM_S = 2.0


def _median_time(fn, repeats=3):
    fn()                                  # warm-up (imports, CasADi function builds)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    out = {"aim_s": AIM_S, "layouts": {}}
    for name in ("nsa_1hpt", "nsa_2hpt"):
        arch = load_architecture(ROOT / "architectures" / f"{name}.toml")
        event = event_from_constraints(arch, None, duration_s=15.0)
        plain = _median_time(lambda: simulate(arch, event=event, check_convergence=False))
        checked = _median_time(lambda: simulate(arch, event=event, check_convergence=True))
        sim = simulate(arch, event=event, check_convergence=False)
        short = TransientEvent(SpeedProfile("exponential", event.profile.initial_rad_s, event.profile.final_rad_s,
                                            event.profile.time_constant_s), 2.0, 0.0, fuse=False)
        expo = _median_time(lambda: simulate(arch, event=short, check_convergence=False), repeats=1)
        cvodes = _median_time(lambda: simulate(arch, event=short, integrator="cvodes", check_convergence=False),
                              repeats=1)
        out["layouts"][arch.name] = {
            "event_15s_s": plain, "event_15s_with_convergence_run_s": checked, "coordinates": sim.modes,
            "steps": int(round(15.0 / sim.step_s)), "aim_met": bool(plain <= AIM_S),
            "run_down_2s_exponential_s": expo, "run_down_2s_cvodes_s": cvodes, "speedup_vs_cvodes": cvodes / expo}
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"blade-off transient benchmark (aim: a 15 s event <= {AIM_S:g} s)")
    for name, r in out["layouts"].items():
        print(f"  {name}: 15 s event {r['event_15s_s']:.2f} s ({r['coordinates']} coordinates, {r['steps']} steps)  "
              f"[{'aim met' if r['aim_met'] else 'AIM MISSED'}]; with the convergence run "
              f"{r['event_15s_with_convergence_run_s']:.2f} s")
        print(f"      2 s run-down: exponential {r['run_down_2s_exponential_s']:.2f} s, CVODES "
              f"{r['run_down_2s_cvodes_s']:.2f} s: {r['speedup_vs_cvodes']:.0f} x faster")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
