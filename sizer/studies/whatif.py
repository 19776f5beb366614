"""What-if sweeps: one constraint-file or layout key (or a grid of two), warm-started.

Each point re-solves the same NLP (limits and layout parameters are solve-time
inputs) from its neighbour's solution. With ``workers > 1`` the points are split
into contiguous blocks, one per process; each block warm-starts within itself
and its first point starts from the layout design.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._counts import MAX_POINTS_PER_KEY, MAX_SWEEP_POINTS, check_sweep_size, check_workers
from .._schema import Field, PatternTable, Table, typical_warning
from ..architecture import Architecture, _top_schema, apply_overrides, architecture_from_dict
from ..constraints import SCHEMA as CONSTRAINT_SCHEMA
from ..constraints import ConstraintSet, constraints_from_dict, design_quantity
from ..errors import InputError
from ..inputs.coupled import NotIsotropic
from ..sizing import ProblemCache, check_inputs, size
from ._events import emit, handled_by, pool_map
from .trade import provenance


@dataclass(frozen=True)
class SweepAxis:
    """One varied key: ``values`` from START to STOP in N even steps."""

    key: str
    target: str            # "constraints" | "layout"
    values: tuple
    unit: str
    #: the first value outside the key's typical range, as an InputWarning naming --vary
    warnings: tuple = ()


def _field_at(schema, dotted: str):
    node: Any = schema
    for part in dotted.split("."):
        if isinstance(node, PatternTable):
            if part in node.fields:
                node = node.fields[part]
                continue
            node = next((spec for rx, spec, _ in node.patterns if rx.match(part)), None)
            if node is None:
                return None
            continue
        if isinstance(node, Table):
            node = node.fields
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def parse_vary(text: str, architecture: Architecture) -> SweepAxis:
    """``KEY=START:STOP:N`` -> SweepAxis, or InputError (exit 2) naming what is wrong."""
    src = "--vary"
    if "=" not in text:
        raise InputError(src, text, allowed="expected KEY=START:STOP:N, e.g. limits.mount_rear_N=150e3:400e3:11",
                         has_value=False)
    key, spec = (s.strip() for s in text.split("=", 1))
    root = key.split(".")[0]
    layout_schema = _top_schema(architecture.fan_method)
    if root in CONSTRAINT_SCHEMA:
        target, spec_field = "constraints", _field_at(CONSTRAINT_SCHEMA, key)
    elif root in layout_schema:
        target, spec_field = "layout", _field_at(layout_schema, key)
    else:
        spec_field = None
        target = ""
    if not isinstance(spec_field, Field) or spec_field.kind not in ("float", "int"):
        raise InputError(src, key, allowed="not a numeric key of the constraint file (limits.*, critical_speed.*, "
                         "strength.*, design.<var>.lower/upper) or of the layout (rotor.*, shaft.*, bearings.*, "
                         "fan.*, mounts.*, structure.*)", has_value=False)
    parts = spec.split(":")
    if len(parts) != 3:
        raise InputError(src, key, spec, "expected START:STOP:N")
    try:
        start, stop = float(parts[0]), float(parts[1])
    except ValueError:
        raise InputError(src, key, spec, "START and STOP must be numbers and N a whole number") from None
    n_text = parts[2].strip().lstrip("+")
    if not n_text.isdigit():
        raise InputError(src, key, spec, f"N must be a whole number of points, from 2 to {MAX_POINTS_PER_KEY}")
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise InputError(src, key, spec, "START and STOP must be finite")
    n = int(n_text) if len(n_text) <= 9 else MAX_POINTS_PER_KEY + 1
    if n < 2:
        raise InputError(src, key, spec, "N must be at least 2 points")
    if n > MAX_POINTS_PER_KEY:
        raise InputError(src, key, spec, f"N must be at most {MAX_POINTS_PER_KEY} points per key "
                         f"({MAX_SWEEP_POINTS} in a grid)")
    if start == stop:
        raise InputError(src, key, spec, "START and STOP must differ for a sweep")
    values = tuple(float(v) for v in np.linspace(start, stop, n))
    if spec_field.kind == "int":
        values = tuple(int(round(v)) for v in values)
        if len(set(values)) != len(values):
            raise InputError(src, key, spec, f"a whole-number key takes at most {abs(round(stop) - round(start)) + 1} "
                             f"distinct points between {start:g} and {stop:g}")
    quantity = spec_field.quantity
    if target == "constraints" and key.startswith("design.") and key.count(".") == 2:
        quantity = design_quantity(key.split(".")[1])
    for i, value in enumerate(values if quantity else ()):
        warning = typical_warning(src, key, value, quantity)
        if warning is not None:      # the first such value of the sweep stands for the others
            warning.allowed = f"value {i + 1} of {len(values)} of the sweep; {warning.allowed}"
            return SweepAxis(key, target, values, spec_field.unit, (warning,))
    return SweepAxis(key, target, values, spec_field.unit)


@dataclass
class WhatIfPoint:
    values: dict
    result: Any            # SizingResult
    index: tuple

    def to_dict(self) -> dict:
        r = self.result
        return {"values": dict(self.values), "status": r.status,
                "objective": {"name": r.objective_name, "value": r.objective_value, "unit": r.objective_unit},
                "design": r.design,
                "constraints": [{"name": c.name, "value": c.value, "lower": c.lower, "upper": c.upper,
                                 "unit": c.unit, "active": c.active, "multiplier": c.multiplier,
                                 "multiplier_unit": c.multiplier_unit,
                                 "margin_percent": c.margin_percent, "limit": c.limit, "limit_key": c.limit_key}
                                for c in r.constraints],
                "solver": {k: r.solver[k] for k in ("return_status", "iterations", "solve_wall_time_s",
                                                    "warm_started")}}


@dataclass
class WhatIfStudy:
    architecture: Any
    constraints: Any
    axes: list
    points: list = field(default_factory=list)
    wall_time_s: float = 0.0
    workers: int = 1
    provenance: dict = field(default_factory=dict)
    model: str = "fe"

    @property
    def engine(self) -> str:
        """What every point's rotor stands on: "coupled" (its casing, mounts and pylon) or "rigid" (ground)."""
        return "coupled" if self.architecture.coupled else "rigid"

    def to_dict(self) -> dict:
        """The ``sizer whatif --json`` object; points in sweep order."""
        return {"model": self.model, "engine": self.engine, "varied": [a.key for a in self.axes],
                "points": [p.to_dict() for p in self.points]}


