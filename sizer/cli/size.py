"""``sizer size``: shaft radii, bearing stiffnesses and span sized with IPOPT (``--robust``: to a
percentile of the uncertain inputs, :mod:`.robust`)."""

from __future__ import annotations

import sys

from .._counts import check_starts
from .common import (
    EXIT_INFEASIBLE,
    EXIT_OK,
    EXIT_SOLVER_FAILED,
    WARNINGS,
    _load_inputs,
    _require_reduced,
    _split_overrides,
    checked_result,
    print_json,
    progress,
    section,
)
from .outputs import report_sizing_outputs, sizing_outputs, write_sizing_outputs
from .robust import add_robust_arguments, check_robust_options_unused, run_robust

# The project's heavier modules (numpy, CasADi, the sizing, studies and reports) are imported inside
# the functions that use them, not at the top: `sizer --help` imports every command module and must
# load neither numpy nor CasADi (tests/test_layering.py::test_help_loads_neither_numpy_nor_casadi).


#: what the rotor stands on in a sizing of a layout with a [structure]
ENGINES = ("coupled", "rigid")


def on_engine(arch, engine: str | None, model: str = "fe", command: str = "size"):
    """The layout as the sizing takes it: on its casing and mounts (``coupled``, the default for a
    layout with a [structure] on the FE model) or on rigid ground. A structure the complex form cannot
    take (cross-coupled supports, a massless housing, a beam casing; for the transient and the
    uncertainty, supports per direction): with ``--engine coupled`` one line, exit 2,
    naming the part; by default rigid ground, said in one note on stderr."""
    from ..errors import InputError
    from ..inputs.coupled import NotIsotropic

    if arch.structure is None:
        if engine == "coupled":
            raise InputError(arch.source, "--engine", "coupled", "needs a [structure] table in the layout (the "
                             "casing and its mounts); this layout stands on rigid ground", has_value=True)
        return arch
    if engine == "rigid" or model != "fe":
        return arch
    try:
        coupled = arch.on_structure()
    except NotIsotropic as exc:
        if engine == "coupled":
            raise InputError(arch.source, "structure", allowed=f"the coupled sizing takes a rigid casing, springs "
                             f"without cross-coupling and housings with mass; {exc}: use --engine rigid (the optimum "
                             "is then checked on the real-coordinate model)", has_value=False) from None
        print(f"sizer {command}: note: {arch.source}: on rigid ground ({exc}; the coupled form takes a rigid casing, "
              "springs without cross-coupling and housings with mass)"
              + ("; the optimum is checked on the real-coordinate model" if command == "size" else ""), file=sys.stderr)
        return arch
    if command in ("transient", "uncertainty") and coupled.rotor.forward_backward:
        why = f"its supports are given per direction, and sizer {command} takes isotropic ones on the coupled engine"
        if engine == "coupled":
            raise InputError(arch.source, "structure", allowed=f"{why}: use --engine rigid", has_value=False)
        print(f"sizer {command}: note: {arch.source}: on rigid ground ({why})", file=sys.stderr)
        return arch
    return coupled


def register(subparsers, parents) -> None:
    head = section()
    head.add_argument("architecture", help="layout file (architectures/*.toml); its design is the start")
    head.add_argument("-c", "--constraints", required=True, help="constraint file (constraints/*.toml)")
    head.add_argument("--set", action="append", metavar="KEY=VALUE",
                      help="override a constraint-file (or layout) key by its dotted path, e.g. "
                           "limits.mount_front_N=250e3 or bearings.front_stiffness_N_per_m=2e8; repeatable")
    tail = section()
    tail.add_argument("--starts", type=int, default=4, metavar="N",
                      help="multistart: the layout design plus N-1 space-filling points (default 4)")
    tail.add_argument("--engine", choices=ENGINES, default=None,
                      help="on a layout with a [structure]: 'coupled' (default) sizes the rotor on its casing, "
                           "mounts and pylon, the mount stiffnesses with it; 'rigid' on rigid ground with the "
                           "free-body mount loads, then checks the optimum on the coupled engine")
    tail.add_argument("--json", action="store_true", help="one JSON object on stdout (SI, signed)")
    tail.add_argument("-o", "--output", metavar="DESIGN.xlsx", help="also write the sizing's workbook (Summary, "
                                                                    "Constraints, Design, Campbell, Response, Inputs)")
    tail.add_argument("--plots", metavar="DIR", help="write <layout>_<set>_<kind>.png here: the Campbell diagram, "
                                                     "response, mode shapes and bending moment of the optimum, and "
                                                     "the rotor drawn at the layout and at the optimum")
    p = subparsers.add_parser("size", help="size shaft radii, bearing stiffnesses and dampers, and the span, with "
                                           "IPOPT",
                              description="Exit codes: 0 optimal, 1 solver failure (with --robust: also a limit "
                                          "that misses its target in the independent check), 2 bad input, 3 "
                                          "infeasible, 130 interrupted (no output changed).",
                              parents=[head, parents.model, tail, *add_robust_arguments(parents), parents.quiet,
                                       parents.no_warnings])
    p.set_defaults(func=run)


def run(args) -> int:
    from ..analysis.coupled_check import coupled_check
    from ..reports.text import sizing_report
    from ..sizing import check_inputs, size

    check_starts(args.starts)
    outputs = sizing_outputs(args)          # the output paths, checked before any work
    cons_over, arch_over = _split_overrides(args.set)
    arch, cons = _load_inputs(args, arch_over, cons_over)
    model = args.model
    if model == "reduced":
        _require_reduced(arch)
    arch = on_engine(arch, args.engine, model)
    if args.robust is not None or args.uncertainty:
        if arch.coupled and arch.rotor.forward_backward:
            from ..errors import InputError  # here, as in on_engine: only on this path
            raise InputError(arch.source, "structure", allowed="supports given per direction: --robust and -u take "
                             "isotropic ones on the coupled engine; use --engine rigid", has_value=False)
        return run_robust(args, arch, cons, outputs)
    check_robust_options_unused(args)
    check_inputs(arch, cons, model)
    WARNINGS.flush()
    bar = progress(args, "sizing")
    result = size(arch, cons, starts=args.starts, model=model, progress=lambda fraction: bar(fraction, 1))
    bar(1, 1, item=f"{arch.name} under '{cons.name}': {result.status}")
    coupled = coupled_check(arch, result)      # the optimum on its casing, mounts and pylon: information
    data = checked_result({**result.to_dict(), "coupled_check": coupled}, [arch])
    written = write_sizing_outputs(result, arch, cons, outputs)
    if args.json:
        print_json(data)
    else:
        print(sizing_report(result, coupled))
    report_sizing_outputs(written, args.json)
    if coupled is not None and coupled["misses"]:
        used = "the coupled engine" if arch.coupled else "rigid ground"
        print(f"sizer size: warning: the coupled engine check of the optimum misses {', '.join(coupled['misses'])} "
              f"(the sizing used {used}; see coupled_check)", file=sys.stderr)
    return {"optimal": EXIT_OK, "infeasible": EXIT_INFEASIBLE}.get(result.status, EXIT_SOLVER_FAILED)
