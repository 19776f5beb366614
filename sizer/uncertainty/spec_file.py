"""Uncertainty files (``uncertainty/*.toml``) read and validated: which inputs are uncertain, how,
and how correlated.

::

    name = "nsa"                              # optional (default: the file name)
    description = "..."                       # optional

    [inputs."fan.hub_mass_kg"]                # any numeric layout or constraint key, dotted as in --set
    distribution = "normal"                   # normal | lognormal | uniform | triangular
    relative = true                           # parameters are factors on the nominal value (default false: SI)
    mean = 1.0
    std = 0.05
    truncate = [0.85, 1.15]                   # optional; inf / -inf for one side

    [correlation]                             # optional
    method = "gaussian-copula"                # or "iman-conover" (rank reordering of the marginal samples)
    measure = "rank"                          # the matrix holds rank (Spearman) correlations, or "normal-scores"
    keys = ["bearings.front_stiffness_N_per_m", "bearings.rear_stiffness_N_per_m"]
    matrix = [[1.0, 0.5], [0.5, 1.0]]         # symmetric, unit diagonal, positive definite

Every mistake is an :class:`~sizer.errors.InputError` (exit 2) naming the file, the key, the
value and what is allowed. :func:`~.binding.bind` then checks the keys against a layout and a
constraint set.
"""


import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._schema import load_toml
from ..errors import InputError
from .distributions import KINDS, Distribution

TOP_KEYS = ("name", "description", "inputs", "correlation")
INPUT_KEYS = ("distribution", "relative", "truncate", "mean", "std", "low", "high", "mode")
CORRELATION_KEYS = ("method", "measure", "keys", "matrix")
METHODS = ("gaussian-copula", "iman-conover")
#: the smallest eigenvalue a correlation matrix may have: below it the matrix is singular to
#: within rounding (a rank correlation of 1 converts to 2 sin(pi / 6) = 0.9999999999999999, whose
#: 2 x 2 matrix has the eigenvalue 1.1e-16 and still factorises), and its Cholesky factor, which
#: makes the correlated samples, amplifies rounding by 1 / sqrt(lambda_min)
MIN_CORRELATION_EIGENVALUE = 1e-10
MEASURES = ("rank", "normal-scores")


@dataclass(frozen=True)
class UncertainInput:
    key: str
    distribution: Distribution
    relative: bool = False

    def describe(self) -> str:
        return self.distribution.describe() + (" x nominal" if self.relative else "")


@dataclass(frozen=True)
class Correlation:
    method: str
    measure: str
    keys: tuple
    matrix: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class UncertaintySpec:
    name: str
    source: str
    sha256: str
    description: str
    inputs: tuple
    correlation: Correlation | None = None

    @property
    def keys(self) -> list:
        return [i.key for i in self.inputs]

    def to_dict(self) -> dict:
        out = {"name": self.name, "file": self.source, "sha256": self.sha256,
               "inputs": [{"key": i.key, "distribution": i.distribution.kind, "relative": i.relative,
                           "parameters": dict(zip(KINDS[i.distribution.kind], i.distribution.params)),
                           "truncate": list(i.distribution.truncate) if i.distribution.truncate else None}
                          for i in self.inputs]}
        if self.correlation is not None:
            c = self.correlation
            out["correlation"] = {"method": c.method, "measure": c.measure, "keys": list(c.keys),
                                  "matrix": c.matrix.tolist()}
        return out


def is_number(v) -> bool:
    """A number a float can hold (an integer of 400 digits is not one)."""
    if not isinstance(v, (int, float)) or isinstance(v, bool):
        return False
    try:
        float(v)
    except OverflowError:
        return False
    return True


def _allowed_params(kind):
    return ", ".join(KINDS[kind])


