"""Command line: ``sizer analyze | size | trade | whatif | transient | uncertainty``. A thin layer over the API.

One module per subcommand registers its arguments (``register(subparsers, parents)``, the
shared flags coming from the parent parsers of :class:`~.common.SharedFlags`) and runs it
(``run(args)``); :mod:`.common` holds what they share. Nothing here loads numpy or CasADi
before a command runs: ``sizer --help`` starts without them.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import InputError
from . import analyze, size, trade, transient, uncertainty, whatif
from .common import (
    EXIT_INFEASIBLE,
    EXIT_INPUT,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_SOLVER_FAILED,
    WARNINGS,
    Progress,
    SharedFlags,
    _Parser,
    _split_overrides,
    checked_result,
    print_json,
)
from .design_file import load_design

# The project's heavier modules (numpy, CasADi, the sizing, studies and reports) are imported inside
# the functions that use them, not at the top: `sizer --help` imports every command module and must
# load neither numpy nor CasADi (tests/test_layering.py::test_help_loads_neither_numpy_nor_casadi).

__all__ = ["EXIT_INFEASIBLE", "EXIT_INPUT", "EXIT_INTERRUPTED", "EXIT_OK", "EXIT_SOLVER_FAILED", "WARNINGS",
           "Progress", "_split_overrides", "build_parser", "checked_result", "load_design", "main", "print_json"]

#: the subcommands, in the order of ``sizer --help``
COMMANDS = (analyze, size, trade, whatif, transient, uncertainty)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sizer", description="Fan blade-off sizing of turbofan LP-rotor architectures.")
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"fbo-sizer {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    parents = SharedFlags()
    for command in COMMANDS:
        command.register(sub, parents)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args, unknown = parser.parse_known_args(argv)
    if unknown:
        # argparse names the top-level parser; say which subcommand refuses them and where its options are
        sys.stderr.write(f"sizer {args.command}: error: unrecognized arguments: {' '.join(unknown)}; "
                         f"'sizer {args.command} --help' lists the options it takes\n")
        return EXIT_INPUT
    from .. import _interrupt
    from ..reports._atomic import staged_outputs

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
