"""``sizer uncertainty``: Monte-Carlo percentiles, exceedance probabilities and sensitivities of one
design under uncertain inputs."""

from __future__ import annotations

import math

from .._counts import WINDMILL_GRID
from ..errors import InputError
from .common import (
    EXIT_OK,
    WARNINGS,
    _check_output,
    _split_overrides,
    check_executor_arguments,
    executor_for,
    finite_json,
    print_json,
    progress,
    section,
)
from .design_file import load_design

# The project's heavier modules (numpy, CasADi, the sizing, studies and reports) are imported inside
# the functions that use them, not at the top: `sizer --help` imports every command module and must
# load neither numpy nor CasADi (tests/test_layering.py::test_help_loads_neither_numpy_nor_casadi).

#: --windmill-speeds range: at least the band's ends and middle; each speed is a banded solve per sample
WINDMILL_SPEEDS_MIN, WINDMILL_SPEEDS_MAX = 3, 241

#: --transient-samples cap: a simulation takes about a second
TRANSIENT_SAMPLES_MAX = 100_000



def register(subparsers, parents) -> None:
    head = section()
    head.add_argument("architecture", help="layout file (architectures/*.toml)")
    head.add_argument("-c", "--constraints", required=True, help="constraint file: the limits whose exceedance is "
                                                                 "estimated")
    head.add_argument("-u", "--uncertainty", required=True, metavar="UNC.toml",
                      help="uncertainty file (uncertainty/*.toml): the distribution of each uncertain key")
    head.add_argument("--design", metavar="RESULT.json", help="the design of a sizer size --json result (default: "
                                                              "the layout's)")
    middle = section()
    middle.add_argument("--samples", type=int, default=1000, metavar="N", help="Monte-Carlo samples (default 1000); "
                        "with --sobol the base N of Saltelli's design (rounded up to a power of two)")
    middle.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (default 0)")
    middle.add_argument("--sobol", action="store_true", help="Saltelli's design and Sobol indices (SALib), N (d + 2) "
                                                             "evaluations; otherwise rank correlations")
    middle.add_argument("--chunk", type=int, default=None, metavar="N", help="samples per task (default 1000)")
    middle.add_argument("--transient-samples", type=int, default=0, metavar="K",
                        help="with [transient.limits] in the set: simulate the blade-off event on the first K "
                             "samples (about a second each; default 0: those limits are not evaluated; at most "
                             f"{TRANSIENT_SAMPLES_MAX})")
    middle.add_argument("--windmill-speeds", type=int, default=None, metavar="N",
                        help="windmill maxima and limits over N equally spaced band speeds as well as the sizing's "
                             f"{WINDMILL_GRID} (61 = sizer analyze's grid; {WINDMILL_SPEEDS_MIN}-"
                             f"{WINDMILL_SPEEDS_MAX}; default: the sizing's speeds only, the quickest)")
    tail = section()
    tail.add_argument("--json", action="store_true", help="one JSON object on stdout (SI)")
    tail.add_argument("-o", "--output", metavar="OUT.xlsx", help="also write a workbook")
    p = subparsers.add_parser("uncertainty", help="Monte-Carlo percentiles, exceedance probabilities and global "
                                                  "sensitivities of one design under uncertain inputs",
                              description="Exit codes: 0 done, 2 bad input, 130 interrupted (no output changed).",
                              parents=[head, parents.other_layout, middle, parents.overrides,
                                       parents.executor("default: an embedded Dask LocalCluster when there is more "
                                                        "than one chunk, one process per core up to 4"),
                                       tail, parents.quiet, parents.no_warnings])
    p.set_defaults(func=run)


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


def run(args) -> int:
    from ..architecture import load_architecture
    from ..constraints import load_constraints
    from ..reports.uncertainty_text import uncertainty_report
    from ..uncertainty.evaluate import DEFAULT_CHUNK
    from ..uncertainty.sampling import next_power_of_two
    from ..uncertainty.spec import load_uncertainty
    from ..uncertainty.study import check_samples, check_seed, run_uncertainty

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
    from .size import on_engine

    # a layout with a [structure] is studied on the coupled engine, as sizer size sizes it
    arch = on_engine(load_architecture(args.architecture, arch_over), None, command="uncertainty")
    cons = load_constraints(args.constraints, cons_over)
    spec = load_uncertainty(args.uncertainty)
    design = load_design(args.design, arch, args.design_from_other_layout) if args.design else None
    from ..uncertainty.study import prepare

    arch_d, bound = prepare(arch, cons, spec, design)      # every input error before any work
    WARNINGS.note(arch, cons, bound)
    total = next_power_of_two(args.samples) * (len(bound.inputs) + 2) if args.sobol else args.samples
    executor = executor_for(args, math.ceil(total / chunk))
    from ..uncertainty.evaluate import BatchEvaluator

    evaluator = BatchEvaluator(arch_d, cons, bound, windmill_speeds=args.windmill_speeds)
    WARNINGS.flush()
    with executor:
        result = run_uncertainty(arch, cons, spec, design=design, samples=args.samples, seed=args.seed,
                                 sobol=args.sobol, executor=executor, chunk=chunk,
                                 progress=progress(args, "uncertainty"), design_source=args.design,
                                 evaluator=evaluator, transient_samples=args.transient_samples)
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
