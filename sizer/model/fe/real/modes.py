"""Complex modes of a real-coordinate system: the state-space pencil, Newton refinement, whirl from
the orbits, the Campbell diagram."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..modes import OVERDAMPED
from .system import PLANAR_TOLERANCE, STRUCTURAL_FRACTION, RealSystem, forward_backward_energy, node_orbits


# ------------------------------------------------------------------------------------- modes
@dataclass(frozen=True)
class ComplexMode:
    """A damped mode at one spin speed: u(t) = Re(shape e^{s t}), s = eigenvalue, Im s > 0.

    whirl : "forward" or "backward" by the larger share of kinetic energy in forward or backward
        circles (:func:`forward_backward_energy`); "planar" when they are equal within
        PLANAR_TOLERANCE (a non-rotating rotor on anisotropic supports)
    forward_fraction : the forward circles' share of the kinetic energy
    mixed : the rotor nodes with a visible orbit (major >= 1e-3 of the largest) do not all turn
        the same way
    casing_energy_fraction : the share of the kinetic energy in the non-rotating DOFs
    """

    spin_rad_s: float
    eigenvalue: complex
    shape: np.ndarray = field(repr=False)
    whirl: str = ""
    forward_fraction: float = 0.0
    mixed: bool = False
    casing_energy_fraction: float = 0.0
    node_kappa: tuple = field(repr=False, default=())

    @property
    def frequency_rad_s(self) -> float:
        return float(self.eigenvalue.imag)

    @property
    def natural_frequency_rad_s(self) -> float:
        return float(abs(self.eigenvalue))

    @property
    def damping_ratio(self) -> float:
        return float(-self.eigenvalue.real / abs(self.eigenvalue))

    @property
    def log_decrement(self) -> float:
        z = min(max(self.damping_ratio, -0.999999), 0.999999)
        return float(2.0 * np.pi * z / np.sqrt(1.0 - z * z))

    @property
    def structural(self) -> bool:
        """A mode of the non-rotating structure (casing, mounts): most of its energy is there."""
        return self.casing_energy_fraction >= STRUCTURAL_FRACTION

    def to_dict(self) -> dict:
        return {"speed_rad_s": self.spin_rad_s, "frequency_rad_s": self.frequency_rad_s,
                "damping_ratio": self.damping_ratio, "whirl": self.whirl, "mixed": self.mixed,
                "casing_energy_fraction": self.casing_energy_fraction, "structural": self.structural}


def _state_pencil(system: RealSystem, spin_rad_s):
    """(A, B) of B z' = A z, z = (u, u'): B = diag(I, M), A = [0 I; -K -(C + Omega G)]."""
    n = system.dof_count
    A = np.zeros((2 * n, 2 * n))
    B = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -system.K
    A[n:, n:] = -(system.C + spin_rad_s * system.G)
    B[:n, :n] = np.eye(n)
    B[n:, n:] = system.M
    return A, B


def refine_mode(system: RealSystem, spin_rad_s, s, psi, max_iter=12):
    """(s, psi) of (s^2 M + s (C + Omega G) + K) psi = 0 by Newton's method from (s, psi),
    normalised by v^H psi = 1 with v the starting shape.

    The state-space eigenvalue of a low mode carries the error of the largest ones (eps |A|, about
    1e-8 relative on the NSA rotors); two or three Newton steps on the N x N problem bring it to
    the precision of that mode alone. Stops when a step moves s by at most 1e-13 |s|; the start is
    kept when Newton fails, wanders off (by more than 1e-6 |s|: a double root, where the bordered
    Jacobian is singular) or does not lower the residual."""
    n = system.dof_count
    M, K = system.M, system.K
    Gc = system.C + spin_rad_s * system.G
    start = np.asarray(psi, dtype=complex)
    v = start / np.vdot(start, start)
    x, lam = start / np.vdot(v, start), complex(s)

    def residual(lam_, x_):
        return np.linalg.norm((lam_ * lam_ * M + lam_ * Gc + K) @ x_) / np.linalg.norm(x_)

    r0 = residual(lam, x)
    J = np.zeros((n + 1, n + 1), dtype=complex)
    J[n, :n] = np.conj(v)
    with np.errstate(all="ignore"):
        for _ in range(max_iter):
            T = lam * lam * M + lam * Gc + K
            J[:n, :n], J[:n, n] = T, (2.0 * lam * M + Gc) @ x
            try:
                step = np.linalg.solve(J, -np.concatenate([T @ x, [np.vdot(v, x) - 1.0]]))
            except np.linalg.LinAlgError:
                break
            if not np.all(np.isfinite(step)):
                break
            x, lam = x + step[:n], lam + step[n]
            if abs(step[n]) <= 1e-13 * abs(lam):
                break
    if not (np.isfinite(lam) and abs(lam - s) <= 1e-6 * abs(s) and residual(lam, x) <= r0):
        return complex(s), start
    return lam, x


def describe_mode(system: RealSystem, spin_rad_s, s, psi) -> ComplexMode:
    """The whirl, its mixing along the rotor and the casing's energy share of an eigenpair."""
    e_f, e_b = forward_backward_energy(system, psi)
    total = e_f + e_b
    fraction = e_f / total if total > 0 else 0.5
    if abs(fraction - 0.5) <= PLANAR_TOLERANCE:
        whirl = "planar"
    else:
        whirl = "forward" if fraction > 0.5 else "backward"
    orbits = node_orbits(system, psi)
    biggest = max(o.major for o in orbits)
    kappas = tuple(o.kappa for o in orbits)
    visible = [o.kappa for o in orbits if biggest > 0 and o.major >= 1e-3 * biggest
               and abs(o.kappa) > PLANAR_TOLERANCE]
    mixed = bool(visible) and min(visible) < 0 < max(visible)
    r = system.rotor_dofs
    u = np.asarray(psi, dtype=complex)
    kinetic = float(np.real(np.vdot(u, system.M @ u)))
    casing = float(np.real(np.vdot(u[r:], system.M[r:, r:] @ u[r:])))
    return ComplexMode(float(spin_rad_s), complex(s), u, whirl, float(fraction), mixed,
                       casing / kinetic if kinetic > 0 else 0.0, kappas)