def _grid(axes) -> list[tuple]:
    if len(axes) == 1:
        return [(i,) for i in range(len(axes[0].values))]
    return [(i, j) for i in range(len(axes[0].values)) for j in range(len(axes[1].values))]


def _inputs_at(base_arch_data, base_cons_data, arch, cons, axes, index):
    arch_over, cons_over = {}, {}
    for axis, i in zip(axes, index):
        value = axis.values[i]
        (arch_over if axis.target == "layout" else cons_over)[axis.key] = value
    a = arch if not arch_over else architecture_from_dict(
        apply_overrides(base_arch_data, arch_over, arch.source), arch.source, arch.sha256)
    if arch.coupled and not a.coupled:          # a layout key's point stands where the sweep's layout does
        try:
            a = a.on_structure()
        except NotIsotropic as exc:
            raise InputError(arch.source, allowed=f"the coupled engine cannot take this point's structure ({exc}): "
                             "sweep it with --engine rigid", has_value=False) from None
    c = cons if not cons_over else constraints_from_dict(
        apply_overrides(base_cons_data, cons_over, cons.source), cons.source, cons.sha256, cons.name)
    values = {axis.key: axis.values[i] for axis, i in zip(axes, index)}
    return a, c, values


def _point_error(axes, index, exc: InputError) -> InputError:
    """An error at one point of a sweep, naming --vary and the point."""
    number = (index[0] * len(axes[1].values) + index[1] if len(axes) == 2 else index[0]) + 1
    total = math.prod(len(a.values) for a in axes)
    where = ", ".join(f"{a.key} = {a.values[i]:g}" for a, i in zip(axes, index))
    return InputError("--vary", allowed=f"at point {number} of {total} ({where}): {exc.message}")


def _neighbour(previous: dict, index: tuple):
    """The solved grid neighbour to warm-start from: the previous point on the row, else
    the point below it in the previous row."""
    if len(index) == 1:
        return previous.get((index[0] - 1,))
    i, j = index
    return previous.get((i, j - 1)) or previous.get((i - 1, j))


def _solve_block(arch, cons, axes, indices, model="fe"):
    """Solve a contiguous block of grid points, each warm-started from the previous one. Emits
    ("point", values, status) as each is done (:mod:`._events`)."""
    base_arch, base_cons = arch.raw, cons.data   # apply_overrides copies; these stay untouched
    cache = ProblemCache()
    out = []
    previous = {}
    for index in indices:
        try:
            a, c, values = _inputs_at(base_arch, base_cons, arch, cons, axes, index)
            neighbour = _neighbour(previous, index)
            # the blade-off simulation and the optimum's report analysis of each point are skipped
            # (a sweep wants the steady trends; a set with [transient.limits] still simulates,
            # since those limits are constraints)
            result = size(a, c, cache=cache, warm_start=neighbour if neighbour and neighbour.optimal else None,
                          model=model, transient=False, analysis=False)
        except InputError as exc:
            raise _point_error(axes, index, exc) from None
        previous[index] = result
        out.append(WhatIfPoint(values, result, index))
        emit("point", ", ".join(f"{key} = {v:g}" for key, v in values.items()), result.status)
    return out


