"""Eigen-analyses of the FE rotor (numpy): synchronous critical speeds, Campbell diagram.

Synchronous critical speeds solve the symmetric pencils of :mod:`.elements`:
forward K phi = omega^2 (M - P) phi, backward K phi = omega^2 (M + P) phi. K is
positive definite (at least two bearings), so with K = L L^T both become standard
symmetric problems in mu = 1/omega^2: L^-1 (M -+ P) L^-T v = mu v. Positive mu give
critical speeds; M - P is indefinite for a disk-like fan (Jp > Jt), and its negative
mu belong to no speed.

The Campbell diagram and the damped modes solve the quadratic eigenproblem
(s^2 M + s (C - i Omega P) + K) phi = 0 at each spin speed Omega through its
first-order (state-space) form. In complex coordinates q ~ e^{st}, a whirl frequency
Im(s) > 0 is forward whirl and < 0 backward; the damping ratio is -Re(s)/|s| and
the log decrement 2 pi zeta / sqrt(1 - zeta^2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

WHIRLS = ("forward", "backward")
#: damping ratio from which a root counts as overdamped (no whirl mode)
OVERDAMPED = 0.9


@dataclass(frozen=True)
class CriticalSpeed:
    """A synchronous critical speed with its whirl direction and mode shape.

    mode : complex-coordinate DOF vector (r, phi per node), scaled to a unit
        largest translation, sign such that the fan translation is >= 0
    """

    speed_rad_s: float
    whirl: str
    mode: np.ndarray
    index: int          # 1 = lowest of its whirl direction


def _cholesky_inverse(K):
    L = np.linalg.cholesky(K)
    return np.linalg.inv(L)


def _standard_form(Linv, B):
    """L^-1 B L^-T, symmetrised; works on one matrix and on stacks (*batch, n, n)."""
    Lt = np.swapaxes(Linv, -1, -2)
    A = Linv @ np.asarray(B, dtype=float) @ Lt
    return 0.5 * (A + np.swapaxes(A, -1, -2))


def synchronous_eigenpairs(K, M, P, whirl="forward"):
    """All positive eigenvalues omega^2 of K phi = omega^2 (M -+ P) phi, ascending, with modes.

    Returns
    -------
    (omega_sq [rad^2/s^2] array, modes (n, k) array)
    """
    if whirl not in WHIRLS:
        raise ValueError(f"whirl must be one of {WHIRLS}")
    B = M - P if whirl == "forward" else M + P
    Linv = _cholesky_inverse(np.asarray(K, dtype=float))
    A = _standard_form(Linv, B)
    mu, v = np.linalg.eigh(A)
    keep = mu > 1e-300
    mu, v = mu[keep], v[:, keep]
    order = np.argsort(-mu)          # largest mu = lowest speed
    mu, v = mu[order], v[:, order]
    return 1.0 / mu, Linv.T @ v


@dataclass(frozen=True)
class StackedSpectra:
    """The synchronous pencils of a stack of rotors (*batch, n, n).

    omega_sq : {whirl: (*batch, n)} ascending, +inf where the pencil has fewer positive
        eigenvalues (M - P indefinite)
    """

    omega_sq: dict


def _omega_sq(mu):
    with np.errstate(divide="ignore"):
        w2 = np.where(mu > 1e-300, 1.0 / np.where(mu > 1e-300, mu, 1.0), np.inf)
    return np.sort(w2, axis=-1)


def synchronous_eigenvalues(K, M, P, whirls=WHIRLS) -> StackedSpectra:
    """omega^2 of the synchronous pencils for a stack of rotors (*batch, n, n), no modes.

    The batched counterpart of :func:`synchronous_eigenpairs`: the same Cholesky standard
    form, one factorisation shared by both whirl directions.
    """
    Linv = _cholesky_inverse(np.asarray(K, dtype=float))
    M, P = np.asarray(M, dtype=float), np.asarray(P, dtype=float)
    out = {}
    for whirl in whirls:
        if whirl not in WHIRLS:
            raise ValueError(f"whirl must be one of {WHIRLS}")
        out[whirl] = _omega_sq(np.linalg.eigvalsh(_standard_form(Linv, M - P if whirl == "forward" else M + P)))
    return StackedSpectra(out)


def normalise_mode(mode, fan_dof):
    """Unit largest translation; sign such that the fan translation is >= 0."""
    trans = mode[0::2]
    scale = trans[np.argmax(np.abs(trans))]
    if scale == 0:
        scale = mode[np.argmax(np.abs(mode))]
    mode = mode / abs(scale)
    if mode[fan_dof] < 0:
        mode = -mode
    return mode


def critical_speeds(K, M, P, fan_dof, ceiling_rad_s, whirls=WHIRLS) -> list[CriticalSpeed]:
    """Synchronous critical speeds up to ``ceiling_rad_s``, forward and backward, ascending."""
    out = []
    for whirl in whirls:
        omega_sq, modes = synchronous_eigenpairs(K, M, P, whirl)
        for i, (w2, mode) in enumerate(zip(omega_sq, modes.T)):
            w = float(np.sqrt(w2))
            if w > ceiling_rad_s:
                break
            out.append(CriticalSpeed(w, whirl, normalise_mode(mode, fan_dof), i + 1))
    return sorted(out, key=lambda c: c.speed_rad_s)


def mac(a, b) -> float:
    """Modal assurance criterion of two real mode vectors (1 = same shape)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.dot(a, b) ** 2 / (np.dot(a, a) * np.dot(b, b)))


