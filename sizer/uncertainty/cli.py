"""The command-line side of the uncertainty studies: ``sizer uncertainty`` and the robust options
of ``sizer size`` (kept here so that :mod:`sizer.cli` only registers them)."""

from __future__ import annotations

import math
import sys

from ..errors import InputError


def add_executor_arguments(p, default_note="default: an embedded Dask LocalCluster"):
    g = p.add_mutually_exclusive_group()
    g.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on an existing Dask cluster, e.g. tcp://10.0.0.5:8786 (dask scheduler / dask worker)")
    g.add_argument("--workers", type=int, default=None, metavar="N",
                   help=f"processes of the embedded Dask LocalCluster ({default_note})")
    g.add_argument("--serial", action="store_true", help="evaluate in this process, no Dask")


def add_uncertainty_parser(sub):
    p = sub.add_parser("uncertainty", help="Monte-Carlo percentiles, exceedance probabilities and global "
                                           "sensitivities of one design under uncertain inputs",
                       description="Exit codes: 0 done, 2 bad input, 130 interrupted (no output changed).")
    p.add_argument("architecture", help="layout file (architectures/*.toml)")
    p.add_argument("-c", "--constraints", required=True, help="constraint file: the limits whose exceedance is "
                                                              "estimated")
    p.add_argument("-u", "--uncertainty", required=True, metavar="UNC.toml",
                   help="uncertainty file (uncertainty/*.toml): the distribution of each uncertain key")
    p.add_argument("--design", metavar="RESULT.json", help="the design of a sizer size --json result (default: "
                                                           "the layout's)")
    p.add_argument("--design-from-other-layout", action="store_true",
                   help="apply a --design sized for another layout (its variables must be this layout's exactly)")
    p.add_argument("--samples", type=int, default=1000, metavar="N", help="Monte-Carlo samples (default 1000); "
                   "with --sobol the base N of Saltelli's design (rounded up to a power of two)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (default 0)")
    p.add_argument("--sobol", action="store_true", help="Saltelli's design and Sobol indices (SALib), N (d + 2) "
                                                        "evaluations; otherwise rank correlations")
    p.add_argument("--chunk", type=int, default=None, metavar="N", help="samples per task (default 1000)")
    p.add_argument("--transient-samples", type=int, default=0, metavar="K",
                   help="with [transient.limits] in the set: simulate the blade-off event on the first K samples "
                        f"(about a second each; default 0: those limits are not evaluated; at most {TRANSIENT_SAMPLES_MAX})")
    p.add_argument("--windmill-speeds", type=int, default=None, metavar="N",
                   help="windmill maxima and limits over N equally spaced band speeds as well as the sizing's "
                        f"{5} (61 = sizer analyze's grid; {WINDMILL_SPEEDS_MIN}-{WINDMILL_SPEEDS_MAX}; default: the "
                        "sizing's speeds only, the quickest)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a key, as for sizer size")
    add_executor_arguments(p, "default: an embedded Dask LocalCluster when there is more than one chunk, one "
                              "process per core up to 4")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout (SI)")
    p.add_argument("-o", "--output", metavar="OUT.xlsx", help="also write a workbook")
    p.set_defaults(func=cmd_uncertainty)
    return p


def add_robust_arguments(p):
    p.add_argument("-u", "--uncertainty", metavar="UNC.toml", help="with --robust: the uncertain inputs")
    p.add_argument("--robust", metavar="Pxx", help="robust sizing: the xx-th percentile of every constrained "
                                                   "quantity within its limit (e.g. P95); needs -u")
    p.add_argument("--check-samples", type=int, default=None, metavar="N",
                   help="samples of the independent Monte-Carlo check of a robust optimum (default 4000; the "
                        "sampled-quantile calibration draws 4 x as many)")
    p.add_argument("--check-transient-samples", type=int, default=None, metavar="K",
                   help="with [transient.limits]: the check simulates the blade-off event on K of its samples "
                        "(those limits get no backoff; default 0: not checked)")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="seed of that check (default 0; the "
                                                                        "calibration draws seed S + 1)")
    add_executor_arguments(p, "for the robust check; default: a LocalCluster when the check has more than one "
                              "chunk")


def check_executor_arguments(args) -> None:
    """--scheduler / --workers refused before any work (nothing is started here)."""
    from .._distributed import DaskExecutor

    DaskExecutor.check_arguments(getattr(args, "scheduler", None), getattr(args, "workers", None))


