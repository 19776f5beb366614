"""Estimators: percentiles, moments, binomial confidence intervals, rank correlations, Sobol indices.

* Percentiles: the sample quantiles of numpy's default (linear interpolation between order
  statistics, Hyndman & Fan type 7).
* Exceedance probability p = k / N with its Clopper-Pearson (exact binomial) interval: the
  beta quantiles B(a/2; k, N - k + 1) and B(1 - a/2; k + 1, N - k), conservative and valid
  at k = 0 (upper bound about 3.7 / N at 95 %), where the Wilson interval is also given.
* Rank correlations: Spearman's rho of each input with each output (Pearson correlation of
  the ranks, average ranks for ties).
* Sobol indices: first-order S1 and total ST by SALib (Saltelli 2010 / Jansen estimators) on
  Saltelli's design, with bootstrap confidence intervals.
"""

from __future__ import annotations

import math

import numpy as np

PERCENTILES = (5, 50, 95, 99)
CONFIDENCE = 0.95


def summary(x: np.ndarray) -> dict:
    """mean, std (N - 1), p5, p50, p95, p99, min, max of the finite samples, and their count."""
    x = np.asarray(x, dtype=float)
    finite = x[np.isfinite(x)]
    if finite.size == 0:
        return {"n": 0}
    p = np.percentile(finite, PERCENTILES)
    if np.ptp(finite) == 0.0:          # no spread: the value itself (np.mean would round it)
        out = {"mean": float(finite[0]), "std": 0.0}
    else:
        out = {"mean": float(np.mean(finite)), "std": float(np.std(finite, ddof=1)) if finite.size > 1 else 0.0}
    out.update({f"p{q}": float(v) for q, v in zip(PERCENTILES, p)})
    out.update({"min": float(np.min(finite)), "max": float(np.max(finite)), "n": int(finite.size)})
    return out


def clopper_pearson(k: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Exact binomial interval for k successes in n trials."""
    # SciPy on call (start-up time: sizer --help and analyze never need it)
    from scipy.stats import beta

    a = 1.0 - confidence
    lo = 0.0 if k == 0 else float(beta.ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(1 - a / 2, k + 1, n - k))
    return lo, hi


def wilson(k: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson's score interval for k successes in n trials."""
    # SciPy on call (start-up time)
    from scipy.special import ndtri

    z = float(ndtri(0.5 + confidence / 2))
    p = k / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, centre - half), min(1.0, centre + half)


def exceedance(flags: np.ndarray, confidence: float = CONFIDENCE) -> dict:
    """Probability that a limit is exceeded, from one boolean per sample, with its intervals."""
    flags = np.asarray(flags, dtype=bool)
    n = int(flags.size)
    k = int(np.count_nonzero(flags))
    lo, hi = clopper_pearson(k, n, confidence)
    wl, wh = wilson(k, n, confidence)
    return {"probability": k / n if n else 0.0, "ci_low": lo, "ci_high": hi, "exceeded": k, "samples": n,
            "confidence": confidence, "method": "clopper-pearson", "wilson_low": wl, "wilson_high": wh}


def _ranks(a: np.ndarray) -> np.ndarray:
    # SciPy on call (start-up time)
    from scipy.stats import rankdata

    return rankdata(a, axis=0)


def spearman(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Spearman's rho of every input column of X (N, d) with every output column of Y (N, m):
    array (m, d); 0 where a column is constant (no rank order)."""
    rx = _ranks(np.asarray(X, dtype=float))
    ry = _ranks(np.asarray(Y, dtype=float))
    rx = rx - rx.mean(axis=0)
    ry = ry - ry.mean(axis=0)
    sx = np.sqrt((rx * rx).sum(axis=0))
    sy = np.sqrt((ry * ry).sum(axis=0))
    num = ry.T @ rx
    den = np.outer(sy, sx)
    with np.errstate(invalid="ignore", divide="ignore"):
        rho = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
    return np.clip(rho, -1.0, 1.0)


def sobol_indices(keys, y: np.ndarray, seed: int, confidence: float = CONFIDENCE) -> dict:
    """First-order and total Sobol indices of one output on Saltelli's design (SALib).

    Returns {"S1": {key: value}, "S1_conf": {...}, "ST": {...}, "ST_conf": {...}}; an output
    without variance gets zeros (nothing to apportion)."""
    # SALib on call: only a Sobol study needs it (start-up time)
    from SALib.analyze import sobol

    y = np.asarray(y, dtype=float)
    d = len(keys)
    if not np.all(np.isfinite(y)) or np.ptp(y) == 0.0:
        zero = {k: 0.0 for k in keys}
        return {"S1": dict(zero), "S1_conf": dict(zero), "ST": dict(zero), "ST_conf": dict(zero)}
    problem = {"num_vars": d, "names": list(keys), "bounds": [[0.0, 1.0]] * d}
    res = sobol.analyze(problem, y, calc_second_order=False, conf_level=confidence, seed=seed,
                        print_to_console=False)

    def clean(v):
        v = float(v)
        return v if math.isfinite(v) else 0.0

    return {name: {k: clean(v) for k, v in zip(keys, res[name])} for name in ("S1", "S1_conf", "ST", "ST_conf")}
