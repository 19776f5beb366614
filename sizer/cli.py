"""Command line: ``sizer analyze | size | trade | whatif | transient | uncertainty``. A thin layer over the API."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from ._counts import check_ceiling, check_starts, check_workers
from ._progress import Progress
from .errors import InputError, InputWarning

EXIT_OK, EXIT_SOLVER_FAILED, EXIT_INPUT, EXIT_INFEASIBLE, EXIT_INTERRUPTED = 0, 1, 2, 3, 130


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit code 2."""

    def error(self, message):
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(EXIT_INPUT)


def _json_default(value):
    try:
        return float(value)
    except (TypeError, ValueError):
        return str(value)


def print_json(obj) -> None:
    sys.stdout.write(json.dumps(obj, indent=2, default=_json_default, allow_nan=False) + "\n")


def _non_finite(obj, path=""):
    """The dotted path of the first NaN or infinity in a result tree, or None."""
    if isinstance(obj, float):
        return None if math.isfinite(obj) else path or "result"
    if hasattr(obj, "dtype") and hasattr(obj, "shape"):          # numpy scalars and arrays
        import numpy as np

        values = np.asarray(obj)
        if values.dtype.kind in "fc" and not np.all(np.isfinite(values)):
            return path or "result"
        return None
    if isinstance(obj, dict):
        items = obj.items()
    elif isinstance(obj, (list, tuple)):
        items = ((f"[{i}]", v) for i, v in enumerate(obj))
    else:
        return None
    for key, value in items:
        key = str(key)
        found = _non_finite(value, f"{path}{key}" if key.startswith("[") or not path else f"{path}.{key}")
        if found:
            return found
    return None


def checked_result(data: dict, architectures) -> dict:
    """``data`` (a result's JSON tree) if every number in it is finite, else InputError (exit 2)
    naming the layout and, where one stands out, the input at the end of its range that
    caused it. Nothing non-finite is ever printed or written."""
    where = _non_finite(data)
    if where is None:
        return data
    from .errors import describe_source

    for arch in architectures:
        suspects = arch.extreme_inputs()
        source = describe_source(arch.source, arch.overrides)
        if len(suspects) == 1:
            key, value, why = suspects[0]
            raise InputError(source, key, value, f"{why}: the model gives a non-finite result with it ({where}); "
                             "bring it towards the middle of its range")
        if suspects:
            listed = ", ".join(f"{k} = {v:g} ({why})" for k, v, why in suspects)
            raise InputError(source, allowed=f"the model gives a non-finite result ({where}); the inputs nearest the "
                             f"ends of their ranges: {listed}")
    names = ", ".join(describe_source(a.source, a.overrides) for a in architectures) or "the inputs"
    raise InputError(names, allowed=f"the model gives a non-finite result ({where}); check the magnitudes of "
                     "the inputs")


class _Warnings:
    """The warnings of one command (:class:`~sizer.errors.InputWarning`: values allowed but unlikely
    to be meant). They are gathered while the inputs load and printed, one line each on stderr,
    once every input has been checked (:meth:`flush`, just before the work starts): a run refused
    with exit 2 before its work prints its one error line only. Each is printed once per run;
    ``--no-warnings`` prints none."""

    def __init__(self):
        self.reset()

    def reset(self, command: str = "", quiet: bool = False) -> None:
        self.command, self.quiet = command, quiet
        self.pending: list = []
        self.shown: set = set()

    def note(self, *sources) -> None:
        """Warnings, lists of them, or inputs that carry them (``.warnings``)."""
        for item in sources:
            if isinstance(item, InputWarning):
                self.pending.append(item)
            elif isinstance(item, (list, tuple)):
                self.pending.extend(item)
            elif item is not None:
                self.pending.extend(getattr(item, "warnings", ()))

    def flush(self) -> None:
        pending, self.pending = self.pending, []
        for warning in pending:
            line = f"sizer {self.command}: warning: {warning.message}"
            if self.quiet or line in self.shown:
                continue
            self.shown.add(line)
            sys.stderr.write(line + "\n")
        sys.stderr.flush()


WARNINGS = _Warnings()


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


