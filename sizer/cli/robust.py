"""The robust options of ``sizer size`` (``-u UNC.toml --robust Pxx``) and the robust sizing."""

from __future__ import annotations

import math
import sys

from ..errors import InputError
from .common import (
    EXIT_INFEASIBLE,
    EXIT_OK,
    EXIT_SOLVER_FAILED,
    WARNINGS,
    check_executor_arguments,
    executor_for,
    finite_json,
    print_json,
    progress,
    section,
)
from .outputs import report_sizing_outputs, write_sizing_outputs
from .uncertainty import TRANSIENT_SAMPLES_MAX

# The project's heavier modules (numpy, CasADi, the sizing, studies and reports) are imported inside
# the functions that use them, not at the top: `sizer --help` imports every command module and must
# load neither numpy nor CasADi (tests/test_layering.py::test_help_loads_neither_numpy_nor_casadi).


def add_robust_arguments(parents) -> list:
    """The parent parsers of sizer size's robust options, in the order of its --help."""
    p = section()
    p.add_argument("-u", "--uncertainty", metavar="UNC.toml", help="with --robust: the uncertain inputs")
    p.add_argument("--robust", metavar="Pxx", help="robust sizing: the xx-th percentile of every constrained "
                                                   "quantity within its limit (e.g. P95); needs -u")
    p.add_argument("--check-samples", type=int, default=None, metavar="N",
                   help="samples of the independent Monte-Carlo check of a robust optimum (default 4000; the "
                        "sampled-quantile calibration draws 4 x as many)")
    p.add_argument("--check-transient-samples", type=int, default=None, metavar="K",
                   help="with [transient.limits]: the check simulates the blade-off event on K of its samples "
                        "(those limits get no backoff; default 0: not checked)")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="seed of that check (default 0; the "
                                                                        "calibration draws seed S + 1)")
    return [p, parents.executor("for the robust check; default: a LocalCluster when the check has more than one "
                                "chunk")]


#: the options of sizer size that belong to robust sizing (unset: None, or False for --serial)
ROBUST_OPTIONS = ("--check-samples", "--check-transient-samples", "--seed", "--scheduler", "--workers", "--serial")


def check_robust_options_unused(args) -> None:
    """sizer size without --robust: a robust-sizing option given anyway is refused, not ignored."""
    for flag in ROBUST_OPTIONS:
        value = getattr(args, flag[2:].replace("-", "_"), None)
        if value is not None and value is not False:
            raise InputError(flag, flag[2:], value, "belongs to robust sizing (-u UNC.toml --robust Pxx); a "
                             "deterministic sizer size runs in this process and draws no samples")


def run_robust(args, arch, cons, outputs=None) -> int:
    """``sizer size ... -u UNC.toml --robust Pxx``; ``outputs``: its workbook and figures
    (:func:`.outputs.sizing_outputs`), written as for a deterministic sizing."""
    from ..reports.text import sizing_report
    from ..reports.uncertainty_text import robust_report
    from ..uncertainty.evaluate import DEFAULT_CHUNK
    from ..uncertainty.robust import DEFAULT_CHECK_SAMPLES, parse_percentile, robust_size
    from ..uncertainty.spec import load_uncertainty
    from ..uncertainty.study import check_samples, check_seed, prepare

    if not args.uncertainty:
        raise InputError("--robust", "robust", args.robust, "needs the uncertain inputs: -u UNC.toml")
    if args.robust is None:
        raise InputError("-u", "uncertainty", args.uncertainty, "sizer size takes -u with --robust Pxx (for "
                         "percentiles of a given design: sizer uncertainty)")
    if args.model != "fe":
        raise InputError("--model", "model", args.model, "robust sizing runs on the FE rotor: --model fe")
    p = parse_percentile(args.robust)
    n = args.check_samples if args.check_samples is not None else DEFAULT_CHECK_SAMPLES
    check_samples(n, "--check-samples")
    seed = check_seed(args.seed if args.seed is not None else 0)
    check_executor_arguments(args)
    k = args.check_transient_samples if args.check_transient_samples is not None else 0
    if isinstance(k, bool) or not 0 <= k <= min(n, TRANSIENT_SAMPLES_MAX):
        raise InputError("--check-transient-samples", "check-transient-samples", k,
                         f"a whole number from 0 to the check's samples ({n:,})")
    spec = load_uncertainty(args.uncertainty)
    _, bound = prepare(arch, cons, spec)            # every input error before any work
    WARNINGS.note(bound)
    executor = executor_for(args, math.ceil(n / DEFAULT_CHUNK))
    WARNINGS.flush()
    with executor:
        robust = robust_size(arch, cons, spec, p, starts=args.starts, check_samples=n, seed=seed,
                             executor=executor, progress=progress(args, "robust check"), transient_samples=k,
                             log=(lambda m: print(m, file=sys.stderr)) if not args.json else None)
    result = robust.sizing
    written = write_sizing_outputs(result, arch, cons, outputs) if outputs else []
    if args.json:
        obj = result.to_dict()
        obj["robust"] = robust.to_dict()
        print_json(finite_json(obj))
    else:
        print(sizing_report(result))
        print(robust_report(robust))
    report_sizing_outputs(written, args.json)
    if result.status == "infeasible":
        return EXIT_INFEASIBLE
    if result.status != "optimal" or not robust.passed:
        return EXIT_SOLVER_FAILED
    return EXIT_OK
