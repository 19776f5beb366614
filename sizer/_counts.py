"""The counts a user may ask for, and their limits: beyond these a run cannot be meant.

One place for every count on the command line and in the API (multistart, processes,
sweep points, the critical-speed ceiling), each refused with its limit stated (exit 2)
before any work starts; and the sizing's windmill grid, which the help of
``sizer uncertainty --windmill-speeds`` states without loading the model.
"""

from __future__ import annotations

import math

from .errors import InputError

#: multistart per sizing: each start is a full IPOPT solve (with verification)
MAX_STARTS = 1000
#: processes for a trade study or a what-if sweep
MAX_WORKERS = 64
#: points per --vary key, and in a whole grid; a warm FE point takes 0.01-1 s
MAX_POINTS_PER_KEY = 1000
MAX_SWEEP_POINTS = 10_000
#: --ceiling: critical speeds are searched up to this multiple of the FBO speed at most
MAX_CEILING = 20.0
#: speeds of the windmill band at which the sizing NLP evaluates the response (the edges included);
#: the verification checks a fine grid and moves the nearest of these where a maximum escapes
WINDMILL_GRID = 5


def _whole(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def check_starts(starts, source="--starts") -> int:
    if not _whole(starts) or not 1 <= starts <= MAX_STARTS:
        raise InputError(source, "starts", starts, f"a whole number from 1 to {MAX_STARTS} (each start is a full "
                         "IPOPT solve; 4 is the default)")
    return starts


def check_workers(workers, source="--workers") -> int:
    if not _whole(workers) or not 1 <= workers <= MAX_WORKERS:
        raise InputError(source, "workers", workers, f"a whole number from 1 to {MAX_WORKERS} (processes; more than "
                         "the machine's cores gains nothing)")
    return workers


def check_ceiling(ceiling, source="--ceiling") -> float:
    if not (isinstance(ceiling, (int, float)) and math.isfinite(ceiling) and 0 < ceiling <= MAX_CEILING):
        raise InputError(source, "ceiling", ceiling, f"a multiple of the FBO speed, > 0 and <= {MAX_CEILING:g}")
    return float(ceiling)


def check_sweep_size(counts, source="--vary") -> None:
    """Points per key and in the whole grid."""
    total = math.prod(counts)
    if total > MAX_SWEEP_POINTS:
        raise InputError(source, allowed=f"{' x '.join(str(n) for n in counts)} = {total} points; a sweep has at most "
                         f"{MAX_SWEEP_POINTS} points in all", has_value=False)
