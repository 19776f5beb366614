"""``sizer uncertainty``: one design of one layout over N samples of its uncertain inputs.

>>> from sizer import load_architecture
>>> from sizer.constraints import load_constraints
>>> from sizer.uncertainty import load_uncertainty, run_uncertainty
>>> r = run_uncertainty(load_architecture("architectures/nsa_2hpt.toml"),
...                     load_constraints("constraints/baseline.toml"),
...                     load_uncertainty("uncertainty/nsa.toml"), samples=2000, seed=1)
>>> r.quantities["bearings.front.force_N"]["p95"], r.exceedance["bearing_front_N (dynamic)"]

Every sample is drawn up front from the seed (:mod:`.sampling`), cut into fixed chunks and
evaluated by the batched FE rotor (:mod:`.evaluate`) on the executor given (serial, a Dask
LocalCluster or a remote cluster: :mod:`sizer._distributed`); the chunks come back in
order, so the numbers are the same wherever they ran.
"""

from __future__ import annotations

import fnmatch
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .._distributed import SerialExecutor, chunks
from ..errors import InputError
from ..model.fe import ritz
from ..sizing.fe_solve import check_fe_inputs
from . import stats
from .evaluate import (
    DEFAULT_CHUNK,
    BatchEvaluator,
    BatchResult,
    design_architecture,
    evaluate_chunk,
    simulate_chunk,
    transient_rows,
)
from .sampling import monte_carlo, saltelli, saltelli_ab_rows
from .spec import BoundSpec, UncertaintySpec, bind

#: quantities charted in the workbook and given Sobol indices (a layout's bearings, mounts, segments)
KEY_PATTERNS = ("critical_speed_rad_s", "response.orbit_m", "bearings.*.force_N", "bearings.*.deflection_m",
                "mounts.*.peak_N", "stress.*.max_von_mises_Pa")

MAX_SAMPLES = 10_000_000
#: simulated samples per task (a simulation takes about a second)
TRANSIENT_CHUNK = 10


def key_quantities(names) -> list:
    return [n for pat in KEY_PATTERNS for n in names if fnmatch.fnmatchcase(n, pat)]


def quantity_unit(name: str) -> str:
    """SI unit of a quantity name (from its suffix, as the analyze JSON names carry it)."""
    leaf = name[:-len(".value")] if name.endswith(".value") else name
    for suffix, unit in (("_rad_s", "rad/s"), ("_Nm", "N m"), ("_Pa", "Pa"), ("_N", "N"), ("_kg", "kg"),
                         ("_rad", "rad"), ("_m", "m")):
        if leaf.endswith(suffix):
            return unit
    return "-"