def _cmd_analyze(args) -> int:
    from .analysis import analyze
    from .reports.text import analysis_report, fe_analysis_report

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
        from .design import apply_design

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
        from .analysis.flags import analysis_flags

        data["flags"] = [f.to_dict() for f in analysis_flags(result)]
        data["design"] = arch.design("fe", result.rotor)
        data["design_source"] = args.design
    data = checked_result(data, [arch])
    if paths:
        result.campbell().plot(paths["campbell"])
        result.unbalance_response().plot(paths["response"])
        if model == "fe":
            from .reports.plots import plot_rotor

            result.mode_shapes_plot(paths["modes"])
            result.bending_moment_plot(paths["bending_moment"])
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
    return EXIT_OK


def _plot_paths(folder, stem, kinds, inputs) -> dict:
    """``<folder>/<stem>_<kind>.png`` for each kind, checked before any work (exit 2)."""
    from .reports._atomic import check_output_path

    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InputError(folder, allowed="--plots needs a folder, and this is a file")
    return {k: check_output_path(folder / f"{stem}_{k}.png", "plot", inputs=inputs) for k in kinds}


def _file_kind(path) -> str | None:
    """ "layout" or "constraints" by the tables a TOML file has, or None."""
    from ._schema import load_toml

    try:
        tree = load_toml(path)
    except InputError:
        return None
    if "fan" in tree or "rotor" in tree or "shaft" in tree:
        return "layout"
    if any(k in tree for k in ("objective", "limits", "critical_speed", "strength", "design", "load_cases")):
        return "constraints"
    return None


def _load_inputs(args, arch_over=None, cons_over=None):
    """The layout and (if given) constraint set of a command; a layout and a constraint file
    given the wrong way round get a hint instead of the first unknown key."""
    from .architecture import load_architecture
    from .constraints import load_constraints

    cons_path = getattr(args, "constraints", None)
    try:
        arch = load_architecture(args.architecture, arch_over)
    except InputError:
        if _file_kind(args.architecture) == "constraints":
            usage = f"sizer {args.command} ARCH.toml" + ("" if args.command == "analyze" else " -c CONS.toml")
            if cons_path and _file_kind(cons_path) == "layout":
                raise InputError(args.architecture, allowed=f"is a constraint file, and -c {cons_path} is a layout: "
                                 f"the two are swapped; use {usage}") from None
            raise InputError(args.architecture, allowed=f"is a constraint file; the layout file comes first: {usage}"
                             ) from None
        raise
    try:
        cons = load_constraints(cons_path, cons_over) if cons_path else None
    except InputError:
        if _file_kind(cons_path) == "layout":
            raise InputError(cons_path, allowed="is a layout file; -c takes a constraint file (constraints/*.toml)"
                             ) from None
        raise
    WARNINGS.note(arch, cons)
    return arch, cons


def _require_reduced(arch):
    if not arch.has_reduced_model:
        raise InputError(arch.source, "rotor", allowed="the reduced (thesis) model describes the two-part overhung "
                         "rotor only ([shaft.a], [shaft.b], two bearings); this layout is FE only: use --model fe",
                         has_value=False)


def _overrides(pairs, source="--set") -> dict:
    from .constraints import parse_override

    out = {}
    for text in pairs or ():
        key, value = parse_override(source, text)
        out[key] = value
    return out


def _split_overrides(pairs):
    """--set keys by their first part: constraint-file keys vs layout keys."""
    from .architecture import _top_schema
    from .constraints import SCHEMA

    cons, arch = {}, {}
    layout_roots = set(_top_schema("direct"))
    for key, value in _overrides(pairs).items():
        root = key.split(".")[0]
        if root in SCHEMA:
            cons[key] = value
        elif root in layout_roots:
            arch[key] = value
        else:
            raise InputError("--set", key, value, "a constraint-file key (" + ", ".join(SCHEMA) +
                             ") or a layout key (" + ", ".join(sorted(layout_roots)) + ")")
    return cons, arch


