"""The output files of a sizing (``-o`` the workbook, ``--plots`` the figures): checked before any
work, written after it, and where they went."""

from __future__ import annotations

import sys
from pathlib import Path

from .common import _check_output, _plot_paths

# The project's heavier modules (numpy, CasADi, the sizing, studies and reports) are imported inside
# the functions that use them, not at the top: `sizer --help` imports every command module and must
# load neither numpy nor CasADi (tests/test_layering.py::test_help_loads_neither_numpy_nor_casadi).


def sizing_outputs(args) -> dict:
    """``sizer size``'s output files (``-o`` the workbook, ``--plots`` the figures), checked before any
    work (exit 2): {"workbook": path or None, "plots": {kind: path} or None}. The figures are named
    after the layout and the constraint set, ``<layout>_<set>_<kind>.png``."""
    inputs = [args.architecture, args.constraints, getattr(args, "uncertainty", None)]
    out = _check_output(args.output, inputs) if args.output else None
    plots = None
    if args.plots:
        kinds = ("campbell", "response", "rotor") + (("modes", "bending_moment") if args.model == "fe" else ())
        stem = f"{Path(args.architecture).stem}_{Path(args.constraints).stem}"
        plots = _plot_paths(args.plots, stem, kinds, inputs)
    return {"workbook": out, "plots": plots}


def write_sizing_outputs(result, arch, cons, outputs) -> list:
    """The workbook and the figures of a sizing (its optimum, or the layout design when it has
    none; the rotor drawn at the layout and at the optimum); returns what was written."""
    written = []
    if outputs["workbook"] is not None:
        from ..reports.excel import write_sizing_workbook
        from ..studies.trade import provenance

        written.append(("Workbook", write_sizing_workbook(result, outputs["workbook"], arch, cons,
                                                          provenance([arch], [cons], {"model": result.model}))))
    paths = outputs["plots"]
    if paths:
        from ..reports.figures import analysis_figures
        from ..reports.plots import plot_rotor, sizing_rotor_panels

        analysis_figures(result.metrics if result.metrics is not None else result.baseline_metrics, paths)
        plot_rotor(sizing_rotor_panels(arch, result), f"{arch.name} under '{cons.name}'", paths["rotor"])
        written.append(("plots", ", ".join(str(p) for p in paths.values())))
    return written


def report_sizing_outputs(written, json_on_stdout: bool) -> None:
    """Where the outputs went: on stderr with --json (stdout holds the JSON alone), else after the report."""
    for what, where in written:
        print(f"{what}: {where}", file=sys.stderr if json_on_stdout or what == "plots" else sys.stdout)