@dataclass
class UncertaintyResult:
    """Percentiles, exceedance probabilities and sensitivities of one design (SI)."""

    architecture: str
    architecture_source: str
    constraint_set: str
    constraint_source: str
    spec: BoundSpec
    samples: object                      # sampling.Samples
    design: dict | None
    design_source: str | None
    quantities: dict
    exceedance: dict
    not_evaluated: list
    sensitivities: dict
    values: BatchResult = field(repr=False, default=None)
    rows_used: np.ndarray = field(repr=False, default=None)
    deterministic: dict = field(default_factory=dict)
    deterministic_exceeded: dict = field(default_factory=dict)
    wall_time_s: float = 0.0
    executor: str = "1 process (serial)"
    chunks: int = 1
    notes: list = field(default_factory=list)
    branch: str = ""
    eigen_solver: dict = field(default_factory=dict)
    windmill_speeds_rad_s: list = field(default_factory=list)
    windmill_description: str = ""

    @property
    def seed(self) -> int:
        return self.samples.seed

    @property
    def key_quantities(self) -> list:
        """The quantities the workbook charts (:data:`KEY_PATTERNS`), in that order."""
        return key_quantities(self.quantities)

    def ranked_sensitivities(self, name: str, top: int = 3) -> list:
        """The inputs that matter most for one quantity: [(key, measure, value)], largest first
        (Sobol's total index ST where the study computed it, else Spearman's rho)."""
        sens = self.sensitivities
        if "sobol" in sens and name in sens["sobol"]:
            st = sens["sobol"][name]["ST"]
            order = sorted(st, key=lambda k: -abs(st[k]))
            return [(k, "ST", st[k]) for k in order[:top]]
        rho = sens["spearman"].get(name, {})
        order = sorted(rho, key=lambda k: -abs(rho[k]))
        return [(k, "rho", rho[k]) for k in order[:top] if math.isfinite(rho[k])]

    def to_dict(self) -> dict:
        s = self.samples
        return {
            "architecture": self.architecture,
            "constraint_set": self.constraint_set,
            "uncertainty": self.spec.spec.to_dict(),
            "design": self.design,
            "design_source": self.design_source,
            "samples": int(self.rows_used.size),
            "evaluations": s.count,
            "sample_design": s.design,
            "saltelli_base": s.base if s.design == "saltelli" else None,
            "seed": s.seed,
            "inputs": [{"key": b.key, "target": b.target, "nominal": b.nominal, "unit": b.unit,
                        "distribution": b.input.describe(),
                        "sample_mean": float(np.mean(s.values[self.rows_used, j])),
                        "sample_std": float(np.std(s.values[self.rows_used, j], ddof=1))
                        if self.rows_used.size > 1 else 0.0}
                       for j, b in enumerate(self.spec.inputs)],
            "quantities": self.quantities,
            "exceedance": self.exceedance,
            "not_evaluated": self.not_evaluated,
            "sensitivities": self.sensitivities,
            "branch": self.branch,
            "executor": self.executor,
            "chunks": self.chunks,
            "wall_time_s": self.wall_time_s,
            "eigen_solver": self.eigen_solver,
            "windmill_speeds_rad_s": self.windmill_speeds_rad_s,
            "notes": self.notes,
        }


def check_samples(samples, source="--samples") -> int:
    if isinstance(samples, bool) or not isinstance(samples, int) or not 2 <= samples <= MAX_SAMPLES:
        raise InputError(source, source.lstrip("-"), samples, f"a whole number from 2 to {MAX_SAMPLES:,}")
    return samples


def check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError("--seed", "seed", seed, "a whole number >= 0")
    return seed


def prepare(architecture, constraints, spec: UncertaintySpec, design: dict | None = None):
    """Every input check of a study (exit 2 before any work): (layout with the design, bound spec)."""
    check_fe_inputs(architecture, constraints)
    arch_d = design_architecture(architecture, design)
    bound = bind(spec, arch_d, constraints, layout=architecture if design else None)
    return arch_d, bound