def _parse_input(source, key, table) -> UncertainInput:
    where = f"inputs.{quoted_key(key)}"
    if not isinstance(table, dict):
        raise InputError(source, where, table, "a table with distribution = ... and its parameters")
    for k in table:
        if k not in INPUT_KEYS:
            raise InputError(source, f"{where}.{k}", allowed="unknown key; allowed here: " + ", ".join(INPUT_KEYS),
                             has_value=False)
    kind = table.get("distribution")
    if kind is None:
        raise InputError(source, f"{where}.distribution", allowed="missing; required: one of "
                         + ", ".join(f'"{k}"' for k in KINDS), has_value=False)
    if kind not in KINDS:
        raise InputError(source, f"{where}.distribution", kind, "one of " + ", ".join(f'"{k}"' for k in KINDS))
    names = KINDS[kind]
    for k in ("mean", "std", "low", "high", "mode"):
        if k in table and k not in names:
            raise InputError(source, f"{where}.{k}", table[k], f"not a parameter of {kind}; {kind} takes "
                             f"{_allowed_params(kind)}")
    values = []
    for n in names:
        if n not in table:
            raise InputError(source, f"{where}.{n}", allowed=f"missing; {kind} needs {_allowed_params(kind)}",
                             has_value=False)
        v = table[n]
        if not is_number(v) or not math.isfinite(v):
            raise InputError(source, f"{where}.{n}", v, "a finite number")
        values.append(float(v))
    if kind in ("normal", "lognormal") and values[1] < 0:
        raise InputError(source, f"{where}.std", values[1], "a number >= 0 (0: no spread)")
    if kind == "lognormal" and values[0] <= 0:
        raise InputError(source, f"{where}.mean", values[0], "a number > 0 (a lognormal variable is positive)")
    if kind == "uniform" and not values[0] <= values[1]:
        raise InputError(source, f"{where}.low", values[0], f"at most {where}.high = {values[1]:g}")
    if kind == "triangular" and not values[0] <= values[1] <= values[2]:
        raise InputError(source, f"{where}.mode", values[1], f"low <= mode <= high (low = {values[0]:g}, "
                         f"high = {values[2]:g})")
    relative = table.get("relative", False)
    if not isinstance(relative, bool):
        raise InputError(source, f"{where}.relative", relative, "true (parameters are factors on the nominal "
                         "value) or false (SI values)")
    truncate = table.get("truncate")
    if truncate is not None:
        if (not isinstance(truncate, list) or len(truncate) != 2 or not all(is_number(v) for v in truncate)
                or any(math.isnan(v) for v in truncate) or not truncate[0] < truncate[1]):
            raise InputError(source, f"{where}.truncate", truncate, "a list [low, high] with low < high "
                             "(inf or -inf for an open side)")
        truncate = (float(truncate[0]), float(truncate[1]))
    dist = Distribution(kind, tuple(values), truncate)
    if truncate is not None and not dist.degenerate:
        lo, hi = dist.mass_bounds()
        if not hi - lo > 1e-12:
            raise InputError(source, f"{where}.truncate", list(truncate), f"keeps no probability of "
                             f"{dist.describe()}; the interval must overlap the distribution")
    if dist.degenerate and truncate is not None and not truncate[0] <= dist.centre <= truncate[1]:
        raise InputError(source, f"{where}.truncate", list(truncate), f"must contain the constant value "
                         f"{dist.centre:g}")
    return UncertainInput(key, dist, relative)


def quoted_key(key: str) -> str:
    return f'"{key}"' if "." in key or "[" in key else key