#: the options of sizer size that belong to robust sizing (unset: None, or False for --serial)
ROBUST_OPTIONS = ("--check-samples", "--check-transient-samples", "--seed", "--scheduler", "--workers", "--serial")


def check_robust_options_unused(args) -> None:
    """sizer size without --robust: a robust-sizing option given anyway is refused, not ignored."""
    for flag in ROBUST_OPTIONS:
        value = getattr(args, flag[2:].replace("-", "_"), None)
        if value is not None and value is not False:
            raise InputError(flag, flag[2:], value, "belongs to robust sizing (-u UNC.toml --robust Pxx); a "
                             "deterministic sizer size runs in this process and draws no samples")


def executor_for(args, n_items: int):
    from .._distributed import DaskExecutor, SerialExecutor

    check_executor_arguments(args)
    if getattr(args, "scheduler", None):
        return DaskExecutor(scheduler=args.scheduler)
    if getattr(args, "serial", False):
        return SerialExecutor()
    workers = getattr(args, "workers", None)
    if workers is not None:
        return DaskExecutor(workers=workers)
    return SerialExecutor() if n_items <= 1 else DaskExecutor()


def provenance(arch, cons, spec, extra=None) -> dict:
    import importlib.metadata as md

    from ..studies.trade import provenance as base

    info = base([arch], [cons], extra or {})
    for pkg in ("dask", "distributed", "SALib", "scipy"):
        try:
            info[pkg] = md.version(pkg)
        except md.PackageNotFoundError:       # pragma: no cover
            info[pkg] = "not installed"
    info["inputs"].append({"kind": "uncertainty", "name": spec.name, "file": spec.source, "sha256": spec.sha256})
    return info


