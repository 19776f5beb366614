"""The real-coordinate rotor and the two-level structure against ROSS (ross-rotordynamics 2.3).

ROSS is not a dependency and is not imported here: the numbers are those its own tests assert,
copied with the file and test they come from (ross/tests/ in the ROSS 2.3.0 distribution), and,
where its tests assert nothing usable, numbers computed with ROSS 2.3.0 by the scratch script in
tests/data/ross_structure_reference.md (its text is there).

The rotors are ROSS's test rotors built in this project's model: a solid steel shaft of 50 mm
diameter and 1.5 m in 6 (or 48) equal Timoshenko elements (ROSS's ``ShaftElement`` with shear,
rotary inertia and gyroscopics; its shear coefficient is Cowper's, as here), two disks
``DiskElement.from_geometry`` (width 70 mm, bore 50 mm, diameter 280 and 350 mm) at 0.5 and 1.0 m,
bearings at both ends. ROSS's steel: E = 211 GPa, G = 81.2 GPa, rho = 7810 kg/m^3. The element
matrices are the same (Nelson's), so the frequencies agree to the digits ROSS's tests print.

ROSS's model has 6 DOFs per node (axial and torsion as well); its lists include a torsional mode
at 650.408 rad/s ("None" whirl in ROSS, the same at every speed), which a lateral model does not
have and which is left out of every comparison below.

Tolerances: the brief's 0.5 % for frequencies and 1 % for responses and forces are the ceiling;
each test asserts what the agreement allows (the printed digits of ROSS's test where tighter).
"""

from __future__ import annotations

import numpy as np
import pytest

from sizer.model.fe.real import Coefficients, Ellipse, campbell, complex_modes, grounded_system, unbalance_response
from sizer.model.fe.rotor import Bearing, Disk, MountLayout, Point, RotorModel, Segment
from sizer.model.fe.structure import BearingSupport, GroundSupport, PointMass, Structure, coupled_system

# ross.materials.steel
E, G_S, RHO = 211e9, 81.2e9, 7810.0
NU = E / (2 * G_S) - 1.0
_MOUNTS = MountLayout(Point(3), Point(0), Point(1), Point(1), 0.0, 0.0, 0.0, 0.0, 0.0)


def _disk(name, station, o_d, width=0.07, i_d=0.05):
    """ROSS's DiskElement.from_geometry: m = rho pi w (o^2 - i^2) / 4, Ip = m (o^2 + i^2) / 8,
    Id = Ip / 2 + m w^2 / 12 (diameters)."""
    m = RHO * np.pi * width * (o_d**2 - i_d**2) / 4
    ip = m * (o_d**2 + i_d**2) / 8
    return Disk(name, station, m, ip, ip / 2 + m * width**2 / 12)


def _rotor(elements=6, second_disk_od=0.35):
    """1.5 m of 50 mm shaft in three 0.5 m segments (stations at the disks), the disks at stations
    1 and 2, bearings "0" (z = 0) and "1" (z = 1.5 m), placeholders for the stiffness."""
    n = elements // 3
    segments = tuple(Segment(f"s{i}", 0.5, 0.0, 0.025, E, NU, RHO, n) for i in range(3))
    disks = (_disk("disk0", 1, 0.28), _disk("fan", 2, second_disk_od))
    return RotorModel(segments, disks, (Bearing("0", 0, 1.0), Bearing("1", 3, 1.0)), _MOUNTS,
                      ("0", "d0", "d1", "1"), 0.0, 1.0, 0.0, fan_disk="fan", theory="timoshenko")


def _both(coefficients):
    return {"0": coefficients, "1": coefficients}


ANISOTROPIC = Coefficients(1e6, 0.8e6)        # rotor3, rotor4, rotor_example, example 3
TORSIONAL = 650.40786626                       # ROSS's torsional mode of these rotors [rad/s]


def _lateral(modes, count):
    return [m.frequency_rad_s for m in modes[:count]]


