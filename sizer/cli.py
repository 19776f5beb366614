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
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except InputError as exc:
        sys.stderr.write(f"sizer {args.command}: error: {exc.message}\n")
        return EXIT_INPUT
    except KeyboardInterrupt:
        sys.stderr.write(f"sizer {args.command}: interrupted; no output file was changed\n")
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