@dataclass(frozen=True)
class ModeSet:
    """Eigenvalues of the quadratic problem at one spin speed.

    frequency_rad_s : signed whirl frequencies Im(s) (> 0 forward), ascending |.| per sign
    damping_ratio : zeta = -Re(s)/|s| per mode
    """

    spin_rad_s: float
    frequency_rad_s: np.ndarray
    damping_ratio: np.ndarray

    @property
    def log_decrement(self) -> np.ndarray:
        z = np.clip(self.damping_ratio, -0.999999, 0.999999)
        return 2.0 * np.pi * z / np.sqrt(1.0 - z * z)


def modal_basis(K, M, max_frequency_rad_s, factor=4.0, minimum=12):
    """Mass-normalised modes of the non-rotating undamped rotor (K phi = w^2 M phi) up to
    ``factor`` x ``max_frequency_rad_s`` (at least ``minimum`` of them): a basis in which the
    whirl modes below ``max_frequency_rad_s`` are reproduced to within a small fraction of a
    per cent (checked in the tests), at a fraction of the cost of the full state-space problem."""
    K, M = np.asarray(K, float), np.asarray(M, float)
    L = np.linalg.cholesky(M)
    Linv = np.linalg.inv(L)
    w2, v = np.linalg.eigh(Linv @ K @ Linv.T)
    keep = max(minimum, int(np.sum(w2 <= (factor * max_frequency_rad_s) ** 2)))
    return Linv.T @ v[:, :min(keep, K.shape[0])]


def _state_matrix(K, M, P, C, spin_rad_s):
    """A of x' = A x, x = (q, q'), for M q'' + (C - i Omega P) q' + K q = 0."""
    n = K.shape[0]
    Minv = np.linalg.inv(M)
    A = np.zeros((2 * n, 2 * n), dtype=complex)
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -Minv @ K
    A[n:, n:] = -Minv @ (C - 1j * spin_rad_s * P)
    return A


def whirl_modes(K, M, P, C, spin_rad_s, max_frequency_rad_s=None, basis=None) -> ModeSet:
    """Damped whirl modes at one spin speed from the state-space form (numpy).

    Modes whose |frequency| exceeds ``max_frequency_rad_s`` are dropped, as are
    non-oscillating (overdamped) roots. With ``basis`` (from :func:`modal_basis`) the
    problem is solved in that reduced modal space.
    """
    K, M, P, C = (np.asarray(a, dtype=float) for a in (K, M, P, C))
    if basis is not None:
        K, M, P, C = (basis.T @ a @ basis for a in (K, M, P, C))
    s = np.linalg.eigvals(_state_matrix(K, M, P, C, spin_rad_s))
    freq = s.imag
    zeta = -s.real / np.abs(s)
    # overdamped roots (zeta >= 0.9) are not whirl modes one crosses; they are dropped
    keep = (np.abs(freq) > 1e-9 * max(1.0, np.max(np.abs(freq)))) & (zeta < OVERDAMPED)
    if max_frequency_rad_s is not None:
        keep &= np.abs(freq) <= max_frequency_rad_s
    freq, zeta = freq[keep], zeta[keep]
    order = np.lexsort((np.abs(freq), freq < 0))
    return ModeSet(float(spin_rad_s), freq[order], zeta[order])