def test_rotor4_campbell():
    """ross/tests/test_rotor_assembly.py::test_campbell (rotor4 = rotor3 built from sections):
    camp.wd at 0, 150 and 300 rad/s, asserted there to assert_allclose's rtol 1e-7 (the torsional
    650.40786626 rad/s left out)."""
    desired = {
        0.0: [82.65303734, 86.65811435, 254.52047828, 274.31285391, 679.48903239],
        150.0: [82.60929602, 86.68625235, 251.70037114, 276.87787937, 652.85679897],
        300.0: [82.48132723, 86.76734307, 245.49092844, 282.33294699, 614.05536277],
    }
    system = grounded_system(_rotor(), _both(ANISOTROPIC))
    diagram = campbell(system, list(desired), max_frequency_rad_s=700.0)
    for modes_at, expected in zip(diagram, desired.values()):
        assert [m.frequency_rad_s for m in modes_at] == pytest.approx(expected, rel=1e-7)


@pytest.mark.parametrize("spin, expected", [
    # ross/tests/test_examples.py::test_example3_w_equals_0rpm (48 elements, wn, pytest.approx rel 1e-3)
    (0.0, [82.65, 86.66, 254.52, 274.31, 679.49]),
    # ::test_example3_w_equals_4000rpm
    (4000 * np.pi / 30, [82.33, 86.86, 239.64, 287.25, 583.49]),
])
def test_example3_anisotropic_bearings(spin, expected):
    """Friswell et al. example 5.9.2 as ROSS builds it: bearings kxx = 1 MN/m, kyy = 0.8 MN/m.
    ROSS's tolerance, rel 1e-3: the printed values are the 6-element rotor's (see
    test_example3_against_ross_48_elements), which the 48-element one differs from by up to 3e-4."""
    system = grounded_system(_rotor(48), _both(ANISOTROPIC))
    found = _lateral(complex_modes(system, spin, max_frequency_rad_s=1000.0), 5)
    assert found == pytest.approx(expected, rel=1e-3)


def test_rotor3_kappa():
    """ross/tests/test_rotor_assembly.py::test_kappa_rotor3 and ::test_kappa_mode_rotor3 (rtol 1e-3):
    at 2000 rad/s the first mode (77.38 rad/s) whirls backward, the second (88.99) forward, with
    these signed minor/major ratios of the node orbits; at rest the first mode is a line."""
    system = grounded_system(_rotor(), _both(ANISOTROPIC))
    rest = complex_modes(system, 0.0)[0]
    assert rest.frequency_rad_s == pytest.approx(82.653037, rel=1e-6)
    assert rest.node_kappa[0] == pytest.approx(0.0, abs=1e-6)
    first, second = complex_modes(system, 2000.0)[:2]
    assert first.frequency_rad_s == pytest.approx(77.37957042, rel=1e-6)
    assert second.frequency_rad_s == pytest.approx(88.98733511566752, rel=1e-6)
    assert (first.whirl, second.whirl) == ("backward", "forward")
    nodes = [0, 1, 2, 3, 4, 5, 6]          # ROSS's nodes: all seven of the 6-element mesh
    assert [first.node_kappa[i] for i in nodes] == pytest.approx(
        [-0.614884, -0.696056, -0.723983, -0.729245, -0.708471, -0.656976, -0.513044], rel=1e-3)
    assert [second.node_kappa[i] for i in nodes] == pytest.approx(
        [0.845687, 0.759788, 0.734308, 0.737393, 0.778295, 0.860137, 0.948157], rel=1e-3)
    # kappa(0, 0) = -0.6148843693807821, kappa(1, 1) = 0.7597878964314968 (the same test)
    assert first.node_kappa[0] == pytest.approx(-0.6148843693807821, rel=1e-4)
    assert second.node_kappa[1] == pytest.approx(0.7597878964314968, rel=1e-4)
    # major axes: node 1 / node 0 of the second mode, 0.671776 / 0.353984 (normalisation cancels)
    orbit = [abs(second.shape[4 * i] + 1j * second.shape[4 * i + 1]) / 2
             + abs(second.shape[4 * i] - 1j * second.shape[4 * i + 1]) / 2 for i in (0, 1)]
    assert orbit[1] / orbit[0] == pytest.approx(0.671776 / 0.353984, rel=2e-3)


