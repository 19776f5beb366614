"""Analytic limits of the rotor model, each worked out by hand here.

Stiffness numbers below are made up but of the NSA order of magnitude
(k1 ~ 1e8 N/m, k2 ~ 6e7 N/rad, k3 ~ 4e7 N m/rad, m ~ 190 kg, Jt ~ 18 kg m^2).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from sizer import analyze
from sizer.architecture import architecture_from_dict
from sizer.model import MountGeometry, campbell, evaluate, loads, rotor

# made-up stiffness and fan, with k1 k3 - k2^2 = 3.6e15 - 3.481e15 = 1.19e14 > 0
K1, K2, K3 = 9.0e7, 5.9e7, 4.0e7
MASS, JT = 190.0, 18.0


# ---------------------------------------------------------------------------------------------
# Jp = Jt: eq. 116 divides by Jp - Jt; the limit is omega^2 = (k1 k3 - k2^2) / (m k3)

def test_equal_inertias_limit():
    # hand: (9.0e7 * 4.0e7 - 5.9e7^2) / (190 * 4.0e7) = 1.19e14 / 7.6e9 = 15657.894736842105
    omega_sq = (9.0e7 * 4.0e7 - 5.9e7**2) / (190.0 * 4.0e7)
    assert omega_sq == pytest.approx(15657.894736842105, rel=1e-14)
    expected = math.sqrt(omega_sq)  # 125.1315 rad/s
    assert rotor.lower_forward_critical_speed(MASS, JT, JT, K1, K2, K3) == pytest.approx(expected, rel=1e-12)
    roots = campbell.synchronous_critical_speeds(MASS, JT, JT, K1, K2, K3)
    assert len(roots) == 1
    assert roots[0] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("factor", [1 + 1e-9, 1 - 1e-9])
def test_equal_inertias_continuity(factor):
    expected = math.sqrt((K1 * K3 - K2**2) / (MASS * K3))
    jp = JT * factor
    # the gyroscopic correction is of order (Jp - Jt) k1 / (m k3) = 1.8e-8 * 9e7 / 7.6e9 ~ 2e-10
    assert rotor.lower_forward_critical_speed(MASS, jp, JT, K1, K2, K3) == pytest.approx(expected, rel=1e-8)
    roots = campbell.synchronous_critical_speeds(MASS, jp, JT, K1, K2, K3)
    assert roots[0] == pytest.approx(expected, rel=1e-8)
    if factor > 1:  # disk-like: the second root of omega^2 is negative, only one critical speed
        assert len(roots) == 1
    else:  # slender by 1e-9: the second forward critical speed exists but is far away, ~ 1/sqrt(Jt - Jp)
        assert len(roots) == 2
        assert roots[1] > 1e3 * roots[0]


# ---------------------------------------------------------------------------------------------
# Jp < Jt (slender rotor): two forward critical speeds

def _quartic_eq_115(lam, omega, m, jp, jt, k1, k2, k3):
    """Eq. 115 as printed: the monic quartic in lambda, and its largest term for scaling."""
    terms = [lam**4, -(omega * jp / jt) * lam**3, -(k1 / m + k3 / jt) * lam**2,
             (omega * k1 * jp / (m * jt)) * lam, (k1 * k3 - k2**2) / (m * jt)]
    return sum(terms), max(abs(t) for t in terms)


def _chi_eq_121(omega, m, jp, jt, k1, k2, k3):
    """Eq. 121 as printed, and its largest term for scaling."""
    terms = [-(jp - jt) * m * omega**4, ((jp - jt) * k1 - m * k3) * omega**2, k1 * k3 - k2**2]
    return sum(terms), max(abs(t) for t in terms)


def _check_synchronous_root(omega, m, jp, jt, k1, k2, k3):
    value, scale = _quartic_eq_115(omega, omega, m, jp, jt, k1, k2, k3)
    assert abs(value) <= 1e-9 * scale
    value, scale = _chi_eq_121(omega, m, jp, jt, k1, k2, k3)
    assert abs(value) <= 1e-9 * scale
    assert abs(rotor.synchronous_determinant(omega, m, jp, jt, k1, k2, k3)) <= 1e-9 * scale


def test_slender_rotor_two_forward_critical_speeds():
    jp, jt = 10.0, 30.0
    # hand: quadratic in s = omega^2, A s^2 + B s + C = 0 with
    # A = -(Jp - Jt) m = 20 * 190 = 3800, B = (Jp - Jt) k1 - m k3 = -1.8e9 - 7.6e9 = -9.4e9, C = 1.19e14
    a, b, c = 3800.0, -9.4e9, 1.19e14
    disc = b * b - 4 * a * c  # 8.836e19 - 1.8088e18 = 8.65512e19
    s_low, s_high = (-b - math.sqrt(disc)) / (2 * a), (-b + math.sqrt(disc)) / (2 * a)
    expected = [math.sqrt(s_low), math.sqrt(s_high)]  # about 112.9 and 1568.6 rad/s
    roots = campbell.synchronous_critical_speeds(MASS, jp, jt, K1, K2, K3)
    assert roots == pytest.approx(expected, rel=1e-9)
    assert roots[0] < roots[1]
    for omega in roots:
        _check_synchronous_root(omega, MASS, jp, jt, K1, K2, K3)
    # the NLP's closed form gives the lower one
    assert rotor.lower_forward_critical_speed(MASS, jp, jt, K1, K2, K3) == pytest.approx(roots[0], rel=1e-12)
    # every whirl root of eq. 115 at those spin speeds: one of them is lambda = omega
    for omega in roots:
        whirl = campbell.whirl_speeds(omega, MASS, jp, jt, K1, K2, K3)[0]
        assert np.min(np.abs(whirl - omega)) <= 1e-6 * omega


def test_slender_layout_lists_both_forward_critical_speeds(layout_dict):
    tree = layout_dict("NSA-1HPT")
    tree["fan"]["polar_inertia_kg_m2"] = 10.0       # made up, Jp < Jt
    tree["fan"]["transverse_inertia_kg_m2"] = 30.0
    arch = architecture_from_dict(tree)
    out = analyze(arch, "corrected").to_dict()
    roots = out["critical_speeds_rad_s"]
    assert len(roots) == 2
    assert roots[0] < roots[1]
    assert out["critical_speed_rad_s"] == roots[0]
    k = out["stiffness"]
    m = out["fan_mass_kg"]
    for omega in roots:
        _check_synchronous_root(omega, m, 10.0, 30.0, k["k1_N_per_m"], k["k2_N_per_rad"], k["k3_Nm_per_rad"])
    # and the closed form used by the NLP agrees with the lower
    assert evaluate(arch.parameters)["critical_speed_rad_s"] == pytest.approx(roots[0], rel=1e-12)


# ---------------------------------------------------------------------------------------------
# point-mass (Jeffcott-like) limit: tiny Jp, Jt

@pytest.mark.parametrize("jp_scale,jt_scale", [(2e-9, 1e-9), (1e-9, 2e-9)])
def test_point_mass_limit(jp_scale, jt_scale):
    length = 2.2806
    jp, jt = jp_scale * MASS * length**2, jt_scale * MASS * length**2
    # hand: omega^2 = (k1 - k2^2 / k3) / m = (9.0e7 - 5.9e7^2 / 4.0e7) / 190 = (9.0e7 - 8.7025e7) / 190
    expected = math.sqrt((9.0e7 - 8.7025e7) / 190.0)  # 125.1315 rad/s
    assert rotor.lower_forward_critical_speed(MASS, jp, jt, K1, K2, K3) == pytest.approx(expected, rel=1e-6)
    assert campbell.synchronous_critical_speeds(MASS, jp, jt, K1, K2, K3)[0] == pytest.approx(expected, rel=1e-6)


# ---------------------------------------------------------------------------------------------
# Very stiff bearings: only the shaft bends

SPAN, OVERHANG = 1.63, 0.6506                               # NSA-1HPT, A.2 listing Lbf, Lff
EI_A = 185e9 * math.pi / 4 * (0.055**4 - 0.045**4)         # part A, steel, eq. 100
EI_B = 120e9 * math.pi / 4 * (0.1917**4 - 0.1713**4)       # part B, titanium, eq. 101


def _beam_flexibility(a, b, ei_a, ei_b):
    """Rigid bearings, by hand.

    Part B: cantilever of length b from the front bearing. Tip force F: deflection F b^3 / (3 EI_B),
    slope F b^2 / (2 EI_B). Tip moment M: slope M b / EI_B, deflection M b^2 / (2 EI_B).
    Part A: simply supported over a, loaded at the front bearing by the end moment of the overhang
    (F b for a tip force, M for a tip moment); it rotates there by (moment) a / (3 EI_A), which tilts
    part B rigidly: tip slope + theta, tip deflection + b theta.
    """
    theta_per_force = b * a / (3 * ei_a)
    theta_per_moment = a / (3 * ei_a)
    a1 = b**3 / (3 * ei_b) + b * theta_per_force
    a2_force = b**2 / (2 * ei_b) + theta_per_force          # slope per tip force
    a2_moment = b**2 / (2 * ei_b) + b * theta_per_moment    # deflection per tip moment (Maxwell: equal)
    a3 = b / ei_b + theta_per_moment
    assert a2_force == pytest.approx(a2_moment, rel=1e-14)
    return a1, a2_force, a3


def test_shaft_flexibility_is_the_beam_formulas():
    hand = _beam_flexibility(SPAN, OVERHANG, EI_A, EI_B)
    assert rotor.shaft_flexibility(SPAN, OVERHANG, EI_A, EI_B) == pytest.approx(hand, rel=1e-12)


def test_very_stiff_bearings_leave_the_shaft():
    k_bearing = 1e16
    hand = _beam_flexibility(SPAN, OVERHANG, EI_A, EI_B)
    total = rotor.total_flexibility(rotor.shaft_flexibility(SPAN, OVERHANG, EI_A, EI_B),
                                    rotor.bearing_flexibility(SPAN, OVERHANG, k_bearing, k_bearing))
    assert total == pytest.approx(hand, rel=1e-6)
    a1, a2, a3 = hand
    k_hand = np.linalg.inv(np.array([[a1, a2], [a2, a3]]))   # = [[k1, -k2], [-k2, k3]]
    k1, k2, k3 = rotor.stiffness_coefficients(total)
    assert (k1, k2, k3) == pytest.approx((k_hand[0, 0], -k_hand[0, 1], k_hand[1, 1]), rel=1e-6)


def test_very_stiff_bearings_through_evaluate(nsa_architectures):
    p = replace(nsa_architectures["NSA-1HPT"].parameters,
                bearing_rear_stiffness_N_per_m=1e16, bearing_front_stiffness_N_per_m=1e16)
    out = evaluate(p)
    a1, a2, a3 = _beam_flexibility(SPAN, OVERHANG, EI_A, EI_B)
    k_hand = np.linalg.inv(np.array([[a1, a2], [a2, a3]]))
    assert out["k1_N_per_m"] == pytest.approx(k_hand[0, 0], rel=1e-6)
    assert out["k2_N_per_rad"] == pytest.approx(-k_hand[0, 1], rel=1e-6)
    assert out["k3_Nm_per_rad"] == pytest.approx(k_hand[1, 1], rel=1e-6)


# ---------------------------------------------------------------------------------------------
# Very stiff shaft: only the bearings give

def _rigid_body_flexibility(a, b, k_rear, k_front):
    """Rigid bar on springs k_rear at z = 0 and k_front at z = a; tip at L = a + b, by hand."""
    length = a + b
    # unit tip force: moments about z = 0 give R_F a = F L; vertical balance R_R = F - R_F
    r_f, r_r = length / a, -b / a
    y_f, y_r = r_f / k_front, r_r / k_rear
    slope_f = (y_f - y_r) / a
    tip_f = y_f + slope_f * b
    # unit tip moment: R_F a = M, R_R = -R_F
    r_f, r_r = 1.0 / a, -1.0 / a
    y_f, y_r = r_f / k_front, r_r / k_rear
    slope_m = (y_f - y_r) / a
    tip_m = y_f + slope_m * b
    assert tip_m == pytest.approx(slope_f, rel=1e-14)  # Maxwell reciprocity
    return tip_f, slope_f, slope_m


@pytest.mark.parametrize("k_rear,k_front", [(1.1e8, 1.1e8), (1.7e8, 0.6e8), (3e7, 9e8)])
def test_bearing_flexibility_is_the_rigid_body_formulas(k_rear, k_front):
    hand = _rigid_body_flexibility(SPAN, OVERHANG, k_rear, k_front)
    assert rotor.bearing_flexibility(SPAN, OVERHANG, k_rear, k_front) == pytest.approx(hand, rel=1e-12)


@pytest.mark.parametrize("k_rear,k_front", [(1.1e8, 1.1e8), (1.7e8, 0.6e8)])
def test_very_stiff_shaft_leaves_the_bearings(k_rear, k_front):
    e_huge = 1e20
    ei_a = e_huge * math.pi / 4 * (0.055**4 - 0.045**4)
    ei_b = e_huge * math.pi / 4 * (0.1917**4 - 0.1713**4)
    hand = _rigid_body_flexibility(SPAN, OVERHANG, k_rear, k_front)
    total = rotor.total_flexibility(rotor.shaft_flexibility(SPAN, OVERHANG, ei_a, ei_b),
                                    rotor.bearing_flexibility(SPAN, OVERHANG, k_rear, k_front))
    assert total == pytest.approx(hand, rel=1e-6)
    a1, a2, a3 = hand
    k_hand = np.linalg.inv(np.array([[a1, a2], [a2, a3]]))
    assert rotor.stiffness_coefficients(total) == pytest.approx(
        (k_hand[0, 0], -k_hand[0, 1], k_hand[1, 1]), rel=1e-6)


# ---------------------------------------------------------------------------------------------
# The stiffness matrix is symmetric positive definite

def _random_parameters(rng, base):
    outer_a, outer_b = rng.uniform(0.03, 0.12), rng.uniform(0.08, 0.25)
    return replace(
        base,
        span_m=rng.uniform(0.8, 2.5), overhang_m=rng.uniform(0.2, 1.0),
        shaft_a_outer_radius_m=outer_a, shaft_a_inner_radius_m=outer_a * rng.uniform(0.0, 0.95),
        shaft_b_outer_radius_m=outer_b, shaft_b_inner_radius_m=outer_b * rng.uniform(0.0, 0.95),
        shaft_a_youngs_modulus_Pa=rng.uniform(70e9, 250e9), shaft_b_youngs_modulus_Pa=rng.uniform(70e9, 250e9),
        bearing_rear_stiffness_N_per_m=10 ** rng.uniform(7, 9), bearing_front_stiffness_N_per_m=10 ** rng.uniform(7, 9),
    )


def _parameter_sets(nsa_architectures):
    sets = [("NSA-1HPT", nsa_architectures["NSA-1HPT"].parameters),
            ("NSA-2HPT", nsa_architectures["NSA-2HPT"].parameters)]
    rng = np.random.default_rng(2009)
    for i in range(6):
        sets.append((f"random-{i}", _random_parameters(rng, sets[0][1])))
    return sets


def test_stiffness_matrix_is_spd_and_inverse_of_flexibility(nsa_architectures):
    for label, p in _parameter_sets(nsa_architectures):
        ei_a = p.shaft_a_youngs_modulus_Pa * math.pi / 4 * (p.shaft_a_outer_radius_m**4 - p.shaft_a_inner_radius_m**4)
        ei_b = p.shaft_b_youngs_modulus_Pa * math.pi / 4 * (p.shaft_b_outer_radius_m**4 - p.shaft_b_inner_radius_m**4)
        a1, a2, a3 = rotor.total_flexibility(
            rotor.shaft_flexibility(p.span_m, p.overhang_m, ei_a, ei_b),
            rotor.bearing_flexibility(p.span_m, p.overhang_m, p.bearing_rear_stiffness_N_per_m,
                                      p.bearing_front_stiffness_N_per_m))
        out = evaluate(p)
        k1, k2, k3 = out["k1_N_per_m"], out["k2_N_per_rad"], out["k3_Nm_per_rad"]
        stiffness = np.array([[k1, -k2], [-k2, k3]])
        assert np.all(np.linalg.eigvalsh(stiffness) > 0), label
        assert np.all(np.linalg.eigvalsh(np.array([[a1, a2], [a2, a3]])) > 0), label
        # K times the flexibility [[a1, a2], [a2, a3]] is the identity
        product = stiffness @ np.array([[a1, a2], [a2, a3]])
        assert np.allclose(product, np.eye(2), rtol=0, atol=1e-10), label
        # positive k2: a tip force tilts the fan with the sign of its displacement (eq. 80)
        assert k2 > 0, label


# ---------------------------------------------------------------------------------------------
# Statics of the bearing (eqs. 126-127) and mount (eqs. 130-133) free bodies

STATICS_CASES = [
    # (F [N], M [N m], F_SB [N], span [m], overhang [m]), made up, mixed signs
    (1.161e6, 9.9e4, 9.3e4, 1.63, 0.6506),
    (-3.34e5, -1.47e5, -1.37e5, 1.81, 0.471),
    (2.0e5, -5.0e4, 1.0e4, 0.9, 0.9),
    (7.5e3, 3.0e5, -2.0e5, 2.4, 0.25),
]


@pytest.mark.parametrize("force,moment,f_sb,span,overhang", STATICS_CASES)
def test_bearing_loads_balance(force, moment, f_sb, span, overhang):
    front, rear = loads.bearing_loads(force, moment, f_sb, span, overhang)
    # eq. 126: F + F_FB + F_RB - 2 F_SB = 0
    terms = [force, front, rear, -2 * f_sb]
    assert abs(sum(terms)) <= 1e-12 * max(abs(t) for t in terms)
    # eq. 127, moments about the front bearing: F beta L + F_SB alpha L - F_RB alpha L - M = 0
    terms = [force * overhang, f_sb * span, -rear * span, -moment]
    assert abs(sum(terms)) <= 1e-12 * max(abs(t) for t in terms)


MOUNT_CASES = [
    # NSA-1HPT mounts, A.2 listing
    MountGeometry(0.9415, 0.2919, 0.1130, 0.1000, 1.3275, 1.4028, 0.3954, 0.1396, 117e3, 3161.0, 9.82),
    # NSA-2HPT mounts, A.3 listing
    MountGeometry(0.7061, 0.2354, 0.1036, 0.1000, 1.5440, 1.6570, 0.4425, 0.1396, 117e3, 3111.0, 9.82),
    # made up
    MountGeometry(1.2, 0.4, 0.2, -0.05, 1.1, 1.9, -0.3, -0.3, 2.5e5, 5200.0, 9.81),
]


@pytest.mark.parametrize("mounts", MOUNT_CASES)
@pytest.mark.parametrize("force,moment,f_sb", [c[:3] for c in STATICS_CASES])
def test_mount_loads_balance(mounts, force, moment, f_sb):
    front, rear = loads.mount_loads(force, moment, f_sb, mounts)
    g = mounts
    weight = g.gravity_m_per_s2 * g.engine_mass_kg
    thrust_link = g.net_thrust_N / math.cos(g.thrust_angle_rad)          # eq. 133, from eq. 131
    # eq. 131: F_T cos(theta) - F_N = 0
    assert thrust_link * math.cos(g.thrust_angle_rad) == pytest.approx(g.net_thrust_N, rel=1e-14)
    # eq. 130: F + F_FM + F_T sin(theta) + F_RM - g m_engine - 2 F_SB = 0
    terms = [force, front, thrust_link * math.sin(g.thrust_angle_rad), rear, -weight, -2 * f_sb]
    assert abs(sum(terms)) <= 1e-12 * max(abs(t) for t in terms)
    # eq. 132, moments about T: F L1 + F_FM L3 + F_SB L5 + F_N L7 + g m L4 - F_SB L2 - F_RM L6 - M = 0
    terms = [force * g.L1_m, front * g.L3_m, f_sb * g.L5_m, g.net_thrust_N * g.L7_m, weight * g.L4_m,
             -f_sb * g.L2_m, -rear * g.L6_m, -moment]
    assert abs(sum(terms)) <= 1e-12 * max(abs(t) for t in terms)


# ---------------------------------------------------------------------------------------------
# Shaft-bending force (eq. 125), shaft strength and shaft mass, by hand

@pytest.mark.parametrize("m_gyro_kNm,span,f_sb_kN", [
    (99.14, 1.63, 92.62),    # Table 6 (NSA-1HPT): M_gyro and F_SB as printed; A.2 Lbf
    (120.47, 1.81, 154.11),  # Table 8 (NSA-2HPT); A.3 Lbf
])
def test_shaft_bending_force_links_the_printed_tables(m_gyro_kNm, span, f_sb_kN):
    # eq. 125: F_SB = M rho pi (RA2^2 - RA1^2) (alpha L)^3 omega^2 / (32 E_A I_A), steel part A
    area = math.pi * (0.055**2 - 0.045**2)
    inertia = math.pi / 4 * (0.055**4 - 0.045**4)
    hand = m_gyro_kNm * 1e3 * 8000.0 * area * span**3 * 448.9336**2 / (32 * 185e9 * inertia)
    got = loads.shaft_bending_force(m_gyro_kNm * 1e3, 8000.0, 0.045, 0.055, span, 185e9, 448.9336)
    assert got == pytest.approx(hand, rel=1e-12)
    # the printed M_gyro (4-5 digits) maps onto the printed F_SB
    assert got == pytest.approx(f_sb_kN * 1e3, rel=5e-4)


def test_von_mises_by_hand():
    moment, torque, r_i, r_o = 6.5e5, 3.34e4, 0.1713, 0.1917   # made-up loads on the NSA part-B section
    inertia = math.pi / 4 * (r_o**4 - r_i**4)
    sigma = moment * r_o / inertia                             # bending, outer fibre
    tau = torque * r_o / (2 * inertia)                         # torsion, J = 2 I
    assert loads.von_mises_stress_squared(moment, torque, r_i, r_o) == pytest.approx(sigma**2 + 3 * tau**2,
                                                                                    rel=1e-12)
    assert loads.von_mises_stress_squared(0.0, torque, r_i, r_o) == pytest.approx(3 * tau**2, rel=1e-12)


@pytest.mark.parametrize("engine", ["NSA-1HPT", "NSA-2HPT"])
def test_shaft_mass_and_stress_outputs(nsa_architectures, engine):
    p = nsa_architectures[engine].parameters
    # shaft mass: rho pi (Ro^2 - Ri^2) length for each part; densities 8000 (A.2/A.3 rho) and 4430
    # (Ti-6Al-4V)
    mass = (8000.0 * math.pi * (0.055**2 - 0.045**2) * p.span_m
            + 4430.0 * math.pi * (0.1917**2 - 0.1713**2) * p.overhang_m)
    out = evaluate(p)
    assert out["shaft_mass_kg"] == pytest.approx(mass, rel=1e-12)
    result = analyze(nsa_architectures[engine], "corrected")
    for case in ("static", "dynamic"):
        force = result.loads[case].unbalance_force_N
        moment = force * p.overhang_m - result.gyroscopic_moment_Nm   # first two terms of eq. 127
        stress = result.shaft_stress[case]
        assert stress.front_bearing_moment_Nm == pytest.approx(moment, rel=1e-12)
        for r_i, r_o, got in ((0.045, 0.055, stress.shaft_a_von_mises_Pa),
                              (0.1713, 0.1917, stress.shaft_b_von_mises_Pa)):
            inertia = math.pi / 4 * (r_o**4 - r_i**4)
            sigma = moment * r_o / inertia
            tau = 33.4e3 * r_o / (2 * inertia)   # lp_shaft_torque_Nm of the layout files (estimate)
            assert got == pytest.approx(math.sqrt(sigma**2 + 3 * tau**2), rel=1e-12)
