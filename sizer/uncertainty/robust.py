"""Robust sizing (``sizer size -u UNC.toml --robust P95``): the chosen percentile of every
constrained quantity within its limit, by a linearised mean + k sigma backoff, then checked by
an independent Monte-Carlo run.

For a row g(d, theta) <= U (theta the uncertain inputs, U possibly one of them) the margin
m = g - U (upper limits; L - g for lower ones) is linearised about the nominal inputs theta0
at the current design d:

    m(theta) ~ m(theta0) + J (theta - theta0),   J_j = [m(theta0 + s_j e_j) - m(theta0 - s_j e_j)] / (2 s_j)

with s_j the input's standard deviation (a secant over +-1 sigma, which carries some of the
curvature a tangent would miss). Then E[m] ~ m(theta0) + J (mu - theta0) and
Var[m] ~ J Sigma J^T, Sigma the inputs' covariance (truncation included; correlated inputs with
the file's matrix, a rank matrix read through 2 sin(pi r / 6)). P[m > 0] <= 1 - p asks
E[m] + k sigma_m <= 0 with k = Phi^-1(p), so the row is solved with its limit moved by the
backoff

    b = J (mu - theta0) + k sqrt(J Sigma J^T)      (row units; U - b, or L + b)

(:func:`sizer.sizing.fe_solve.size_fe` ``backoffs``). b depends on the design, so the sizing is
repeated from its last answer (warm start) with b recomputed at each optimum until b settles
(every change below ``tolerance`` of its limit). The J come from the scalar path the sizing's
verification uses (:func:`~sizer.sizing.fe_problem.evaluate_design` and each row's ``value``),
so the rows are the sizing's own.

Limits of the approximation (docs/uncertainty.md): the margin must be close to linear in the
inputs over a few sigma and close to normal, and a row that is a maximum over stations or
speeds may switch station; the independent Monte-Carlo check at the end (another seed, every
row the batched evaluation carries) states whether the target was met.
"""

from __future__ import annotations

import copy
import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy import special

from .._distributed import SerialExecutor, chunks
from ..architecture import architecture_from_dict
from ..errors import InputError
from ..sizing import ProblemCache, size
from ..sizing.fe_problem import evaluate_design, solve_parameters
from .evaluate import DEFAULT_CHUNK, BatchEvaluator, BatchResult, design_architecture, evaluate_chunk_margins
from .sampling import monte_carlo
from .spec import BoundSpec, bind, normal_correlation, tree_set
from .study import prepare, run_uncertainty

DEFAULT_CHECK_SAMPLES = 4000
#: the calibration draws this many times the check's samples: its quantile error then matters
#: half as much as the check's own sampling error
CALIBRATION_FACTOR = 4
MAX_PASSES = 8
#: the backoffs have settled when none moves by more than this many standard deviations of its margin
#: (0.01 sigma moves a 5 % exceedance by phi(1.645) x 0.01 = 0.1 percentage points)
TOLERANCE = 0.01


def parse_percentile(text) -> float:
    """"P95" / "p99.5" / "95" -> 95.0 (InputError otherwise)."""
    s = str(text).strip()
    raw = s[1:] if s[:1] in "Pp" else s
    try:
        p = float(raw)
    except ValueError:
        p = float("nan")
    if not (50.0 < p < 100.0):
        raise InputError("--robust", "robust", s, "a percentile P50 < Pxx < P100, e.g. P95 or P99")
    return p


