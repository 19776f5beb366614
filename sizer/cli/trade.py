"""``sizer trade``: every layout under every constraint set, sized and written to a workbook."""

from __future__ import annotations

import argparse
import sys

from .._counts import check_starts
from .common import EXIT_OK, WARNINGS, _check_output, _load_inputs, checked_result, print_json, progress, section

# The project's heavier modules (numpy, CasADi, the sizing, studies and reports) are imported inside
# the functions that use them, not at the top: `sizer --help` imports every command module and must
# load neither numpy nor CasADi (tests/test_layering.py::test_help_loads_neither_numpy_nor_casadi).


def register(subparsers, parents) -> None:
    head = section()
    head.add_argument("architectures", nargs="*", help="layout files (default: architectures/nsa_1hpt.toml and "
                                                       "nsa_2hpt.toml)")
    head.add_argument("-c", "--constraints", action="append", metavar="CONS.toml",
                      help="constraint file; repeatable (default: every constraints/*.toml)")
    head.add_argument("-o", "--output", default="outputs/trade_study.xlsx", help="workbook path "
                                                                                  "(default outputs/trade_study.xlsx)")
    tail = section()
    tail.add_argument("--starts", type=int, default=4, metavar="N", help="multistart per case (default 4)")
    tail.add_argument("--no-reduced", action="store_true",
                      help="with --model fe, skip sizing each case on the reduced model for comparison")
    tail.add_argument("--embed-plots", action="store_true", help="add a Plots sheet with the matplotlib figures")
    tail.add_argument("--json", action="store_true", help='print {"cases": [one sizer size --json object per case]}')
    tail.add_argument("--scheduler", metavar="ADDRESS", help="run the cases on an existing Dask cluster, e.g. "
                                                             "tcp://10.0.0.5:8786 (one task per constraint set)")
    p = subparsers.add_parser("trade", help="trade study: every layout under every constraint set, to Excel",
                              description="With no files: the shipped NSA-1HPT and NSA-2HPT layouts under every "
                                          "constraint set in ./constraints, written to outputs/trade_study.xlsx. "
                                          "Exit codes: 0 every case ran (an infeasible or failed case is a result "
                                          "of the study, counted on the closing line), 2 bad input, 130 "
                                          "interrupted.",
                              parents=[head, parents.model, tail, parents.quiet, parents.no_warnings])
    p.set_defaults(func=run)


#: the name a layout with a [structure] carries in the trade when it is sized on rigid ground
RIGID_SUFFIX = " (rigid ground)"


def both_engines(layouts: list, model: str) -> list:
    """The trade's layouts: one with a [structure] twice on the FE model, on rigid ground (named
    with :data:`RIGID_SUFFIX`) and on the coupled engine (its own name)."""
    from dataclasses import replace

    from .size import on_engine

    out = []
    for arch in layouts:
        coupled = on_engine(arch, None, model, command="trade")
        # a layout without a [structure], on the reduced model, or one the coupled form cannot take (its
        # note says why): once, on rigid ground
        out += [replace(arch, name=arch.name + RIGID_SUFFIX), coupled] if coupled.coupled else [arch]
    return out


def engine_pairs(layouts: list, study) -> list:
    """:func:`~sizer.analysis.coupled_check.rigid_and_coupled` of every layout x set sized both ways."""
    from ..analysis.coupled_check import rigid_and_coupled

    coupled = {a.name: a for a in layouts if a.coupled}
    out = []
    for case in study.cases:
        if case.architecture in coupled:
            rigid = study.case(case.architecture + RIGID_SUFFIX, case.constraint_set)
            out.append(rigid_and_coupled(coupled[case.architecture], rigid, case))
    return out


def run(args) -> int:
    from ..studies import default_inputs, trade_study

    check_starts(args.starts)
    default_layouts, default_sets = (None, None)
    if not args.architectures or not args.constraints:
        default_layouts, default_sets = default_inputs()
    layout_paths = args.architectures or default_layouts
    set_paths = args.constraints or default_sets
    out = _check_output(args.output, [*layout_paths, *set_paths])
    layouts = both_engines([_load_inputs(argparse.Namespace(command="trade", architecture=p))[0]
                            for p in layout_paths], args.model)
    sets = [_load_inputs(argparse.Namespace(command="trade", architecture=layout_paths[0], constraints=p))[1]
            for p in set_paths]
    from .._distributed import cluster_or_none
    from ..studies.trade import check_case

    for cons in sets:
        for arch in layouts:
            check_case(arch, cons, args.model)
    WARNINGS.flush()
    from ..reports.excel.trade import case_figures, write_trade_workbook

    if args.scheduler is None:
        # matplotlib and the drawing loaded once here, before the study forks its processes, instead
        # of by each of them for its first case's figures (0.7 s of CPU each)
        from ..reports import _mpl, rotor_drawing  # noqa: F401

    with cluster_or_none(args.scheduler) as executor:
        # each case's drawing and Campbell solves made by the process that sized it (case_figures)
        study = trade_study(layouts, sets, starts=args.starts, progress=progress(args, "trade study"),
                            model=args.model, compare_reduced=not args.no_reduced, executor=executor,
                            case_extras=case_figures)

    data = study.to_dict()
    from ..analysis.coupled_check import coupled_check

    # each case as sizer size --json has it: a layout with a [structure] gets its optimum's coupled check
    by_name = {a.name: a for a in layouts}
    for case, entry in zip(study.cases, data["cases"]):
        entry["coupled_check"] = coupled_check(by_name[case.architecture], case)
    for entry in data.get("reduced", ()):
        entry["coupled_check"] = None       # the reduced model's answer: no coupled check
    data = checked_result(data, layouts)
    pairs = engine_pairs(layouts, study)
    write_trade_workbook(study, out, embed_plots=args.embed_plots, rigid_and_coupled=pairs)
    from ..reports.text import study_outcome, trade_report

    if pairs:
        data["rigid_and_coupled"] = pairs
    if args.json:
        print_json(data)
        print(f"Workbook: {out}\n{study_outcome(study.cases)}", file=sys.stderr)     # stdout holds the JSON alone
    else:
        print(trade_report(study, out))
        if pairs:
            from ..reports.text_coupled import rigid_and_coupled_report

            print("\n" + rigid_and_coupled_report(pairs))
    # a study that ran every case succeeded: an infeasible or failed case is one of its results
    return EXIT_OK