def test_rotor3_unbalance_orbit():
    """ross/tests/test_rotor_assembly.py::test_unbalance (rtol 1e-4): 1 kg m at node 0, phase 0,
    at 50 and 100 rad/s: the orbit's major semi-axis at node 0, and the amplitude seen by a probe
    at 45 degrees, |X cos 45 + Y sin 45|."""
    system = grounded_system(_rotor(), _both(ANISOTROPIC))
    major = [0.0035259958428500164, 0.005518031001232163]
    probe = [0.003158927232913641, 0.004620055491206476]
    for spin, a, p in zip((50.0, 100.0), major, probe):
        result = unbalance_response(system, spin, unbalance_kg_m={0: 1.0})
        orbit = result.orbit(0)
        assert orbit.major == pytest.approx(a, rel=1e-4)
        assert abs(orbit.x + orbit.y) / np.sqrt(2) == pytest.approx(p, rel=1e-4)


def test_rotor_example():
    """ross.rotor_assembly.rotor_example's doctest: np.round(modal.wd[:4]) = [92, 96, 275, 297]
    at rest (rotor3 with two 280 mm disks)."""
    system = grounded_system(_rotor(second_disk_od=0.28), _both(ANISOTROPIC))
    assert np.round(_lateral(complex_modes(system, 0.0), 4)).tolist() == [92.0, 96.0, 275.0, 297.0]


def test_example3_against_ross_48_elements():
    """The same rotor as ROSS 2.3 computes it with 48 elements (tests/data/ross_structure_reference.md,
    part "ex3 48"): the numbers ROSS's test_example3 asserts above are the 6-element ones (rotor3's,
    within its 1e-3), the Timoshenko element converging as h^2; on the same mesh the two agree
    to 1e-8."""
    system = grounded_system(_rotor(48), _both(ANISOTROPIC))
    ross = {0.0: [82.65294815, 86.65801345, 254.51563776, 274.30713034, 679.29689669, 716.56465857],
            4000 * np.pi / 30: [82.3253865, 86.86359692, 239.63862747, 287.24256132, 583.3962493, 806.50094881]}
    for spin, expected in ross.items():
        found = _lateral(complex_modes(system, spin, max_frequency_rad_s=1000.0), 6)
        assert found == pytest.approx(expected, rel=1e-7)


# Example 6 of ross/tests/test_examples.py (Friswell et al. example 5.9.4): cross-coupled bearings
# kxx = kyy = 1 MN/m, kxy = 0.5 MN/m (kyx = 0), 48 elements, at 4000 rpm. ROSS's test asserts
# Friswell's printed natural frequencies [11.66, 14.80, 33.97, 49.19, 97.97, 126.61] Hz with
# pytest.approx(rel=1), i.e. to 100 %: it does not pin the model. ROSS 2.3's own values (scratch
# script, part "ex6"): whirl frequency wd [rad/s], log decrement, whirl, the torsional mode left out.
EX6_ROSS = [(84.17677172, 0.14048154, "backward"), (89.00055048, -0.16859325, "forward"),
            (245.8023725, 0.45190811, "backward"), (300.62476434, -0.34534655, "forward"),
            (593.76097444, 0.35773529, None), (832.18954346, -0.36929076, None)]
# ROSS 2.3's wn = |s| in Hz for the same modes (the list test_example6 compares, torsional 103.52 Hz out)
EX6_ROSS_WN_HZ = [13.4004974778, 14.1699758466, 39.2217172274, 47.9181339798, 94.6530373151, 132.6756471803]


def test_example6_cross_coupled_bearings():
    """The skew part of kxy feeds energy into forward whirl and takes it from backward whirl: the
    forward modes have negative log decrements (unstable), the backward ones positive."""
    system = grounded_system(_rotor(48), _both(Coefficients(1e6, 1e6, kxy=5e5)))
    found = complex_modes(system, 4000 * np.pi / 30, max_frequency_rad_s=1000.0)[:6]
    for mode, (wd, log_dec, whirl), wn_hz in zip(found, EX6_ROSS, EX6_ROSS_WN_HZ):
        assert mode.frequency_rad_s == pytest.approx(wd, rel=1e-6)
        assert mode.natural_frequency_rad_s / (2 * np.pi) == pytest.approx(wn_hz, rel=1e-6)
        assert mode.log_decrement == pytest.approx(log_dec, rel=1e-5)
        if whirl is not None:       # ROSS calls the higher two "Mixed": their node orbits turn both ways
            assert mode.whirl == whirl
        else:
            assert mode.mixed


