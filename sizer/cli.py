"""Command line: ``sizer analyze | size | trade | whatif``. A thin layer over the API."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .errors import InputError

EXIT_OK, EXIT_SOLVER_FAILED, EXIT_INPUT, EXIT_INFEASIBLE = 0, 1, 2, 3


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


def _cmd_analyze(args) -> int:
    from .analysis import analyze
    from .architecture import load_architecture
    from .reports.text import analysis_report

    arch = load_architecture(args.architecture)
    result = analyze(arch, args.convention)
    if args.plots:
        from .reports._atomic import check_output_path

        folder = Path(args.plots)
        if folder.exists() and not folder.is_dir():
            raise InputError(folder, allowed="--plots needs a folder, and this is a file")
        stem = Path(args.architecture).stem
        campbell_png = check_output_path(folder / f"{stem}_campbell.png", "plot")
        response_png = check_output_path(folder / f"{stem}_response.png", "plot")
        result.campbell().plot(campbell_png)
        result.unbalance_response().plot(response_png)
        if not args.json:
            print(f"plots: {campbell_png}, {response_png}", file=sys.stderr)
    if args.json:
        print_json(result.to_dict())
    else:
        print(analysis_report(result))
    return EXIT_OK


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
    from .architecture import load_architecture
    from .constraints import load_constraints
    from .reports.text import sizing_report
    from .sizing import size

    if args.starts < 1:
        raise InputError("--starts", "starts", args.starts, "a whole number >= 1")
    cons_over, arch_over = _split_overrides(args.set)
    arch = load_architecture(args.architecture, arch_over)
    cons = load_constraints(args.constraints, cons_over)
    result = size(arch, cons, starts=args.starts)
    if args.json:
        print_json(result.to_dict())
    else:
        print(sizing_report(result))
    return {"optimal": EXIT_OK, "infeasible": EXIT_INFEASIBLE}.get(result.status, EXIT_SOLVER_FAILED)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sizer", description="Fan blade-off sizing of turbofan LP-rotor architectures.")
    from . import __version__

    parser.add_argument("--version", action="version", version=f"fbo-sizer {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("analyze", help="analyse one engine layout at its FBO speed")
    p.add_argument("architecture", help="layout file (architectures/*.toml)")
    p.add_argument("--convention", choices=("corrected", "thesis"), default="corrected",
                   help="corrected: MODEL_NOTES.md physics (default); thesis: the listings' choices")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout (SI, signed)")
    p.add_argument("--plots", metavar="DIR", help="write the Campbell and unbalance-response PNGs here")
    p.set_defaults(func=_cmd_analyze)

    p = sub.add_parser("size", help="size shaft radii, bearing stiffnesses and span with IPOPT",
                       description="Exit codes: 0 optimal, 1 solver failure, 2 bad input, 3 infeasible.")
    p.add_argument("architecture", help="layout file (architectures/*.toml); its design is the start")
    p.add_argument("-c", "--constraints", required=True, help="constraint file (constraints/*.toml)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a constraint-file (or layout) key by its dotted path, e.g. "
                        "limits.mount_front_N=250e3; repeatable")
    p.add_argument("--starts", type=int, default=1, metavar="N",
                   help="multistart: the layout design plus N-1 space-filling points (default 1)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout (SI, signed)")
    p.set_defaults(func=_cmd_size)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except InputError as exc:
        sys.stderr.write(f"sizer {args.command}: error: {exc.message}\n")
        return EXIT_INPUT
    except BrokenPipeError:
        # the reader (head, less) went away; nothing left to say
        sys.stderr.close()
        return EXIT_OK
    except KeyboardInterrupt:
        sys.stderr.write(f"sizer {args.command}: interrupted; no output file was changed\n")
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
