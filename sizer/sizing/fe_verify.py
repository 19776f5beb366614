"""The independent check of an FE sizing's answer, and the rows of a design as reports show them.

An IPOPT ``Solve_Succeeded`` is reported as ``optimal`` only when the design passes
:func:`verify`:

1. a numpy re-evaluation of every constraint by dense solves at the design (no NLP
   variables): every limit holds (FEASIBILITY_TOLERANCE);
2. a dense eigen-solve on the NLP mesh: each tracked eigenpair is the intended one (the
   j-th forward critical speed, to MODE_SPEED_TOLERANCE, mode-shape MAC >= MAC_MINIMUM), so no
   untracked mode has slipped in between;
3. the same design on a mesh twice as fine: each tracked mode matches and every limit holds
   within MESH_TOLERANCE; the largest change of any constrained value is reported as
   ``mesh_refinement_error``;
4. the windmill band's maxima found by the analysis's search (a fine grid, the forward
   criticals in the band and, in the forward/backward form, every synchronous root there, every
   interior local maximum refined) meet their limits; a maximum over a limit rejects the answer
   (the search then moves an NLP grid speed onto it and solves again); in the forward/backward form
   the reported windmill rows carry these maxima (:func:`constraint_results`);
5. the damped synchronous critical continued from forward 1 meets ``min_damping_ratio``
   within DAMPING_TOLERANCE.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..analysis.fe import windmill_loads
from ..constraints import ConstraintSet
from ..model.fe import modes as fe_modes
from ..model.fe.modes import mac
from .check import FEASIBILITY_TOLERANCE, Verdict
from .constraint_rows import constraint_rows
from .fe_problem import WINDMILL_CHECK_POINTS, WINDMILL_GRID, FESizingNLP, evaluate_design, solve_parameters
from .fe_transient import TRANSIENT_TOLERANCE
from .objective import objective_value
from .result import SizingResult
from .row import margin_fraction as _margin

#: relative violation of a limit tolerated on the twice-finer mesh (discretisation error)
MESH_TOLERANCE = 5e-3
MODE_SPEED_TOLERANCE = 1e-6
MAC_MINIMUM = 0.99
#: the damped synchronous critical's damping ratio may fall short of a min_damping_ratio limit by
#: this fraction: the NLP holds the damped eigenpair at the spin of the undamped critical, the check
#: continues the mode to the spin where its whirl equals the spin (the damped critical), and the
#: damping ratio moves a little with the spin
DAMPING_TOLERANCE = 0.05


def _limit(row, params):
    return float(params[row.param]) if row.limit_key else 0.0


def constraint_results(nlp: FESizingNLP, state, params, sensitivity=None, objective_unit="N") -> list:
    """Every row at an evaluated design (values from dense numpy solves); multipliers from the
    parametric ``sensitivity`` of the objective to the limits, if given
    (:func:`~.constraint_rows.constraint_rows`)."""
    multiplier = None if sensitivity is None else (
        lambda k, row, limit: sensitivity[nlp.p_names.index(row.param)] if row.limit_key else 0.0)
    rows = constraint_rows(nlp.rows, state.ctx, [_limit(row, params) for row in nlp.rows], objective_unit,
                           multiplier, residual_active=True)
    if not state.mats.forward_backward or not any(r.load_case == "windmill" for r in nlp.rows):
        return rows
    # forward/backward form: a windmill row reports the band's maximum (the check's search, every in-band
    # root among its speeds), not the largest of the NLP's grid speeds, between which an untracked, lightly
    # damped, nearly backward root may rise higher; the complex form's rows keep the grid's (its in-band
    # resonances are tracked forward criticals; the verification holds its band maxima to the limits), and
    # an unbounded maximum (an undamped root in the band) leaves the grid's value (the check rejects it)
    loads = _band_loads(state, params)
    out = []
    for row, result in zip(nlp.rows, rows):
        found = loads.maxima[row.key][0] if row.load_case == "windmill" else None
        if found is not None and np.isfinite(found) and found > result.value:
            value = float(found)
            result = replace(result, value=value, margin_percent=100.0 * _margin(row, value, result.limit))
        out.append(result)
    return out


def verify(nlp: FESizingNLP, architecture, raw, design, params) -> tuple[bool, dict, object]:
    """The independent check of an IPOPT answer (see the module docstring)."""
    failures = []
    state = evaluate_design(architecture, nlp.variables, design, params, spec=nlp.eval_spec)
    worst = max((max(float(r) for r in row.residuals(state.ctx)) for row in nlp.rows if row.residuals(state.ctx)),
                default=-1.0)
    values = {row.name: row.value(state.ctx) for row in nlp.rows}
    margins = {row.name: _margin(row, values[row.name], _limit(row, params)) for row in nlp.rows}
    min_margin = min(margins.values(), default=1.0)
    # a transient row's value is the simulated peak (exact factor at this design): it is held to
    # the simulation's accuracy, every other row to the solver's
    excess = {row.name: -margins[row.name] - (TRANSIENT_TOLERANCE if row.load_case == "transient"
                                               else FEASIBILITY_TOLERANCE) for row in nlp.rows}
    if excess and max(excess.values()) > 0:
        name = max(excess, key=excess.get)
        failures.append(f"numpy re-evaluation: {name} misses its limit by {100 * -margins[name]:.3g} %")
    tracked_f, tracked_i = nlp.tracked_of(raw.x)
    fine_rotor = architecture.rotor.refined(2)
    fine = evaluate_design(architecture, nlp.variables, design, params, rotor=fine_rotor,
                           spec=nlp.eval_spec)
    modes = []
    engine_order = _engine_order(nlp, tracked_f, state)
    for label, tracked, dense, dense_modes, fine_s, fine_modes in (
            ("forward", tracked_f, state.forward, state.forward_modes, fine.forward, fine.forward_modes),
            ("intact forward", tracked_i, state.intact, state.intact_modes, fine.intact, fine.intact_modes)):
        for j, (s, phi) in enumerate(tracked):
            entry = {"mode": f"{label} {j + 1}", "speed_nlp_rad_s": s * float(state.rotor.operating_speed_rad_s)}
            if j >= len(dense):
                failures.append(f"{label} {j + 1}: no such mode in the dense solve")
                modes.append(dict(entry, ok=False))
                continue
            # an engine mode on supports per direction is checked against the dense engine mode nearest in
            # shape (the lateral and vertical ones cross); every other mode against the dense one of its index
            engine = label == "forward" and j in engine_order
            k = engine_order[j] if engine else j
            if engine:
                entry["dense_index"] = k + 1
            speed_dense = float(dense[k])
            m_nlp = mac(phi, dense_modes[:, k])
            # the fine mesh has twice the nodes; its even nodes are the NLP mesh's nodes
            fine_vec = architecture.rotor.on_coarse_nodes(fine_modes[:, k]) if k < fine_modes.shape[1] else None
            m_fine = mac(dense_modes[:, k], fine_vec) if fine_vec is not None else 0.0
            speed_fine = float(fine_s[k]) if k < len(fine_s) else float("nan")
            ok = (abs(s - speed_dense) <= MODE_SPEED_TOLERANCE * speed_dense and m_nlp >= MAC_MINIMUM
                  and m_fine >= MAC_MINIMUM)
            omega = float(state.rotor.operating_speed_rad_s)
            entry.update({"speed_dense_rad_s": speed_dense * omega, "speed_fine_mesh_rad_s": speed_fine * omega,
                          "mac_nlp_vs_dense": m_nlp, "mac_mesh_vs_fine": m_fine, "ok": bool(ok)})
            if not ok and engine:
                failures.append(f"{label} {j + 1}: the tracked eigenpair is none of the engine modes of a dense "
                                f"solve (tracked {s * omega:.2f} rad/s, nearest in shape {speed_dense * omega:.2f} "
                                f"rad/s, MAC {m_nlp:.3f})")
            elif not ok:
                failures.append(f"{label} {j + 1}: the tracked eigenpair is not the {j + 1}. mode of a dense solve "
                                f"(tracked {s * omega:.2f} rad/s, dense {speed_dense * omega:.2f} rad/s, MAC "
                                f"{m_nlp:.3f})")
            modes.append(entry)
    fine_values = {row.name: row.value(fine.ctx) for row in nlp.rows}
    refinement = 0.0
    fine_worst = 1.0
    for row in nlp.rows:
        limit = _limit(row, params)
        denom = abs(limit) if limit else max(abs(values[row.name]), 1e-12)
        refinement = max(refinement, abs(fine_values[row.name] - values[row.name]) / denom)
        fm = _margin(row, fine_values[row.name], limit)
        fine_worst = min(fine_worst, fm)
        if row.physical and fm < -MESH_TOLERANCE:
            failures.append(f"on the twice-finer mesh {row.name} misses its limit by {-100 * fm:.3g} %")
    damping = _damping_check(nlp, state, params)
    for d in damping:
        if not d["ok"]:
            failures.append(f"damped eigen-solve: forward {d['mode']} has damping ratio "
                            f"{d['damping_ratio_eigen']:.4g}, the NLP's (at the undamped critical's spin) "
                            f"{d['damping_ratio_nlp']:.4g}; the limit is "
                            f"{d['limit']:.4g}")
    windmill = _windmill_check(nlp, architecture, design, params, state)
    for w in windmill:
        if w["fine_max"] > w["limit"] * (1 + MESH_TOLERANCE):
            failures.append(f"windmill band: {w['row']} reaches {w['fine_max']:.6g} at {w['speed_rad_s']:.2f} rad/s "
                            f"on a {WINDMILL_CHECK_POINTS}-point grid, over its limit {w['limit']:.6g}")
    info = {
        "passed": not failures,
        "windmill_check": windmill,
        "damping_check": damping,
        "method": "numpy re-evaluation by dense solves; dense eigen-solve on the NLP mesh and on a mesh twice as "
                  "fine (mode order and MAC)",
        "mesh": {s.name: s.elements for s in architecture.rotor.segments},
        "mesh_fine": {s.name: s.elements for s in fine_rotor.segments},
        "max_residual_nlp_mesh": worst,
        "min_margin_percent_nlp_mesh": 100.0 * min_margin,
        "min_margin_percent_fine_mesh": 100.0 * fine_worst,
        "mesh_refinement_error": refinement,
        "mesh_tolerance": MESH_TOLERANCE,
        "modes_checked": modes,
        "fine_mesh_values": fine_values,
        "failures": failures,
    }
    return not failures, info, state


def _engine_order(nlp, tracked, state) -> dict:
    """{tracked index: dense index} of the engine modes (the first ``branch.engine`` forward criticals)
    on supports given per direction, where the lateral and vertical engine-on-mount modes may cross:
    each tracked one matched to the engine mode of a dense solve nearest in shape (MAC), when that is a
    one-to-one match; {} otherwise, and on isotropic supports (the order is then checked as it is)."""
    e = nlp.branch.engine
    if not (state.rotor.forward_backward and e > 1) or len(tracked) < e or len(state.forward) < e:
        return {}
    order = {j: max(range(e), key=lambda k, phi=phi: mac(phi, state.forward_modes[:, k]))
             for j, (_, phi) in enumerate(tracked[:e])}
    return order if len(set(order.values())) == e else {}


class FECheck:
    """The FE model's :class:`~.check.AnswerCheck`: :func:`verify` on ``architecture``'s mesh with
    the solve-time parameters ``params()`` returns at the call (a run moves its windmill grid and
    its transient factors); ``rows`` is the check's record, ``state`` the design's dense state."""

    def __init__(self, architecture, params):
        self.architecture, self.params = architecture, params

    def __call__(self, nlp, raw, design) -> Verdict:
        ok, info, state = verify(nlp, self.architecture, raw, design, self.params())
        return Verdict(ok, info, info["failures"], objective_value(nlp.objective, state.ctx) if ok else None, state)


def _damping_check(nlp, state, params) -> list:
    """Each damping row's ratio (the NLP's damped eigenpair at the undamped critical's spin) against
    the damped synchronous critical continued from the undamped mode at the design: the latter's
    ratio must meet the limit within DAMPING_TOLERANCE."""
    out = []
    for row in nlp.rows:
        if row.quantity != "damping_ratio":
            continue
        j = row.mode
        m = state.mats
        undamped = float(state.forward[j - 1] * state.rotor.operating_speed_rad_s)
        d = fe_modes.damped_synchronous_critical(m.K, m.M, m.P, m.C, undamped, state.forward_modes[:, j - 1])
        speed, zeta = d.speed_rad_s, (d.damping_ratio if d.status in ("tracked", "overdamped") else 0.0)
        limit = float(params[row.param])
        out.append({"mode": j, "damping_ratio_nlp": float(row.value(state.ctx)), "damping_ratio_eigen": zeta,
                    "damped_speed_rad_s": speed, "limit": limit,
                    "ok": bool(zeta >= limit * (1 - DAMPING_TOLERANCE))})
    return out


def _windmill_check(nlp, architecture, design, params, state) -> list:
    """Each windmill row's maximum over the band, found by the analysis's search (a fine grid, the
    forward criticals inside the band, each interior local maximum refined), and where it is."""
    rows = [r for r in nlp.rows if r.load_case == "windmill"]
    if not rows:
        return []
    loads = _band_loads(state, params)
    out = []
    for r in rows:
        value, speed = loads.maxima[r.key]
        out.append({"row": r.name, "limit": float(params[r.param]), "grid_max": float(r.value(state.ctx)),
                    "fine_max": value, "speed_rad_s": speed})
    return out


#: the last few designs' band maxima, by their dense state (the verification and the reported rows share them)
_BAND_LOADS: dict = {}


def _band_loads(state, params):
    """The windmill band's maxima at a design (:func:`~sizer.analysis.fe_extras.windmill_loads`): a
    WINDMILL_CHECK_POINTS grid over the NLP grid's span, the tracked forward criticals and (forward/backward
    form) every synchronous root inside the band as candidate speeds, each interior maximum refined."""
    grid = [params[f"windmill_grid_{i}"] for i in range(WINDMILL_GRID)]
    band = (min(grid), max(grid))
    key = (id(state.mats), band)
    kept = _BAND_LOADS.get(key)
    if kept is not None and kept[0] is state.mats:
        return kept[1]
    omega = float(state.rotor.operating_speed_rad_s)
    loads = windmill_loads(state.rotor, state.mats, band, [float(s) * omega for s in state.forward],
                           WINDMILL_CHECK_POINTS)
    if len(_BAND_LOADS) >= 8:
        _BAND_LOADS.pop(next(iter(_BAND_LOADS)))
    _BAND_LOADS[key] = (state.mats, loads)
    return loads


def _move_windmill_grid(params, speed) -> dict:
    """The grid with its nearest interior point moved to ``speed`` (the edges stay)."""
    keys = [f"windmill_grid_{i}" for i in range(WINDMILL_GRID)]
    interior = keys[1:-1]
    nearest = min(interior, key=lambda k: abs(params[k] - speed))
    out = dict(params)
    out[nearest] = float(speed)
    return out


def recheck_on_fe(fe_case: SizingResult, architecture, constraints: ConstraintSet, design: dict) -> dict:
    """A design (e.g. the reduced model's optimum) evaluated against the FE case's constraints.

    Returns {"rows": [ConstraintResult on the FE rotor], "missed": [names], "worst_margin_percent",
    "summary"} -- how far that design is from what it claims when the FE rotor checks it.
    """
    nlp = fe_case.nlp
    params = solve_parameters(architecture, constraints, None)
    full = dict(architecture.design("fe"), **{k: v for k, v in design.items() if k in architecture.design("fe")})
    state = evaluate_design(architecture, nlp.variables, full, params, spec=nlp.eval_spec)
    rows = constraint_results(nlp, state, params, objective_unit=constraints.objective_unit)
    phys = [c for c in rows if c.physical]
    missed = [c for c in phys if c.margin_percent < -1e-4]
    worst = min(phys, key=lambda c: c.margin_percent) if phys else None
    if missed:
        summary = f"{len(missed)} of {len(phys)} missed; worst {worst.name} by {-worst.margin_percent:.1f} %"
    else:
        summary = f"none of {len(phys)} missed"
    return {"rows": rows, "missed": [c.name for c in missed],
            "worst_margin_percent": worst.margin_percent if worst else None, "summary": summary,
            "objective_on_fe": objective_value(constraints.objective, state.ctx), "analysis": state}