@dataclass
class RobustResult:
    percentile: float
    k: float
    sizing: object                      # SizingResult of the last pass
    backoffs: dict                      # row name -> b [row units]
    sigma: dict                         # row name -> sigma of its margin
    shift: dict                         # row name -> J (mu - theta0)
    limits: dict
    units: dict
    history: list = field(default_factory=list)
    converged: bool = False
    last_change: float = 0.0
    check: object = None                # UncertaintyResult of the independent run
    verdicts: dict = field(default_factory=dict)
    passed: bool = False
    summary: str = ""
    skipped: list = field(default_factory=list)
    wall_time_s: float = 0.0
    linear_backoffs: dict = field(default_factory=dict)
    sampled_exceedance: dict = field(default_factory=dict)
    solved_backoffs: dict = field(default_factory=dict)     # the backoffs the final design was sized with
    sampled_sigma: dict = field(default_factory=dict)       # std of each row's margin in the calibration draws
    #: how many times each kind of backoff was evaluated at an optimum (the last evaluation of a
    #: kind that settles re-sizes nothing; the re-sizings are the entries of ``history``)
    evaluations: dict = field(default_factory=lambda: {"linearised": 0, "sampled": 0})

    @property
    def target(self) -> float:
        return 1.0 - self.percentile / 100.0

    @property
    def resizings(self) -> dict:
        """Sizings with each kind of backoff (the deterministic sizing before them not counted)."""
        kinds = [h["kind"] for h in self.history]
        return {k: kinds.count(k) for k in ("linearised", "sampled")}

    def to_dict(self) -> dict:
        return {
            "percentile": self.percentile, "k": self.k, "target_exceedance": self.target,
            "method": "per-row backoffs: linearised mean + k sigma (central differences over +-1 sigma of each "
                      "input at each optimum) iterated until they settle, then sampled quantiles of each row's "
                      "margin at the optimum (fixed draws, one standard error on the safe side) iterated until "
                      "they settle; an independent Monte-Carlo run checks the answer",
            "passes": len(self.history), "backoff_evaluations": dict(self.evaluations),
            "resizings": self.resizings, "converged": self.converged, "last_change_sigma": self.last_change,
            "calibration_exceedance": self.sampled_exceedance,
            "rows": {name: {"backoff": self.backoffs[name], "sized_with_backoff": self.solved_backoffs.get(name),
                            "linearised_backoff": self.linear_backoffs.get(name),
                            "sigma": self.sigma.get(name, 0.0), "sampled_sigma": self.sampled_sigma.get(name),
                            "mean_shift": self.shift.get(name, 0.0), "limit": self.limits.get(name),
                            "unit": self.units.get(name)} for name in self.backoffs},
            "not_backed_off": self.skipped,
            "history": self.history,
            "check": None if self.check is None else {
                "samples": self.check.samples.count, "seed": self.check.samples.seed,
                "exceedance": {k: dict(v, verdict=self.verdicts.get(k)) for k, v in self.check.exceedance.items()},
                "not_evaluated": self.check.not_evaluated,
                "passed": self.passed, "summary": self.summary},
            "wall_time_s": self.wall_time_s,
        }


def _margin(row, value, limit):
    return value - limit if row.kind == "upper" else limit - value


def input_covariance(bound: BoundSpec) -> tuple[np.ndarray, np.ndarray]:
    """(means, covariance) of the inputs [SI], truncation included; correlated as the file says."""
    means, stds = [], []
    for b in bound.inputs:
        m, s = b.input.distribution.moments()
        scale = b.nominal if b.input.relative else 1.0
        means.append(m * scale)
        stds.append(abs(s * scale))
    means, stds = np.array(means), np.array(stds)
    corr = np.eye(len(means))
    c = bound.correlation
    if c is not None:
        idx = [bound.keys.index(k) for k in c.keys]
        sub = normal_correlation(c.matrix, c.measure) if c.method == "gaussian-copula" else np.array(c.matrix)
        for a, i in enumerate(idx):
            for b_, j in enumerate(idx):
                corr[i, j] = sub[a, b_]
    return means, corr * np.outer(stds, stds)


class RowSensitivity:
    """Margins of the sizing's rows at a design, and their central differences in each input."""

    def __init__(self, architecture, constraints, spec, nlp):
        self.layout, self.constraints, self.spec, self.nlp = architecture, constraints, spec, nlp
        self.rows = [r for r in nlp.rows if r.limit_key and r.physical and r.load_case != "transient"]
        self.skipped = [{"constraint": r.name, "reason": "a transient row: its surrogate factor comes from the "
                                                            "simulation, which the backoff does not differentiate"}
                        for r in nlp.rows if r.limit_key and r.physical and r.load_case == "transient"]

    def _margins(self, arch, params):
        state = evaluate_design(arch, self.nlp.variables, {}, params, rotor=arch.rotor, spec=self.nlp.eval_spec)
        return np.array([_margin(r, r.value(state.ctx), float(params[r.param])) for r in self.rows])

    def at(self, design):
        """(bound spec at the design, margins at theta0, Jacobian (rows, inputs), input means, covariance)."""
        arch_d = design_architecture(self.layout, design)
        bound = bind(self.spec, arch_d, self.constraints, layout=self.layout)
        params0 = solve_parameters(arch_d, self.constraints, None)
        m0 = self._margins(arch_d, params0)
        means, cov = input_covariance(bound)
        J = np.zeros((len(self.rows), len(bound.inputs)))
        for j, b in enumerate(bound.inputs):
            s = math.sqrt(cov[j, j])
            if s == 0.0:
                continue
            lo_, hi_ = b.input.distribution.support()
            scale = b.nominal if b.input.relative else 1.0
            lo_, hi_ = sorted((lo_ * scale, hi_ * scale))
            # the +-1 sigma points, kept inside what the input can take (its support)
            plus, minus = min(b.nominal + s, hi_), max(b.nominal - s, lo_)
            if plus <= minus:
                continue
            m = []
            for v in (plus, minus):
                if b.target == "layout":
                    tree = design_tree_copy(arch_d)
                    tree_set(tree, list(b.parts), float(v))
                    arch = architecture_from_dict(tree, arch_d.source, validated=True)
                    m.append(self._margins(arch, params0))
                else:
                    params = dict(params0)
                    params[b.param] = float(v)
                    m.append(self._margins(arch_d, params))
            J[:, j] = (m[0] - m[1]) / (plus - minus)
        theta0 = np.array([b.nominal for b in bound.inputs])
        return bound, m0, J, means - theta0, cov