def run_uncertainty(architecture, constraints, spec: UncertaintySpec, design: dict | None = None,
                    samples: int = 1000, seed: int = 0, sobol: bool = False, executor=None,
                    chunk: int = DEFAULT_CHUNK, progress=None, design_source: str | None = None,
                    evaluator: BatchEvaluator | None = None, transient_samples: int = 0) -> UncertaintyResult:
    """Evaluate ``design`` (default: the layout's) over ``samples`` draws of the uncertain inputs.

    Parameters
    ----------
    sobol : Saltelli's design and Sobol indices (SALib); N (d + 2) evaluations with N the next
        power of two of ``samples``. Needs independent inputs: with a [correlation] table the
        study falls back to plain Monte Carlo and rank correlations (noted).
    executor : :class:`~sizer._distributed.SerialExecutor` (default) or an entered
        :class:`~sizer._distributed.DaskExecutor`
    chunk : samples per task (the cut is fixed by the sample count and this alone)
    transient_samples : with [transient.limits] in the set, simulate the blade-off event on the
        first K samples (each a full simulation, about a second): the peaks' percentiles and each
        transient limit's exceedance over those K, with its interval from K
    """
    check_samples(samples)
    check_seed(seed)
    if chunk < 1:
        raise InputError("--chunk", "chunk", chunk, "a whole number >= 1")
    t0 = time.perf_counter()
    notes = []
    if evaluator is None:
        arch_d, bound = prepare(architecture, constraints, spec, design)
        evaluator = BatchEvaluator(arch_d, constraints, bound)
    bound = evaluator.bound
    use_sobol = bool(sobol)
    if use_sobol and bound.correlation is not None:
        use_sobol = False
        notes.append("Sobol indices need independent inputs and the file correlates some: plain Monte Carlo and "
                     "rank (Spearman) correlations instead")
    draw = saltelli(bound, samples, seed) if use_sobol else monte_carlo(bound, samples, seed)
    if use_sobol and draw.base != samples:
        notes.append(f"Saltelli's design: N = {draw.base} (the power of two at or above --samples {samples}), "
                     f"{draw.count} evaluations")
    executor = executor or SerialExecutor()
    slices = chunks(draw.count, chunk)
    nominal = np.array([[b.nominal for b in bound.inputs]], dtype=float)
    made = {}

    def meanwhile():
        # this process's own part, while a cluster's workers evaluate the samples (after them, on
        # a serial executor): the deterministic answer, and the statistics' SciPy loaded
        made["det"] = evaluator(nominal)
        import scipy.stats  # noqa: F401  (the intervals and ranks of sizer.uncertainty.stats; 1 s to load)

    parts = executor.map(evaluate_chunk, [draw.values[s] for s in slices], shared=evaluator, progress=progress,
                         meanwhile=meanwhile)
    values = BatchResult.concatenate(parts)
    rows = saltelli_ab_rows(draw) if use_sobol else np.arange(draw.count)
    det = made["det"]
    quantities = {}
    for name, v in values.quantities.items():
        entry = stats.summary(v[rows])
        entry["deterministic"] = float(det.quantities[name][0])
        entry["unit"] = quantity_unit(name)
        quantities[name] = entry
    exceedance = {}
    for name, flags in values.exceeded.items():
        entry = stats.exceedance(flags[rows])
        entry["deterministic_exceeded"] = bool(det.exceeded[name][0])
        row = next(r for r in evaluator.rows if r.name == name)
        limit = evaluator.params.get(row.param) if row.limit_key else 0.0
        uncertain = any(b.target == "constraints" and b.param == row.param for b in bound.inputs)
        entry.update({"limit_key": row.limit_key, "kind": row.kind, "unit": row.unit,
                      "limit": float(limit) if limit is not None else None, "limit_uncertain": uncertain})
        exceedance[name] = entry
    not_evaluated = evaluator.skipped_rows()
    t_rows = transient_rows(evaluator)
    if transient_samples and not t_rows:
        notes.append(f"transient samples ({transient_samples}) asked for, but the set has no [transient.limits]: "
                     "nothing simulated")
    if transient_samples and t_rows:
        k = min(int(transient_samples), rows.size)
        picked = draw.values[rows[:k]]
        parts = executor.map(simulate_chunk, [picked[s] for s in chunks(k, TRANSIENT_CHUNK)], shared=evaluator,
                             progress=progress)
        peaks = {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}
        nominal_peaks = simulate_chunk(evaluator, nominal)
        for row in t_rows:
            key = row.param[len("transient."):]
            entry = stats.summary(peaks[key])
            entry["deterministic"] = float(nominal_peaks[key][0])
            entry["unit"] = quantity_unit(key)
            entry["samples_simulated"] = k
            quantities[f"transient.{key}"] = entry
            e = stats.exceedance(peaks[key] > peaks[f"limit.{key}"])
            e.update({"deterministic_exceeded": bool(nominal_peaks[key][0] > nominal_peaks[f"limit.{key}"][0]),
                      "limit_key": row.limit_key, "kind": row.kind, "unit": row.unit,
                      "limit": float(evaluator.params[row.param]),
                      "limit_uncertain": any(b.target == "constraints" and b.param == row.param for b in bound.inputs),
                      "simulated": k})
            exceedance[row.name] = e
        not_evaluated = [n for n in not_evaluated if n["constraint"] not in {r.name for r in t_rows}]
        notes.append(f"transient limits: the set's blade-off event simulated on the first {k} samples (their "
                     "peaks' percentiles and exceedance intervals are over those samples)")
    sens = sensitivities(bound, draw, values, rows, seed, use_sobol)
    result = UncertaintyResult(
        architecture=architecture.name, architecture_source=architecture.source,
        constraint_set=constraints.name, constraint_source=constraints.source, spec=bound, samples=draw,
        design=dict(design) if design else None, design_source=design_source, quantities=quantities,
        exceedance=exceedance, not_evaluated=not_evaluated, sensitivities=sens, values=values,
        rows_used=rows, deterministic={k: float(v[0]) for k, v in det.quantities.items()},
        deterministic_exceeded={k: bool(v[0]) for k, v in det.exceeded.items()},
        wall_time_s=time.perf_counter() - t0, executor=executor.describe(), chunks=len(slices), notes=notes,
        branch=evaluator.branch.label(), eigen_solver=eigen_solver_summary(evaluator, values, draw.count),
        windmill_speeds_rad_s=[float(w) for w in evaluator.grid], windmill_description=evaluator.windmill_description())
    return result