# ------------------------------------------------------------------------------ two levels
def _two_level(masses, bearing, support):
    """ross/tests/test_rotor_assembly.py::test_global_index's rotor: rotor3 with two 280 mm disks,
    bearings from nodes 0 and 6 to linked nodes 7 and 8 (BearingElement(n, n_link=...)), each
    linked node a PointMass on a support bearing to the ground."""
    structure = Structure(
        bodies=(PointMass("n7", masses[0]), PointMass("n8", masses[1])),
        bearings=(BearingSupport("0", bearing, "n7"), BearingSupport("1", bearing, "n8")),
        ground_supports=(GroundSupport("Support0", "n7", support), GroundSupport("Support1", "n8", support)))
    return coupled_system(_rotor(second_disk_od=0.28), structure)


def test_two_level_ross_global_index_rotor():
    """test_global_index's rotor (point masses 1 kg, bearings and supports kxx = 1 MN/m, kyy =
    0.8 MN/m, undamped); ROSS asserts only its DOF indices there, so the frequencies are ROSS
    2.3's (scratch script, part "two-level A"), the torsional mode at 774.35 rad/s left out."""
    system = _two_level((1.0, 1.0), ANISOTROPIC, ANISOTROPIC)
    ross = {0.0: [75.91024971, 81.2208689, 206.7262625, 226.91952679, 594.93261459, 620.97268452],
            200.0: [75.90135815, 81.22426715, 204.57799939, 229.13501879, 579.67007118, 635.17910892]}
    for spin, expected in ross.items():
        found = complex_modes(system, spin, max_frequency_rad_s=700.0)
        assert [m.frequency_rad_s for m in found] == pytest.approx(expected, rel=1e-7)
    assert [m.whirl for m in found] == ["backward", "forward"] * 3
    # 1 kg supports on 1 MN/m stand near 1000 rad/s: no mode below 700 rad/s is theirs
    assert not any(m.structural for m in found)


B_BEARING = Coefficients(1e6, 0.8e6, kxy=2e5, kyx=-1e5, cxx=200.0, cyy=300.0)
B_SUPPORT = Coefficients(5e6, 2e6, cxx=1e3, cyy=1.5e3)
B_MASSES = (20.0, 15.0)
# ROSS 2.3, scratch script part "two-level B": (wd rad/s, log decrement), the first eight lateral modes
B_MODES = {
    0.0: [(85.13367105, 0.07292974), (91.98751627, 0.02281125), (225.37738398, 0.36053712),
          (273.1555925, 0.10741023), (352.171396, 0.67002039), (422.20636378, 0.71340343),
          (514.09475026, 0.28194252), (596.49253881, 0.32546578)],
    300.0: [(85.03977918, 0.09467327), (92.06173795, -0.00511633), (222.90562028, 0.44213083),
            (275.79231695, 0.06621265), (351.86432146, 0.66137001), (421.94910883, 0.70689869),
            (513.17873782, 0.28298921), (595.4533537, 0.3298285)],
}


def test_two_level_ross_damped_cross_coupled_modes():
    """Heavier supports (20 and 15 kg), cross-coupled damped bearings, damped anisotropic supports:
    whirl frequencies to 1e-7, log decrements to 1e-5 (absolute 1e-7 for the near-zero one)."""
    system = _two_level(B_MASSES, B_BEARING, B_SUPPORT)
    for spin, expected in B_MODES.items():
        found = complex_modes(system, spin, max_frequency_rad_s=650.0)
        assert len(found) == len(expected)
        for mode, (wd, log_dec) in zip(found, expected):
            assert mode.frequency_rad_s == pytest.approx(wd, rel=1e-7)
            assert mode.log_decrement == pytest.approx(log_dec, rel=1e-5, abs=1e-7)
    # ROSS's whirl at 300 rad/s: Backward, Forward, Backward, Forward for the first four
    assert [m.whirl for m in found[:4]] == ["backward", "forward", "backward", "forward"]
    # the supports alone, each on its bearing to a fixed rotor, would stand at sqrt((k_s + k_b) / m_s):
    # 374 and 548 rad/s (20 kg), 432 and 632 rad/s (15 kg); the four modes from 352 rad/s up are
    # theirs, the first four the rotor's
    assert [m.structural for m in found] == [False] * 4 + [True] * 4


