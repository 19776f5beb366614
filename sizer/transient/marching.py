"""Time marching of the reduced blade-off equations.

:class:`ExponentialMarcher` propagates x = (eta_D, eta_D') exactly over a step with the speed
and the acceleration frozen at the step's midpoint: exact at constant speed, second order in the
step when the speed varies, with no stability limit from the high modes. :func:`cvodes_states`
integrates the same equations with CasADi's CVODES (Adams) as a cross-check. Both take the
forcing from :func:`unbalance_forcing`.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .. import _interrupt
from ..model._math import cos, if_else, sin

#: the exponential scheme's step: at 1 revolution a fast run-down (tau = 1 s) is 0.6 % off,
#: at 0.5 it is 3e-6 off and at 0.25 1e-8 (NSA-2HPT, c = 1e5 N s/m, against CVODES)
REVS_PER_STEP = 0.5
#: within this fraction of a forward critical speed the integrator keeps the redline step
CRITICAL_STEP_WINDOW = 0.25


def _phi1(z):
    """(e^z - 1) / z, stable near z = 0."""
    small = np.abs(z) < 1e-8
    safe = np.where(small, 1.0, z)
    return np.where(small, 1.0 + 0.5 * z, np.expm1(safe) / safe)


class ExponentialMarcher:
    """Exact propagation of x' = A x + b0 e^{i Omega s} over a step with A, b0 frozen at the
    step's midpoint speed and acceleration (a second-order scheme for a varying speed, exact at
    a constant one, with no stability limit from the high modes):

        x(t + s) = e^{A s} x(t) + V diag((e^{lambda s} - e^{i W s}) / (lambda - i W)) V^-1 b0

    with A = V diag(lambda) V^-1; the rotor angle is re-anchored exactly at every step start."""

    def __init__(self, red, rotor, event, revs_per_step=1.0):
        self.red, self.rotor, self.event = red, rotor, event
        self.revs_per_step = revs_per_step
        self.h = 2 * np.pi / event.profile.initial_rad_s * revs_per_step      # the step at redline
        if event.release_time_s > 0:
            self.h = min(self.h, event.release_time_s / 20)
        self.h_max = self.h
        self.criticals = ()            # forward critical speeds [rad/s]: steps stay short near them

    def boundaries(self, t0, t_end) -> np.ndarray:
        """The step boundaries from t0 to t_end. A step freezes the speed and the forcing's
        frequency at its midpoint: the forcing's phase is then off by about |Omega'| h^2 / 8 over
        a step, and the rotor's gyroscopic terms by Omega' h. The step is the redline one while the
        speed falls fastest (``revs_per_step`` revolutions at redline, the error measured there),
        and grows as the run-down slows, as long as the phase error stays that of the redline
        step and the step covers no more than ``revs_per_step`` revolutions at the speed then: a
        third as many steps over an exponential run-down to 120 rad/s, with the same accuracy. Within
        CRITICAL_STEP_WINDOW of a forward critical speed (``self.criticals``) the step is the redline
        one: a lightly damped resonance is sensitive to the speed frozen over a step."""
        profile = self.event.profile
        h0 = self.h
        if profile.kind == "constant":
            n = max(1, int(np.ceil((t_end - t0) / h0 - 1e-9)))
            return np.minimum(t0 + h0 * np.arange(n + 1), t_end)
        phase_error = abs(float(profile.acceleration(t0))) * h0 * h0 / 8.0
        times, t = [t0], t0
        tr = self.event.release_time_s
        while t < t_end - 1e-12:
            h = 2 * np.pi * self.revs_per_step / max(float(profile.speed(t)), 1e-9)
            accel = abs(float(profile.acceleration(t)))
            if accel > 0 and phase_error > 0:
                h = min(h, np.sqrt(8.0 * phase_error / accel))
            w = float(profile.speed(t))
            near = any(abs(w - c) <= CRITICAL_STEP_WINDOW * c for c in self.criticals)
            h = h0 if (t < tr or near) else max(h, h0)
            t = min(t + h, t_end)
            times.append(t)
        times = np.array(times)
        if times.size > 1:
            self.h_max = max(self.h_max, float(np.max(np.diff(times))))
        return times

    def prepare(self, phase, starts, steps):
        """Eigendecompositions of A at every step's midpoint, in one batched LAPACK call."""
        ev = self.event
        mids = np.asarray(starts) + 0.5 * np.asarray(steps)
        omega, domega = ev.profile.speed(mids), ev.profile.acceleration(mids)
        d = self.red.dynamic
        A = np.zeros((mids.size, 2 * d, 2 * d), dtype=complex)
        A[:, :d, d:] = np.eye(d)
        A[:, d:, :d] = -(phase.k[None] - 1j * domega[:, None, None] * self.red.p[None])
        A[:, d:, d:] = -(self.red.c[None] - 1j * omega[:, None, None] * self.red.p[None])
        lam, V = np.linalg.eig(A)
        return omega, domega, lam, V, np.linalg.inv(V)

    def states(self, phase, t0, x0, s, decomp=None):
        """States at t0 + s (s a 1-D array within one step) from the state x0 at t0.

        ``decomp`` = (omega, domega, lam, V, V^-1) of the step, from :meth:`prepare` (computed
        here for the step's midpoint when not given)."""
        ev = self.event
        s = np.asarray(s, float)
        if decomp is None:
            h = float(np.max(s)) if s.size else 0.0
            decomp = [x[0] for x in self.prepare(phase, [t0], [h])]
        omega, domega, lam, V, Vinv = decomp
        d = self.red.dynamic
        tm = t0 + 0.5 * (float(np.max(s)) if s.size else 0.0)
        f0 = complex_forcing(self.rotor, release_share(ev, tm), omega, domega, float(ev.profile.theta(t0)))
        b0 = np.zeros(2 * d, dtype=complex)
        b0[d:] = phase.g * f0
        y0, c0 = Vinv @ x0, Vinv @ b0
        growth = np.exp(np.outer(lam, s))
        forced = np.exp(1j * omega * s)[None, :] * s[None, :] * _phi1(np.outer(lam - 1j * omega, s))
        return V @ (growth * y0[:, None] + forced * c0[:, None])


