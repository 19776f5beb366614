"""Fan mass properties three ways: direct, geometry (eqs. 82-96), scaled (eqs. 104-110)."""

from __future__ import annotations

import math

import pytest

from sizer import InputError
from sizer.architecture import architecture_from_dict
from sizer.model import fan

# ---------------------------------------------------------------------------------------------
# direct: the NSA engines (A.2/A.3 listings)

def test_direct_nsa_fan():
    props = fan.direct_fan(hub_mass_kg=98.6040, airfoil_mass_kg=5.7889, airfoil_count=18, airfoils_lost=2,
                           polar_inertia_kg_m2=31.8992, transverse_inertia_kg_m2=18.3463,
                           fan_diameter_m=1.77, airfoil_length_m=0.616, airfoil_cm_fraction=0.42)
    # hand calculation from the A.2 listing: m = 98.6040 + 16 x 5.7889 = 191.2264 kg
    # (listing: Maf = 92.6224 for 16 airfoils)
    assert props.mass_kg == pytest.approx(191.2264, rel=1e-12)
    assert props.lost_mass_kg == pytest.approx(2 * 92.6224 / 16, rel=1e-12)
    # the lost airfoils' centre of mass: r_cm = 1.77/2 + (0.42 - 1) 0.616 = 0.52772 m, m_lost = 11.5778 kg
    r_cm, m_lost = 1.77 / 2 + (0.42 - 1) * 0.616, 2 * 5.7889
    assert r_cm == pytest.approx(0.52772, rel=1e-12)
    # the remaining fan's first moment is minus the lost blades' (the intact fan is balanced):
    # m eps = m_lost r_cm = 11.5778 x 0.52772 = 6.10984 kg m, eps = 6.10984 / 191.2264 = 0.0319508 m
    assert props.unbalance_kg_m == pytest.approx(m_lost * r_cm, rel=1e-12)
    assert props.unbalance_kg_m == pytest.approx(6.10984, abs=0.5e-5)
    assert props.eccentricity_m == pytest.approx(m_lost * r_cm / 191.2264, rel=1e-12)
    assert props.eccentricity_m == pytest.approx(0.0319508, abs=0.5e-7)
    # eq. 103 in the listing's form, over the total mass: 6.10984 / (191.2264 + 11.5778) = 0.0301268 m
    # (the thesis listing's value, 30.127 mm in docs/reduced_model.md's table), low by
    # m / (m + m_lost) = 191.2264 / 202.8042 = 0.942911
    assert props.thesis_eccentricity_m == pytest.approx(m_lost * r_cm / (191.2264 + m_lost), rel=1e-12)
    assert props.thesis_eccentricity_m == pytest.approx(0.0301268, abs=0.5e-7)  # printed digits
    assert props.thesis_eccentricity_m / props.eccentricity_m == pytest.approx(0.942911, abs=0.5e-6)
    assert props.polar_inertia_kg_m2 == 31.8992
    assert props.transverse_inertia_kg_m2 == 18.3463


@pytest.mark.parametrize("engine", ["NSA-1HPT", "NSA-2HPT"])
def test_direct_layouts(nsa_architectures, engine):
    arch = nsa_architectures[engine]
    assert arch.fan_method == "direct"
    assert arch.parameters.fan_mass_kg == pytest.approx(191.2264, rel=1e-12)       # hand calculation above
    assert arch.parameters.eccentricity_m == pytest.approx(0.0319508, abs=0.5e-7)  # hand calculation above
    assert arch.parameters.thesis_eccentricity_m == pytest.approx(0.0301268, abs=0.5e-7)  # hand calculation above
    assert arch.rotor.eccentricity_m == arch.parameters.eccentricity_m                  # the FE rotor's unbalance
    assert arch.parameters.fan_polar_inertia_kg_m2 == pytest.approx(31.8992, rel=1e-12)       # A.2/A.3 Jp
    assert arch.parameters.fan_transverse_inertia_kg_m2 == pytest.approx(18.3463, rel=1e-12)  # A.2/A.3 Jt


# ---------------------------------------------------------------------------------------------
# geometry: a made-up titanium hub and airfoil set

HUB = dict(density_kg_per_m3=4430.0, R1_m=0.30, R2_m=0.25, R3_m=0.10,
           D1_m=0.40, D2_m=0.05, D3_m=0.02, D4_m=0.06)
AIRFOIL = dict(airfoil_mass_kg=4.0, airfoil_count=20, airfoils_lost=2, airfoil_length_m=0.5,
               airfoil_width_m=0.2, airfoil_cm_fraction=0.42)


