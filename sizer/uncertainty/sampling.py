"""Sample designs: plain Monte Carlo (optionally correlated) and Saltelli's design for Sobol indices.

Every sample is generated up front from the seed, in the main process, as uniform variates
u (N, d) and then the inputs' inverse CDFs; workers only evaluate slices of the finished
matrix. So a seed fixes the study whatever the chunking or the number of workers.

Correlation (``[correlation]`` of the file):

* ``gaussian-copula``: z = Phi^-1(u) independent normals, z' = z L^T with L L^T the
  normal-scores correlation (a rank correlation r becomes 2 sin(pi r / 6), Pearson 1907),
  u' = Phi(z'), then each marginal's inverse CDF. Rank correlations are those of the copula
  exactly, whatever the marginals.
* ``iman-conover``: the independent marginal samples are re-ordered, column by column, so
  that their ranks follow van der Waerden scores with the target rank correlation (Iman &
  Conover 1982, with the correction for the scores' own sample correlation). The marginal
  samples are unchanged; only their pairing moves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special

from .spec import BoundSpec, normal_correlation


@dataclass(frozen=True)
class Samples:
    """The sampled inputs [SI], one row per sample, columns in the order of ``keys``.

    design : "monte-carlo" or "saltelli"; base : N of Saltelli's design (rows = N (d + 2)),
    else the sample count
    """

    keys: tuple
    values: np.ndarray
    seed: int
    design: str
    base: int

    @property
    def count(self) -> int:
        return int(self.values.shape[0])


def _copula(u, idx, corr):
    L = np.linalg.cholesky(normal_correlation(corr.matrix, corr.measure))
    z = special.ndtri(np.clip(u[:, idx], 2.0 ** -53, 1 - 2.0 ** -53))
    u = u.copy()
    u[:, idx] = special.ndtr(z @ L.T)
    return u


def _iman_conover(x, idx, corr):
    """Re-order the columns ``idx`` of x so that their rank correlation approaches the target."""
    n = x.shape[0]
    k = len(idx)
    scores = special.ndtri(np.arange(1, n + 1) / (n + 1.0))
    # the scores, paired as the independent samples are (their ranks), so the result stays random
    ranks = np.argsort(np.argsort(x[:, idx], axis=0), axis=0)
    T = scores[ranks]
    E = np.corrcoef(T, rowvar=False) if k > 1 else np.ones((1, 1))
    P = np.linalg.cholesky(np.asarray(corr.matrix, dtype=float))
    Q = np.linalg.cholesky(E)
    Tstar = T @ np.linalg.inv(Q).T @ P.T
    out = x.copy()
    for j, col in enumerate(idx):
        order = np.argsort(np.argsort(Tstar[:, j]))
        out[:, col] = np.sort(x[:, col])[order]
    return out


def _to_values(bound: BoundSpec, u) -> np.ndarray:
    return np.column_stack([b.values(u[:, j]) for j, b in enumerate(bound.inputs)]) if bound.inputs else u


def monte_carlo(bound: BoundSpec, n: int, seed: int) -> Samples:
    """N samples of the inputs (correlated as the file says)."""
    rng = np.random.default_rng(seed)
    d = len(bound.inputs)
    u = rng.random((n, d))
    corr = bound.correlation
    idx = [bound.keys.index(k) for k in corr.keys] if corr is not None else []
    if corr is not None and corr.method == "gaussian-copula":
        u = _copula(u, idx, corr)
    x = _to_values(bound, u)
    if corr is not None and corr.method == "iman-conover":
        x = _iman_conover(x, idx, corr)
    return Samples(tuple(bound.keys), x, seed, "monte-carlo", n)


def next_power_of_two(n: int) -> int:
    return 1 << max(0, int(n - 1).bit_length())


def saltelli(bound: BoundSpec, n: int, seed: int) -> Samples:
    """Saltelli's design for first-order and total Sobol indices (SALib, scrambled Sobol'
    sequence): N (d + 2) rows, N rounded up to a power of two. Needs independent inputs."""
    # SALib on call: only a Sobol study needs it (start-up time)
    from SALib.sample import sobol as sobol_sample

    base = next_power_of_two(n)
    d = len(bound.inputs)
    problem = {"num_vars": d, "names": list(bound.keys), "bounds": [[0.0, 1.0]] * d}
    u = sobol_sample.sample(problem, base, calc_second_order=False, scramble=True, seed=seed)
    return Samples(tuple(bound.keys), _to_values(bound, np.asarray(u, dtype=float)), seed, "saltelli", base)


def saltelli_ab_rows(samples: Samples) -> np.ndarray:
    """Indices of the A and B blocks of Saltelli's design (2N independent-design rows): the rows
    the percentiles and exceedance probabilities are estimated from."""
    d = len(samples.keys)
    step = d + 2
    n = samples.base
    idx = np.arange(n) * step
    return np.sort(np.concatenate([idx, idx + step - 1]))
