"""Whirl speeds and synchronous critical speeds (eqs. 111-116); numpy only.

These are eigenvalue computations for reports and checks; the NLP uses the
closed form :func:`sizer.model.rotor.lower_forward_critical_speed` instead.
"""

from __future__ import annotations

import numpy as np


def whirl_speeds(omega_rad_s, mass_kg, polar_inertia_kg_m2, transverse_inertia_kg_m2, k1, k2, k3):
    """The four roots lambda of the characteristic quartic, eq. 115, at each spin speed.

    Parameters
    ----------
    omega_rad_s : spin speeds [rad/s], scalar or 1-D array

    Returns
    -------
    array (n, 4) [rad/s], each row sorted high to low:
    forward (upper, tends to omega*Jp/Jt), forward (lower), backward (lower
    magnitude), backward (higher magnitude). For an undamped rotor with a
    positive-definite stiffness all four are real (eq. 115 text).
    """
    omegas = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
    m, jp, jt = mass_kg, polar_inertia_kg_m2, transverse_inertia_kg_m2
    det = k1 * k3 - k2**2
    out = np.empty((omegas.size, 4))
    for i, w in enumerate(omegas):
        coeffs = [1.0, -w * jp / jt, -(k1 / m + k3 / jt), w * k1 * jp / (m * jt), det / (m * jt)]
        roots = np.roots(coeffs)
        out[i] = np.sort(roots.real)[::-1]
    return out


def synchronous_critical_speeds(mass_kg, polar_inertia_kg_m2, transverse_inertia_kg_m2,
                                k1, k2, k3, whirl=1):
    """Every synchronous critical speed on the line lambda = whirl*omega, lowest first.

    Solves chi(omega) = 0 (eq. 121; eq. 116 for whirl = +1) as a quadratic in
    omega^2 and keeps the real positive roots. Forward (whirl = +1): one root
    for a disk-like fan (Jp > Jt), two for a slender rotor (Jp < Jt) whose
    gyroscopic term softens, none if their discriminant is negative; exactly
    one at Jp = Jt. Backward (whirl = -1): two roots.

    Returns
    -------
    list of float [rad/s]
    """
    gyro = whirl * polar_inertia_kg_m2 - transverse_inertia_kg_m2
    a = -gyro * mass_kg
    b = gyro * k1 - mass_kg * k3
    c = k1 * k3 - k2**2
    if a == 0.0:
        squares = [-c / b]
    else:
        disc = b * b - 4.0 * a * c
        if disc < 0.0:
            return []
        root = np.sqrt(disc)
        # cancellation-free pair: q = -(b + sign(b) sqrt(disc)) / 2, s = q/a and c/q
        q = -0.5 * (b + np.copysign(root, b))
        squares = [q / a, c / q]
    return sorted(float(np.sqrt(s)) for s in squares if s > 0.0)
