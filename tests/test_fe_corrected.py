"""The ``corrected`` convention reproduces an independent massless-shaft FE rotor.

Reference: an independent finite-element rotor (Euler-Bernoulli shaft elements with no
mass, 8 in part A and 4 in part B, rigid disk, two isotropic linear bearings) of the NSA
layouts (thesis appendix A.2/A.3), at omega = 448.9336 rad/s, gave the values in FE_TABLE.
The tolerance of each check is half a unit in the last printed digit, except where noted.

A second, in-test FE model of the same kind (built here with numpy, not with
sizer) is solved too, so that the FE table's signs and its last digits can be
judged independently of the printed table.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sizer import analyze, analyze_parameters
from sizer.model import loads

# The massless-shaft FE rotor's values, at omega = 448.9336 rad/s. Tuples: (value, half unit of the last printed digit).
FE_TABLE = {
    "NSA-1HPT": {
        "forward_critical_rad_s": (135.98, 0.005),
        "backward_critical_rad_s": (99.28, 0.005),
        "displacement_m": (-0.038793, 0.5e-6),
        "tilt_amplitude_rad": (0.053831, 0.5e-6),
        "rear_bearing_spring_kN": (43.107, 0.0005),
        "front_bearing_spring_kN": (377.110, 0.0005),
    },
    "NSA-2HPT": {
        "forward_critical_rad_s": (191.285, 0.0005),
        "backward_critical_rad_s": (112.50, 0.005),
        "displacement_m": (-0.049116, 0.5e-6),
        "tilt_amplitude_rad": (0.088407, 0.5e-6),
        "rear_bearing_spring_kN": (57.022, 0.0005),
        "front_bearing_spring_kN": (788.853, 0.0005),
    },
}
ENGINES = tuple(FE_TABLE)


@pytest.fixture(scope="module")
def corrected(nsa_architectures):
    """The corrected convention on the reference's unbalance: the table was computed with the thesis's
    m eps (eq. 103 over the total fan mass); the tool's own is the lost blades' m_lost r_cm, larger by
    (m + m_lost) / m (test_fan_properties), and the model is linear in it (checked below)."""
    return {name: analyze_parameters(replace(arch.parameters, eccentricity_m=arch.parameters.thesis_eccentricity_m),
                                     name, "corrected") for name, arch in nsa_architectures.items()}


@pytest.mark.parametrize("engine", ENGINES)
def test_the_lost_blades_unbalance_scales_the_response(nsa_architectures, corrected, engine):
    """The default (the lost blades' unbalance) against the reference's: every linear output scaled by
    (m + m_lost) / m = (191.2264 + 11.5778) / 191.2264, the critical speeds unchanged."""
    ratio = (191.2264 + 2 * 5.7889) / 191.2264
    own, ref = analyze(nsa_architectures[engine], "corrected"), corrected[engine]
    assert own.critical_speed_rad_s == ref.critical_speed_rad_s
    assert own.displacement_m == pytest.approx(ratio * ref.displacement_m, rel=1e-12)
    assert own.tilt_rad == pytest.approx(ratio * ref.tilt_rad, rel=1e-12)
    assert own.loads["static"].unbalance_force_N == pytest.approx(ratio * ref.loads["static"].unbalance_force_N,
                                                                   rel=1e-12)


def _close(value, ref):
    expected, half_unit = ref
    return value == pytest.approx(expected, abs=half_unit)


@pytest.mark.parametrize("engine", ENGINES)
def test_forward_critical_speed(corrected, engine):
    r = corrected[engine]
    expected, half_unit = FE_TABLE[engine]["forward_critical_rad_s"]
    assert len(r.critical_speeds_rad_s) == 1  # disk-like fan, Jp > Jt: one forward critical speed
    if engine == "NSA-2HPT":
        # 6 significant digits printed: relative 5e-5. Not to half a unit (5e-4 rad/s): an exact
        # massless-beam FE (test_in_test_fe_reproduces_the_fe_table below) gives 191.2891, i.e. the
        # printed 191.285 is 4 units off in its last digit (Table 4 of the thesis prints 191.28).
        assert r.critical_speed_rad_s == pytest.approx(expected, rel=5e-5)
    else:
        assert _close(r.critical_speed_rad_s, FE_TABLE[engine]["forward_critical_rad_s"])
    # the JSON value (campbell roots) and the NLP's closed form (eq. 116) are the same number
    p = r.parameters
    from sizer.model import rotor
    closed = rotor.lower_forward_critical_speed(p.fan_mass_kg, p.fan_polar_inertia_kg_m2,
                                                p.fan_transverse_inertia_kg_m2, r.k1_N_per_m,
                                                r.k2_N_per_rad, r.k3_Nm_per_rad)
    assert closed == pytest.approx(r.critical_speed_rad_s, rel=1e-12)


@pytest.mark.parametrize("engine", ENGINES)
def test_backward_critical_speed(corrected, engine):
    r = corrected[engine]
    assert len(r.backward_critical_speeds_rad_s) == 2
    assert r.backward_critical_speeds_rad_s == sorted(r.backward_critical_speeds_rad_s)
    assert _close(r.backward_critical_speed_rad_s, FE_TABLE[engine]["backward_critical_rad_s"])
    assert r.backward_critical_speeds_rad_s[0] == r.backward_critical_speed_rad_s


@pytest.mark.parametrize("engine", ENGINES)
def test_unbalance_response(corrected, engine):
    r = corrected[engine]
    # r0 is signed in the FE table too: negative = supercritical self-centring (fan centre opposite
    # the unbalance).
    assert _close(r.displacement_m, FE_TABLE[engine]["displacement_m"])
    # Our tilt is signed in the eq. 80 convention (phi = phi_y - i phi_x, the slope dr/dz, so a tip
    # force tilts the fan with the sign of its displacement). Supercritically the fan centre is on the
    # far side (r0 < 0) and the tilt follows it: phi0 < 0. The FE table gives the tilt amplitude
    # (its rotation dof has the opposite sign convention), so the magnitudes are compared.
    assert r.tilt_rad < 0
    assert _close(abs(r.tilt_rad), FE_TABLE[engine]["tilt_amplitude_rad"])


@pytest.mark.parametrize("engine", ENGINES)
def test_bearing_spring_forces_are_eqs_128_129_without_shaft_bending(corrected, engine):
    """The FE spring forces equal eqs. 128-129 (corrected) with F_SB = 0 (the FE shaft has no mass)."""
    r = corrected[engine]
    p = r.parameters
    f_dynamic = r.loads["dynamic"].unbalance_force_N
    front, rear = loads.bearing_loads(f_dynamic, r.gyroscopic_moment_Nm, 0.0, p.span_m, p.overhang_m)
    assert _close(abs(front) / 1e3, FE_TABLE[engine]["front_bearing_spring_kN"])
    assert _close(abs(rear) / 1e3, FE_TABLE[engine]["rear_bearing_spring_kN"])
    # F_SB enters eqs. 128 and 129 additively: the reported dynamic loads are these plus F_SB
    assert r.loads["dynamic"].bearing_front_N == pytest.approx(front + r.shaft_bending_force_N, rel=1e-12)
    assert r.loads["dynamic"].bearing_rear_N == pytest.approx(rear + r.shaft_bending_force_N, rel=1e-12)


# ---------------------------------------------------------------------------------------------
# In-test finite-element rotor (independent of sizer.model): massless Euler-Bernoulli elements,
# dofs (y, dy/dz) per node, 8 elements in part A and 4 in part B as the reference, springs at
# node 0 (rear bearing) and node 8 (front bearing), rigid disk at the last node.

def _beam_element(ei, length):
    h = length
    return ei / h**3 * np.array([[12.0, 6 * h, -12.0, 6 * h],
                                 [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                                 [-12.0, -6 * h, 12.0, -6 * h],
                                 [6 * h, 2 * h * h, -6 * h, 4 * h * h]])


def _fe_stiffness(p, n_a=8, n_b=4):
    ei_a = p.shaft_a_youngs_modulus_Pa * np.pi / 4 * (p.shaft_a_outer_radius_m**4 - p.shaft_a_inner_radius_m**4)
    ei_b = p.shaft_b_youngs_modulus_Pa * np.pi / 4 * (p.shaft_b_outer_radius_m**4 - p.shaft_b_inner_radius_m**4)
    elements = [(ei_a, p.span_m / n_a)] * n_a + [(ei_b, p.overhang_m / n_b)] * n_b
    n_dof = 2 * (len(elements) + 1)
    k = np.zeros((n_dof, n_dof))
    for e, (ei, length) in enumerate(elements):
        k[2 * e:2 * e + 4, 2 * e:2 * e + 4] += _beam_element(ei, length)
    k[0, 0] += p.bearing_rear_stiffness_N_per_m
    k[2 * n_a, 2 * n_a] += p.bearing_front_stiffness_N_per_m
    return k, n_a


def _bisect(f, lo, hi, iterations=200):
    f_lo = f(lo)
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if f_lo * f(mid) <= 0:
            hi = mid
        else:
            lo, f_lo = mid, f(mid)
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("engine", ENGINES)
def test_in_test_fe_reproduces_the_fe_table(nsa_architectures, corrected, engine):
    p = nsa_architectures[engine].parameters
    r = corrected[engine]
    k_full, n_a = _fe_stiffness(p)
    # condensed fan stiffness: inverse of the tip block of the flexibility
    k_tip = np.linalg.inv(np.linalg.inv(k_full)[-2:, -2:])
    k1, k2, k3 = k_tip[0, 0], -k_tip[0, 1], k_tip[1, 1]
    # cubic elements are exact for a massless beam under end loads: eq. 78 must agree to round-off
    assert (k1, k2, k3) == pytest.approx((r.k1_N_per_m, r.k2_N_per_rad, r.k3_Nm_per_rad), rel=1e-9)

    m, jp, jt = p.fan_mass_kg, p.fan_polar_inertia_kg_m2, p.fan_transverse_inertia_kg_m2
    # synchronous determinant on lambda = +omega (forward) and lambda = -omega (backward), eq. 113
    forward = _bisect(lambda w: (k1 - m * w * w) * (k3 - jt * w * w + jp * w * w) - k2**2, 50.0, 400.0)
    backward = _bisect(lambda w: (k1 - m * w * w) * (k3 - jt * w * w - jp * w * w) - k2**2, 50.0, 300.0)
    assert forward == pytest.approx(r.critical_speed_rad_s, rel=1e-9)
    assert backward == pytest.approx(r.backward_critical_speed_rad_s, rel=1e-9)
    if engine == "NSA-1HPT":
        assert _close(forward, FE_TABLE[engine]["forward_critical_rad_s"])
    else:  # the exact FE lands 4 units off the printed last digit too (see test_forward_critical_speed)
        assert forward == pytest.approx(FE_TABLE[engine]["forward_critical_rad_s"][0], rel=5e-5)
    assert _close(backward, FE_TABLE[engine]["backward_critical_rad_s"])

    # forced synchronous response: disk inertia m on y, (Jt - Jp) on the tilt (gyroscopic stiffening)
    w, eps = p.operating_speed_rad_s, p.thesis_eccentricity_m       # the reference's unbalance
    k_dyn = k_full.copy()
    k_dyn[-2, -2] -= m * w * w
    k_dyn[-1, -1] += (jp - jt) * w * w
    rhs = np.zeros(k_full.shape[0])
    rhs[-2] = m * eps * w * w
    u = np.linalg.solve(k_dyn, rhs)
    assert _close(u[-2], FE_TABLE[engine]["displacement_m"])
    assert _close(abs(u[-1]), FE_TABLE[engine]["tilt_amplitude_rad"])
    assert u[-2] == pytest.approx(r.displacement_m, rel=1e-8)
    assert u[-1] == pytest.approx(r.tilt_rad, rel=1e-8)  # same slope convention: same sign
    # bearing forces on the shaft are -k y at the bearing nodes: the signs of eqs. 128-129
    front_fe = -p.bearing_front_stiffness_N_per_m * u[2 * n_a]
    rear_fe = -p.bearing_rear_stiffness_N_per_m * u[0]
    assert _close(abs(front_fe) / 1e3, FE_TABLE[engine]["front_bearing_spring_kN"])
    assert _close(abs(rear_fe) / 1e3, FE_TABLE[engine]["rear_bearing_spring_kN"])
    front, rear = loads.bearing_loads(r.loads["dynamic"].unbalance_force_N, r.gyroscopic_moment_Nm, 0.0,
                                      p.span_m, p.overhang_m)
    assert front == pytest.approx(front_fe, rel=1e-8)
    assert rear == pytest.approx(rear_fe, rel=1e-8)
