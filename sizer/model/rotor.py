"""Rotor stiffness and dynamics of the overhung fan rotor (thesis section 2, 3.2, 3.3).

Geometry (thesis fig. 1, 9, 13): rear bearing at z = 0, front bearing at
z = span = alpha*L, fan centre of mass at z = L = span + overhang. Part A of the
LP shaft lies between the bearings, part B is the overhang. Every function runs
on numpy floats/arrays and on CasADi symbols (see :mod:`sizer.model._math`).

Complex coordinates (eq. 80): r = x + i y is the fan-centre displacement and
phi = phi_y - i phi_x the fan tilt, the slope dr/dz of the shaft at the fan, so
that a tip force gives a tilt of the same sign as the displacement.
"""

from __future__ import annotations

from ._math import PI, sqrt


def area_moment_of_inertia(inner_radius_m, outer_radius_m):
    """Second moment of area of a hollow circular section, eqs. 100-101.

    Parameters
    ----------
    inner_radius_m : [m]
    outer_radius_m : [m]

    Returns
    -------
    I : [m^4]
    """
    return PI / 4.0 * (outer_radius_m**4 - inner_radius_m**4)


def cross_section_area(inner_radius_m, outer_radius_m):
    """Area of a hollow circular section [m^2]."""
    return PI * (outer_radius_m**2 - inner_radius_m**2)


def length_fractions(span_m, overhang_m):
    """Shaft length L and the fractions alpha, beta of eq. 47 (alpha + beta = 1).

    Parameters
    ----------
    span_m : rear-to-front bearing distance, alpha*L [m]
    overhang_m : front bearing to fan centre of mass, beta*L [m]

    Returns
    -------
    (L [m], alpha [-], beta [-])
    """
    length = span_m + overhang_m
    return length, span_m / length, overhang_m / length


def shaft_flexibility(span_m, overhang_m, bending_stiffness_a_Nm2, bending_stiffness_b_Nm2):
    """Shaft flexibility with rigid bearings, eqs. 27-43 (matrix form eqs. 44-46).

    Part A is a beam simply supported at both bearings that carries the
    overhang's end moment at the front bearing; part B is a cantilever from the
    front bearing to the fan.

    Parameters
    ----------
    span_m : [m]
    overhang_m : [m]
    bending_stiffness_a_Nm2 : E_A * I_A of part A [N m^2]
    bending_stiffness_b_Nm2 : E_B * I_B of part B [N m^2]

    Returns
    -------
    (asf1 [m/N], asf2 [1/N = rad/(N m)], asf3 [rad/(N m)]):
        fan displacement per force (eq. 31), tilt per force = displacement per
        moment (eqs. 34, 39), tilt per moment (eq. 42).
    """
    length, alpha, beta = length_fractions(span_m, overhang_m)
    ca_ = alpha / bending_stiffness_a_Nm2
    cb_ = beta / bending_stiffness_b_Nm2
    asf1 = beta**2 * length**3 / 3.0 * (ca_ + cb_)                 # eq. 31
    asf2 = beta * length**2 / 6.0 * (2.0 * ca_ + 3.0 * cb_)        # eqs. 34, 39
    asf3 = length / 3.0 * (ca_ + 3.0 * cb_)                        # eq. 42
    return asf1, asf2, asf3


def bearing_flexibility(span_m, overhang_m, rear_stiffness_N_per_m, front_stiffness_N_per_m):
    """Rigid-shaft flexibility from the two bearing springs, eqs. 47-69 (matrix eqs. 70-72).

    Parameters
    ----------
    span_m : [m]
    overhang_m : [m]
    rear_stiffness_N_per_m : k_RB [N/m]
    front_stiffness_N_per_m : k_FB [N/m]

    Returns
    -------
    (abs1 [m/N], abs2 [1/N], abs3 [rad/(N m)]), eqs. 60, 61 (= 67), 68.
    """
    length, alpha, beta = length_fractions(span_m, overhang_m)
    k_r, k_f = rear_stiffness_N_per_m, front_stiffness_N_per_m
    abs1 = (k_r + k_f * beta**2) / (k_r * k_f * alpha**2)                  # eq. 60, (alpha-1)^2 = beta^2
    abs2 = (k_r + k_f * beta) / (k_r * k_f * alpha**2 * length)            # eq. 61
    # eq. 68: (kR+kF)^2 / ((kR kF^2 + kF kR^2) alpha^2 L^2), one factor (kR+kF) cancelled
    abs3 = (k_r + k_f) / (k_r * k_f * alpha**2 * length**2)
    return abs1, abs2, abs3


