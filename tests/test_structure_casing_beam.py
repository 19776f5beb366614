"""The casing as non-rotating beam segments (sizer/model/fe/casing_beam.py) in the two-level model.

* A rigid motion of the mesh carries the casing's mass, centre of gravity and pitch inertia
  (``BeamCasing.mass_kg`` ...), to 1e-12.
* A uniform beam's natural frequencies: Euler-Bernoulli pinned-pinned omega_n = (n pi / L)^2
  sqrt(E I / rho A) and free-free (beta_n L = 4.7300, 7.8532, 10.9956; Blevins, Formulas for
  Natural Frequency and Mode Shape, table 8-1) to 1e-5; a stubby tube, where shear matters,
  against the exact simply supported Timoshenko beam (below) to 1e-3. The brief's ceiling: 0.5 %.
* A stiff beam casing (every E x 1e6) is the rigid casing of the same mass, CG and inertia: the
  coupled criticals, damped modes, bearing and mount forces and fan orbit to 1e-4, the difference
  falling as 1/E (the casing's compliance).
* Against ROSS 2.3: the casing as a second, non-gyroscopic shaft of a ``CoAxialRotor`` (the rotor's
  bearings linked to its nodes, ``BearingElement(n, n_link=...)``; mounts to the ground at two of
  its nodes): whirl frequencies to 1e-8 at 0 and 300 rad/s, orbits and forces to 1e-6 (ROSS's
  numbers from the scratch script in tests/data/ross_structure_reference.md, part "casing beam").
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import eigh

from sizer import load_architecture
from sizer.analysis.structure import synchronous_criticals
from sizer.model.fe.casing_beam import BeamCasing, CasingSegment
from sizer.model.fe.elements import cowper_shear_coefficient
from sizer.model.fe.real import Coefficients, complex_modes, unbalance_response
from sizer.model.fe.structure import (
    BearingSupport,
    GroundSupport,
    Mount,
    RigidCasing,
    Structure,
    coupled_system,
)
from test_fe_real_ross import NU, RHO, _rotor
from test_fe_real_ross import E as E_ROSS

E, DENSITY = 200e9, 7800.0


def _plane(casing, stations=()):
    return casing.plane_matrices(stations)


def _frequencies(K, M, fixed=()):
    keep = [i for i in range(K.shape[0]) if i not in fixed]
    w2 = eigh(K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], eigvals_only=True)
    return np.sqrt(np.clip(w2, 0.0, None))


def _tube(length, inner, outer, elements, theory="timoshenko", **kw):
    return BeamCasing("c", 0.0, (CasingSegment(length, E, DENSITY, inner_radius_m=inner, outer_radius_m=outer,
                                               elements=elements, **kw),), theory)


# ------------------------------------------------------------------------------ the beam alone
@pytest.mark.parametrize("theory", ["timoshenko", "euler-bernoulli"])
def test_a_rigid_motion_carries_the_rigid_bodys_mass_cg_and_inertia(theory):
    casing = BeamCasing("c", -0.2, (
        CasingSegment(1.5, 200e9, 8200.0, inner_radius_m=0.394, outer_radius_m=0.40, added_mass_kg=1200.0),
        CasingSegment(0.6, 110e9, 4430.0, area_m2=0.05, area_moment_m4=0.0075),
        CasingSegment(0.7, 70e9, 2800.0, inner_radius_m=0.92, outer_radius_m=0.93, added_mass_kg=600.0)), theory)
    z, K, M = _plane(casing, stations=(0.0, 1.451, 2.28))
    n = z.size
    translation, rotation = np.zeros(2 * n), np.zeros(2 * n)
    translation[0::2] = 1.0
    rotation[0::2], rotation[1::2] = z - casing.cg_z_m, 1.0
    assert translation @ M @ translation == pytest.approx(casing.mass_kg, rel=1e-12)
    assert translation @ M @ rotation == pytest.approx(0.0, abs=1e-9 * casing.mass_kg)
    assert rotation @ M @ rotation == pytest.approx(casing.transverse_inertia_kg_m2, rel=1e-12)
    # and a rigid motion strains nothing
    assert np.abs(K @ translation).max() < 1e-12 * np.abs(K).max()
    assert np.abs(K @ rotation).max() < 1e-9 * np.abs(K).max()
    # by hand: 8200 pi (0.40^2 - 0.394^2) 1.5 + 1200, 4430 x 0.05 x 0.6, 2800 pi (0.93^2 - 0.92^2) 0.7 + 600
    by_hand = (8200 * np.pi * (0.40**2 - 0.394**2) * 1.5 + 1200 + 4430 * 0.05 * 0.6
               + 2800 * np.pi * (0.93**2 - 0.92**2) * 0.7 + 600)
    assert casing.mass_kg == pytest.approx(by_hand, rel=1e-12)
    # the stations are nodes
    assert all(np.min(np.abs(z - s)) < 1e-12 for s in (0.0, 1.451, 2.28))


def test_pinned_pinned_euler_bernoulli_beam():
    """omega_n = (n pi / L)^2 sqrt(E I / (rho A)): 40 elements give the first three to 1e-5."""
    casing = _tube(2.0, 0.04, 0.05, 40, "euler-bernoulli")
    z, K, M = _plane(casing)
    area, inertia = casing.segments[0].section
    exact = [(n * np.pi / 2.0) ** 2 * np.sqrt(E * inertia / (DENSITY * area)) for n in (1, 2, 3)]
    found = _frequencies(K, M, fixed=(0, 2 * (z.size - 1)))[:3]
    assert found == pytest.approx(exact, rel=1e-5)


def test_free_free_euler_bernoulli_beam():
    """Two rigid modes at zero, then omega_n = (beta_n L)^2 / L^2 sqrt(E I / (rho A))."""
    casing = _tube(2.0, 0.04, 0.05, 40, "euler-bernoulli")
    z, K, M = _plane(casing)
    area, inertia = casing.segments[0].section
    beta_l = np.array([4.730040745, 7.853204624, 10.99560784])
    found = _frequencies(K, M)
    assert found[:2] == pytest.approx([0.0, 0.0], abs=1e-3 * found[2])
    assert found[2:5] == pytest.approx((beta_l / 2.0) ** 2 * np.sqrt(E * inertia / (DENSITY * area)), rel=1e-5)


def _timoshenko_pinned(inner, outer, length, count):
    """The exact natural frequencies of a simply supported Timoshenko beam (w = W sin kz, psi = Psi
    cos kz, k = n pi / L in rho A w'' = kappa G A (w'' - psi')'', rho I psi'' = E I psi'' + kappa G A
    (w' - psi)): for each n the two roots of (kGA k^2 - rho A w^2)(E I k^2 + kGA - rho I w^2) =
    (kGA k)^2, and the shear mode of n = 0, w = 0 and psi constant, at w^2 = kGA / (rho I); the
    ``count`` lowest."""
    area = np.pi * (outer**2 - inner**2)
    inertia = np.pi / 4 * (outer**4 - inner**4)
    kga = cowper_shear_coefficient(inner, outer, 0.3) * E / 2.6 * area
    roots = [np.sqrt(kga / (DENSITY * inertia))]
    for n in range(1, 10):
        k = n * np.pi / length
        quadratic = [DENSITY * area * DENSITY * inertia,
                     -(kga * k**2 * DENSITY * inertia + DENSITY * area * (E * inertia * k**2 + kga)),
                     kga * E * inertia * k**4]
        roots += list(np.sqrt(np.roots(quadratic).real))
    return np.sort(roots)[:count]


def test_pinned_pinned_timoshenko_stubby_tube():
    """A tube 1.5 m long and 0.5 m across (a casing's proportions): shear lowers the first mode by
    21 % from Euler-Bernoulli's; 80 Timoshenko elements give the exact beam's five lowest to 1e-3."""
    casing = _tube(1.5, 0.20, 0.25, 80)
    z, K, M = _plane(casing)
    found = _frequencies(K, M, fixed=(0, 2 * (z.size - 1)))[:5]
    exact = _timoshenko_pinned(0.20, 0.25, 1.5, 5)
    assert found == pytest.approx(exact, rel=1e-3)
    area, inertia = casing.segments[0].section
    euler = (np.pi / 1.5) ** 2 * np.sqrt(E * inertia / (DENSITY * area))
    assert found[0] / euler == pytest.approx(0.787, abs=1e-3)


def test_a_section_is_the_tube_of_the_same_area_and_moment():
    tube = CasingSegment(1.0, E, DENSITY, inner_radius_m=0.30, outer_radius_m=0.32, elements=5)
    area, inertia = tube.section
    section = CasingSegment(1.0, E, DENSITY, area_m2=area, area_moment_m4=inertia, elements=5)
    assert section.radii == pytest.approx((0.30, 0.32), rel=1e-12)
    for a, b in zip(_plane(BeamCasing("c", 0.0, (tube,))), _plane(BeamCasing("c", 0.0, (section,)))):
        assert np.allclose(a, b, rtol=0.0, atol=1e-12 * np.abs(a).max())
    with pytest.raises(ValueError, match="solid circle"):
        CasingSegment(1.0, E, DENSITY, area_m2=0.1, area_moment_m4=0.1**2 / (4 * np.pi) * 0.99)
    with pytest.raises(ValueError, match="one pair"):
        CasingSegment(1.0, E, DENSITY, inner_radius_m=0.3, outer_radius_m=0.32, area_m2=0.1, area_moment_m4=0.1)


def test_added_mass_lowers_every_frequency_by_the_density_ratio():
    """Added mass raises the effective density (both rho A and rho I): omega ~ 1 / sqrt(rho)."""
    bare, loaded = _tube(1.5, 0.20, 0.25, 20), _tube(1.5, 0.20, 0.25, 20, added_mass_kg=500.0)
    ratio = loaded.mass_kg / bare.mass_kg
    assert loaded.mass_kg - bare.mass_kg == pytest.approx(500.0, rel=1e-12)
    fixed = (0, 40)
    assert _frequencies(*_plane(loaded)[1:], fixed)[:6] == pytest.approx(
        _frequencies(*_plane(bare)[1:], fixed)[:6] / np.sqrt(ratio), rel=1e-10)


def test_a_station_off_the_casing_is_refused():
    casing = _tube(1.0, 0.2, 0.25, 4)
    with pytest.raises(ValueError, match="stations outside it"):
        casing.mesh((1.2,))
    nodes, _ = casing.mesh((0.33, 0.33 + 1e-12))
    assert nodes.size == 4 + 1 + 1 and np.isclose(nodes, 0.33, atol=1e-9).sum() == 1


# ------------------------------------------------------------------------------ mounts
def test_a_ground_support_is_a_mount_to_the_ground():
    k = Coefficients(2e6, 1.5e6)
    g = GroundSupport("m", "casing", k, 0.25)
    assert g == Mount("m", "casing", k, 0.25, to="ground") and g.kind == "ground"
    assert Mount("m", "casing", k).kind == "mount"
    with pytest.raises(ValueError, match="to must be one of"):
        Mount("m", "casing", k, to="wing")
    structure = _ross_structure(Coefficients(2e6, 1.5e6))
    moved = replace(structure, mounts=structure.ground_supports, ground_supports=())
    a, b = coupled_system(_rotor(), structure), coupled_system(_rotor(), moved)
    assert np.array_equal(a.K, b.K) and [c.kind for c in a.connections] == [c.kind for c in b.connections]
    with pytest.raises(ValueError, match="ground_supports"):
        coupled_system(_rotor(), replace(structure, ground_supports=(Mount("m", "casing", k, 0.25),)))


# ------------------------------------------------------------------------------ stiff = rigid
def _nsa_beam_casing(factor=1.0):
    """A casing for NSA-1HPT (test fixture, illustrative): core casing 1.5 m of 6 mm steel at 0.40 m
    with 1200 kg of HP spool and accessories smeared on it, intermediate case 0.6 m of titanium
    (A = 0.05 m^2, I = 0.0075 m^4) with 500 kg, fan case 0.7 m of 10 mm aluminium at 0.93 m with
    600 kg; from 0.2 m aft of the rear bearing to 0.32 m forward of the fan. ``factor`` scales
    every E."""
    return BeamCasing("casing", -0.2, (
        CasingSegment(1.5, 200e9 * factor, 8200.0, inner_radius_m=0.394, outer_radius_m=0.40, added_mass_kg=1200.0),
        CasingSegment(0.6, 110e9 * factor, 4430.0, area_m2=0.05, area_moment_m4=0.0075, added_mass_kg=500.0),
        CasingSegment(0.7, 70e9 * factor, 2800.0, inner_radius_m=0.92, outer_radius_m=0.93, added_mass_kg=600.0)))


@pytest.fixture(scope="module")
def on_pylon(repo_root):
    arch = load_architecture(repo_root / "architectures/coupled/nsa_1hpt_on_pylon.toml")
    return arch.rotor, arch.structure.build(arch.rotor)


def _numbers(system, rotor):
    speed = rotor.operating_speed_rad_s
    response = unbalance_response(system, speed, rotor)
    return {"criticals": np.array([m.spin_rad_s for m in synchronous_criticals(system, 900.0)]),
            "modes": np.array([m.eigenvalue for m in complex_modes(system, speed, 900.0)]),
            "forces": np.array([response.force(n, kind).major for kind in ("bearing", "mount")
                                for n in ("front", "rear")]),
            "fan": response.fan_orbit.major}


def _worst(a, b):
    return max(float(np.max(np.abs(a[k] / b[k] - 1.0))) for k in a)


def test_a_stiff_beam_casing_is_the_rigid_casing(on_pylon):
    """Every E x 1e6: the rigid casing of the beam's mass, CG and inertia to 1e-4 (criticals, damped
    modes at redline, bearing and mount forces, fan orbit); the difference falls as 1/E (x 1e2 ->
    x 1e4: a hundredfold); at the real moduli the flexible casing moves the rear mount's load by
    tens of per cent (the casing's bending matters for the mount loads)."""
    rotor, structure = on_pylon
    beam = _nsa_beam_casing()
    rigid = RigidCasing("casing", beam.mass_kg, beam.cg_z_m, beam.transverse_inertia_kg_m2)
    reference = _numbers(coupled_system(rotor, replace(structure, bodies=(rigid,))), rotor)
    found = {f: _numbers(coupled_system(rotor, replace(structure, bodies=(_nsa_beam_casing(f),))), rotor)
             for f in (1.0, 1e2, 1e4, 1e6)}
    assert all(len(v["criticals"]) == len(reference["criticals"]) == 8 for v in found.values())
    assert _worst(found[1e6], reference) < 1e-4
    assert _worst(found[1e2], reference) / _worst(found[1e4], reference) == pytest.approx(100.0, rel=0.05)
    rear_mount = found[1.0]["forces"][3] / reference["forces"][3]
    assert 0.3 < rear_mount < 0.8


# ------------------------------------------------------------------------------ ROSS
def _ross_structure(mount, bearing=Coefficients(1e6, 0.8e6)):
    """The scratch script's CoAxialRotor: ROSS's rotor3 shaft (1.5 m, 50 mm, 6 elements) with its
    280 and 350 mm disks; the casing a non-gyroscopic steel tube 1.5 m long, 300/320 mm bore/outer
    diameter, 6 elements; the bearings from rotor nodes 0 and 6 to casing nodes 7 and 13 (z = 0,
    1.5 m), the mounts to the ground at casing nodes 8 and 12 (z = 0.25, 1.25 m)."""
    casing = BeamCasing("casing", 0.0, (CasingSegment(1.5, E_ROSS, RHO, inner_radius_m=0.15, outer_radius_m=0.16,
                                                      poisson_ratio=NU, elements=6),))
    return Structure(bodies=(casing,),
                     bearings=(BearingSupport("0", bearing, "casing"), BearingSupport("1", bearing, "casing")),
                     ground_supports=(GroundSupport("Mount0", "casing", mount, 0.25),
                                      GroundSupport("Mount1", "casing", mount, 1.25)))


#: ROSS 2.3, part "casing beam": lateral whirl frequencies [rad/s] (its torsional mode at 650.408 out)
#: and its whirl labels (F, B; M = ROSS's "Mixed")
ROSS_MODES = {
    0.0: ([72.36320125, 77.7447067, 142.18957461, 162.44181446, 183.62920575, 206.53824114, 323.16854007,
           351.30984139, 684.21426433, 722.78918903, 1037.66545674, 1073.6859917], None),
    300.0: ([72.3156467, 77.7542077, 139.04063812, 164.91961988, 183.59494406, 206.51950273, 321.50173988,
             352.83985172, 620.13987314, 783.88572344, 1029.98415567, 1078.82483833], "BFMFMMMFBFBM"),
}


def test_ross_coaxial_casing_beam_modes():
    system = coupled_system(_rotor(), _ross_structure(Coefficients(2e6, 1.5e6)))
    for spin, (expected, labels) in ROSS_MODES.items():
        found = complex_modes(system, spin, max_frequency_rad_s=1100.0)
        assert [m.frequency_rad_s for m in found] == pytest.approx(expected, rel=1e-8)
        if labels is not None:      # where ROSS names a direction, it is ours
            for mode, label in zip(found, labels):
                if label != "M":
                    assert mode.whirl == {"F": "forward", "B": "backward"}[label]
    # the casing's own modes: 183.6 and 206.5 rad/s carry over 90 % of their energy in it
    assert [round(m.casing_energy_fraction, 2) for m in found[4:6]] == [0.92, 0.94]


#: ROSS 2.3, part "casing resp": mounts damped (cxx 500, cyy 800 N s/m), 1e-3 kg m at node 4, phase 0;
#: orbits (major, minor) [m] at rotor node 4 and casing nodes 7, 8, 10, 13; force ellipses (major,
#: minor) [N] of bearing 0, mount 0, bearing 1, mount 1
ROSS_RESPONSE = {
    75.0: ({4: (0.00014715654, 0.00011888491), 7: (2.7695133e-05, 1.9542637e-05), 8: (2.866126e-05, 2.0902537e-05),
            10: (3.0785388e-05, 2.3641672e-05), 13: (3.4431046e-05, 2.7657425e-05)},
           [(40.077869, 31.378708), (46.903498, 38.198869), (47.099582, 34.644407), (58.490545, 44.57682)]),
    150.0: ({4: (1.9808164e-05, 2.2700439e-06), 7: (4.3326392e-05, 1.3176636e-05), 8: (3.0718746e-05, 6.8464591e-06),
             10: (7.0900031e-06, 5.5565688e-06), 13: (3.5696978e-05, 2.1314818e-05)},
            [(19.148364, 2.301291), (59.371283, 9.9390253), (11.475061, 4.922413), (40.010223, 24.867803)]),
    300.0: ({4: (8.4704423e-06, 3.2279063e-06), 7: (4.2748128e-05, 1.9710352e-05), 8: (2.9149597e-05, 1.399114e-05),
             10: (2.536505e-06, 1.8885415e-06), 13: (3.9041832e-05, 1.4739525e-05)},
            [(54.181687, 23.923341), (44.204323, 28.436402), (40.579267, 8.1987141), (38.574204, 18.329884)]),
}


def test_ross_coaxial_casing_beam_response():
    """Orbits and force peaks over a revolution to 1e-6 (ROSS's printed 8 digits; the brief: 1 %)."""
    system = coupled_system(_rotor(), _ross_structure(Coefficients(2e6, 1.5e6, cxx=500.0, cyy=800.0)))
    casing = system.bodies["casing"]
    for spin, (orbits, forces) in ROSS_RESPONSE.items():
        result = unbalance_response(system, spin, unbalance_kg_m={4: 1e-3})
        for node, (major, minor) in orbits.items():
            if node <= 6:
                orbit = result.orbit(node)
            else:
                u = result.amplitude[casing][4 * (node - 7):4 * (node - 7) + 2]
                orbit = type(result.orbit(0))(complex(u[0]), complex(u[1]))
            assert (orbit.major, orbit.minor) == pytest.approx((major, minor), rel=1e-6)
        names = [("0", "bearing"), ("Mount0", "ground"), ("1", "bearing"), ("Mount1", "ground")]
        for (name, kind), (major, minor) in zip(names, forces):
            force = result.force(name, kind)
            assert (force.major, force.minor) == pytest.approx((major, minor), rel=1e-6)


def test_the_beam_casing_has_no_gyroscopic_term_and_takes_housings_and_a_pylon():
    """G is zero on every casing DOF (it does not spin); a massless housing k_h behind a bearing k_b
    on the beam is one spring k_b k_h / (k_b + k_h) (modes at 300 rad/s to 1e-9); a pylon of 1e15 N/m
    is the ground (1e-6)."""
    from sizer.model.fe.structure import Pylon

    mount = Coefficients(2e6, 1.5e6, cxx=500.0, cyy=800.0)
    k_b, k_h = 1e6, 4e6
    plain = _ross_structure(mount)
    system = coupled_system(_rotor(), plain)
    block = system.bodies["casing"]
    assert not np.any(system.G[block, :]) and not np.any(system.G[:, block])
    housed = replace(plain, bearings=(BearingSupport("0", Coefficients(k_b, k_b), "casing",
                                                     housing=Coefficients(k_h, k_h)),
                                      BearingSupport("1", Coefficients(k_b, k_b), "casing")))
    series = k_b * k_h / (k_b + k_h)
    direct = replace(plain, bearings=(BearingSupport("0", Coefficients(series, series), "casing"),
                                      BearingSupport("1", Coefficients(k_b, k_b), "casing")))
    a = [m.eigenvalue for m in complex_modes(coupled_system(_rotor(), housed), 300.0, 1100.0)]
    b = [m.eigenvalue for m in complex_modes(coupled_system(_rotor(), direct), 300.0, 1100.0)]
    assert np.allclose(a, b, rtol=1e-9, atol=0.0)
    to_pylon = replace(plain, mounts=tuple(replace(m, to="pylon") for m in plain.ground_supports), ground_supports=(),
                       pylon=Pylon(50.0, Coefficients(1e15, 1e15)))
    c = [m.frequency_rad_s for m in complex_modes(coupled_system(_rotor(), to_pylon), 300.0, 1100.0)]
    d = [m.frequency_rad_s for m in complex_modes(system, 300.0, 1100.0)]
    assert c == pytest.approx(d, rel=1e-6)
