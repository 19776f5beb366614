"""FBO forces and the quasi-static structure loads (thesis section 3.4), plus shaft
strength and mass. Every function runs on numpy floats and on CasADi symbols.

Sign convention (corrected convention): a force is positive in the direction of
the unbalance (the displaced centre of mass at t = 0, eq. 4); bearing and mount
forces are the reactions of the free bodies of figs. 24 and 25.
"""

from __future__ import annotations

from ._math import tan
from .rotor import area_moment_of_inertia, cross_section_area


def static_unbalance_force(mass_kg, eccentricity_m, omega_rad_s):
    """F_unb,static = m eps omega^2, eq. 109 [N]."""
    return mass_kg * eccentricity_m * omega_rad_s**2


def dynamic_unbalance_force(mass_kg, eccentricity_m, displacement_m, omega_rad_s):
    """F_unb,dynamic = m (eps + r0) omega^2, eq. 122 [N]."""
    return mass_kg * (eccentricity_m + displacement_m) * omega_rad_s**2


def gyroscopic_moment(polar_inertia_kg_m2, transverse_inertia_kg_m2, omega_rad_s, tilt_rad):
    """M_gyro = (Jp - Jt) omega^2 phi0, eq. 124 [N m]."""
    return (polar_inertia_kg_m2 - transverse_inertia_kg_m2) * omega_rad_s**2 * tilt_rad


def shaft_bending_force(gyroscopic_moment_Nm, density_a_kg_per_m3, inner_radius_a_m, outer_radius_a_m,
                        span_m, youngs_modulus_a_Pa, omega_rad_s):
    """Force on each bearing from the whirling mass of part A, eq. 125 [N].

    F_SB = M_gyro rho pi (R_A2^2 - R_A1^2) (alpha L)^3 omega^2 / (32 E_A I_A): the
    centrifugal force of part A's mass on the deflection shape of a simply
    supported beam loaded by the fan moment at the front bearing.
    """
    area = cross_section_area(inner_radius_a_m, outer_radius_a_m)
    inertia = area_moment_of_inertia(inner_radius_a_m, outer_radius_a_m)
    return (gyroscopic_moment_Nm * density_a_kg_per_m3 * area * span_m**3 * omega_rad_s**2
            / (32.0 * youngs_modulus_a_Pa * inertia))


def bearing_loads(unbalance_force_N, gyroscopic_moment_Nm, shaft_bending_force_N, span_m, overhang_m):
    """Front and rear bearing loads, eqs. 126-129 (fig. 24).

    Returns
    -------
    (F_FB [N], F_RB [N]) with F_FB = M/(alpha L) + F_SB - F/alpha (eq. 128) and
    F_RB = F beta/alpha + F_SB - M/(alpha L) (eq. 129); alpha L = span, beta/alpha
    = overhang/span.
    """
    f, m, f_sb = unbalance_force_N, gyroscopic_moment_Nm, shaft_bending_force_N
    length = span_m + overhang_m
    alpha = span_m / length
    front = m / span_m + f_sb - f / alpha                                   # eq. 128
    rear = f * overhang_m / span_m + f_sb - m / span_m                      # eq. 129
    return front, rear


def mount_loads(unbalance_force_N, gyroscopic_moment_Nm, shaft_bending_force_N, mounts):
    """Front and rear engine-mount loads, eqs. 130-135 (fig. 25).

    Parameters
    ----------
    unbalance_force_N, gyroscopic_moment_Nm, shaft_bending_force_N : [N], [N m], [N]
    mounts : object with the fig. 25 lever arms L1_m ... L7_m [m],
        thrust_angle_rad [rad], net_thrust_N [N], engine_mass_kg [kg],
        gravity_m_per_s2 [m/s^2]

    Returns
    -------
    (F_FM [N] eq. 134, F_RM [N] eq. 135)
    """
    f, m, f_sb = unbalance_force_N, gyroscopic_moment_Nm, shaft_bending_force_N
    l1, l2, l3, l4, l5, l6, l7 = (mounts.L1_m, mounts.L2_m, mounts.L3_m, mounts.L4_m,
                                  mounts.L5_m, mounts.L6_m, mounts.L7_m)
    weight = mounts.gravity_m_per_s2 * mounts.engine_mass_kg
    thrust, tan_theta = mounts.net_thrust_N, tan(mounts.thrust_angle_rad)
    base = l3 + l6
    front = (m + f_sb * (2 * l6 + l2 - l5) + weight * (l6 - l4) - f * (l1 + l6)
             - thrust * (l6 * tan_theta + l7)) / base                       # eq. 134
    rear = (f * (l1 - l3) + f_sb * (2 * l3 + l5 - l2) + weight * (l3 + l4)
            + thrust * (l7 - l3 * tan_theta) - m) / base                    # eq. 135
    return front, rear


def front_bearing_bending_moment(unbalance_force_N, gyroscopic_moment_Nm, overhang_m):
    """Shaft bending moment at the front-bearing section, M = F beta L - M_gyro [N m].

    The overhang's moment balance about the front bearing (the first two terms
    of eq. 127); the same moment acts on part A and part B at that section.
    """
    return unbalance_force_N * overhang_m - gyroscopic_moment_Nm


def von_mises_stress_squared(bending_moment_Nm, torque_Nm, inner_radius_m, outer_radius_m):
    """sigma_vM^2 = sigma_b^2 + 3 tau^2 at the outer fibre of a hollow shaft [Pa^2].

    sigma_b = M R_o / I, tau = T R_o / J with J = 2 I. Returned squared so that
    the NLP compares it with the squared allowable and never takes a square root.
    """
    inertia = area_moment_of_inertia(inner_radius_m, outer_radius_m)
    sigma = bending_moment_Nm * outer_radius_m / inertia
    tau = torque_Nm * outer_radius_m / (2.0 * inertia)
    return sigma**2 + 3.0 * tau**2


def shaft_mass(span_m, overhang_m, density_a_kg_per_m3, inner_radius_a_m, outer_radius_a_m,
               density_b_kg_per_m3, inner_radius_b_m, outer_radius_b_m):
    """Mass of the two LP-shaft parts, rho pi (Ro^2 - Ri^2) length each [kg]."""
    return (density_a_kg_per_m3 * cross_section_area(inner_radius_a_m, outer_radius_a_m) * span_m
            + density_b_kg_per_m3 * cross_section_area(inner_radius_b_m, outer_radius_b_m) * overhang_m)
