"""Each sample's margin of a sizing row, from the row's own residuals (bisection on the limit)."""

from __future__ import annotations

import numpy as np

#: bisection steps of :func:`row_margins` (the bracket shrinks by 2^-52: to rounding)
MARGIN_STEPS = 52


def row_margins(row, ctx, S: int) -> np.ndarray:
    """Each sample's margin of ``row`` in row units, m = value - limit (upper limits) or
    limit - value (lower limits), from the row's own residuals: the limit is moved by c
    (U + c, or L - c) and the c at which the row turns from exceeded to met is found by
    bisection, for every sample at once. Bracket: c > -U for an upper limit U > 0 and c < L for
    a lower limit L > 0 (the rows divide by their limit); a margin beyond the bracket is
    clipped to its end."""
    base = ctx.params
    limit = np.array(np.broadcast_to(np.asarray(base[row.param], dtype=float), (S,)))
    upper = row.kind == "upper"

    def exceeded(c):
        p = dict(base)
        p[row.param] = limit + c if upper else limit - c
        ctx.params = p
        try:
            res = [np.broadcast_to(np.asarray(r, dtype=float), (S,)) for r in row.residuals(ctx)]
        finally:
            ctx.params = base
        return np.max(res, axis=0) > 0.0 if res else np.zeros(S, dtype=bool)

    span = max(float(np.max(np.abs(limit))), 1e-12)
    tiny = 1e-12
    if upper:
        lo = np.where(limit > 0, -limit * (1 - tiny), -span)
        hi = np.full(S, span)
        for _ in range(60):                     # grow the top until no sample exceeds it
            if not exceeded(hi).any():
                break
            hi = hi * 2.0
    else:
        hi = np.where(limit > 0, limit * (1 - tiny), span)
        lo = np.full(S, -span)
        for _ in range(60):                     # grow the bottom until every sample exceeds it
            if exceeded(lo).all():
                break
            lo = lo * 2.0
    for _ in range(MARGIN_STEPS):
        mid = 0.5 * (lo + hi)
        e = exceeded(mid)
        lo = np.where(e, mid, lo)
        hi = np.where(e, hi, mid)
    return 0.5 * (lo + hi)
