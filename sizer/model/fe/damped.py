"""Damped modes of the FE rotor continued from undamped ones (numpy): the damped mode most like
an undamped shape at one spin (:func:`damped_mode_near`), and the damped synchronous critical
speed that continues an undamped critical as the dampers are switched on
(:func:`damped_synchronous_critical`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .whirl import OVERDAMPED, WHIRLS, state_matrix

#: the eigenpair found from the undamped shape is accepted when its MAC with it is at least this
NEAR_MODE_MAC = 0.9


def damped_mode_near(K, M, P, C, spin_rad_s, phi):
    """The damped forward whirl mode at ``spin_rad_s`` most like the undamped shape ``phi``
    (largest MAC of the displacement part): (eigenvalue lambda = sigma + i omega_d, complex
    displacement shape psi), from (lambda^2 M + lambda (C - i Omega P) + K) psi = 0.

    Newton's method on the quadratic problem from phi (:func:`_newton_mode`, a few n x n solves)
    gives the eigenpair; it is taken when its shape has a MAC of NEAR_MODE_MAC with phi and its
    whirl is forward. Otherwise every eigenpair of the state-space matrix is computed (2n x 2n,
    ten times the cost) and the largest MAC taken."""
    K, M, P, C = (np.asarray(a, dtype=float) for a in (K, M, P, C))
    n = K.shape[0]
    phi = np.asarray(phi, dtype=float)

    def mac_c(v):
        return abs(np.vdot(phi, v)) ** 2 / (np.vdot(phi, phi).real * np.vdot(v, v).real)

    near = _newton_mode(K, M, P, C, spin_rad_s, phi)
    if near is not None and near[0].imag > 0 and mac_c(near[1]) >= NEAR_MODE_MAC:
        return near
    s, vecs = np.linalg.eig(state_matrix(K, M, P, C, spin_rad_s))
    forward = np.where(s.imag > 0)[0]
    j = max(forward, key=lambda k: mac_c(vecs[:n, k]))
    return complex(s[j]), vecs[:n, j]


def _newton_mode(K, M, P, C, spin_rad_s, phi, max_iter=25):
    """(lambda, psi) with (lambda^2 M + lambda (C - i Omega P) + K) psi = 0 by Newton's method
    from the forward root of phi's quadratic Rayleigh quotient (phi^T T(lambda) phi = 0) and
    psi = phi, normalised by phi^T psi = phi^T phi. Converged when a step moves lambda by less
    than 1e-14 |lambda| (then one more step); None unless the residual |T psi| is then at most
    1e-12 |T|_1 |psi|."""
    G = C - 1j * spin_rad_s * P
    roots = np.roots([phi @ M @ phi, phi @ G @ phi, phi @ K @ phi])
    if not np.any(roots.imag > 0):
        return None
    lam = complex(max(roots, key=lambda r: r.imag))
    psi = phi.astype(complex)
    n = K.shape[0]
    v = phi / (phi @ phi)
    J = np.zeros((n + 1, n + 1), dtype=complex)
    J[n, :n] = v
    settled = False
    for _ in range(max_iter):
        T = lam * lam * M + lam * G + K
        J[:n, :n], J[:n, n] = T, (2.0 * lam * M + G) @ psi
        try:
            step = np.linalg.solve(J, -np.concatenate([T @ psi, [v @ psi - 1.0]]))
        except np.linalg.LinAlgError:
            return None
        psi, lam = psi + step[:n], lam + step[n]
        if settled:
            break
        settled = abs(step[n]) <= 1e-14 * abs(lam)
    else:
        return None
    T = lam * lam * M + lam * G + K
    if np.linalg.norm(T @ psi) > 1e-12 * np.linalg.norm(T, 1) * np.linalg.norm(psi):
        return None
    return lam, psi


def complex_mac(a, b) -> float:
    """Modal assurance criterion of two complex (or real) vectors, |a^H b|^2 / (|a|^2 |b|^2)."""
    a, b = np.asarray(a, complex), np.asarray(b, complex)
    return float(abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real))


#: a continuation step is accepted when its shape has at least this MAC with the previous step's
CONTINUATION_MAC = 0.95
#: the damped critical's eigenvalue must be one of the state-space problem's at its speed to this
EIGENVALUE_TOLERANCE = 1e-8


@dataclass(frozen=True)
class DampedSynchronousCritical:
    """A synchronous critical speed with the bearing dampers, continued from its undamped mode.

    speed_rad_s : the spin Omega at which the mode's whirl frequency equals the spin (None when
        the mode is overdamped or its track was lost)
    eigenvalue : lambda = sigma +- i Omega of (lambda^2 M + lambda (C - i Omega P) + K) psi = 0
    mac : complex MAC of the damped shape with the undamped mode it was continued from
    status : "tracked", "overdamped" (zeta reached OVERDAMPED) or "lost" (no continuous path)
    """

    whirl: str
    undamped_speed_rad_s: float
    speed_rad_s: float | None
    damping_ratio: float | None
    eigenvalue: complex | None
    mac: float | None
    status: str
    shape: np.ndarray | None = None
    note: str = ""


#: the relative step below which Newton's stalled steps count as converged (round-off, not progress)
ROUNDOFF_FLOOR = 1e-11


def _synchronous_newton(K, M, P, C, sign, v, psi, sigma, omega, tol=1e-13, max_iter=30):
    """Newton's method on the synchronous damped eigenproblem in real unknowns (psi, sigma, omega):

        F = (lambda^2 M + lambda (C - i omega P) + K) psi = 0,   v^T psi = 1,
        lambda = sigma + i sign omega,  the spin equal to the whirl frequency omega.

    F is not holomorphic in lambda (the spin is Im lambda), so the Jacobian is written out for sigma
    and omega separately: dF/dsigma = (2 lambda M + C - i omega P) psi, dF/domega = i sign (2 lambda M + C
    - i omega P) psi - i lambda P psi. Returns (psi, sigma, omega, converged)."""
    n = K.shape[0]
    previous = np.inf
    for _ in range(max_iter):
        lam = sigma + 1j * sign * omega
        T = lam * lam * M + lam * (C - 1j * omega * P) + K
        D = 2.0 * lam * M + C - 1j * omega * P
        F = T @ psi
        Nrm = v @ psi - 1.0
        d_sigma = D @ psi
        d_omega = 1j * sign * d_sigma - 1j * lam * (P @ psi)
        J = np.zeros((2 * n + 2, 2 * n + 2))
        J[:n, :n], J[:n, n:2 * n] = T.real, -T.imag
        J[n:2 * n, :n], J[n:2 * n, n:2 * n] = T.imag, T.real
        J[:n, 2 * n], J[n:2 * n, 2 * n] = d_sigma.real, d_sigma.imag
        J[:n, 2 * n + 1], J[n:2 * n, 2 * n + 1] = d_omega.real, d_omega.imag
        J[2 * n, :n], J[2 * n + 1, n:2 * n] = v, v
        rhs = -np.concatenate([F.real, F.imag, [Nrm.real, Nrm.imag]])
        try:
            step = np.linalg.solve(J, rhs)
        except np.linalg.LinAlgError:
            return psi, sigma, omega, False
        psi = psi + step[:n] + 1j * step[n:2 * n]
        sigma, omega = sigma + step[2 * n], omega + step[2 * n + 1]
        if omega <= 0:
            return psi, sigma, omega, False
        scale = max(abs(sigma), omega)
        size = max(abs(step[2 * n]), abs(step[2 * n + 1]))
        shape_done = np.max(np.abs(step[:2 * n])) <= 1e-10 * np.max(np.abs(psi))
        if size <= tol * scale and shape_done:
            return psi, sigma, omega, True
        # on a badly conditioned system (the coupled engine's: cond(J) ~ 4e10) the steps stall at the
        # round-off floor above tol: converged once they stop shrinking there
        if shape_done and size <= ROUNDOFF_FLOOR * scale and size >= 0.25 * previous:
            return psi, sigma, omega, True
        previous = size
    return psi, sigma, omega, False


def damped_synchronous_critical(K, M, P, C, undamped_speed_rad_s, undamped_mode,
                                whirl="forward") -> DampedSynchronousCritical:
    """The damped synchronous critical that continues one undamped critical speed.

    The dampers are switched on gradually, C(a) = a C for a from 0 to 1: at a = 0 the undamped
    critical (lambda = +-i omega_j, shape phi_j) solves the synchronous problem exactly, and each
    step's answer, by :func:`_synchronous_newton`, starts the next. A step is accepted when Newton
    converges and the shape keeps a MAC of CONTINUATION_MAC with the previous step's (else the step
    is halved), so the answer is the continuation of that undamped mode and of no other: two
    undamped criticals cannot end on one eigenvalue unless their paths meet, which is reported
    ("lost"). The answer is then checked to be an eigenvalue of the state-space problem at its own
    speed (a zero of omega_d(Omega) - Omega on the damped Campbell diagram)."""
    if whirl not in WHIRLS:
        raise ValueError(f"whirl must be one of {WHIRLS}")
    K, M, P, C = (np.asarray(a, dtype=float) for a in (K, M, P, C))
    sign = 1.0 if whirl == "forward" else -1.0
    v = np.asarray(undamped_mode, dtype=float)
    v = v / np.linalg.norm(v)
    psi = v.astype(complex) / (v @ v)
    sigma, omega = 0.0, float(undamped_speed_rad_s)
    if not np.any(C):
        return DampedSynchronousCritical(whirl, omega, omega, 0.0, 1j * sign * omega, 1.0, "tracked", v)
    a, step = 0.0, 0.125
    while a < 1.0:
        trial = min(1.0, a + step)
        psi_t, sigma_t, omega_t, ok = _synchronous_newton(K, M, P, trial * C, sign, v, psi, sigma, omega)
        if ok and complex_mac(psi_t, psi) >= CONTINUATION_MAC:
            a, psi, sigma, omega = trial, psi_t, sigma_t, omega_t
            zeta = -sigma / abs(complex(sigma, omega))
            if zeta >= OVERDAMPED:
                return DampedSynchronousCritical(whirl, float(undamped_speed_rad_s), None, float(zeta), None,
                                                 complex_mac(psi, v), "overdamped", None,
                                                 f"damping ratio {zeta:.3g} at {trial:.3g} x the dampers")
            step = min(2.0 * step, 0.25)
            continue
        step *= 0.5
        if step < 1e-4:
            return DampedSynchronousCritical(whirl, float(undamped_speed_rad_s), None, None, None, None, "lost", None,
                                             f"no continuous path beyond {a:.3g} x the dampers")
    lam = complex(sigma, sign * omega)
    zeta = -sigma / abs(lam)
    # the answer must be a root of the full problem at its own spin speed
    roots = np.linalg.eigvals(state_matrix(K, M, P, C, omega))
    gap = float(np.min(np.abs(roots - lam))) / abs(lam)
    if gap > EIGENVALUE_TOLERANCE:
        return DampedSynchronousCritical(whirl, float(undamped_speed_rad_s), None, None, None, None, "lost", None,
                                         f"the continued value is {gap:.2g} from every eigenvalue at its speed")
    return DampedSynchronousCritical(whirl, float(undamped_speed_rad_s), float(omega), float(zeta), lam,
                                     complex_mac(psi, v), "tracked", psi)
