"""``sizer analyze``: one layout (or a sized design) analysed at its FBO speed."""

from __future__ import annotations

import sys
from pathlib import Path

from .._counts import check_ceiling
from ..errors import InputError
from .common import EXIT_OK, WARNINGS, _load_inputs, _plot_paths, _require_reduced, checked_result, print_json, section
from .design_file import load_design

# The project's heavier modules (numpy, CasADi, the sizing, studies and reports) are imported inside
# the functions that use them, not at the top: `sizer --help` imports every command module and must
# load neither numpy nor CasADi (tests/test_layering.py::test_help_loads_neither_numpy_nor_casadi).


def register(subparsers, parents) -> None:
    own = section()
    own.add_argument("architecture", help="layout file (architectures/*.toml)")
    own.add_argument("--model", choices=("fe", "reduced"), default=None,
                     help="fe: the finite-element rotor (default); reduced: the thesis's 4-DoF model")
    own.add_argument("--convention", choices=("corrected", "thesis"), default=None,
                     help="reduced model only (and selects it): corrected = the physics of section 2 (default), "
                          "thesis = the choices of the MATLAB listings that reproduce Tables 3-12")
    own.add_argument("--ceiling", type=float, default=None, metavar="X",
                     help="FE: search critical speeds up to X times the FBO speed (default 2)")
    own.add_argument("--json", action="store_true", help="one JSON object on stdout (SI, signed)")
    own.add_argument("--plots", metavar="DIR", help="write the Campbell and unbalance-response PNGs here (FE: also "
                                                     "the mode shapes, the bending moment along the shaft and the "
                                                     "rotor drawn to scale)")
    own.add_argument("--design", metavar="RESULT.json", help="FE: analyse the design of a sizer size --json result "
                                                             "(default: the layout's)")
    p = subparsers.add_parser("analyze", help="analyse one engine layout at its FBO speed",
                              parents=[own, parents.other_layout, parents.no_warnings])
    p.set_defaults(func=run)


def _model_choice(args) -> str:
    """--model, with --convention alone selecting the reduced model (the thesis's)."""
    model = getattr(args, "model", None)
    convention = getattr(args, "convention", None)
    if model is None:
        return "reduced" if convention is not None else "fe"
    if model == "fe" and convention is not None:
        raise InputError("--convention", "convention", convention,
                         "a convention belongs to the reduced model; use it with --model reduced (or alone)")
    return model


def run(args) -> int:
    from ..analysis import analyze
    from ..reports.text import analysis_report, fe_analysis_report

    model = _model_choice(args)
    if args.design and model == "reduced":
        raise InputError("--design", "design", args.design, "a sized design is analysed on the FE rotor, whose "
                         "design variables (dampers among them) a sizer size --json result holds; leave out "
                         "--model reduced / --convention")
    if args.design_from_other_layout and not args.design:
        raise InputError("--design-from-other-layout", allowed="applies to a --design file; give --design "
                         "RESULT.json", has_value=False)
    kinds = ("campbell", "response") + (("modes", "bending_moment", "rotor") if model == "fe" else ())
    inputs = [args.architecture, args.design]
    paths = _plot_paths(args.plots, Path(args.architecture).stem, kinds, inputs) if args.plots else None
    arch, _ = _load_inputs(args)
    if model == "reduced":
        _require_reduced(arch)
        WARNINGS.flush()
        result = analyze(arch, args.convention or "corrected", model="reduced")
    else:
        from ..design import apply_design

        ceiling = None
        if args.ceiling is not None:
            ceiling = check_ceiling(args.ceiling) * float(arch.rotor.operating_speed_rad_s)
        rotor = arch.rotor
        if args.design:
            rotor = apply_design(rotor, arch.variables("fe"),
                                 load_design(args.design, arch, args.design_from_other_layout))
        WARNINGS.flush()
        result = analyze(arch, model="fe", ceiling_rad_s=ceiling, rotor=rotor)
    data = result.to_dict()
    if model == "fe":
        data["flags"] = [f.to_dict() for f in result.flags()]
        data["design"] = arch.design("fe", result.rotor)
        data["design_source"] = args.design
        structure = _structure_outputs(arch, result, data)      # issue 19: the engine around the rotor
    data = checked_result(data, [arch])
    if paths:
        from ..reports.figures import analysis_figures

        analysis_figures(result, paths)
        if model == "fe":
            from ..reports.plots import plot_rotor

            panels = [("layout design", arch.rotor)] + ([(f"design of {args.design}", result.rotor)]
                                                        if args.design else [])
            plot_rotor(panels, arch.name, paths["rotor"])
        print("plots: " + ", ".join(str(p) for p in paths.values()), file=sys.stderr)
    if args.json:
        print_json(data)
    elif model == "reduced":
        print(analysis_report(result))
    else:
        print(fe_analysis_report(result, design=(args.design, arch.design("fe"), data["design"]) if args.design
                                 else None))
        if structure is not None:
            print("\n" + structure.report())
    return EXIT_OK


def _structure_outputs(arch, result, data):
    """The coupled engine's analysis (sizer.analysis.structure) of a layout with a [structure] or
    bearings per direction, its keys added to ``data``; None otherwise (today's output unchanged)."""
    from ..analysis.structure import analyze_structure, has_structure_outputs

    if not has_structure_outputs(arch):
        return None
    structure = analyze_structure(arch, result)
    structure.add_to(data)
    return structure
