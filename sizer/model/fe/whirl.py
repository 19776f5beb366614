"""Damped whirl modes of the FE rotor at one spin speed (numpy): the Campbell diagram.

They solve the quadratic eigenproblem (s^2 M + s (C - i Omega P) + K) phi = 0 at each spin
speed Omega through its first-order (state-space) form. In complex coordinates q ~ e^{st}, a
whirl frequency Im(s) > 0 is forward whirl and < 0 backward; the damping ratio is -Re(s)/|s| and
the log decrement 2 pi zeta / sqrt(1 - zeta^2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

WHIRLS = ("forward", "backward")
#: damping ratio from which a root counts as overdamped (no whirl mode)
OVERDAMPED = 0.9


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


def state_matrix(K, M, P, C, spin_rad_s):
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
    s = np.linalg.eigvals(state_matrix(K, M, P, C, spin_rad_s))
    freq = s.imag
    zeta = -s.real / np.abs(s)
    # overdamped roots (zeta >= 0.9) are not whirl modes one crosses; they are dropped
    keep = (np.abs(freq) > 1e-9 * max(1.0, np.max(np.abs(freq)))) & (zeta < OVERDAMPED)
    if max_frequency_rad_s is not None:
        keep &= np.abs(freq) <= max_frequency_rad_s
    freq, zeta = freq[keep], zeta[keep]
    order = np.lexsort((np.abs(freq), freq < 0))
    return ModeSet(float(spin_rad_s), freq[order], zeta[order])