def _cmd_size(args) -> int:
    from .reports.text import sizing_report
    from .sizing import check_inputs, size

    check_starts(args.starts)
    outputs = sizing_outputs(args)          # the output paths, checked before any work
    cons_over, arch_over = _split_overrides(args.set)
    arch, cons = _load_inputs(args, arch_over, cons_over)
    model = args.model
    if model == "reduced":
        _require_reduced(arch)
    from .uncertainty.cli import check_robust_options_unused, cmd_size_robust

    if args.robust is not None or args.uncertainty:
        return cmd_size_robust(args, arch, cons, outputs)
    check_robust_options_unused(args)
    check_inputs(arch, cons, model)
    WARNINGS.flush()
    bar = Progress("sizing", quiet=args.quiet)
    result = size(arch, cons, starts=args.starts, model=model, progress=lambda fraction: bar(fraction, 1))
    bar(1, 1, item=f"{arch.name} under '{cons.name}': {result.status}")
    data = checked_result(result.to_dict(), [arch])
    written = write_sizing_outputs(result, arch, cons, outputs)
    if args.json:
        print_json(data)
    else:
        print(sizing_report(result))
    report_sizing_outputs(written, args.json)
    return {"optimal": EXIT_OK, "infeasible": EXIT_INFEASIBLE}.get(result.status, EXIT_SOLVER_FAILED)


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
        from .reports.excel import write_sizing_workbook
        from .studies.trade import provenance

        written.append(("Workbook", write_sizing_workbook(result, outputs["workbook"], arch, cons,
                                                          provenance([arch], [cons], {"model": result.model}))))
    paths = outputs["plots"]
    if paths:
        from .reports.plots import plot_rotor, sizing_rotor_panels

        analysis = result.metrics if result.metrics is not None else result.baseline_metrics
        analysis.campbell().plot(paths["campbell"])
        analysis.unbalance_response().plot(paths["response"])
        if "modes" in paths:
            analysis.mode_shapes_plot(paths["modes"])
            analysis.bending_moment_plot(paths["bending_moment"])
        plot_rotor(sizing_rotor_panels(arch, result), f"{arch.name} under '{cons.name}'", paths["rotor"])
        written.append(("plots", ", ".join(str(p) for p in paths.values())))
    return written


def report_sizing_outputs(written, json_on_stdout: bool) -> None:
    """Where the outputs went: on stderr with --json (stdout holds the JSON alone), else after the report."""
    for what, where in written:
        print(f"{what}: {where}", file=sys.stderr if json_on_stdout or what == "plots" else sys.stdout)


def _check_output(path, inputs=(), what="workbook"):
    """The output path checked before any work (exit 2): writable, and not an input file."""
    from .reports._atomic import check_output_path

    out = check_output_path(path, what, inputs=[p for p in inputs if p])
    if what == "workbook" and out.suffix.lower() != ".xlsx":
        raise InputError(out, allowed="a workbook's path ends in .xlsx (it is written as an Excel workbook)")
    return out


def _cmd_trade(args) -> int:
    from .studies import default_inputs, trade_study

    check_starts(args.starts)
    default_layouts, default_sets = (None, None)
    if not args.architectures or not args.constraints:
        default_layouts, default_sets = default_inputs()
    layout_paths = args.architectures or default_layouts
    set_paths = args.constraints or default_sets
    out = _check_output(args.output, [*layout_paths, *set_paths])
    layouts = [_load_inputs(argparse.Namespace(command="trade", architecture=p))[0] for p in layout_paths]
    sets = [_load_inputs(argparse.Namespace(command="trade", architecture=layout_paths[0], constraints=p))[1]
            for p in set_paths]
    from ._distributed import cluster_or_none
    from .studies.trade import check_case

    for cons in sets:
        for arch in layouts:
            check_case(arch, cons, args.model)
    WARNINGS.flush()
    with cluster_or_none(args.scheduler) as executor:
        study = trade_study(layouts, sets, starts=args.starts, progress=Progress("trade study", quiet=args.quiet), model=args.model,
                            compare_reduced=not args.no_reduced, executor=executor)
    from .reports.excel import write_trade_workbook

    data = checked_result(study.to_dict(), layouts)
    write_trade_workbook(study, out, embed_plots=args.embed_plots)
    from .reports.text import study_outcome, trade_report

    if args.json:
        print_json(data)
        print(f"Workbook: {out}\n{study_outcome(study.cases)}", file=sys.stderr)     # stdout holds the JSON alone
    else:
        print(trade_report(study, out))
    # a study that ran every case succeeded: an infeasible or failed case is one of its results
    return EXIT_OK