def _parse_correlation(source, table, keys) -> Correlation:
    if not isinstance(table, dict):
        raise InputError(source, "correlation", table, "a table: method, measure, keys, matrix")
    for k in table:
        if k not in CORRELATION_KEYS:
            raise InputError(source, f"correlation.{k}", allowed="unknown key; allowed here: "
                             + ", ".join(CORRELATION_KEYS), has_value=False)
    method = table.get("method", "gaussian-copula")
    if method not in METHODS:
        raise InputError(source, "correlation.method", method, "one of " + ", ".join(f'"{m}"' for m in METHODS))
    measure = table.get("measure", "rank")
    if measure not in MEASURES:
        raise InputError(source, "correlation.measure", measure, "one of " + ", ".join(f'"{m}"' for m in MEASURES))
    if method == "iman-conover" and measure != "rank":
        raise InputError(source, "correlation.measure", measure, 'Iman-Conover imposes rank correlations: "rank"')
    ck = table.get("keys")
    if not isinstance(ck, list) or len(ck) < 2 or not all(isinstance(k, str) for k in ck):
        raise InputError(source, "correlation.keys", ck, "a list of at least two keys of [inputs]")
    for k in ck:
        if k not in keys:
            raise InputError(source, "correlation.keys", k, "a key of [inputs]: " + ", ".join(keys))
    if len(set(ck)) != len(ck):
        raise InputError(source, "correlation.keys", ck, "each key once")
    m = table.get("matrix")
    n = len(ck)
    if (not isinstance(m, list) or len(m) != n
            or not all(isinstance(r, list) and len(r) == n and all(is_number(v) for v in r) for r in m)):
        raise InputError(source, "correlation.matrix", m, f"a {n} x {n} list of lists of numbers (one row per key)")
    a = np.array(m, dtype=float)
    if not np.all(np.isfinite(a)) or np.any(np.abs(a) > 1.0):
        raise InputError(source, "correlation.matrix", m, "entries between -1 and 1")
    if not np.allclose(np.diag(a), 1.0, atol=1e-12, rtol=0):
        raise InputError(source, "correlation.matrix", m, "ones on the diagonal")
    if not np.allclose(a, a.T, atol=1e-12, rtol=0):
        raise InputError(source, "correlation.matrix", m, "symmetric (matrix[i][j] = matrix[j][i])")
    converted = method == "gaussian-copula" and measure == "rank"
    target = normal_correlation(a, measure) if method == "gaussian-copula" else a
    smallest = float(np.linalg.eigvalsh(target)[0])
    if not smallest >= MIN_CORRELATION_EIGENVALUE:
        upper = np.abs(np.triu(a, 1))
        i, j = np.unravel_index(int(np.argmax(upper)), upper.shape)
        what = " after the rank-to-normal conversion 2 sin(pi r / 6)" if converted else ""
        raise InputError(source, "correlation.matrix", m, f"positive definite, its smallest eigenvalue at least "
                         f"{MIN_CORRELATION_EIGENVALUE:g}{what} (this one's is {smallest:.3g}): the correlations "
                         f"are singular or contradict each other; the pair nearest +-1 is {ck[i]} and {ck[j]} "
                         f"({a[i, j]:g}). Two inputs correlated by +-1 are one input: give one of them")
    return Correlation(method, measure, tuple(ck), a)


def normal_correlation(matrix: np.ndarray, measure: str) -> np.ndarray:
    """The normal-scores correlation of the Gaussian copula: rank r -> 2 sin(pi r / 6)
    (Pearson's relation for the bivariate normal), exact on the diagonal."""
    if measure == "normal-scores":
        return np.array(matrix, dtype=float)
    out = 2.0 * np.sin(np.pi * np.asarray(matrix, dtype=float) / 6.0)
    np.fill_diagonal(out, 1.0)
    return out


def uncertainty_from_dict(data, source="<dict>", sha256="", default_name="uncertainty") -> UncertaintySpec:
    if not isinstance(data, dict):
        raise InputError(source, allowed="expected a TOML table at the top level")
    for k in data:
        if k not in TOP_KEYS:
            raise InputError(source, k, allowed="unknown key; allowed here: " + ", ".join(TOP_KEYS), has_value=False)
    for k in ("name", "description"):
        if k in data and not isinstance(data[k], str):
            raise InputError(source, k, data[k], "a string")
    inputs = data.get("inputs")
    if not isinstance(inputs, dict) or not inputs:
        raise InputError(source, "inputs", allowed='missing; required: at least one [inputs."<key>"] table',
                         has_value=False)
    parsed = tuple(_parse_input(source, k, v) for k, v in inputs.items())
    corr = None
    if "correlation" in data:
        corr = _parse_correlation(source, data["correlation"], [p.key for p in parsed])
    return UncertaintySpec(data.get("name", default_name), str(source), sha256, data.get("description", ""),
                           parsed, corr)


def load_uncertainty(path) -> UncertaintySpec:
    """Read and validate an uncertainty file (InputError naming file, key and value)."""
    path = Path(path)
    data = load_toml(path)
    return uncertainty_from_dict(data, str(path), hashlib.sha256(path.read_bytes()).hexdigest(), path.stem)
