"""Trade study: every layout under every constraint set, one ``size()`` per case."""

from __future__ import annotations

import copy
import datetime as _dt
import os
import platform
from dataclasses import dataclass, field, replace
from pathlib import Path

import casadi
import numpy

from .. import __version__
from .._counts import check_starts, check_workers
from ..architecture import Architecture
from ..constraints import LOAD_CASE_DEFAULTS, ConstraintSet
from ..errors import InputError
from ..sizing import ProblemCache, SizingResult, check_inputs, size
from ..sizing.fe_params import structure_key
from ..sizing.fe_problem import FE_IPOPT_OPTIONS
from ..sizing.fe_verify import recheck_on_fe
from ..sizing.problem import IPOPT_OPTIONS
from ._events import emit, handled_by, pool_map

#: The shipped defaults (relative to the working directory, i.e. the repository root).
DEFAULT_LAYOUTS = ("architectures/nsa_1hpt.toml", "architectures/nsa_2hpt.toml")
DEFAULT_CONSTRAINT_DIR = "constraints"


def default_inputs(root=".") -> tuple[list[Path], list[Path]]:
    """The shipped NSA layouts and every shipped constraint set, or InputError if absent."""
    root = Path(root)
    layouts = [root / p for p in DEFAULT_LAYOUTS]
    missing = [p for p in layouts if not p.is_file()]
    if missing:
        raise InputError(missing[0], allowed="not found; run `sizer trade` from the repository root or name the "
                         "layout files")
    cons = sorted((root / DEFAULT_CONSTRAINT_DIR).glob("*.toml"))
    if not cons:
        raise InputError(root / DEFAULT_CONSTRAINT_DIR, allowed="holds no *.toml constraint sets; name them with -c")
    return layouts, cons


#: the IPOPT options each model's NLP is solved with (a warm start adds its own on top)
SOLVER_OPTIONS = {"fe": FE_IPOPT_OPTIONS, "reduced": IPOPT_OPTIONS}


def provenance(architectures, constraint_sets, extra=None, reduced_too: bool = False) -> dict:
    """Where every number came from: tool and library versions, time, input hashes, solver.

    The solver options are those of the model that was run, ``extra["model"]`` (default "fe",
    the model of ``sizer size``, ``transient`` and ``uncertainty``); ``reduced_too``: the reduced
    model answered the cases as well (an FE trade study's comparison), and its options are
    recorded beside them as ``reduced_solver_options``.
    """
    model = (extra or {}).get("model", "fe")
    info = {
        "tool": f"fbo-sizer {__version__}",
        "created": _dt.datetime.now(_dt.timezone.utc).astimezone().isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "casadi": casadi.__version__,
        "numpy": numpy.__version__,
        "solver": "IPOPT via CasADi nlpsol (exact Hessian)",
        "solver_options": dict(SOLVER_OPTIONS[model]),
        # the SHA-256 is of the file as read; "overrides" are the --set keys applied on top of it
        "inputs": [{"kind": "layout", "name": a.name, "file": a.source, "sha256": a.sha256,
                    "overrides": {k: v for k, v in a.overrides}} for a in architectures]
        + [{"kind": "constraint set", "name": c.name, "file": c.source, "sha256": c.sha256,
            "overrides": {k: v for k, v in c.overrides}} for c in constraint_sets],
    }
    if reduced_too and model != "reduced":
        info["reduced_solver_options"] = dict(SOLVER_OPTIONS["reduced"])
    info.update(extra or {})
    return info


@dataclass
class TradeStudy:
    """Results of a trade study: ``cases`` ordered by constraint set, then layout."""

    architectures: list
    constraint_sets: list
    cases: list = field(default_factory=list)
    provenance: dict = field(default_factory=dict)
    model: str = "fe"
    reduced: dict = field(default_factory=dict)    # (layout, set) -> the reduced model's answer
    rechecks: dict = field(default_factory=dict)   # (layout, set) -> that answer re-checked on the FE rotor
    extras: dict = field(default_factory=dict)     # (layout, set) -> case_extras' answer (see trade_study)

    def case(self, architecture: str, constraint_set: str) -> SizingResult:
        for c in self.cases:
            if c.architecture == architecture and c.constraint_set == constraint_set:
                return c
        raise KeyError((architecture, constraint_set))

    def to_dict(self) -> dict:
        """The ``sizer trade --json`` object: one ``sizer size --json`` object per case."""
        out = {"model": self.model, "cases": [c.to_dict() for c in self.cases]}
        if self.reduced:
            out["reduced"] = []
            for key, r in self.reduced.items():
                entry = r.to_dict()
                check = self.rechecks.get(key)
                if check is not None:
                    entry["checked_on_fe"] = {
                        "summary": check["summary"], "missed": check["missed"],
                        "worst_margin_percent": check["worst_margin_percent"],
                        "objective_on_fe": check["objective_on_fe"],
                        "constraints": [{"name": c.name, "value": c.value, "limit": c.limit, "unit": c.unit,
                                         "margin_percent": c.margin_percent} for c in check["rows"]]}
                out["reduced"].append(entry)
        return out


