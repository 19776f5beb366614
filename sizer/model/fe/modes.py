"""Eigen-analyses of the FE rotor (numpy): synchronous critical speeds.

Synchronous critical speeds solve the symmetric pencils of :mod:`.elements`:
forward K phi = omega^2 (M - P) phi, backward K phi = omega^2 (M + P) phi. K is
positive definite (at least two bearings), so with K = L L^T both become standard
symmetric problems in mu = 1/omega^2: L^-1 (M -+ P) L^-T v = mu v. Positive mu give
critical speeds; M - P is indefinite for a disk-like fan (Jp > Jt), and its negative
mu belong to no speed.

The damped whirl modes (the Campbell diagram) are :mod:`.whirl`, the damped modes continued
from undamped ones :mod:`.damped`, and API 684's amplification factor and separation margins
:mod:`.api684`; their names are importable from here too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .api684 import (
    API684_CAP,
    API684_OFFSET,
    API684_SLOPE,
    api684_actual_margin,
    api684_margin_formula,
    api684_required_margin,
    half_power_amplification,
)
from .damped import damped_mode_near, damped_synchronous_critical
from .whirl import OVERDAMPED, WHIRLS, modal_basis, state_matrix, whirl_modes

# names of .whirl, .damped and .api684 that callers import from here
__all__ = [
    "API684_CAP", "API684_OFFSET", "API684_SLOPE", "OVERDAMPED", "WHIRLS", "CriticalSpeed", "StackedSpectra",
    "api684_actual_margin", "api684_margin_formula", "api684_required_margin", "critical_speeds", "damped_mode_near",
    "damped_synchronous_critical", "half_power_amplification", "mac", "modal_basis", "normalise_mode", "state_matrix",
    "synchronous_eigenpairs", "synchronous_eigenvalues", "whirl_modes",
]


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


#: a generalised eigenvalue Omega^2 of a synchronous pencil with a larger imaginary share is no
#: critical speed of the undamped system
REAL_ROOT = 1e-8


def real_synchronous_roots(K, B, ceiling_rad_s: float = np.inf) -> list:
    """[(Omega [rad/s], eigenvector)] of K psi = Omega^2 B psi, ascending: the roots real and positive
    to REAL_ROOT and at most ``ceiling_rad_s``, for pencils a symmetric solve does not take (the
    real-coordinate model's K psi = Omega^2 (M - i G) psi; a cross-coupled forward/backward K2; a
    singular B, whose infinite roots are dropped)."""
    # SciPy on call: the generalised eigen-solve of a general pencil
    from scipy.linalg import eig

    w2, vecs = eig(K, B)
    out = []
    for k in range(w2.size):
        lam = w2[k]
        if not np.isfinite(lam) or lam.real <= 0 or abs(lam.imag) > REAL_ROOT * abs(lam):
            continue
        w = float(np.sqrt(lam.real))
        if w <= ceiling_rad_s:
            out.append((w, vecs[:, k]))
    return sorted(out, key=lambda t: t[0])