def design_tree_copy(arch):
    tree = copy.deepcopy(dict(arch.data))
    if arch.form == "explicit":
        for i, s in enumerate(arch.rotor.segments):
            tree["rotor"]["segment"][i]["elements"] = int(s.elements)
    return tree


def _calibrated_backoffs(architecture, constraints, spec, design, percentile, samples, seed, executor):
    """Backoffs from sampled quantiles at ``design``: b = Q_(1 - a')(m) - m(theta0) per row the
    batched evaluation carries, a' = :func:`calibration_level` (the target a = 1 - p/100 less the
    estimate's sampling error). Returns ({row: b}, {row: sampled exceedance}, {row: std of m})."""
    arch_d = design_architecture(architecture, design)
    bound = bind(spec, arch_d, constraints, layout=architecture)
    ev = BatchEvaluator(arch_d, constraints, bound)
    draw = monte_carlo(bound, samples, seed)
    ex = executor or SerialExecutor()
    parts = ex.map(evaluate_chunk_margins, [draw.values[sl] for sl in chunks(draw.count, DEFAULT_CHUNK)], shared=ev)
    res = BatchResult.concatenate(parts)
    nominal = ev(np.array([[b.nominal for b in bound.inputs]], dtype=float), margins=True)
    a = 1.0 - percentile / 100.0
    a_cal = calibration_level(a, samples)
    out, prob, spread = {}, {}, {}
    for name, m in res.margins.items():
        q = float(np.quantile(m, 1.0 - a_cal))
        out[name] = max(0.0, q - float(nominal.margins[name][0]))
        prob[name] = float(np.mean(m > 0.0))
        spread[name] = float(np.std(m))
    return out, prob, spread


#: one-sided 95 % normal quantile: the calibration aims below the target by this many standard errors
CALIBRATION_Z = 1.6449


def calibration_level(a: float, n: int) -> float:
    """The exceedance the sampled backoff aims at: a - z sqrt(a (1 - a) / n), so that the target a
    is the upper one-sided 95 % confidence bound of the calibration sample's estimate."""
    return max(a - CALIBRATION_Z * math.sqrt(a * (1.0 - a) / n), 0.5 / n)