def _cmd_whatif(args) -> int:
    from .studies import parse_vary, whatif_study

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
    from ._distributed import cluster_or_none
    from .studies.whatif import check_sweep

    check_sweep(arch, cons, axes, args.model, args.workers)
    WARNINGS.note(*axes)
    WARNINGS.flush()

    with cluster_or_none(args.scheduler) as executor:
        study = whatif_study(arch, cons, axes, workers=args.workers, progress=Progress("what-if", quiet=args.quiet), model=args.model,
                             executor=executor)
    data = checked_result(study.to_dict(), [arch])
    if out is not None:
        from .reports.excel import write_whatif_workbook

        write_whatif_workbook(study, out)
    if args.json:
        print_json(data)
        if out is not None:
            print(f"Workbook: {out}", file=sys.stderr)     # stdout holds the JSON alone
    else:
        from .reports.text import whatif_report

        print(whatif_report(study, out))
    return EXIT_OK


def load_design(path, architecture, other_layout: bool = False) -> dict:
    """The design of a ``sizer size --json`` result file for ``architecture`` (InputError naming the
    file and the field otherwise). Every value is checked as a layout's value would be; a design
    sized for another layout is refused unless ``other_layout`` and its variables are this
    layout's exactly. A variable the file leaves out keeps the layout's value."""
    from ._schema import Field, check_value, collecting_warnings
    from .constraints import design_quantity

    p = Path(path)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(p, allowed="no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(p, allowed=f"cannot be read ({exc})") from None
    except json.JSONDecodeError as exc:
        raise InputError(p, allowed=f"not JSON ({exc.msg}, line {exc.lineno}); expected the output of "
                         "sizer size --json") from None
    except RecursionError:
        raise InputError(p, allowed="not JSON this tool can read (nested too deeply); expected the output of "
                         "sizer size --json") from None
    if not isinstance(data, dict):
        raise InputError(p, allowed="expected a JSON object: the output of sizer size --json")
    design = data.get("design")
    if not isinstance(design, dict):
        status = data.get("status")
        if "design" in data:
            raise InputError(p, "design", design, "a table of {variable: value} (SI), as sizer size --json "
                             "writes it")
        raise InputError(p, "design", allowed="missing" + (f" (the sizing's status is {status!r})"
                                                           if isinstance(status, str) else "")
                         + "; expected the output of sizer size --json with an optimal design", has_value=False)
    variables = {v.name: v for v in architecture.variables("fe")}
    bores = {f"{s.name}_inner_radius_m" for s in architecture.rotor.segments}
    sized_for = data.get("architecture")
    if "architecture" not in data:
        raise InputError(p, "architecture", allowed=f"missing; expected the output of sizer size --json, which names "
                         f"the layout it sized (this one is {architecture.name})", has_value=False)
    if not isinstance(sized_for, str):
        raise InputError(p, "architecture", sized_for, f"the name of the layout the design was sized for, a string "
                         f"(this one is {architecture.name})")
    if sized_for != architecture.name:
        if not other_layout:
            raise InputError(p, "architecture", sized_for, f"the design was sized for {sized_for}, not for "
                             f"{architecture.name} ({architecture.source}); to apply it anyway (its variables must "
                             f"be {architecture.name}'s exactly) pass --design-from-other-layout")
        given = {k for k in design if not k.endswith("_inner_radius_m")}
        if given != set(variables):
            extra, lacking = sorted(given - set(variables)), sorted(set(variables) - given)
            parts = ([f"{sized_for}'s has {', '.join(extra)}"] if extra else []) + (
                [f"it lacks {', '.join(lacking)}"] if lacking else [])
            raise InputError(p, "design", allowed=f"sized for {sized_for}: its variables are not "
                             f"{architecture.name}'s ({'; '.join(parts)}); a design applies to another layout only "
                             "when the variables match exactly", has_value=False)
    for k in design:
        if k not in variables and k not in bores:
            raise InputError(p, f"design.{k}", allowed=f"not a design variable of {architecture.name}; its "
                             f"variables are: {', '.join(variables)}", has_value=False)
    checked = {}
    with collecting_warnings() as found:
        for k, v in design.items():
            var = variables.get(k)
            damping = var is not None and var.kind == "damping"
            spec = Field(unit=var.unit if var else "m", positive=not damping and var is not None,
                         nonnegative=damping or var is None, quantity=design_quantity(k) if var else "bore")
            checked[k] = check_value(p, f"design.{k}", v, spec)
    layout = architecture.design("fe")
    for seg in architecture.rotor.segments:
        outer_key, wall_key, bore_key = (f"{seg.name}_outer_radius_m", f"{seg.name}_wall_m",
                                         f"{seg.name}_inner_radius_m")
        outer, wall = checked.get(outer_key, layout[outer_key]), checked.get(wall_key, layout[wall_key])
        if wall > outer:
            key = wall_key if wall_key in checked else outer_key
            other = outer_key if key == wall_key else wall_key
            raise InputError(p, f"design.{key}", checked[key], f"the wall can be at most the outer radius "
                             f"(design.{other} = {checked.get(other, layout[other]):g}; equal: a solid shaft)")
        if bore_key in checked and abs(checked[bore_key] - (outer - wall)) > 1e-9 * outer:
            raise InputError(p, f"design.{bore_key}", checked[bore_key], f"the outer radius less the wall, "
                             f"{outer - wall:g}, as sizer size writes it (the file's radii do not agree)")
    lacking = [k for k in variables if k not in checked]
    if lacking:       # a reduced-model result has no dampers, for one
        found.append(InputWarning(p, "design", allowed=f"gives no {', '.join(lacking)}: the layout's "
                                  f"{'value is' if len(lacking) == 1 else 'values are'} used (--no-warnings hides "
                                  "this)", has_value=False))
    WARNINGS.note(found)
    return {k: v for k, v in checked.items() if k in variables}


def _cmd_transient(args) -> int:
    from .design import apply_design
    from .reports.text import transient_report
    from .transient import event_from_constraints, simulate
    from .transient.event import speed_table_path

    inputs = [args.architecture, args.constraints, args.design]
    out = _check_output(args.output, inputs) if args.output else None
    png = (_plot_paths(args.plots, Path(args.architecture).stem, ("transient",), inputs)["transient"] if args.plots
           else None)
    cons_over, arch_over = _split_overrides(args.set)
    arch, cons = _load_inputs(args, arch_over, cons_over)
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
        from .reports.plots import plot_transient

        plot_transient(result, png)
        print(f"plots: {png}", file=sys.stderr)
    if out is not None:
        from .reports.excel.transient import write_transient_workbook
        from .studies.trade import provenance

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
    from .analysis import analyze_fe
    from .analysis.flags import design_flags

    analysis = analyze_fe(arch, rotor=rotor, windmill_speed_rad_s=result.event.profile.final_rad_s)
    peaks = {"peaks": result.peaks, "crossing_peaks": result.crossing_peaks, "steady_redline": result.steady_redline}
    return [f for f in design_flags(analysis, peaks) if any(a.startswith("transient.") for a in f.applies_to)]


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sizer", description="Fan blade-off sizing of turbofan LP-rotor architectures.")
    from . import __version__

    parser.add_argument("--version", action="version", version=f"fbo-sizer {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("analyze", help="analyse one engine layout at its FBO speed")
    p.add_argument("architecture", help="layout file (architectures/*.toml)")
    p.add_argument("--model", choices=("fe", "reduced"), default=None,
                   help="fe: the finite-element rotor (default); reduced: the thesis's 4-DoF model")
    p.add_argument("--convention", choices=("corrected", "thesis"), default=None,
                   help="reduced model only (and selects it): corrected = the physics of section 2 (default), "
                        "thesis = the choices of the MATLAB listings that reproduce Tables 3-12")
    p.add_argument("--ceiling", type=float, default=None, metavar="X",
                   help="FE: search critical speeds up to X times the FBO speed (default 2)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout (SI, signed)")
    p.add_argument("--plots", metavar="DIR", help="write the Campbell and unbalance-response PNGs here (FE: also "
                                                   "the mode shapes, the bending moment along the shaft and the "
                                                   "rotor drawn to scale)")
    p.add_argument("--design", metavar="RESULT.json", help="FE: analyse the design of a sizer size --json result "
                                                           "(default: the layout's)")
    p.add_argument("--design-from-other-layout", action="store_true",
                   help="apply a --design sized for another layout (its variables must be this layout's exactly)")
    p.set_defaults(func=_cmd_analyze)

    p = sub.add_parser("size", help="size shaft radii, bearing stiffnesses and span with IPOPT",
                       description="Exit codes: 0 optimal, 1 solver failure (with --robust: also a limit "
                                   "that misses its target in the independent check), 2 bad input, 3 infeasible.")
    p.add_argument("architecture", help="layout file (architectures/*.toml); its design is the start")
    p.add_argument("-c", "--constraints", required=True, help="constraint file (constraints/*.toml)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a constraint-file (or layout) key by its dotted path, e.g. "
                        "limits.mount_front_N=250e3; repeatable")
    p.add_argument("--model", choices=("fe", "reduced"), default="fe",
                   help="fe: the finite-element rotor, every optimum verified on a twice-finer mesh (default); "
                        "reduced: the thesis's 4-DoF model")
    p.add_argument("--starts", type=int, default=4, metavar="N",
                   help="multistart: the layout design plus N-1 space-filling points (default 4)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout (SI, signed)")
    p.add_argument("-o", "--output", metavar="DESIGN.xlsx", help="also write the sizing's workbook (Summary, "
                                                                  "Constraints, Design, Campbell, Response, Inputs)")
    p.add_argument("--plots", metavar="DIR", help="write <layout>_<set>_<kind>.png here: the Campbell diagram, "
                                                  "response, mode shapes and bending moment of the optimum, and "
                                                  "the rotor drawn at the layout and at the optimum")
    from .uncertainty.cli import add_robust_arguments, add_uncertainty_parser

    add_robust_arguments(p)
    p.set_defaults(func=_cmd_size)

    p = sub.add_parser("trade", help="trade study: every layout under every constraint set, to Excel",
                       description="With no files: the shipped NSA-1HPT and NSA-2HPT layouts under every "
                                   "constraint set in ./constraints, written to outputs/trade_study.xlsx. Exit "
                                   "codes: 0 every case ran (an infeasible or failed case is a result of the "
                                   "study, counted on the closing line), 2 bad input, 130 interrupted.")
    p.add_argument("architectures", nargs="*", help="layout files (default: architectures/nsa_1hpt.toml and "
                                                    "nsa_2hpt.toml)")
    p.add_argument("-c", "--constraints", action="append", metavar="CONS.toml",
                   help="constraint file; repeatable (default: every constraints/*.toml)")
    p.add_argument("-o", "--output", default="outputs/trade_study.xlsx", help="workbook path "
                                                                               "(default outputs/trade_study.xlsx)")
    p.add_argument("--model", choices=("fe", "reduced"), default="fe",
                   help="fe: the finite-element rotor, every optimum verified on a twice-finer mesh (default); "
                        "reduced: the thesis's 4-DoF model")
    p.add_argument("--starts", type=int, default=4, metavar="N", help="multistart per case (default 4)")
    p.add_argument("--no-reduced", action="store_true",
                   help="with --model fe, skip sizing each case on the reduced model for comparison")
    p.add_argument("--embed-plots", action="store_true", help="add a Plots sheet with the matplotlib figures")
    p.add_argument("--json", action="store_true", help='print {"cases": [one sizer size --json object per case]}')
    p.add_argument("--scheduler", metavar="ADDRESS", help="run the cases on an existing Dask cluster, e.g. "
                                                          "tcp://10.0.0.5:8786 (one task per constraint set)")
    p.set_defaults(func=_cmd_trade)

    p = sub.add_parser("whatif", help="sweep a constraint or layout key (or a grid of two) with warm starts")
    p.add_argument("architecture", help="layout file")
    p.add_argument("-c", "--constraints", required=True, help="constraint file")
    p.add_argument("--vary", action="append", metavar="KEY=START:STOP:N",
                   help="key to sweep (a --set path or a layout key), N >= 2 points; give two for a grid")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="fixed override, as for sizer size")
    p.add_argument("-o", "--output", metavar="PATH.xlsx", help="also write a workbook")
    p.add_argument("--model", choices=("fe", "reduced"), default="fe",
                   help="fe: the finite-element rotor, every optimum verified on a twice-finer mesh (default); "
                        "reduced: the thesis's 4-DoF model")
    p.add_argument("--workers", type=int, default=1, metavar="N", help="processes to run the points in")
    p.add_argument("--json", action="store_true", help='print {"varied": [...], "points": [...]}')
    p.add_argument("--scheduler", metavar="ADDRESS", help="run the blocks of points on an existing Dask cluster, "
                                                          "e.g. tcp://10.0.0.5:8786 (a block per worker)")
    p.set_defaults(func=_cmd_whatif)

    p = sub.add_parser("transient", help="simulate the blade-off event: release, fuse, run-down, windmilling",
                       description="Exit codes: 0 done, 2 bad input, 3 a [transient.limits] peak exceeded.")
    p.add_argument("architecture", help="layout file")
    p.add_argument("-c", "--constraints", help="constraint file: its [transient] table sets the event and limits")
    p.add_argument("--design", metavar="RESULT.json", help="the design of a sizer size --json result")
    p.add_argument("--design-from-other-layout", action="store_true",
                   help="apply a --design sized for another layout (its variables must be this layout's exactly)")
    p.add_argument("--duration", type=float, metavar="S", help="simulated seconds (default 15, or the set's)")
    p.add_argument("--constant-speed", action="store_true",
                   help="stay at redline with the fuse already broken (the sudden-release case)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a key, as for sizer size")
    p.add_argument("--no-check", action="store_true", help="skip the convergence re-run (twice the modes, half "
                                                            "the step)")
    p.add_argument("--json", action="store_true", help="peaks, steady_redline, crossing peaks and a decimated "
                                                       "history as JSON")
    p.add_argument("--plots", metavar="DIR", help="write <layout>_transient.png here")
    p.add_argument("-o", "--output", metavar="OUT.xlsx", help="also write a workbook (Transient, Inputs)")
    p.set_defaults(func=_cmd_transient)

    add_uncertainty_parser(sub)
    for name in ("size", "trade", "whatif", "uncertainty"):
        sub.choices[name].add_argument("--quiet", action="store_true",
                                       help="no progress on stderr (a bar on a terminal, else a line per "
                                            "finished case, point or chunk)")
    for command in sub.choices.values():
        command.add_argument("--no-warnings", action="store_true",
                             help="do not print the warnings about values outside their typical range (unit "
                                  "slips) or physically unlikely inputs; the values are used as given either way")
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    from . import _interrupt
    from .reports._atomic import staged_outputs

    WARNINGS.reset(args.command, quiet=args.no_warnings)
    with _interrupt.sigint_guard():
        try:
            with staged_outputs():      # output files are renamed into place only at the end
                code = args.func(args)
            WARNINGS.flush()            # any a command found after its work started
            return code
        except InputError as exc:
            sys.stderr.write(f"sizer {args.command}: error: {exc.message}\n")
            return EXIT_INPUT
        except BrokenPipeError:
            # the reader (head, less) went away; nothing left to say
            sys.stderr.close()
            return EXIT_OK
        except KeyboardInterrupt:
            return _interrupted(args)
        except BaseException:
            # an interrupt that surfaced as another error inside a C extension (CasADi's
            # "DM.__array__ returned a result with an exception set" SystemError)
            if _interrupt.interrupted():
                return _interrupted(args)
            raise


def _interrupted(args) -> int:
    sys.stderr.write(f"sizer {args.command}: interrupted; no output file was changed\n")
    sys.stderr.flush()
    _quiet_shutdown()
    return EXIT_INTERRUPTED


def _quiet_shutdown() -> None:
    """After an interrupt's one line, nothing more on stderr: libraries torn down mid-task (Dask's
    client and event loop when Ctrl-C lands while a cluster starts) log and warn as the
    interpreter exits ("Task exception was never retrieved", un-awaited coroutines)."""
    import logging
    import os
    import warnings

    logging.disable(logging.CRITICAL)
    warnings.simplefilter("ignore")
    try:
        sys.stderr = open(os.devnull, "w")
    except OSError:
        pass


if __name__ == "__main__":
    raise SystemExit(main())