def _strip(result):
    """What crosses a process boundary: no CasADi objects."""
    result.nlp = None
    result.raw = None
    return result


def _size_cases(pairs, starts, model, compare_reduced, indices=None, case_extras=None, cache=None):
    """Size (layout, set) pairs in this process with one NLP cache (``cache``, default a new one);
    returns [(case, reduced, check, extra)] in order. Emits ("step", k, fraction) as case k's sizing
    advances and ("case", k, status) when it is done (:mod:`._events`); ``indices`` are the pairs'
    numbers in the study; ``case_extras(layout, set, case)``, if given, runs on each case here, once
    it is sized."""
    cache = cache or ProblemCache()
    out = []
    for k, (arch, cons) in zip(indices or range(len(pairs)), pairs):
        case = size(arch, cons, starts=starts, cache=cache, model=model,
                    progress=lambda fraction, k=k: emit("step", k, fraction))
        reduced = check = None
        if model == "fe" and compare_reduced and arch.has_reduced_model:
            reduced = size(arch, reduced_counterpart(cons), starts=starts, cache=cache, model="reduced")
            if reduced.optimal and case.nlp is not None:
                check = recheck_on_fe(case, arch, cons, reduced.design)
                check.pop("analysis", None)
        extra = case_extras(arch, cons, case) if case_extras is not None else None
        out.append((case, reduced, check, extra))
        emit("case", k, case.status)
    return out


def reduced_counterpart(constraints: ConstraintSet) -> ConstraintSet:
    """The set as the reduced model answers it beside the FE model: every load from its
    steady ("dynamic") case, as the FE loads are the steady redline response, unless the file
    names its [load_cases] itself. FE-only keys are ignored by the reduced model (noted)."""
    if constraints.explicit_load_cases:
        return constraints
    data = copy.deepcopy(dict(constraints.data))
    data["load_cases"] = {k: "dynamic" for k in LOAD_CASE_DEFAULTS}
    return replace(constraints, data=data)


def _worker(payload, cache=None):
    """The cases of one task in a worker process, with one NLP cache for the task (default a new one).
    Not one per process across its tasks: which tasks a process gets depends on timing, and a cached
    NLP carries what its earlier solves left (a reduced case's elastic diagnosis came out two ways in
    three identical trades), so every task starts from fresh NLPs and a study gives one answer."""
    pairs, starts, model, compare_reduced, indices, case_extras = payload
    if cache is None:
        cache = ProblemCache()
    return [(_strip(case), _strip(reduced) if reduced is not None else None, check, extra)
            for case, reduced, check, extra in _size_cases(pairs, starts, model, compare_reduced, indices,
                                                           case_extras, cache)]


def _dask_cases(shared, pairs):
    # a cache of the task's own: a cluster's worker outlives the study
    starts, model, compare_reduced, case_extras = shared
    return _worker((pairs, starts, model, compare_reduced, None, case_extras), ProblemCache())


def bundles(pairs, model) -> list[list[int]]:
    """The study's cases as the tasks of its processes: the cases of one layout whose sets have the
    same NLP structure (objective and rows; they differ in limits, bounds or windmill side, e.g.
    baseline and windmill_below) in one task, so that they share its NLPs (built once: a second
    case of the structure took 1.4 s less); every other case a task of its own. The tasks likely
    longest first: a set with transient limits re-solves after each simulation of the event, then
    the larger tasks; within that the study's order."""
    groups: dict = {}
    for k, (arch, cons) in enumerate(pairs):
        key = (id(arch), structure_key(arch, cons, None, None)) if model == "fe" else k
        groups.setdefault(key, []).append(k)
    tasks = list(groups.values())
    return sorted(tasks, key=lambda t: (not any(pairs[k][1].transient_limits for k in t), -len(t)))


def default_workers(n_cases: int) -> int:
    """Processes for a trade study: one per core, at most two, never more than cases."""
    return max(1, min(2, os.cpu_count() or 1, n_cases))


