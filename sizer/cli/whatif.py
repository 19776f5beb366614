"""``sizer whatif``: a constraint or layout key swept (or a grid of two), each point warm-started."""

from __future__ import annotations

import sys

from .._counts import check_workers
from ..errors import InputError
from .common import (
    EXIT_OK,
    WARNINGS,
    _check_output,
    _load_inputs,
    _require_reduced,
    _split_overrides,
    checked_result,
    print_json,
    progress,
    section,
)
from .size import ENGINES, on_engine

# The project's heavier modules (numpy, CasADi, the sizing, studies and reports) are imported inside
# the functions that use them, not at the top: `sizer --help` imports every command module and must
# load neither numpy nor CasADi (tests/test_layering.py::test_help_loads_neither_numpy_nor_casadi).


def register(subparsers, parents) -> None:
    head = section()
    head.add_argument("architecture", help="layout file")
    head.add_argument("-c", "--constraints", required=True, help="constraint file")
    head.add_argument("--vary", action="append", metavar="KEY=START:STOP:N",
                      help="key to sweep (a --set path or a layout key), N >= 2 points; give two for a grid")
    head.add_argument("--set", action="append", metavar="KEY=VALUE", help="fixed override, as for sizer size")
    head.add_argument("-o", "--output", metavar="PATH.xlsx", help="also write a workbook")
    tail = section()
    tail.add_argument("--engine", choices=ENGINES, default=None,
                      help="on a layout with a [structure]: 'coupled' (default) sizes every point on its casing, "
                           "mounts and pylon; 'rigid' on rigid ground with the free-body mount loads")
    tail.add_argument("--workers", type=int, default=1, metavar="N", help="processes to run the points in")
    tail.add_argument("--json", action="store_true", help='print {"varied": [...], "points": [...]}')
    tail.add_argument("--scheduler", metavar="ADDRESS", help="run the blocks of points on an existing Dask cluster, "
                                                             "e.g. tcp://10.0.0.5:8786 (a block per worker)")
    p = subparsers.add_parser("whatif", help="sweep a constraint or layout key (or a grid of two) with warm starts",
                              parents=[head, parents.model, tail, parents.quiet, parents.no_warnings])
    p.set_defaults(func=run)


def run(args) -> int:
    from ..studies import parse_vary, whatif_study

    out = _check_output(args.output, [args.architecture, args.constraints]) if args.output else None
    if not args.vary:
        raise InputError("--vary", allowed="give at least one --vary KEY=START:STOP:N", has_value=False)
    if len(args.vary) > 2:
        raise InputError("--vary", allowed="at most two --vary keys (a grid)", has_value=False)
    check_workers(args.workers)
    cons_over, arch_over = _split_overrides(args.set)
    arch, cons = _load_inputs(args, arch_over, cons_over)
    axes = [parse_vary(v, arch) for v in args.vary]
    if args.model == "reduced":
        _require_reduced(arch)
    arch = on_engine(arch, args.engine, args.model, command="whatif")
    from .._distributed import cluster_or_none
    from ..studies.whatif import check_sweep

    check_sweep(arch, cons, axes, args.model, args.workers)
    WARNINGS.note(*axes)
    WARNINGS.flush()

    with cluster_or_none(args.scheduler) as executor:
        study = whatif_study(arch, cons, axes, workers=args.workers, progress=progress(args, "what-if"),
                             model=args.model, executor=executor)
    data = checked_result(study.to_dict(), [arch])
    if out is not None:
        from ..reports.excel import write_whatif_workbook

        write_whatif_workbook(study, out)
    if args.json:
        print_json(data)
        if out is not None:
            print(f"Workbook: {out}", file=sys.stderr)     # stdout holds the JSON alone
    else:
        from ..reports.text import whatif_report

        print(whatif_report(study, out))
    return EXIT_OK
