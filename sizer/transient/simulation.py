"""Time simulation of the blade-off event on the FE rotor: a Galerkin reduction
(:mod:`.reduction`) marched by an exponential integrator (:mod:`.marching`).

Equations (complex coordinates, see docs/fe_model.md), with the spin Omega(t) and rotor angle
theta(t) = integral of Omega dt:

    M q'' + (C - i Omega P) q' - i Omega' P q + K(t) q = m eps u(t) (Omega^2 - i Omega') e^{i theta} e_fan

The -i Omega' P q term is the polar inertia's moment under angular acceleration (ROSS's
"Kst"); the forcing's -i Omega' part is the unbalance's tangential (Euler) force: the forcing is
-m eps u d^2/dt^2 e^{i theta}, the inertia of the displaced centre of mass. u(t) ramps the
unbalance up over the release time (a step when it is 0). K(t) switches from the intact to the
post-fuse front stiffness when the front-bearing force |k x + c x'| first passes the fuse rating
(the instant bisected inside its step).

Reduction: the modes of the post-fuse and the intact rotor up to DEFAULT_CUTOFF_FACTOR x the
layout's operating speed, their static shapes under a unit force at the fan and at each bearing
with an intact stiffness, and the damped steady responses at redline and (in a run-down) at the
windmill speed, made M-orthonormal; every coordinate is then dynamic. The number of coordinates
is stated in the result.

Integration: the exponential integrator, REVS_PER_STEP of a revolution at redline per step,
longer where the run-down slows but not within CRITICAL_STEP_WINDOW of a forward critical speed
(:meth:`~.marching.ExponentialMarcher.boundaries`), output at ``points_per_rev`` samples per
revolution at redline. ``integrator="cvodes"`` runs CasADi's
CVODES (Adams) on the same reduced equations instead (no fuse, no speed table: a cross-check).

``check_convergence`` re-runs with twice the cut-off and half the step (and a hundredth of the
CVODES tolerance) and reports how much the peaks move.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..model.fe import modes as fe_modes
from ..model.fe import response as fe_response
from ..model.fe.rotor import RotorModel, assemble
from ..quantities import point_values
from .event import TransientEvent, event_from_constraints
from .marching import REVS_PER_STEP, ExponentialMarcher, complex_forcing, cvodes_states, march, release_share
from .reduction import reduce_rotor
from .result import TransientResult

DEFAULT_CUTOFF_FACTOR = 20.0
DEFAULT_RTOL = 1e-8
POINTS_PER_REV = 24
#: the window around a forward critical speed in which the crossing peak is looked for
CROSSING_WINDOW = 0.15


def simulate(architecture, rotor: RotorModel | None = None, event: TransientEvent | None = None,
             cutoff_factor: float = DEFAULT_CUTOFF_FACTOR, points_per_rev: int = POINTS_PER_REV,
             revs_per_step: float = REVS_PER_STEP, check_convergence: bool = True, energy: bool = False,
             initial_state=None, integrator: str = "exponential", rtol: float = DEFAULT_RTOL) -> TransientResult:
    """Simulate the blade-off event for a layout (or ``rotor``, e.g. a sized one).

    Parameters
    ----------
    architecture : validated layout (name, default rotor)
    rotor : the FE rotor [SI]; default ``architecture.rotor``
    event : the event (default: :func:`~.event.event_from_constraints` with no set)
    cutoff_factor : the basis's modes up to this multiple of the operating speed [-]
    points_per_rev : output points per revolution at redline [-]
    revs_per_step : the step of the exponential scheme in revolutions at redline [-]
    check_convergence : re-run with twice the cut-off and half the step and report the change of
        the peaks (``convergence``)
    energy : also return the reduced rotor's energy along the run (tests)
    initial_state : optional complex (eta_D, eta_D') at t = 0 (tests)
    integrator : "exponential" (default) or "cvodes" (CasADi's CVODES on the same reduced
        equations; no fuse and no table profile: for cross-checks)
    rtol : CVODES's relative tolerance
    """
    t_start = time.perf_counter()
    rotor = rotor or architecture.rotor
    if rotor.forward_backward:      # the reduction and the outputs below are the complex (isotropic) form's
        raise ValueError(f"{getattr(architecture, 'source', architecture)}: supports per direction: the blade-off "
                         "transient takes isotropic supports (the CLI runs such a layout on rigid ground)")
    event = event or event_from_constraints(architecture)
    redline = float(event.profile.initial_rad_s)
    steady_speeds = {float(event.profile.initial_rad_s), float(event.profile.final_rad_s)}
    red = reduce_rotor(rotor, cutoff_factor * float(rotor.operating_speed_rad_s),
                       sorted((w for w in steady_speeds if w > 0), reverse=True))
    d = red.dynamic
    fused_bearing = None
    if event.fuse:
        fused_bearing = next((b for b in rotor.bearings if b.intact_stiffness_N_per_m is not None
                              and b.fuse_load_N is not None), None)
    x0 = np.zeros(2 * d, dtype=complex)
    if initial_state is not None:
        x0 = np.concatenate([np.asarray(initial_state[0], complex), np.asarray(initial_state[1], complex)])
    n_sub = max(1, int(round(points_per_rev * revs_per_step)))
    duration = event.duration_s
    pieces = []            # (times, states, intact?)
    break_time = None
    if integrator == "cvodes":
        if fused_bearing is not None or event.profile.kind == "table":
            raise ValueError("the CVODES cross-check runs without a fuse and without a speed table")
        grid = np.arange(1, int(round(duration * redline * points_per_rev / (2 * np.pi))) + 1) \
            * 2 * np.pi / (redline * points_per_rev)
        eta, deta = cvodes_states(red, rotor, event, red.fused, grid, 0.0, x0, rtol)
        pieces.append((grid, np.vstack([eta, deta]), False))
    else:
        marcher = ExponentialMarcher(red, rotor, event, revs_per_step)
        marcher.criticals = _forward_criticals(rotor, 1.05 * redline)
        t0, state = 0.0, x0
        if fused_bearing is not None:
            row = red.bearing_rows[fused_bearing.name]
            k_i, c_b, rating = fused_bearing.intact_stiffness_N_per_m, fused_bearing.damping_Ns_per_m, \
                fused_bearing.fuse_load_N

            def load(times, X):
                eta, deta = _full_coordinates(red, red.intact, rotor, event, times, X, d)
                return np.abs(k_i * (row @ eta) + c_b * (row @ deta))

            def stop(times, X):
                over = np.where(load(times, X) >= rating)[0]
                return int(over[0]) if over.size else None

            times, states, stopped = march(marcher, red.intact, 0.0, x0, duration, n_sub, stop)
            pieces += [(tt, xx, True) for tt, xx in zip(times, states)]
            if stopped is not None:
                ts, xs, s, i = stopped
                lo = 0.0 if i == 0 else s[i - 1]
                hi = s[i]
                for _ in range(60):             # bisect the break instant inside the step
                    mid = 0.5 * (lo + hi)
                    if load(np.array([ts + mid]), marcher.states(red.intact, ts, xs, np.array([mid])))[0] >= rating:
                        hi = mid
                    else:
                        lo = mid
                keep = s[s < hi]
                if keep.size:
                    pieces.append((ts + keep, marcher.states(red.intact, ts, xs, keep), True))
                break_time = float(ts + hi)
                t0, state = break_time, marcher.states(red.intact, ts, xs, np.array([hi]))[:, 0]
            else:
                t0 = duration
        if t0 < duration - 1e-12:
            times, states, _ = march(marcher, red.fused, t0, state, duration, n_sub)
            pieces += [(tt, xx, False) for tt, xx in zip(times, states)]
    t = np.concatenate([[0.0]] + [p[0] for p in pieces])
    X = np.hstack([x0[:, None]] + [p[1] for p in pieces])
    intact_flags = np.concatenate([[fused_bearing is not None]] + [np.full(p[0].size, p[2]) for p in pieces])
    history = _outputs(red, rotor, event, t, X, intact_flags, d)
    peaks = {k: _peak(history, k) for k in history if k not in ("t_s", "speed_rad_s", "fan_x_m", "fan_y_m")}
    crit = _forward_criticals(rotor, 1.05 * redline, intact=False)
    crossing = []
    for wc in crit:
        if wc >= redline or event.constant_speed:
            continue
        lo, hi = (1 - CROSSING_WINDOW) * wc, (1 + CROSSING_WINDOW) * wc
        sel = (history["speed_rad_s"] >= lo) & (history["speed_rad_s"] <= hi)
        if np.any(sel):
            crossing.append({"critical_rad_s": wc, "window_rad_s": [lo, hi],
                             "peaks": {k: _peak(history, k, sel) for k in peaks}})
    result = TransientResult(
        architecture=getattr(architecture, "name", str(architecture)), event=event, history=history, peaks=peaks,
        crossing_peaks=crossing, steady_redline=steady_state(rotor, redline), fuse_break_time_s=break_time,
        fuse_state=("breaks at the fuse load" if fused_bearing is not None and break_time is not None else
                    "intact throughout (the fuse load was never reached)" if fused_bearing is not None else
                    "broken from the start" + ("" if not event.fuse else
                                               " (the layout gives no intact stiffness and fuse load)")),
        modes=d, cutoff_rad_s=red.cutoff_rad_s, basis=red.description, wall_time_s=0.0,
        rtol=rtol if integrator == "cvodes" else 0.0,
        critical_speeds_rad_s=crit, energy=_energy(red, X, intact_flags, d) if energy else None,
        integrator=integrator, step_s=marcher.h if integrator == "exponential" else None,
        step_max_s=marcher.h_max if integrator == "exponential" else None)
    if check_convergence:
        # the same output grid: the change measures the reduction and the integration, not where
        # the samples fall on a peak
        fine = simulate(architecture, rotor, event, 2 * cutoff_factor, points_per_rev, revs_per_step / 2,
                        check_convergence=False, integrator=integrator, rtol=rtol * 0.01)
        change = {k: abs(fine.peaks[k]["value"] - v["value"]) / max(abs(fine.peaks[k]["value"]), 1e-30)
                  for k, v in peaks.items()}
        result.convergence = {"modes": fine.modes, "cutoff_rad_s": fine.cutoff_rad_s,
                              "step_s": fine.step_s,
                              "max_relative_change_of_peaks": max(change.values()), "per_peak": change,
                              "fine_peaks": {k: fine.peaks[k]["value"] for k in peaks}}
    result.wall_time_s = time.perf_counter() - t_start
    return result


def _forward_criticals(rotor, ceiling_rad_s, intact=True) -> list:
    """The forward critical speeds below ``ceiling_rad_s`` after the fuse (and, with ``intact``,
    with the front support intact too) [rad/s]."""
    states = [assemble(rotor)]
    stiff = {b.name: b.intact_stiffness_N_per_m for b in rotor.bearings if b.intact_stiffness_N_per_m is not None}
    if intact and stiff:
        states.append(assemble(rotor, bearing_stiffness=stiff))
    return sorted(c.speed_rad_s for m in states for c in fe_modes.critical_speeds(
        m.K, m.M, m.P, m.fan_dof, ceiling_rad_s, whirls=("forward",)))


def _force_of_time(rotor, event, t, X, r):
    """The complex unbalance force (:func:`unbalance_forcing`) at the times t."""
    profile = event.profile
    return complex_forcing(rotor, release_share(event, np.asarray(t, dtype=float)), profile.speed(t),
                            profile.acceleration(t), profile.theta(t))


def _full_coordinates(red, phase, rotor, event, t, X, r):
    """(eta, eta') in the whole basis: the quasi-static part recovered from the dynamic part,
    eta_S = R (g_S f - k_SD eta_D), and its rate with f' = i Omega f (the rotating force)."""
    eta_d, deta_d = X[0:r], X[r:2 * r]
    if phase.R.size == 0:
        return eta_d, deta_d
    f = _force_of_time(rotor, event, t, X, r)
    eta_s = phase.R @ (np.outer(phase.g_s, f) - phase.k_sd @ eta_d)
    deta_s = phase.R @ (np.outer(phase.g_s, 1j * event.profile.speed(t) * f) - phase.k_sd @ deta_d)
    return np.vstack([eta_d, eta_s]), np.vstack([deta_d, deta_s])


def _parts(name, z) -> dict:
    """A complex amplitude as a point's outputs give it: real and imaginary parts, squared modulus."""
    return {f"{name}_re": z.real, f"{name}_im": z.imag, f"{name}_sq": z.real**2 + z.imag**2}


def _listed(values: dict, extras: dict) -> dict:
    """The registered quantities' ``values`` with the ``extras`` {key: {name: value}} each listed after
    its key (the fan's x and y after its orbit, a bearing's spring force after its force)."""
    out = {}
    for key, value in values.items():
        out[key] = value
        out.update(extras.pop(key, {}))
    for more in extras.values():
        out.update(more)
    return out


def _outputs(red, rotor, event, t, X, intact_flags, r):
    """The histories: every registered quantity ``[transient.limits]`` may limit
    (:func:`sizer.quantities.point_values`) from the outputs at each instant, as the steady analysis
    has them (:func:`sizer.model.fe.response.point_outputs`) with the complex force k x + c x' of each
    bearing at that instant; and the fan's x and y and each bearing's spring force k |x|."""
    eta = np.empty((red.basis.shape[1], t.size), dtype=complex)
    deta = np.empty_like(eta)
    for flag, phase in ((True, red.intact), (False, red.fused)):
        sel = intact_flags == flag
        if np.any(sel):
            eta[:, sel], deta[:, sel] = _full_coordinates(red, phase, rotor, event, t[sel], X[:, sel], r)
    fan = (red.fan_row if red.fan_orbit_row is None else red.fan_orbit_row) @ eta
    tilt = red.fan_tilt_row @ eta
    bearings, extras = {}, {"fan_orbit_m": {"fan_x_m": fan.real, "fan_y_m": fan.imag}}
    for b in rotor.bearings:
        row = red.bearing_rows[b.name]
        x, v = row @ eta, row @ deta
        k = np.where(intact_flags, b.intact_stiffness_N_per_m, b.stiffness_N_per_m) \
            if b.intact_stiffness_N_per_m is not None else b.stiffness_N_per_m
        # the bearing's whole force on the casing |k x + c x'| (its registered force), and its spring's
        # alone k |x| (what a load cell in series with the spring, or ROSS's k x, reports)
        bearings[b.name] = {**_parts("deflection", x), **_parts("force", k * x + b.damping_Ns_per_m * v),
                            "spring_force_re": (k * x).real}
        extras[f"bearing_{b.name}_N"] = {f"bearing_{b.name}_spring_N": np.abs(k * x)}
    if rotor.casing is None:        # the casing's free body with the complex forces at each instant
        mounts = fe_response.mount_outputs(rotor, bearings)
    else:
        # on the coupled engine each mount's own spring force k s + c s' at each instant, the static
        # part (weight, thrust) from the free body as in the steady analysis
        static = fe_response.static_mount_loads(rotor)
        mounts = {}
        for m in rotor.casing.mounts:
            row = red.mount_rows[m.name]
            f = m.stiffness_N_per_m * (row @ eta) + m.damping_Ns_per_m * (row @ deta)
            mounts[m.name] = {"static": static.get(m.name, 0.0), **_parts("rotating", f)}
    outputs = {"bearings": bearings, "mounts": mounts, "fan": (fan.real, fan.imag), "tilt": (tilt.real, tilt.imag)}
    values = point_values("transient.limits")(outputs)
    values = {k: np.broadcast_to(np.asarray(v, dtype=float), t.shape).copy() for k, v in values.items()}
    return {"t_s": t, "speed_rad_s": event.profile.speed(t), **_listed(values, extras)}


def _peak(history, key, sel=None):
    values = history[key] if sel is None else np.where(sel, history[key], -np.inf)
    i = int(np.argmax(values))
    return {"value": float(history[key][i]), "time_s": float(history["t_s"][i]),
            "speed_rad_s": float(history["speed_rad_s"][i])}


def _energy(red, X, intact_flags, r):
    """Kinetic + strain energy of the dynamic coordinates (condensed stiffness)."""
    eta, deta = X[0:r], X[r:2 * r]
    e = np.empty(eta.shape[1])
    for j in range(eta.shape[1]):
        k = red.intact.k if intact_flags[j] else red.fused.k
        e[j] = 0.5 * np.real(np.vdot(deta[:, j], deta[:, j])) + 0.5 * np.real(np.vdot(eta[:, j], k @ eta[:, j]))
    return e


def steady_state(rotor: RotorModel, speed_rad_s: float) -> dict:
    """The same quantities from the damped steady-state response at ``speed_rad_s`` (post-fuse)."""
    mats = assemble(rotor)
    q = fe_response.solve_response(rotor, mats, speed_rad_s)
    outputs = fe_response.point_outputs(rotor, mats, speed_rad_s, q.real, q.imag)
    values = {k: float(v) for k, v in point_values("transient.limits")(outputs).items()}
    extras = {f"bearing_{b.name}_N": {f"bearing_{b.name}_spring_N": float(
        abs(b.stiffness_N_per_m) * np.sqrt(outputs["bearings"][b.name]["deflection_sq"]))} for b in rotor.bearings}
    return _listed(values, extras)


def with_damping(rotor: RotorModel, damping_Ns_per_m: float) -> RotorModel:
    """The rotor with every bearing damper set (tests, what-ifs)."""
    return replace(rotor, bearings=tuple(replace(b, damping_Ns_per_m=damping_Ns_per_m) for b in rotor.bearings))