# ROSS 2.3, scratch script part "resp B": unbalance 1e-3 kg m at node 4 (the 280 mm disk at z = 1 m),
# phase 0. Per speed: orbit (major, minor) [m] at nodes 0, 4, 6 and at the linked nodes 7, 8; the
# force ellipses (major, minor) [N] of bearing 0, support 0, bearing 1, support 1.
B_RESPONSE = {
    50.0: ({0: (2.6281791e-06, 1.5809111e-06), 4: (6.8412193e-06, 5.1999782e-06), 6: (4.1477261e-06, 2.5971558e-06),
            7: (7.6728351e-07, 2.7017029e-07), 8: (1.2059178e-06, 4.4280524e-07)},
           [(1.5006129, 1.3363514), (1.5386945, 1.3501047), (2.3716327, 2.1967518), (2.4165345, 2.2136388)]),
    100.0: ({0: (3.9922067e-05, 2.5975154e-05), 4: (8.4780599e-05, 3.898718e-05), 6: (3.5452068e-05, 1.8688164e-05),
             7: (8.0957163e-06, 6.8874533e-06), 8: (6.3183688e-06, 5.470394e-06)},
            [(33.43487, 14.502452), (34.828762, 16.100548), (29.710616, 10.53397), (30.631882, 11.377603)]),
    200.0: ({0: (5.9151973e-05, 2.0708573e-05), 4: (9.8775136e-06, 6.6014125e-06), 6: (4.0279075e-05, 5.9421788e-06),
             7: (2.2997252e-05, 3.9221602e-06), 8: (1.4274722e-05, 1.014297e-06)},
            [(29.906104, 17.455383), (47.812414, 20.376977), (21.407904, 5.3658303), (29.75665, 5.7769045)]),
    400.0: ({0: (3.8707515e-05, 1.5098622e-05), 4: (3.4656223e-05, 2.0199268e-05), 6: (5.1807488e-05, 4.7375378e-05),
             7: (2.5999141e-05, 6.0070655e-06), 8: (5.2013813e-05, 9.4689849e-06)},
            [(40.069799, 3.6111727), (82.163235, 27.095019), (53.185531, 12.15489), (119.5567, 53.315536)]),
}
#: orbit whirl from the same script: forward everywhere except the disk (node 4) at 200 rad/s
B_BACKWARD = {(200.0, 4)}


def test_two_level_ross_unbalance_orbits_and_forces():
    """Orbits and the forces' peaks over a revolution (major semi-axes) to 1e-6 (ROSS's numbers
    are printed to 8 digits); the brief's ceiling is 1 %."""
    system = _two_level(B_MASSES, B_BEARING, B_SUPPORT)
    for spin, (orbits, forces) in B_RESPONSE.items():
        result = unbalance_response(system, spin, unbalance_kg_m={4: 1e-3})
        for node, (major, minor) in orbits.items():
            if node <= 6:
                orbit = result.orbit(node)
            else:
                u = result.amplitude[system.bodies[f"n{node}"]]
                orbit = Ellipse(complex(u[0]), complex(u[1]))
            assert (orbit.major, orbit.minor) == pytest.approx((major, minor), rel=1e-6)
            assert orbit.whirl == ("backward" if (spin, node) in B_BACKWARD else "forward")
        names = [("0", "bearing"), ("Support0", "ground"), ("1", "bearing"), ("Support1", "ground")]
        for (name, kind), (major, minor) in zip(names, forces):
            force = result.force(name, kind)
            assert (force.major, force.minor) == pytest.approx((major, minor), rel=1e-6)