def _hub_by_hand():
    rho, pi = 4430.0, math.pi
    # eq. 82: rings
    m_d1 = rho * pi * (0.30**2 - 0.10**2) * 0.40     # = rho pi 0.08 x 0.40 = rho pi 0.032
    m_d2 = rho * pi * (0.25**2 - 0.10**2) * 0.05     # = rho pi 0.0525 x 0.05 = rho pi 0.002625
    m_d4 = rho * pi * (0.25**2 - 0.10**2) * 0.06     # = rho pi 0.0525 x 0.06 = rho pi 0.00315
    assert m_d1 == pytest.approx(rho * pi * 0.032, rel=1e-13)
    assert m_d2 == pytest.approx(rho * pi * 0.002625, rel=1e-13)
    assert m_d4 == pytest.approx(rho * pi * 0.00315, rel=1e-13)
    # eq. 83
    mass = m_d1 - 2 * m_d2 - 2 * m_d4
    # eq. 86: J = m (R_o^2 + R_i^2) / 2
    jp = 0.5 * m_d1 * (0.09 + 0.01) - 2 * 0.5 * m_d2 * (0.0625 + 0.01) - 2 * 0.5 * m_d4 * (0.0625 + 0.01)
    # eq. 87: m/12 [3 (R_o^2 + R_i^2) + D^2], plus the parallel-axis terms of the recesses:
    # D2 recess at (D2 + 3 D3 + 2 D4)/2 = (0.05 + 0.06 + 0.12)/2 = 0.115 m from the mid-plane,
    # D4 recess at (D2 + D3)/2 = (0.05 + 0.02)/2 = 0.035 m, each with its OWN mass (the printed
    # eq. 87 writes m_hubD2 in the D4 term; the parallel-axis theorem needs m_hubD4).
    jt_d1 = m_d1 / 12 * (3 * (0.09 + 0.01) + 0.40**2)
    jt_d2 = m_d2 / 12 * (3 * (0.0625 + 0.01) + 0.05**2) + m_d2 * 0.115**2
    jt_d4 = m_d4 / 12 * (3 * (0.0625 + 0.01) + 0.06**2) + m_d4 * 0.035**2
    jt = jt_d1 - 2 * jt_d2 - 2 * jt_d4
    return mass, jp, jt


def _airfoils_by_hand():
    n, m_af, length, width = 18, 4.0, 0.5, 0.2           # 20 - 2 remaining airfoils
    r_cm = 0.30 + 0.42 * 0.5                             # eq. 88: R1 + 0.42 L_af = 0.51 m
    t = 0.05 * width                                     # thickness 5 % of B = 0.01 m
    jp = n * m_af * ((width**2 / 12 + 0.0897 * length**2) + r_cm**2)      # eq. 90
    # Jt about a diameter: every remaining airfoil at theta_k = 2 pi k / n, a thin plate in the
    # plane of rotation (radial length L_af, tangential width B, axial thickness t):
    # m [(0.0897 L^2 + r_cm^2) sin^2 + B^2/12 cos^2 + t^2/12]
    jt = 0.0
    for k in range(n):
        theta = 2 * math.pi * k / n
        jt += m_af * ((0.0897 * length**2 + r_cm**2) * math.sin(theta) ** 2
                      + width**2 / 12 * math.cos(theta) ** 2 + t**2 / 12)
    return jp, jt


def test_hub_mass_properties():
    assert fan.hub_mass_properties(**HUB) == pytest.approx(_hub_by_hand(), rel=1e-12)


def test_airfoil_mass_properties_explicit_sum():
    jp, jt = fan.airfoil_mass_properties(airfoil_mass_kg=4.0, remaining_count=18, hub_outer_radius_m=0.30,
                                         airfoil_length_m=0.5, airfoil_width_m=0.2, airfoil_cm_fraction=0.42)
    jp_hand, jt_hand = _airfoils_by_hand()
    assert jp == pytest.approx(jp_hand, rel=1e-12)
    assert jt == pytest.approx(jt_hand, rel=1e-12)
    # perpendicular-axis check: Jt = Jp/2 + n m t^2 / 12 (the plate has thickness)
    assert jt == pytest.approx(jp_hand / 2 + 18 * 4.0 * 0.01**2 / 12, rel=1e-12)