def release_share(event, t):
    """u(t): the unbalance's share at time t, a half-cosine ramp over the release time (numpy or CasADi)."""
    tr = event.release_time_s
    if tr <= 0:
        return 1.0
    return if_else(t < tr, 0.5 * (1 - cos(np.pi * t / tr)), 1.0)


def unbalance_forcing(rotor, u, omega, domega, theta):
    """(Re, Im) of the blade-off forcing m eps u (Omega^2 - i Omega') e^{i theta} [N]: the centripetal
    and tangential (Euler) inertia of the displaced centre of mass, -m eps u d^2/dt^2 e^{i theta}.
    Numpy arrays or CasADi expressions; both integrators use it."""
    amplitude = rotor.fan.mass_kg * rotor.eccentricity_m * u
    c, s_ = cos(theta), sin(theta)
    return amplitude * (omega**2 * c + domega * s_), amplitude * (omega**2 * s_ - domega * c)


def complex_forcing(rotor, u, omega, domega, theta):
    re, im = unbalance_forcing(rotor, u, omega, domega, theta)
    return re + 1j * im


def march(marcher, phase, t0, x0, t_end, n_sub, stop=None, chunk=512):
    """Step from t0 to t_end; ``stop(times, states)`` returns the index of the first output at
    which to stop (the fuse), or None. Returns (times, states, stopped).

    Per chunk of steps: one batched eigendecomposition of every step's A, the step-to-step
    recursion on the state alone (two small products per step), then every output of the chunk
    at once."""
    ev, red, rotor = marcher.event, marcher.red, marcher.rotor
    if stop is not None:
        chunk = 16          # the fuse breaks early: small chunks waste no work
    d = red.dynamic
    times, states = [], []
    x = np.asarray(x0, complex)
    frac = np.arange(1, n_sub + 1) / n_sub
    edges = marcher.boundaries(t0, t_end)
    k0 = 0
    while k0 < edges.size - 1:
        block = edges[k0:k0 + chunk + 1]
        k0 += block.size - 1
        starts, steps = block[:-1], np.diff(block)
        n = starts.size
        omega, domega, lam, V, Vinv = marcher.prepare(phase, starts, steps)
        f0 = complex_forcing(rotor, release_share(ev, starts + 0.5 * steps), omega, domega, ev.profile.theta(starts))
        c = np.einsum("kij,kj->ki", Vinv[:, :, d:], phase.g[None, :] * f0[:, None])
        s = steps[:, None] * frac[None, :]                                    # (n, n_sub)
        growth = np.exp(lam[:, :, None] * s[:, None, :])                     # (n, 2d, n_sub)
        forced = (np.exp(1j * omega[:, None] * s)[:, None, :] * s[:, None, :]
                  * _phi1((lam[:, :, None] - 1j * omega[:, None, None]) * s[:, None, :]))
        y = np.empty((n, 2 * d), dtype=complex)
        xk = x
        for k in range(n):
            y[k] = Vinv[k] @ xk
            xk = V[k] @ (growth[k, :, -1] * y[k] + forced[k, :, -1] * c[k])
        X = np.einsum("kij,kjs->kis", V, growth * y[:, :, None] + forced * c[:, :, None])   # (n, 2d, n_sub)
        tt = starts[:, None] + s
        if stop is not None:
            flat_t, flat_X = tt.ravel(), X.transpose(1, 0, 2).reshape(2 * d, -1)
            i = stop(flat_t, flat_X)
            if i is not None:
                k = i // n_sub
                x_k = x if k == 0 else X[k - 1][:, -1]
                times += [tt[j] for j in range(k)]
                states += [X[j] for j in range(k)]
                return times, states, (float(starts[k]), x_k, s[k], i % n_sub)
        times += [tt[j] for j in range(n)]
        states += [X[j] for j in range(n)]
        x = X[-1][:, -1]
    return times, states, None