def _worker(payload):
    arch, cons, axes, indices, model = payload
    points = _solve_block(arch, cons, axes, indices, model=model)
    for p in points:           # what crosses the process boundary: no CasADi objects
        p.result.nlp = None
        p.result.raw = None
    return points


def _dask_block(shared, indices):
    arch, cons, axes, model = shared
    return _worker((arch, cons, axes, indices, model))


def check_sweep(architecture: Architecture, constraints: ConstraintSet, axes: list, model: str = "fe",
                workers: int = 1) -> None:
    """Every input error of a sweep, raised before its first solve (exit 2): the axes, the
    processes, the number of points and every point's whole input."""
    if not 1 <= len(axes) <= 2:
        raise InputError("--vary", allowed="give one --vary for a sweep or two for a grid")
    if len(axes) == 2 and axes[0].key == axes[1].key:
        raise InputError("--vary", axes[1].key, allowed="the two --vary keys must differ", has_value=False)
    check_workers(workers)
    check_sweep_size([len(a.values) for a in axes])
    check_points(architecture, constraints, axes, model)


def check_points(architecture: Architecture, constraints: ConstraintSet, axes: list, model: str = "fe") -> None:
    """Every point's whole input -- the files with the point's values, the bounds and the model's
    own rules, as a sizing checks them before its solve -- before the first solve (about 1 ms a
    point): a bad value is exit 2 at once, naming --vary and the point."""
    for index in _grid(axes):
        try:
            a, c, _ = _inputs_at(architecture.raw, constraints.data, architecture, constraints, axes, index)
            check_inputs(a, c, model)
        except InputError as exc:
            raise _point_error(axes, index, exc) from None


def whatif_study(architecture: Architecture, constraints: ConstraintSet, axes: list[SweepAxis],
                 workers: int = 1, progress=None, model: str = "fe", executor=None) -> WhatIfStudy:
    """Sweep one or two keys; every grid point is sized, and none is dropped.

    Parameters
    ----------
    axes : one or two SweepAxis (from :func:`parse_vary`); two make a grid
    workers : processes to run the points in (contiguous blocks)
    progress : optional callable(done, total), called in the main process
    executor : an entered :class:`~sizer._distributed.DaskExecutor` (``--scheduler``): the
        blocks (one per worker, or ``workers`` of them) run on its cluster instead
    """
    check_sweep(architecture, constraints, axes, model, workers)
    indices = _grid(axes)
    t0 = time.perf_counter()
    study = WhatIfStudy(architecture, constraints, list(axes), workers=workers, model=model)
    total = len(indices)
    if executor is not None:
        n_blocks = max(1, min(total, workers if workers > 1 else executor.workers))
        size_ = math.ceil(total / n_blocks)
        blocks = [indices[i:i + size_] for i in range(0, total, size_)]
        def block_done(k, n, item=None):
            if progress:
                progress(min(total, k * size_), total, item=item and "points finished")

        for block_points in executor.map(_dask_block, blocks, shared=(architecture, constraints, axes, model),
                                         progress=block_done):
            study.points.extend(block_points)
        study.workers = len(blocks)
    else:
        finished = []

        def on_event(event):
            _, where, status = event
            finished.append(where)
            if progress:
                progress(len(finished), total, item=f"{where}: {status}")

        if workers == 1 or total < 2 * workers:
            with handled_by(on_event):
                study.points = _solve_block(architecture, constraints, axes, indices, model=model)
            study.workers = 1
        else:
            size_ = math.ceil(total / workers)
            blocks = [indices[i:i + size_] for i in range(0, total, size_)]
            for block_points in pool_map(_worker, [(architecture, constraints, axes, b, model) for b in blocks],
                                         on_event):
                study.points.extend(block_points)
    study.wall_time_s = time.perf_counter() - t0
    study.provenance = provenance([architecture], [constraints],
                                  {"varied": [f"{a.key} = {a.values[0]:g} .. {a.values[-1]:g} ({len(a.values)} points)"
                                              for a in axes], "workers": study.workers, "model": model,
                                   "engine": study.engine,
                                   **({"cluster": executor.describe()} if executor is not None else {})})
    return study