def damped_mode_near(K, M, P, C, spin_rad_s, phi):
    """The damped forward whirl mode at ``spin_rad_s`` most like the undamped shape ``phi``
    (largest MAC of the displacement part): (eigenvalue lambda = sigma + i omega_d, complex
    displacement shape psi), from (lambda^2 M + lambda (C - i Omega P) + K) psi = 0."""
    K, M, P, C = (np.asarray(a, dtype=float) for a in (K, M, P, C))
    n = K.shape[0]
    s, vecs = np.linalg.eig(_state_matrix(K, M, P, C, spin_rad_s))
    forward = np.where(s.imag > 0)[0]
    phi = np.asarray(phi, dtype=float)

    def mac_c(v):
        return abs(np.vdot(phi, v)) ** 2 / (np.vdot(phi, phi).real * np.vdot(v, v).real)

    j = max(forward, key=lambda k: mac_c(vecs[:n, k]))
    return complex(s[j]), vecs[:n, j]


def damped_synchronous_mode(K, M, P, C, undamped_speed_rad_s, whirl="forward", basis=None, tol=1e-10,
                            max_iter=50):
    """The damped synchronous critical near an undamped one: the spin Omega at which a damped
    whirl frequency of the chosen direction equals Omega (fixed-point iteration from the undamped
    critical speed). Returns (speed [rad/s], damping ratio [-]) or (None, None) when no damped
    mode of that direction stays near it (overdamped)."""
    sign = 1.0 if whirl == "forward" else -1.0
    omega = float(undamped_speed_rad_s)
    zeta = None
    for _ in range(max_iter):
        ms = whirl_modes(K, M, P, C, omega, 4.0 * omega, basis)
        freq = sign * ms.frequency_rad_s
        candidates = np.where(freq > 0)[0]
        if candidates.size == 0:
            return None, None
        j = candidates[np.argmin(np.abs(freq[candidates] - omega))]
        new, zeta = float(freq[j]), float(ms.damping_ratio[j])
        if abs(new - omega) <= tol * omega:
            return new, zeta
        omega = new
    return omega, zeta


def half_power_amplification(speeds, amplitude):
    """API 684's amplification factor from a response curve: N_c / (N_2 - N_1), with N_1 and
    N_2 the speeds either side of the peak N_c where the amplitude is peak / sqrt(2)
    (linear interpolation). Returns (AF, N_c, N_1, N_2), or (None, N_c, None, None) when the
    curve does not fall to half power on both sides within the speeds given."""
    speeds, amplitude = np.asarray(speeds, float), np.asarray(amplitude, float)
    k = int(np.argmax(amplitude))
    peak = amplitude[k]
    level = peak / np.sqrt(2.0)

    def crossing(indices):
        for i, j in zip(indices[:-1], indices[1:]):
            if amplitude[j] <= level <= amplitude[i]:
                f = (amplitude[i] - level) / (amplitude[i] - amplitude[j])
                return speeds[i] + f * (speeds[j] - speeds[i])
        return None

    n1 = crossing(list(range(k, -1, -1)))
    n2 = crossing(list(range(k, len(speeds))))
    if n1 is None or n2 is None or n2 <= n1:
        return None, float(speeds[k]), None, None
    return float(speeds[k] / (n2 - n1)), float(speeds[k]), float(n1), float(n2)


def api684_required_margin(amplification, above=False):
    """Separation margin API 684 (API 617 8th ed., 4.8.2) asks of a critical with this
    amplification factor, as a fraction: none below AF 2.5; 0.17 (1 - 1/(AF - 1.5)) for a
    critical below the operating range, 0.10 + 0.17 (1 - 1/(AF - 1.5)) above it (at most 0.26)."""
    if amplification is None or amplification < 2.5:
        return 0.0
    sm = 0.17 * (1.0 - 1.0 / (amplification - 1.5))
    return min(0.10 + sm, 0.26) if above else sm