def cvodes_states(red, rotor, event, phase, grid, t0, x0, rtol):
    """CVODES (Adams) on the real form, for cross-checks (constant and exponential profiles)."""
    d = red.dynamic
    x = ca.SX.sym("x", 4 * d)
    t = ca.SX.sym("t")
    er, ei, vr, vi = x[0:d], x[d:2 * d], x[2 * d:3 * d], x[3 * d:4 * d]
    omega, domega, theta = event.profile.casadi(t, None)
    fr, fi = unbalance_forcing(rotor, release_share(event, t), omega, domega, theta)
    g = ca.DM(phase.g)
    K, C, P = ca.DM(phase.k), ca.DM(red.c), ca.DM(red.p)
    ar = g * fr - (C @ vr + omega * (P @ vi)) - domega * (P @ ei) - K @ er
    ai = g * fi - (C @ vi - omega * (P @ vr)) + domega * (P @ er) - K @ ei
    dae = {"x": x, "t": t, "ode": ca.vertcat(vr, vi, ar, ai)}
    opts = {"abstol": rtol * 1e-6, "reltol": rtol, "max_num_steps": 2000000, "linear_multistep_method": "adams",
            "nonlinear_solver_iteration": "functional"}
    integ = ca.integrator("blade_off", "cvodes", dae, float(t0), [float(g_) for g_ in grid], opts)
    xr = np.concatenate([x0[:d].real, x0[:d].imag, x0[d:].real, x0[d:].imag])
    out = integ(x0=xr)["xf"]
    _interrupt.check()          # CasADi swallows a Ctrl-C inside CVODES
    out = np.array(out)
    return out[0:d] + 1j * out[d:2 * d], out[2 * d:3 * d] + 1j * out[3 * d:4 * d]

