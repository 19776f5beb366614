"""``sizer transient``: the blade-off event simulated in time (release, fuse, run-down, windmilling)."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import InputError
from .common import (
    EXIT_INFEASIBLE,
    EXIT_OK,
    WARNINGS,
    _check_output,
    _load_inputs,
    _plot_paths,
    _split_overrides,
    checked_result,
    print_json,
    section,
)
from .design_file import load_design

# The project's heavier modules (numpy, CasADi, the sizing, studies and reports) are imported inside
# the functions that use them, not at the top: `sizer --help` imports every command module and must
# load neither numpy nor CasADi (tests/test_layering.py::test_help_loads_neither_numpy_nor_casadi).


def register(subparsers, parents) -> None:
    head = section()
    head.add_argument("architecture", help="layout file")
    head.add_argument("-c", "--constraints", help="constraint file: its [transient] table sets the event and limits")
    head.add_argument("--design", metavar="RESULT.json", help="the design of a sizer size --json result")
    middle = section()
    middle.add_argument("--duration", type=float, metavar="S", help="simulated seconds (default 15, or the set's)")
    middle.add_argument("--constant-speed", action="store_true",
                        help="stay at redline with the fuse already broken (the sudden-release case)")
    tail = section()
    tail.add_argument("--no-check", action="store_true", help="skip the convergence re-run (twice the modes, half "
                                                               "the step)")
    tail.add_argument("--json", action="store_true", help="peaks, steady_redline, crossing peaks and a decimated "
                                                          "history as JSON")
    tail.add_argument("--plots", metavar="DIR", help="write <layout>_transient.png here")
    tail.add_argument("-o", "--output", metavar="OUT.xlsx", help="also write a workbook (Transient, Inputs)")
    p = subparsers.add_parser("transient", help="simulate the blade-off event: release, fuse, run-down, windmilling",
                              description="Exit codes: 0 done, 2 bad input, 3 a [transient.limits] peak exceeded.",
                              parents=[head, parents.other_layout, middle, parents.overrides, tail,
                                       parents.no_warnings])
    p.set_defaults(func=run)


def run(args) -> int:
    from ..design import apply_design
    from ..reports.text import transient_report
    from ..transient import event_from_constraints, simulate
    from ..transient.event import speed_table_path

    inputs = [args.architecture, args.constraints, args.design]
    out = _check_output(args.output, inputs) if args.output else None
    png = (_plot_paths(args.plots, Path(args.architecture).stem, ("transient",), inputs)["transient"] if args.plots
           else None)
    cons_over, arch_over = _split_overrides(args.set)
    arch, cons = _load_inputs(args, arch_over, cons_over)
    from .size import on_engine

    arch = on_engine(arch, None, command="transient")     # a layout with a [structure]: on its casing and mounts
    if cons is None and cons_over:
        raise InputError("--set", next(iter(cons_over)), allowed="a constraint-file key needs -c CONS.toml",
                         has_value=False)
    rotor = arch.rotor
    if args.design:
        rotor = apply_design(rotor, arch.variables("fe"),
                             load_design(args.design, arch, args.design_from_other_layout))
    if args.duration is not None and not 0 < args.duration <= 600:
        raise InputError("--duration", "duration", args.duration, "seconds, > 0 and <= 600")
    table = speed_table_path(cons)
    if table is not None:           # the run-down table is an input too: never the output
        if args.output:
            _check_output(args.output, inputs + [table])
        if args.plots:
            _plot_paths(args.plots, Path(args.architecture).stem, ("transient",), inputs + [table])
    event = event_from_constraints(arch, cons, constant_speed=args.constant_speed, duration_s=args.duration)
    WARNINGS.flush()
    result = simulate(arch, rotor=rotor, event=event, check_convergence=not args.no_check)
    flags = _transient_flags(arch, rotor, result)
    data = result.to_dict()
    data["flags"] = [f.to_dict() for f in flags]
    data = checked_result(data, [arch])
    if png is not None:
        from ..reports.plots import plot_transient

        plot_transient(result, png)
        print(f"plots: {png}", file=sys.stderr)
    if out is not None:
        from ..reports.excel.transient import write_transient_workbook
        from ..studies.trade import provenance

        write_transient_workbook(result, out, arch, cons, provenance([arch], [cons] if cons else []))
    if args.json:
        print_json(data)
        if out is not None:
            print(f"Workbook: {out}", file=sys.stderr)     # stdout holds the JSON alone
    else:
        print(transient_report(result, flags))
        if out is not None:
            print(f"\nWorkbook: {out}")
    exceeded = [k for k, v in event.limits.items() if k in result.peaks and result.peaks[k]["value"] > v * (1 + 1e-9)]
    return EXIT_INFEASIBLE if exceeded else EXIT_OK


def _transient_flags(arch, rotor, result) -> list:
    """The resonances behind a simulated event's peaks: an undamped critical its run-down crosses,
    a peak while crossing a critical (with the critical's damping from the rotor's analysis)."""
    from ..analysis import analyze_fe
    from ..analysis.flags import design_flags

    analysis = analyze_fe(arch, rotor=rotor, windmill_speed_rad_s=result.event.profile.final_rad_s)
    peaks = {"peaks": result.peaks, "crossing_peaks": result.crossing_peaks, "steady_redline": result.steady_redline}
    return [f for f in design_flags(analysis, peaks) if any(a.startswith("transient.") for a in f.applies_to)]
