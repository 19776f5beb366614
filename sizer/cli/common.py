"""What the subcommands share: exit codes, the parser with one-line errors, the shared flags
(argparse parent parsers), --set split between the two files, the inputs and output paths
checked before any work, the warnings of a run, the executor of --scheduler / --workers /
--serial and the JSON on stdout.

The imports of modules that load numpy, CasADi, matplotlib, openpyxl, SciPy or Dask are inside
the functions that need them: ``sizer --help`` and the input checks start without them.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from .._progress import Progress
from ..errors import InputError, InputWarning

# The project's heavier modules (numpy, CasADi, the sizing, studies and reports) are imported inside
# the functions that use them, not at the top: `sizer --help` imports every command module and must
# load neither numpy nor CasADi (tests/test_layering.py::test_help_loads_neither_numpy_nor_casadi).

__all__ = ["EXIT_INFEASIBLE", "EXIT_INPUT", "EXIT_INTERRUPTED", "EXIT_OK", "EXIT_SOLVER_FAILED", "WARNINGS",
           "Progress", "SharedFlags", "checked_result", "executor_for", "finite_json", "print_json", "progress",
           "section"]

EXIT_OK, EXIT_SOLVER_FAILED, EXIT_INPUT, EXIT_INFEASIBLE, EXIT_INTERRUPTED = 0, 1, 2, 3, 130


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit code 2."""

    def error(self, message):
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(EXIT_INPUT)


def progress(args, label: str) -> Progress:
    """The progress on stderr of a command's work (``--quiet``: none; see :mod:`sizer._progress`)."""
    return Progress(label, quiet=getattr(args, "quiet", False))


def section() -> argparse.ArgumentParser:
    """A stretch of one command's own arguments: a parent parser, joined with the shared flags
    in the order the command lists them (``add_parser(name, parents=[...])``), which is the order
    of its --help."""
    return argparse.ArgumentParser(add_help=False)


class SharedFlags:
    """The flags several commands take, each declared once as a parent parser (as pytest's
    ``getgroup``/``addoption`` declare an option once for every plugin)."""

    def __init__(self):
        self.model = section()
        self.model.add_argument("--model", choices=("fe", "reduced"), default="fe",
                                help="fe: the finite-element rotor, every optimum verified on a twice-finer mesh "
                                     "(default); reduced: the thesis's 4-DoF model")
        self.other_layout = section()
        self.other_layout.add_argument("--design-from-other-layout", action="store_true",
                                       help="apply a --design sized for another layout (its variables must be this "
                                            "layout's exactly)")
        self.overrides = section()
        self.overrides.add_argument("--set", action="append", metavar="KEY=VALUE",
                                    help="override a key, as for sizer size")
        self.quiet = section()
        self.quiet.add_argument("--quiet", action="store_true",
                                help="no progress on stderr (a bar on a terminal, else a line per finished case, "
                                     "point or chunk)")
        self.no_warnings = section()
        self.no_warnings.add_argument("--no-warnings", action="store_true",
                                      help="do not print the warnings about values outside their typical range (unit "
                                           "slips) or physically unlikely inputs; the values are used as given either "
                                           "way")

    @staticmethod
    def executor(default_note: str = "default: an embedded Dask LocalCluster") -> argparse.ArgumentParser:
        """--scheduler | --workers | --serial: where the samples are evaluated."""
        p = section()
        g = p.add_mutually_exclusive_group()
        g.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on an existing Dask cluster, e.g. tcp://10.0.0.5:8786 (dask scheduler / dask worker)")
        g.add_argument("--workers", type=int, default=None, metavar="N",
                       help=f"processes of the embedded Dask LocalCluster ({default_note})")
        g.add_argument("--serial", action="store_true", help="evaluate in this process, no Dask")
        return p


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
    from ..errors import describe_source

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



def _plot_paths(folder, stem, kinds, inputs) -> dict:
    """``<folder>/<stem>_<kind>.png`` for each kind, checked before any work (exit 2)."""
    from ..reports._atomic import check_output_path

    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InputError(folder, allowed="--plots needs a folder, and this is a file")
    return {k: check_output_path(folder / f"{stem}_{k}.png", "plot", inputs=inputs) for k in kinds}



def _file_kind(path) -> str | None:
    """ "layout" or "constraints" by the tables a TOML file has, or None."""
    from .._schema import load_toml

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
    from ..architecture import load_architecture
    from ..constraints import load_constraints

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
    from ..constraints import parse_override

    out = {}
    for text in pairs or ():
        key, value = parse_override(source, text)
        out[key] = value
    return out



def _split_overrides(pairs):
    """--set keys by their first part: constraint-file keys vs layout keys."""
    from ..architecture import _top_schema
    from ..constraints import SCHEMA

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



def _check_output(path, inputs=(), what="workbook"):
    """The output path checked before any work (exit 2): writable, and not an input file."""
    from ..reports._atomic import check_output_path

    out = check_output_path(path, what, inputs=[p for p in inputs if p])
    if what == "workbook" and out.suffix.lower() != ".xlsx":
        raise InputError(out, allowed="a workbook's path ends in .xlsx (it is written as an Excel workbook)")
    return out



def check_executor_arguments(args) -> None:
    """--scheduler / --workers refused before any work (nothing is started here)."""
    from .._distributed import DaskExecutor

    DaskExecutor.check_arguments(getattr(args, "scheduler", None), getattr(args, "workers", None))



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
