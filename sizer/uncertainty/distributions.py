"""The four input distributions, optionally truncated, as inverse CDFs of a uniform variate.

Every sample is drawn as x = F^-1(u) with u uniform in (0, 1): plain Monte Carlo,
the Gaussian copula and Saltelli's design all produce u first, so one transform serves
them all. Truncation to [a, b] maps u onto [F(a), F(b)] before the inverse (exact
inverse-CDF truncation, no rejection, so a seed fixes every sample).

* ``normal``: mean, std (std = 0: the constant mean)
* ``lognormal``: mean, std of the variable itself (not of its log): sigma_ln^2 =
  ln(1 + (std/mean)^2), mu_ln = ln(mean) - sigma_ln^2 / 2
* ``uniform``: low, high
* ``triangular``: low, mode, high
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import special

KINDS = {
    "normal": ("mean", "std"),
    "lognormal": ("mean", "std"),
    "uniform": ("low", "high"),
    "triangular": ("low", "mode", "high"),
}

#: u is kept this far inside (0, 1): F^-1(0) of an unbounded distribution is infinite
U_EPS = 2.0 ** -53


@dataclass(frozen=True)
class Distribution:
    """One input distribution (parameters in the units of the key, or factors when relative).

    truncate : (low, high) or None; either end may be +-inf
    """

    kind: str
    params: tuple
    truncate: tuple | None = None

    # ----------------------------------------------------------------- untruncated CDF and inverse
    def _lognormal(self):
        mean, std = self.params
        s2 = math.log1p((std / mean) ** 2)
        return math.log(mean) - 0.5 * s2, math.sqrt(s2)

    def _cdf(self, x):
        x = np.asarray(x, dtype=float)
        k = self.kind
        if k == "normal":
            mean, std = self.params
            return special.ndtr((x - mean) / std)
        if k == "lognormal":
            mu, s = self._lognormal()
            with np.errstate(divide="ignore"):
                return np.where(x > 0, special.ndtr((np.log(np.maximum(x, 1e-300)) - mu) / s), 0.0)
        if k == "uniform":
            lo, hi = self.params
            return np.clip((x - lo) / (hi - lo), 0.0, 1.0)
        lo, mode, hi = self.params
        left = np.where(mode > lo, (x - lo) ** 2 / ((hi - lo) * max(mode - lo, 1e-300)), 0.0)
        right = np.where(hi > mode, 1.0 - (hi - x) ** 2 / ((hi - lo) * max(hi - mode, 1e-300)), 1.0)
        return np.clip(np.where(x <= lo, 0.0, np.where(x < mode, left, np.where(x < hi, right, 1.0))), 0.0, 1.0)

    def _ppf(self, u):
        k = self.kind
        if k == "normal":
            mean, std = self.params
            return mean + std * special.ndtri(u)
        if k == "lognormal":
            mu, s = self._lognormal()
            return np.exp(mu + s * special.ndtri(u))
        if k == "uniform":
            lo, hi = self.params
            return lo + u * (hi - lo)
        lo, mode, hi = self.params
        c = (mode - lo) / (hi - lo)
        return np.where(u < c, lo + np.sqrt(u * (hi - lo) * (mode - lo)),
                        hi - np.sqrt((1.0 - u) * (hi - lo) * (hi - mode)))

    @property
    def degenerate(self) -> bool:
        """No spread: every sample is the same number."""
        if self.kind in ("normal", "lognormal"):
            return self.params[1] == 0
        return self.params[0] == self.params[-1]

    @property
    def centre(self) -> float:
        """The value of a degenerate distribution (and the nominal of the others' reports)."""
        if self.kind in ("normal", "lognormal"):
            return float(self.params[0])
        if self.kind == "uniform":
            return 0.5 * (self.params[0] + self.params[1])
        return float(self.params[1])

    def mass_bounds(self) -> tuple[float, float]:
        """(F(a), F(b)) of the truncation (0, 1 without one)."""
        if self.truncate is None:
            return 0.0, 1.0
        a, b = self.truncate
        return float(self._cdf(a)), float(self._cdf(b))

    def ppf(self, u) -> np.ndarray:
        """x = F^-1(u) of the (truncated) distribution for u in [0, 1)."""
        u = np.asarray(u, dtype=float)
        if self.degenerate:
            return np.full(u.shape, self.centre)
        lo, hi = self.mass_bounds()
        u = lo + np.clip(u, U_EPS, 1.0 - U_EPS) * (hi - lo)
        x = self._ppf(u)
        if self.truncate is not None:          # rounding at the ends of the truncation
            x = np.clip(x, self.truncate[0], self.truncate[1])
        return x

    def support(self) -> tuple[float, float]:
        """Smallest and largest value a sample can take (truncation included)."""
        if self.degenerate:
            return self.centre, self.centre
        if self.kind == "normal":
            lo, hi = -math.inf, math.inf
        elif self.kind == "lognormal":
            lo, hi = math.ulp(0.0), math.inf      # open at 0: every sample is > 0
        else:
            lo, hi = float(self.params[0]), float(self.params[-1])
        if self.truncate is not None:
            lo, hi = max(lo, self.truncate[0]), min(hi, self.truncate[1])
        return lo, hi

    def moments(self) -> tuple[float, float]:
        """Mean and standard deviation, truncation included (numerically, on 20001 quantiles)."""
        if self.degenerate:
            return self.centre, 0.0
        u = (np.arange(20001) + 0.5) / 20001
        x = self.ppf(u)
        return float(np.mean(x)), float(np.std(x))

    def describe(self) -> str:
        names = KINDS[self.kind]
        text = f"{self.kind}(" + ", ".join(f"{n}={v:.6g}" for n, v in zip(names, self.params)) + ")"
        if self.truncate is not None:
            text += f" truncated to [{self.truncate[0]:.6g}, {self.truncate[1]:.6g}]"
        return text