def eigen_solver_summary(evaluator: BatchEvaluator, values: BatchResult, count: int) -> dict:
    """How the samples' critical speeds were solved (stated in the JSON and the text report)."""
    if evaluator.ritz_start is None:
        out = {"method": "dense", "samples": count,
               "description": "every eigenvalue of every sample (Cholesky standard form)"}
    else:
        out = {"method": "certified Ritz", "samples": count, "relative_tolerance_omega_sq": ritz.RELATIVE_TOLERANCE,
               "pencils": dict(evaluator.ritz_start.counts), "dense_solves": int(values.dense_eigen_solves),
               "description": "the lowest criticals by subspace iteration from the nominal rotor's modes, each "
                              "sample certified (Kato-Temple bound and Sylvester inertia count); a sample not "
                              "certified is solved densely"}
    if evaluator.nominal_damped is not None:
        out["damped_mode"] = {
            "method": "Newton from the nominal damped forward-1 mode",
            "residual_tolerance": ritz.DAMPED_RESIDUAL_TOLERANCE, "min_mac": ritz.DAMPED_MIN_MAC,
            "dense_solves": int(values.dense_damped_solves),
            "description": "the damped forward-1 eigenpair at each sample's undamped forward-1 critical speed "
                           "(the damping-ratio and API 684 rows); a sample that does not converge or whose shape "
                           "is not its undamped forward-1 mode is solved by the state-space eigen-solve"}
    return out


def sensitivities(bound, draw, values, rows, seed, use_sobol) -> dict:
    """Spearman's rho of every input with every quantity; Sobol S1 / ST of the key ones."""
    keys = list(bound.keys)
    names = list(values.quantities)
    X = draw.values[rows]
    Y = np.column_stack([values.quantities[n][rows] for n in names])
    finite = np.isfinite(Y)
    whole = np.all(finite, axis=0)
    rho = np.zeros((len(names), len(keys)))
    if np.any(whole):
        rho[whole] = stats.spearman(X, Y[:, whole])
    # a quantity unbounded in some samples (a resonance): its rank correlation over the finite ones
    for i in np.nonzero(~whole)[0]:
        rho[i] = stats.spearman(X[finite[:, i]], Y[finite[:, i], i:i + 1])[0] if finite[:, i].sum() > 2 else 0.0
    out = {"method": "sobol" if use_sobol else "spearman",
           "inputs": keys,
           "spearman": {n: {k: float(rho[i, j]) for j, k in enumerate(keys)} for i, n in enumerate(names)}}
    if use_sobol:
        out["sobol"] = {n: stats.sobol_indices(keys, values.quantities[n], seed) for n in key_quantities(names)}
        out["sobol_estimator"] = ("SALib sobol.analyze: first-order (Saltelli 2010) and total (Jansen 1999) "
                                  "indices, 95 % bootstrap intervals")
    return out