def robust_size(architecture, constraints, spec, percentile: float, starts: int = 4,
                check_samples: int = DEFAULT_CHECK_SAMPLES, seed: int = 0, executor=None, progress=None,
                max_passes: int = MAX_PASSES, tolerance: float = TOLERANCE, log=None, calibrate: bool = True,
                calibration_samples: int | None = None, transient_samples: int = 0) -> RobustResult:
    """Size ``architecture`` so that the ``percentile`` of each constrained quantity meets its limit.

    The linearised backoffs are iterated to convergence first; with ``calibrate`` they are then
    replaced, for every row the batched evaluation carries, by sampled quantiles of the row's
    margin at the current optimum (``calibration_samples`` draws, default 4 x ``check_samples``,
    seed + 1, the same draws each pass) and the sizing repeated until those settle too. The
    independent check draws ``check_samples`` with ``seed``; with ``transient_samples`` K it also
    simulates the set's blade-off event on K of them (the transient limits get no backoff, so
    this is where they are judged)."""
    t0 = time.perf_counter()
    prepare(architecture, constraints, spec)            # every input error before any solve (exit 2)
    k = float(special.ndtri(percentile / 100.0))
    cache = ProblemCache()
    result = size(architecture, constraints, starts=starts, cache=cache, transient=False)
    history = [{"pass": 0, "kind": "deterministic", "status": result.status, "objective": result.objective_value,
                "max_backoff_change": None}]
    backoffs, sigma, shift, limits, units = {}, {}, {}, {}, {}
    out = RobustResult(percentile, k, result, backoffs, sigma, shift, limits, units, history)
    if not result.optimal:
        out.summary = f"the deterministic sizing is {result.status}: no robust sizing from it"
        out.wall_time_s = time.perf_counter() - t0
        return out
    nominal_params = solve_parameters(architecture, constraints, None)

    def resize(kind, change):
        nonlocal result
        nxt = size(architecture, constraints, starts=starts, cache=cache, warm_start=result, transient=False,
                   backoffs=dict(backoffs))
        if not nxt.optimal:
            # a warm start from the previous answer may fail where the multistart finds the branch
            nxt = size(architecture, constraints, starts=max(starts, 4), cache=cache, transient=False,
                       backoffs=dict(backoffs))
        history.append({"pass": len(history), "kind": kind, "status": nxt.status, "objective": nxt.objective_value,
                        "max_backoff_change": change, "backoffs": dict(backoffs)})
        result = nxt
        out.sizing = result
        out.solved_backoffs = dict(backoffs)
        return result.optimal

    def relative_change(new, spread):
        """Largest change of a backoff in standard deviations of its margin (1e-9 of the limit when
        the margin has no spread)."""
        return max((abs(new[n] - backoffs.get(n, 0.0)) / max(spread.get(n, 0.0), 1e-9 * abs(limits[n]), 1e-300)
                    for n in new), default=0.0)

    change = math.inf
    ok = True
    for p in range(1, max_passes + 1):                  # 1. linearised mean + k sigma
        sens = RowSensitivity(architecture, constraints, spec, result.nlp)
        bound, m0, J, dmu, cov = sens.at(result.design)
        var = np.einsum("ij,jk,ik->i", J, cov, J)
        new = {}
        for i, row in enumerate(sens.rows):
            s_i = math.sqrt(max(var[i], 0.0))
            sh = float(J[i] @ dmu)
            new[row.name] = max(0.0, sh + k * s_i)
            sigma[row.name], shift[row.name] = s_i, sh
            limits[row.name] = float(nominal_params[row.param])
            units[row.name] = row.unit
        out.skipped = sens.skipped
        change = relative_change(new, sigma)
        backoffs.update(new)
        out.evaluations["linearised"] = p
        settled = change <= tolerance and p > 1
        if log:
            log(f"robust: linearised backoffs, evaluation {p}: largest change {change:.3g} sigma; "
                + ("settled" if settled else f"re-sizing {p} with them"))
        if settled:
            break
        ok = resize("linearised", change)
        if not ok:
            break
    out.linear_backoffs = dict(backoffs)
    if not ok:
        out.sampled_sigma = {}
    if ok and calibrate:                                # 2. sampled quantiles at the optimum
        n_cal = calibration_samples or CALIBRATION_FACTOR * check_samples
        for p in range(1, max_passes + 1):
            new, prob, spread = _calibrated_backoffs(architecture, constraints, spec, result.design, percentile,
                                                     n_cal, seed + 1, executor)
            change = relative_change(new, spread)
            backoffs.update(new)
            out.sampled_exceedance = prob
            out.sampled_sigma = spread
            out.evaluations["sampled"] = p
            if log:
                log(f"robust: sampled-quantile backoffs ({n_cal} draws), evaluation {p}: largest change "
                    f"{change:.3g} sigma, largest sampled exceedance {max(prob.values(), default=0.0):.4f}; "
                    + ("settled" if change <= tolerance else f"re-sizing {p} with them"))
            if change <= tolerance:
                break
            ok = resize("sampled", change)
            if not ok:
                break
    out.last_change = change
    out.converged = result.optimal and change <= tolerance
    if result.optimal:
        out.check = run_uncertainty(architecture, constraints, spec, design=result.design, samples=check_samples,
                                    seed=seed, executor=executor, progress=progress, design_source="the robust optimum",
                                    transient_samples=transient_samples)
        target = out.target
        missed = []
        for name, e in out.check.exceedance.items():
            if e["ci_high"] <= target:
                v = "meets the target"
            elif e["ci_low"] > target:
                v = "MISSES the target"
                missed.append(name)
            else:
                v = "consistent with the target (the target is inside the 95 % interval)"
            out.verdicts[name] = v
        out.passed = not missed and out.converged
        worst = max(out.check.exceedance.items(), key=lambda kv: kv[1]["probability"], default=None)
        if missed:
            out.summary = f"{len(missed)} limit(s) miss the target P(exceeded) <= {target:.4g}: " + ", ".join(missed)
        elif worst is not None:
            out.summary = (f"every evaluated limit meets P(exceeded) <= {target:.4g} within its 95 % interval; the "
                           f"largest is {worst[0]} at {worst[1]['probability']:.4f} [{worst[1]['ci_low']:.4f}, "
                           f"{worst[1]['ci_high']:.4f}]")
        if not out.converged:
            out.summary += f"; the backoffs did not settle in {max_passes} passes"
    else:
        out.summary = f"the sizing with the backoffs is {result.status}"
    out.wall_time_s = time.perf_counter() - t0
    return out