def finite_json(obj):
    """The object with every non-finite float replaced by None (JSON has no NaN or Inf)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_json(v) for v in obj]
    if hasattr(obj, "item") and not isinstance(obj, (str, bytes)):
        try:
            return finite_json(obj.item())
        except (TypeError, ValueError):
            return obj
    return obj


#: --windmill-speeds range: at least the band's ends and middle; each speed is a banded solve per sample
WINDMILL_SPEEDS_MIN, WINDMILL_SPEEDS_MAX = 3, 241
#: --transient-samples cap: a simulation takes about a second
TRANSIENT_SAMPLES_MAX = 100_000


def cmd_uncertainty(args) -> int:
    from ..architecture import load_architecture
    from ..cli import (
        EXIT_OK,
        WARNINGS,
        Progress,
        _check_output,
        _split_overrides,
        load_design,
        print_json,
    )
    from ..constraints import load_constraints
    from ..reports.uncertainty_text import uncertainty_report
    from .evaluate import DEFAULT_CHUNK
    from .sampling import next_power_of_two
    from .spec import load_uncertainty
    from .study import check_samples, check_seed, run_uncertainty

    out = (_check_output(args.output, [args.architecture, args.constraints, args.uncertainty, args.design])
           if args.output else None)
    check_samples(args.samples)
    check_seed(args.seed)
    check_executor_arguments(args)
    chunk = args.chunk if args.chunk is not None else DEFAULT_CHUNK
    if chunk < 1:
        raise InputError("--chunk", "chunk", chunk, "a whole number >= 1")
    if args.windmill_speeds is not None and not WINDMILL_SPEEDS_MIN <= args.windmill_speeds <= WINDMILL_SPEEDS_MAX:
        raise InputError("--windmill-speeds", "windmill-speeds", args.windmill_speeds,
                         f"a whole number from {WINDMILL_SPEEDS_MIN} to {WINDMILL_SPEEDS_MAX}")
    if isinstance(args.transient_samples, bool) or not 0 <= args.transient_samples <= TRANSIENT_SAMPLES_MAX:
        raise InputError("--transient-samples", "transient-samples", args.transient_samples,
                         f"a whole number from 0 to {TRANSIENT_SAMPLES_MAX:,}")
    cons_over, arch_over = _split_overrides(args.set)
    arch = load_architecture(args.architecture, arch_over)
    cons = load_constraints(args.constraints, cons_over)
    spec = load_uncertainty(args.uncertainty)
    design = load_design(args.design, arch, args.design_from_other_layout) if args.design else None
    from .study import prepare

    arch_d, bound = prepare(arch, cons, spec, design)      # every input error before any work
    WARNINGS.note(arch, cons, bound)
    total = next_power_of_two(args.samples) * (len(bound.inputs) + 2) if args.sobol else args.samples
    executor = executor_for(args, math.ceil(total / chunk))
    from .evaluate import BatchEvaluator

    evaluator = BatchEvaluator(arch_d, cons, bound, windmill_speeds=args.windmill_speeds)
    WARNINGS.flush()
    with executor:
        result = run_uncertainty(arch, cons, spec, design=design, samples=args.samples, seed=args.seed,
                                 sobol=args.sobol, executor=executor, chunk=chunk,
                                 progress=Progress("uncertainty", quiet=args.quiet), design_source=args.design, evaluator=evaluator,
                                 transient_samples=args.transient_samples)
    if out is not None:
        from ..reports.excel.uncertainty import write_uncertainty_workbook

        write_uncertainty_workbook(result, out, arch, cons, provenance(
            arch, cons, spec, {"seed": args.seed, "samples": args.samples, "workers": result.executor,
                               "windmill_speeds": args.windmill_speeds or "the sizing's",
                               "transient_samples": args.transient_samples}))
    if args.json:
        print_json(finite_json(result.to_dict()))
    else:
        print(uncertainty_report(result, out))
    return EXIT_OK


def cmd_size_robust(args, arch, cons, outputs=None) -> int:
    """``sizer size ... -u UNC.toml --robust Pxx``; ``outputs``: its workbook and figures
    (:func:`sizer.cli.sizing_outputs`), written as for a deterministic sizing."""
    from ..cli import (
        EXIT_INFEASIBLE,
        EXIT_OK,
        EXIT_SOLVER_FAILED,
        WARNINGS,
        Progress,
        print_json,
        report_sizing_outputs,
        write_sizing_outputs,
    )
    from ..reports.text import sizing_report
    from ..reports.uncertainty_text import robust_report
    from .evaluate import DEFAULT_CHUNK
    from .robust import DEFAULT_CHECK_SAMPLES, parse_percentile, robust_size
    from .spec import load_uncertainty
    from .study import check_samples, check_seed, prepare

    if not args.uncertainty:
        raise InputError("--robust", "robust", args.robust, "needs the uncertain inputs: -u UNC.toml")
    if args.robust is None:
        raise InputError("-u", "uncertainty", args.uncertainty, "sizer size takes -u with --robust Pxx (for "
                         "percentiles of a given design: sizer uncertainty)")
    if args.model != "fe":
        raise InputError("--model", "model", args.model, "robust sizing runs on the FE rotor: --model fe")
    p = parse_percentile(args.robust)
    n = args.check_samples if args.check_samples is not None else DEFAULT_CHECK_SAMPLES
    check_samples(n, "--check-samples")
    seed = check_seed(args.seed if args.seed is not None else 0)
    check_executor_arguments(args)
    k = args.check_transient_samples if args.check_transient_samples is not None else 0
    if isinstance(k, bool) or not 0 <= k <= min(n, TRANSIENT_SAMPLES_MAX):
        raise InputError("--check-transient-samples", "check-transient-samples", k,
                         f"a whole number from 0 to the check's samples ({n:,})")
    spec = load_uncertainty(args.uncertainty)
    _, bound = prepare(arch, cons, spec)            # every input error before any work
    WARNINGS.note(bound)
    executor = executor_for(args, math.ceil(n / DEFAULT_CHUNK))
    WARNINGS.flush()
    with executor:
        robust = robust_size(arch, cons, spec, p, starts=args.starts, check_samples=n, seed=seed,
                             executor=executor, progress=Progress("robust check", quiet=args.quiet), transient_samples=k,
                             log=(lambda m: print(m, file=sys.stderr)) if not args.json else None)
    result = robust.sizing
    written = write_sizing_outputs(result, arch, cons, outputs) if outputs else []
    if args.json:
        obj = result.to_dict()
        obj["robust"] = robust.to_dict()
        print_json(finite_json(obj))
    else:
        print(sizing_report(result))
        print(robust_report(robust))
    report_sizing_outputs(written, args.json)
    if result.status == "infeasible":
        return EXIT_INFEASIBLE
    if result.status != "optimal" or not robust.passed:
        return EXIT_SOLVER_FAILED
    return EXIT_OK