def test_geometry_fan_and_layout(layout_dict):
    hub_m, hub_jp, hub_jt = _hub_by_hand()
    af_jp, af_jt = _airfoils_by_hand()
    mass = hub_m + 18 * 4.0                                              # eqs. 84-85
    # eq. 103 with D_fan = 2 (R1 + L_af) = 1.6 m: r_cm of the lost airfoils = 0.8 - 0.58 x 0.5 = 0.51 m;
    # the remaining fan's offset m_lost r_cm / m (the thesis's listings divide by m + m_lost)
    eps = (1.6 / 2 + (0.42 - 1) * 0.5) * 2 * 4.0 / mass
    props = fan.geometry_fan(hub=HUB, **AIRFOIL)
    assert props.mass_kg == pytest.approx(mass, rel=1e-12)
    assert props.polar_inertia_kg_m2 == pytest.approx(hub_jp + af_jp, rel=1e-12)        # eq. 95
    assert props.transverse_inertia_kg_m2 == pytest.approx(hub_jt + af_jt, rel=1e-12)   # eq. 96
    assert props.eccentricity_m == pytest.approx(eps, rel=1e-12)
    assert props.hub_mass_kg == pytest.approx(hub_m, rel=1e-12)

    tree = layout_dict("NSA-1HPT")
    tree["fan"] = {"method": "geometry", **AIRFOIL, "hub": dict(HUB)}
    arch = architecture_from_dict(tree)
    p = arch.parameters
    assert (p.fan_mass_kg, p.fan_polar_inertia_kg_m2, p.fan_transverse_inertia_kg_m2, p.eccentricity_m) == \
        pytest.approx((mass, hub_jp + af_jp, hub_jt + af_jt, eps), rel=1e-12)


# ---------------------------------------------------------------------------------------------
# scaled: a made-up reference engine, eqs. 104-110

REFERENCE = dict(
    name="made-up reference", hub_mass_kg=120.0, airfoil_mass_kg=7.0, airfoil_count=20, airfoils_lost=2,
    diameter_m=2.0, airfoil_length_m=0.7, airfoil_cm_fraction=0.42,
    polar_inertia_kg_m2=50.0, transverse_inertia_kg_m2=28.0,
    shaft_a_inner_radius_m=0.05, shaft_a_outer_radius_m=0.06,
    shaft_b_inner_radius_m=0.18, shaft_b_outer_radius_m=0.20,
    bearing_stiffness_N_per_m=1.7e8, operating_speed_rad_s=400.0,
)
NEW = dict(airfoil_mass_kg=5.0, airfoil_count=18, airfoils_lost=2, fan_diameter_m=1.6,
           airfoil_length_m=0.55, airfoil_cm_fraction=0.42)
NEW_SHAFT_A = (0.045, 0.055)
NEW_SPEED = 450.0


def _scaled_by_hand():
    # eq. 104: hub / intact airfoil mass kept: 120 / (20 x 7) = 6/7; new hub = 6/7 x 18 x 5 = 77.142857 kg
    hub = 120.0 / (20 * 7.0) * (18 * 5.0)
    assert hub == pytest.approx(540.0 / 7.0, rel=1e-14)
    mass = hub + 16 * 5.0                                   # eq. 85, after the loss: 157.142857 kg
    ref_mass = 120.0 + 18 * 7.0                             # reference after the loss: 246 kg
    # eq. 106: Jp / (m D^2 / 4) kept: 50 / (246 x 2.0^2 / 4) = 0.2032520; new Jp = that x m x 1.6^2 / 4
    jp = 50.0 / (246.0 * 2.0**2 / 4) * (mass * 1.6**2 / 4)
    jt = 28.0 / 50.0 * jp                                   # eq. 107
    # eq. 108: part-B radii in proportion to part-A radii
    rb_inner = 0.18 / 0.05 * 0.045                          # = 0.162 m
    rb_outer = 0.20 / 0.06 * 0.055                          # = 0.183333 m
    # the remaining fan's offset for both engines: r_cm m_lost / m
    ref_eps = (2.0 / 2 + (0.42 - 1) * 0.7) * (2 * 7.0) / ref_mass               # 0.594 x 14 / 246
    eps = (1.6 / 2 + (0.42 - 1) * 0.55) * (2 * 5.0) / mass                      # 0.481 x 10 / 157.14
    assert ref_eps == pytest.approx(0.594 * 14 / 246, rel=1e-14)
    # eqs. 109-110: k / (m eps omega^2) kept, m eps = m_lost r_cm: 1.7e8 / (8.316 x 400^2) x (4.81 x 450^2)
    k = 1.7e8 / (ref_mass * ref_eps * 400.0**2) * (mass * eps * 450.0**2)
    assert k == pytest.approx(1.7e8 / (8.316 * 400.0**2) * (4.81 * 450.0**2), rel=1e-12)
    return dict(hub=hub, mass=mass, jp=jp, jt=jt, eps=eps, rb_inner=rb_inner, rb_outer=rb_outer, k=k)