def stiffness_coefficients(flexibility):
    """Condensed fan stiffness from the total flexibility, eqs. 73-78.

    Parameters
    ----------
    flexibility : (atf1 [m/N], atf2 [1/N], atf3 [rad/(N m)]), the sum of shaft and
        bearing flexibility (eqs. 73-74).

    Returns
    -------
    (k1 [N/m], k2 [N/rad], k3 [N m/rad]) of K = [[k1, -k2], [-k2, k3]] (eq. 81).
    """
    a1, a2, a3 = flexibility
    det = a1 * a3 - a2**2                                                  # eq. 76
    return a3 / det, a2 / det, a1 / det                                    # eq. 78


def total_flexibility(shaft, bearings):
    """Superposition of shaft and bearing flexibility, eqs. 73-74."""
    return tuple(s + b for s, b in zip(shaft, bearings))


def synchronous_determinant(omega_rad_s, mass_kg, polar_inertia_kg_m2, transverse_inertia_kg_m2,
                            k1, k2, k3, whirl=1):
    """chi of eq. 121: determinant of eq. 113 on the synchronous line lambda = whirl*omega.

    ``whirl = +1`` is the forward line (eq. 121 as printed); ``whirl = -1`` the
    backward line lambda = -omega, where the gyroscopic term changes sign.

    Returns
    -------
    chi : [N^2] (units of k1*k3)
    """
    s = omega_rad_s**2
    gyro = whirl * polar_inertia_kg_m2 - transverse_inertia_kg_m2
    return -gyro * mass_kg * s**2 + (gyro * k1 - mass_kg * k3) * s + (k1 * k3 - k2**2)


def lower_forward_critical_speed(mass_kg, polar_inertia_kg_m2, transverse_inertia_kg_m2, k1, k2, k3):
    """Lowest forward synchronous critical speed, eq. 116 in a smooth, cancellation-free form.

    eq. 116 solves chi(omega) = 0 (eq. 121) as a quadratic in s = omega^2:
    A s^2 + B s + C = 0 with A = -(Jp - Jt) m, B = (Jp - Jt) k1 - m k3,
    C = k1 k3 - k2^2 > 0. For a disk-like fan (Jp >= Jt, A <= 0) the
    discriminant B^2 - 4AC >= B^2 is never negative, the root is unique and
    s = 2C / (sqrt(B^2 - 4AC) - B), which stays finite through Jp = Jt (where it
    is the condensed-stiffness limit C / (m k3)). This is the form the NLP uses.
    For Jp < Jt it is the lower of the two forward critical speeds where they exist.

    Returns
    -------
    omega_cr : [rad/s]
    """
    delta_j = polar_inertia_kg_m2 - transverse_inertia_kg_m2
    a = -delta_j * mass_kg
    b = delta_j * k1 - mass_kg * k3
    c = k1 * k3 - k2**2
    return sqrt(2.0 * c / (sqrt(b**2 - 4.0 * a * c) - b))


def unbalance_response(omega_rad_s, mass_kg, polar_inertia_kg_m2, transverse_inertia_kg_m2,
                       k1, k2, k3, eccentricity_m, tilt_uses_k3=False):
    """Synchronous unbalance response amplitudes, eqs. 117-121.

    Parameters
    ----------
    omega_rad_s : spin speed [rad/s]
    mass_kg, polar_inertia_kg_m2, transverse_inertia_kg_m2 : fan m, Jp, Jt
    k1 [N/m], k2 [N/rad], k3 [N m/rad] : eq. 78
    eccentricity_m : epsilon [m]
    tilt_uses_k3 : the thesis listing's tilt (K(4,4) = k3 in place of k2 in eq. 120)

    Returns
    -------
    (r0 [m], phi0 [rad]): signed; negative r0 means the fan centre sits on the
    far side of the axis from the unbalance (supercritical self-centring).
    """
    chi = synchronous_determinant(omega_rad_s, mass_kg, polar_inertia_kg_m2,
                                  transverse_inertia_kg_m2, k1, k2, k3)
    forcing = mass_kg * eccentricity_m * omega_rad_s**2
    delta_j = polar_inertia_kg_m2 - transverse_inertia_kg_m2
    r0 = forcing * (delta_j * omega_rad_s**2 + k3) / chi                  # eq. 119
    phi0 = forcing * (k3 if tilt_uses_k3 else k2) / chi                   # eq. 120
    return r0, phi0
