"""Benchmark: ``sizer uncertainty`` throughput, the LocalCluster's speed-up and Dask's overhead.

Run from anywhere::

    python benchmarks/bench_uncertainty.py                 # readable report (about 2 minutes)
    python benchmarks/bench_uncertainty.py --json          # the same numbers as JSON
    python benchmarks/bench_uncertainty.py --samples 20000 # a quicker run

One design (NSA-2HPT's layout) under constraints/baseline.toml with uncertainty/nsa.toml (14
inputs), every quantity and every row of the set, measured in one run:

1. the baseline: the scalar path, one sample at a time (the layout built from its tree, the
   dense evaluation the sizing verifies with, every row's value), per sample;
2. the batched path in this process (a 1000-sample chunk, best of 3 after a warm-up): per
   sample, and the ratio to 1;
   the same with dense eigen-solves instead of the certified Ritz ones (the ratio of the two),
   on the layout's mesh and on one twice as fine (the dense route grows as n^3);
3. ``--samples`` (default 100,000) samples on an embedded LocalCluster of 2 worker processes,
   cluster start-up apart; aim <= 30 s for 100,000 on this 2-core machine;
4. the same samples in one process (serial) and on a 1-worker LocalCluster: the 2-worker
   cluster's speed-up over one process, measured;
5. Dask's overhead per task: 400 empty tasks on the 2-worker cluster (submit to result).

It is a measurement, not a test: the exit code is 0 whichever way the aims go.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sizer._distributed import DaskExecutor, SerialExecutor  # noqa: E402
from sizer.architecture import architecture_from_dict, load_architecture  # noqa: E402
from sizer.constraints import load_constraints  # noqa: E402
from sizer.sizing.fe_problem import EvalSpec, evaluate_design  # noqa: E402
from sizer.uncertainty import load_uncertainty  # noqa: E402
from sizer.uncertainty.evaluate import BatchEvaluator, design_architecture, sample_architecture  # noqa: E402
from sizer.uncertainty.sampling import monte_carlo  # noqa: E402
from sizer.uncertainty.spec import bind  # noqa: E402
from sizer.uncertainty.study import run_uncertainty  # noqa: E402

AIM_100K_S = 30.0
LAYOUT = ROOT / "architectures" / "nsa_2hpt.toml"
CONSTRAINTS = ROOT / "constraints" / "baseline.toml"
UNCERTAINTY = ROOT / "uncertainty" / "nsa.toml"


def _noop(shared, item):
    return None


def scalar_per_sample(evaluator, values, n):
    """The scalar route, one sample at a time: what a loop over the analysis would cost."""
    rows = evaluator.evaluated_rows()
    spec = EvalSpec((), 1 if any(r.needs_damped_mode for r in rows) else 0)
    t = time.perf_counter()
    for i in range(n):
        a, params = sample_architecture(evaluator, values[i])
        state = evaluate_design(a, a.variables("fe"), {}, params, rotor=a.rotor, spec=spec)
        for row in rows:
            row.value(state.ctx)
    return (time.perf_counter() - t) / n


def batched_per_sample(evaluator, values, repeat: int = 3) -> float:
    """Seconds per sample of one 1000-sample chunk, the best of ``repeat`` after a warm-up call of
    the same size (the first call of a size pays for its arrays' first pages)."""
    chunk = values[:1000]
    evaluator(chunk)
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        evaluator(chunk)
        best = min(best, time.perf_counter() - t)
    return best / len(chunk)


def fine_mesh_ratio(arch, cons, spec, values) -> dict:
    """Per sample, certified Ritz and dense eigen-solves on a mesh twice as fine as the layout's."""
    tree = copy.deepcopy(dict(arch.data))
    mesh = {f"shaft_{p}_elements": 2 * arch.rotor.segment(f"shaft_{p}").elements for p in ("a", "b")}
    tree["mesh"] = mesh
    fine = architecture_from_dict(tree, arch.source, validated=True)
    bound = bind(spec, fine, cons)
    out = {"elements": mesh}
    for eigen in ("ritz", "dense"):
        out[f"{eigen}_per_sample_ms"] = 1e3 * batched_per_sample(BatchEvaluator(fine, cons, bound, eigen=eigen), values)
    out["ritz_vs_dense_eigen"] = out["dense_per_sample_ms"] / out["ritz_per_sample_ms"]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--samples", type=int, default=100_000)
    ap.add_argument("--scalar-samples", type=int, default=200)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    arch = load_architecture(LAYOUT)
    cons = load_constraints(CONSTRAINTS)
    spec = load_uncertainty(UNCERTAINTY)
    arch_d = design_architecture(arch, None)
    bound = bind(spec, arch_d, cons)
    ev = BatchEvaluator(arch_d, cons, bound)
    values = monte_carlo(bound, max(args.scalar_samples, 2000), seed=1).values
    ev(values[:50])                                                   # warm-up
    out = {"machine": {"cpus": os.cpu_count(), "python": platform.python_version(), "numpy": np.__version__,
                       "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None},
           "design": "NSA-2HPT layout", "constraints": "baseline", "inputs": len(bound.inputs),
           "rows": len(ev.evaluated_rows()), "quantities": None, "samples": args.samples}
    # 1-2. per sample: scalar vs batched, one process
    scalar = scalar_per_sample(ev, values, args.scalar_samples)
    batched = batched_per_sample(ev, values)
    r = ev(values[:1000])
    dense = batched_per_sample(BatchEvaluator(arch_d, cons, bound, eigen="dense"), values)
    out["fine_mesh"] = fine_mesh_ratio(arch, cons, spec, values[:1000])
    out["quantities"] = len(r.quantities)
    out["dense_eigen_solves"] = r.dense_eigen_solves
    out["batched_dense_eigen_per_sample_ms"] = 1e3 * dense
    out["ritz_vs_dense_eigen"] = dense / batched
    out["scalar_per_sample_ms"] = 1e3 * scalar
    out["batched_per_sample_ms"] = 1e3 * batched
    out["batched_vs_scalar"] = scalar / batched
    # 3-4. the study: serial, 1-worker and 2-worker LocalCluster
    kw = dict(samples=args.samples, seed=1)
    t = time.perf_counter()
    serial = run_uncertainty(arch, cons, spec, executor=SerialExecutor(), evaluator=ev, **kw)
    out["serial_s"] = time.perf_counter() - t
    runs = {}
    for n in (1, 2):
        t = time.perf_counter()
        with DaskExecutor(workers=n) as ex:
            start = time.perf_counter() - t
            t = time.perf_counter()
            res = run_uncertainty(arch, cons, spec, executor=ex, evaluator=ev, **kw)
            runs[n] = {"startup_s": start, "study_s": time.perf_counter() - t,
                       "identical_to_serial": res.to_dict()["quantities"] == serial.to_dict()["quantities"]
                       and res.to_dict()["exceedance"] == serial.to_dict()["exceedance"]}
            if n == 2:
                m = 400
                t = time.perf_counter()
                ex.map(_noop, list(range(m)), shared=ev)
                out["dask_overhead_per_task_ms"] = 1e3 * (time.perf_counter() - t) / m
    out["localcluster"] = runs
    out["speedup_2_workers_vs_serial"] = out["serial_s"] / runs[2]["study_s"]
    out["speedup_2_workers_vs_1_worker"] = runs[1]["study_s"] / runs[2]["study_s"]
    per_100k = runs[2]["study_s"] * 100_000 / args.samples
    out["two_workers_per_100k_s"] = per_100k
    out["aim_100k_s"] = AIM_100K_S
    out["aim_met"] = per_100k <= AIM_100K_S
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"sizer uncertainty benchmark: NSA-2HPT layout design, baseline set, {len(bound.inputs)} inputs, "
          f"{out['quantities']} quantities, {out['rows']} rows; {os.cpu_count()} CPUs, load "
          f"{', '.join(f'{v:.1f}' for v in out['machine']['load_average'] or [])}")
    print(f"  per sample, one process:  scalar path {out['scalar_per_sample_ms']:.2f} ms, batched "
          f"{out['batched_per_sample_ms']:.3f} ms  ({out['batched_vs_scalar']:.1f} x); batched with dense "
          f"eigen-solves {out['batched_dense_eigen_per_sample_ms']:.3f} ms (certified Ritz "
          f"{out['ritz_vs_dense_eigen']:.2f} x faster; {out['dense_eigen_solves']} of its solves went dense)")
    fm = out["fine_mesh"]
    print(f"  mesh twice as fine ({fm['elements']['shaft_a_elements']} + {fm['elements']['shaft_b_elements']} "
          f"elements): certified Ritz {fm['ritz_per_sample_ms']:.3f} ms, dense eigen-solves "
          f"{fm['dense_per_sample_ms']:.3f} ms per sample ({fm['ritz_vs_dense_eigen']:.2f} x)")
    print(f"  {args.samples:,} samples: serial {out['serial_s']:.1f} s; LocalCluster 1 worker "
          f"{runs[1]['study_s']:.1f} s (+{runs[1]['startup_s']:.1f} s start), 2 workers {runs[2]['study_s']:.1f} s "
          f"(+{runs[2]['startup_s']:.1f} s start)")
    print(f"  speed-up of 2 workers: {out['speedup_2_workers_vs_serial']:.2f} x over one process, "
          f"{out['speedup_2_workers_vs_1_worker']:.2f} x over a 1-worker cluster; results identical to serial: "
          f"{runs[1]['identical_to_serial'] and runs[2]['identical_to_serial']}")
    print(f"  100,000 samples on 2 workers: {per_100k:.1f} s (aim <= {AIM_100K_S:.0f} s: "
          f"{'met' if out['aim_met'] else 'MISSED'})")
    print(f"  Dask overhead per task: {out['dask_overhead_per_task_ms']:.2f} ms (400 empty tasks; a 1000-sample "
          f"chunk computes for about {1e3 * 1000 * batched:.0f} ms)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