def test_scaled_fan_function():
    hand = _scaled_by_hand()
    ref = {k: v for k, v in REFERENCE.items() if k != "name"}
    s = fan.scaled_fan(reference=ref, shaft_a_inner_radius_m=NEW_SHAFT_A[0], shaft_a_outer_radius_m=NEW_SHAFT_A[1],
                       operating_speed_rad_s=NEW_SPEED, **NEW)
    assert s.fan.hub_mass_kg == pytest.approx(hand["hub"], rel=1e-12)
    assert s.fan.mass_kg == pytest.approx(hand["mass"], rel=1e-12)
    assert s.fan.polar_inertia_kg_m2 == pytest.approx(hand["jp"], rel=1e-12)
    assert s.fan.transverse_inertia_kg_m2 == pytest.approx(hand["jt"], rel=1e-12)
    assert s.fan.eccentricity_m == pytest.approx(hand["eps"], rel=1e-12)
    assert s.shaft_b_inner_radius_m == pytest.approx(hand["rb_inner"], rel=1e-12)
    assert s.shaft_b_outer_radius_m == pytest.approx(hand["rb_outer"], rel=1e-12)
    assert s.bearing_stiffness_N_per_m == pytest.approx(hand["k"], rel=1e-12)


def _scaled_layout(layout_dict):
    tree = layout_dict("NSA-1HPT")
    tree["rotor"]["operating_speed_rad_s"] = NEW_SPEED
    tree["shaft"]["a"]["inner_radius_m"], tree["shaft"]["a"]["outer_radius_m"] = NEW_SHAFT_A
    del tree["shaft"]["b"]["inner_radius_m"], tree["shaft"]["b"]["outer_radius_m"]  # filled in by eq. 108
    del tree["bearings"]                                                               # filled in by eq. 110
    tree["fan"] = {"method": "scaled", "airfoil_mass_kg": 5.0, "airfoil_count": 18, "airfoils_lost": 2,
                   "diameter_m": 1.6, "airfoil_length_m": 0.55, "airfoil_cm_fraction": 0.42,
                   "reference": dict(REFERENCE)}
    return tree


def test_scaled_layout_fills_in_shaft_b_and_bearings(layout_dict):
    hand = _scaled_by_hand()
    arch = architecture_from_dict(_scaled_layout(layout_dict))
    p = arch.parameters
    assert arch.fan_method == "scaled"
    assert p.fan_mass_kg == pytest.approx(hand["mass"], rel=1e-12)
    assert p.fan_polar_inertia_kg_m2 == pytest.approx(hand["jp"], rel=1e-12)
    assert p.fan_transverse_inertia_kg_m2 == pytest.approx(hand["jt"], rel=1e-12)
    assert p.eccentricity_m == pytest.approx(hand["eps"], rel=1e-12)
    assert p.shaft_b_inner_radius_m == pytest.approx(hand["rb_inner"], rel=1e-12)
    assert p.shaft_b_outer_radius_m == pytest.approx(hand["rb_outer"], rel=1e-12)
    assert p.bearing_rear_stiffness_N_per_m == pytest.approx(hand["k"], rel=1e-12)
    assert p.bearing_front_stiffness_N_per_m == pytest.approx(hand["k"], rel=1e-12)
    assert p.shaft_b_youngs_modulus_Pa == 120e9  # kept from the file


def test_scaled_layout_keeps_given_values(layout_dict):
    tree = _scaled_layout(layout_dict)
    tree["shaft"]["b"].update(inner_radius_m=0.15, outer_radius_m=0.17)
    tree["bearings"] = {"rear_stiffness_N_per_m": 2e8, "front_stiffness_N_per_m": 3e8}
    p = architecture_from_dict(tree).parameters
    assert (p.shaft_b_inner_radius_m, p.shaft_b_outer_radius_m) == (0.15, 0.17)
    assert (p.bearing_rear_stiffness_N_per_m, p.bearing_front_stiffness_N_per_m) == (2e8, 3e8)


@pytest.mark.parametrize("which", ["bearings", "shaft.b"])
def test_scaled_layout_rejects_half_given(layout_dict, which):
    tree = _scaled_layout(layout_dict)
    if which == "bearings":
        tree["bearings"] = {"rear_stiffness_N_per_m": 2e8}
    else:
        tree["shaft"]["b"]["outer_radius_m"] = 0.17
    with pytest.raises(InputError) as info:
        architecture_from_dict(tree, source="scaled.toml")
    assert info.value.key == which
    assert "both" in info.value.message and "neither" in info.value.message