def complex_modes(system: RealSystem, spin_rad_s, max_frequency_rad_s=None, refine=True) -> list:
    """The damped modes at one spin speed, ascending in whirl frequency Im s > 0 [rad/s].

    Non-oscillating roots, overdamped ones (damping ratio >= modes.OVERDAMPED) and the infinite
    roots of massless DOFs are dropped, as are modes above ``max_frequency_rad_s``."""
    n = system.dof_count
    A, B = _state_pencil(system, float(spin_rad_s))
    if np.all(np.diag(system.M) > 0) and np.linalg.cond(system.M) < 1e12:
        # every DOF has mass: the standard form M^-1 is 3-4 times quicker than the QZ pencil
        A[n:] = np.linalg.solve(system.M, A[n:])
        s, vecs = np.linalg.eig(A)
    else:
        # SciPy on call: the generalised eigen-solve of a pencil with a singular M only
        from scipy.linalg import eig

        s, vecs = eig(A, B)
    finite = np.isfinite(s)
    s, vecs = s[finite], vecs[:, finite]
    scale = max(1.0, float(np.max(np.abs(s)))) if s.size else 1.0
    keep = s.imag > 1e-9 * scale
    with np.errstate(invalid="ignore", divide="ignore"):
        keep &= (-s.real / np.abs(s)) < OVERDAMPED
    if max_frequency_rad_s is not None:
        keep &= s.imag <= 1.05 * max_frequency_rad_s
    out = []
    for k in np.nonzero(keep)[0]:
        lam, psi = complex(s[k]), vecs[:n, k]
        if refine:
            lam, psi = refine_mode(system, spin_rad_s, lam, psi)
        if max_frequency_rad_s is not None and lam.imag > max_frequency_rad_s:
            continue
        psi = psi / psi[np.argmax(np.abs(psi[:system.rotor_dofs] if system.rotor_dofs else psi))]
        out.append(describe_mode(system, spin_rad_s, lam, psi))
    return sorted(out, key=lambda m: m.frequency_rad_s)


def campbell(system: RealSystem, speeds, max_frequency_rad_s=None) -> list:
    """[complex_modes(system, w) for w in speeds]: the Campbell diagram's modes."""
    return [complex_modes(system, float(w), max_frequency_rad_s) for w in np.asarray(speeds, dtype=float)]