def trade_study(architectures: list[Architecture], constraint_sets: list[ConstraintSet], starts: int = 4,
                progress=None, model: str = "fe", compare_reduced: bool = True, workers: int | None = None,
                executor=None, case_extras=None) -> TradeStudy:
    """Size every layout under every constraint set.

    Parameters
    ----------
    architectures, constraint_sets : validated inputs
    starts : multistart count per case (see ``size``; the CLI's default, 4)
    progress : optional callable(done, total)
    model : "fe" (default) or "reduced"
    compare_reduced : with the FE model, also size each two-part layout on the reduced model
        and re-check that optimum on the FE rotor, so the workbook shows both answers
    workers : processes (default: one per core, at most two); each takes the next case when free
    executor : an entered :class:`~sizer._distributed.DaskExecutor` (``--scheduler``): each
        constraint set's cases go to the cluster as one task
    case_extras : optional callable(layout, set, case) -> a picklable value, run in the process
        that sized the case, right after it (a module-level function: it crosses to the worker
        processes); kept in ``study.extras[(layout name, set name)]``. The workbook's per-case
        drawings and Campbell solves are made this way (``sizer trade``), in parallel with the
        other cases' sizings instead of one after another at the end
    """
    names = [a.name for a in architectures]
    if len(set(names)) != len(names):
        raise InputError(architectures[0].source, "name", names[0], "each layout in a trade study needs its own name")
    set_names = [c.name for c in constraint_sets]
    if len(set(set_names)) != len(set_names):
        raise InputError(constraint_sets[0].source, "name", set_names[0],
                         "each constraint set in a trade study needs its own name")
    for cons in constraint_sets:       # every case's inputs are checked before any solve
        for arch in architectures:
            check_case(arch, cons, model)
    study = TradeStudy(list(architectures), list(constraint_sets), model=model)
    pairs = [(a, c) for c in constraint_sets for a in architectures]
    total = len(pairs)
    check_starts(starts)
    workers = default_workers(total) if workers is None else max(1, min(check_workers(workers), total))
    results = {}
    if executor is not None:
        groups = [[k for k, (_, c) in enumerate(pairs) if c is cons] for cons in constraint_sets]
        groups = [g for g in groups if g]

        def group_done(done, n, item=None):
            if progress:
                progress(sum(len(g) for g in groups[:done]), total, item=item and "cases finished")

        answers = executor.map(_dask_cases, [[pairs[k] for k in g] for g in groups],
                               shared=(starts, model, compare_reduced, case_extras), progress=group_done)
        for g, res in zip(groups, answers):
            for k, r in zip(g, res):
                results[k] = r
        workers = executor.workers
    else:
        under_way, finished = {}, set()

        def on_event(event):
            # a case's fraction done as its sizing advances; a line when a case is done
            kind, k, value = event
            if kind == "step":
                under_way[k] = float(value)
            else:
                finished.add(k)
                under_way.pop(k, None)
            if progress:
                a, c = pairs[k]
                # the line counts finished cases only: another case nearly done must not round it up
                progress(len(finished) + sum(under_way.values()), total,
                         item=f"{a.name} under '{c.name}': {value}" if kind == "case" else None,
                         finished=len(finished))

        if workers == 1:
            cache = ProblemCache()
            with handled_by(on_event):
                for k, pair in enumerate(pairs):
                    results[k] = _size_cases([pair], starts, model, compare_reduced, [k], case_extras, cache)[0]
        else:
            # each task to whichever process is free (:func:`bundles`: the likely longest first), so
            # no process idles while another finishes a heavy set
            tasks = bundles(pairs, model)
            answers = pool_map(_worker, [([pairs[k] for k in t], starts, model, compare_reduced, t, case_extras)
                                         for t in tasks], on_event, processes=workers)
            for t, answer in zip(tasks, answers):
                for k, r in zip(t, answer):
                    results[k] = r
    for k, (a, c) in enumerate(pairs):
        case, reduced, check, extra = results[k]
        study.cases.append(case)
        if extra is not None:
            study.extras[(a.name, c.name)] = extra
        if reduced is not None:
            study.reduced[(a.name, c.name)] = reduced
        if check is not None:
            study.rechecks[(a.name, c.name)] = check
    study.provenance = provenance(architectures, constraint_sets, {"starts_per_case": starts, "model": model,
                                                                   "workers": workers,
                                                                   **({"cluster": executor.describe()}
                                                                      if executor is not None else {})},
                                  reduced_too=bool(study.reduced))
    return study


def check_case(architecture, constraints, model) -> None:
    """The input errors a case would hit, raised before any solving (exit 2)."""
    check_inputs(architecture, constraints, model)
