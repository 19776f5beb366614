"""Sized designs under the blade-off transient.

Every FE optimum is simulated through the event of its constraint set (:mod:`sizer.transient`)
and the peaks are reported next to the steady values. With ``[transient.limits]`` the peaks are
also constraints, through a surrogate the NLP can carry (see :func:`.row.fe_quantity_rows`):

    peak(key) ~= beta_key * max_i S_i(key)

with S_i the damped steady responses at redline and at each crossed critical. The factor beta
is the simulated peak over max S_i at the last answer. The driver re-simulates at each answer,
updates beta and re-solves warm until beta settles (relative change <= TRANSIENT_TOLERANCE);
the final answer's own simulation, with its convergence check, is what the limits are checked
against.
"""

from __future__ import annotations

from ..transient.event import event_from_constraints
from ..transient.simulation import simulate

#: relative change of the surrogate's factors at which the sequence stops, and the violation of
#: a transient limit the check tolerates: about the simulation's own accuracy (its convergence
#: check moves the peaks by 1e-3 to 5e-3 on the NSA layouts)
TRANSIENT_TOLERANCE = 5e-3
TRANSIENT_ITERATIONS = 8


def simulate_design(architecture, constraints, rotor, check_convergence: bool = False):
    """The set's event simulated on ``rotor`` (a sized FE rotor)."""
    event = event_from_constraints(architecture, constraints)
    return simulate(architecture, rotor=rotor, event=event, check_convergence=check_convergence)


def transient_factors(rows, state, peaks: dict) -> dict:
    """beta per transient row at ``state``: simulated peak / the largest steady response S_i."""
    out = {}
    for row in rows:
        if row.load_case != "transient":
            continue
        key = row.key
        largest = max(row.points(state.ctx))
        out[f"transient_beta.{key}"] = float(peaks[key]["value"] / largest) if largest > 0 else 1.0
    return out


def transient_summary(sim, limits: dict, how: str) -> dict:
    """The report of one simulated optimum: peaks, steady redline values, the crossing peaks, the
    limits (if any) checked against the peaks, and how the simulation was made."""
    keys = [k for k in sim.peaks if k.endswith("_N") or k == "fan_orbit_m"]
    checked = []
    fine = (sim.convergence or {}).get("fine_peaks", {})
    for key, limit in limits.items():
        value = sim.peaks[key]["value"]
        # the limit must hold on the convergence run (twice the modes, half the step) as well
        worst = max(value, fine.get(key, value))
        checked.append({"key": f"transient.limits.{key}", "peak": value, "peak_convergence_run": fine.get(key),
                        "limit": float(limit), "margin_percent": 100.0 * (limit - worst) / limit,
                        "holds": bool(worst <= limit * (1 + TRANSIENT_TOLERANCE))})
    ev = sim.event.profile
    return {
        "peaks": {k: sim.peaks[k] for k in keys},
        "steady_redline": {k: sim.steady_redline[k] for k in keys if k in sim.steady_redline},
        "crossing_peaks": [{"critical_rad_s": c["critical_rad_s"], "window_rad_s": c["window_rad_s"],
                            "peaks": {k: c["peaks"][k] for k in keys}} for c in sim.crossing_peaks],
        "fuse": {"state": sim.fuse_state, "break_time_s": sim.fuse_break_time_s},
        "event": {"profile": ev.kind, "initial_speed_rad_s": ev.initial_rad_s, "final_speed_rad_s": ev.final_rad_s,
                  "time_constant_s": ev.time_constant_s if ev.kind == "exponential" else None,
                  "duration_s": sim.event.duration_s, "release_time_s": sim.event.release_time_s},
        "limits": checked,
        "model": {"modes": sim.modes, "cutoff_rad_s": sim.cutoff_rad_s, "step_s": getattr(sim, "step_s", None),
                  "integrator": getattr(sim, "integrator", "exponential")},
        "convergence": ({"max_relative_change_of_peaks": sim.convergence["max_relative_change_of_peaks"],
                         "modes": sim.convergence["modes"], "step_s": sim.convergence["step_s"]}
                        if sim.convergence else None),
        "how": how,
        "wall_time_s": sim.wall_time_s,
    }


def factor_change(new: dict, old: dict) -> float:
    return max((abs(v / old[k] - 1.0) for k, v in new.items()), default=0.0)
