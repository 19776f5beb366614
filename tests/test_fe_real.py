"""The real-coordinate rotor and the two-level structure against the complex form, limits and hand
calculations.

* Isotropic input: the real formulation (4 DOF per node, sizer.model.fe.real) and the project's
  complex one (sizer.model.fe.rotor.assemble, K, M, P, C in r = x + i y) are one equation, so
  their eigenvalues and unbalance responses agree to 1e-10 on both shipped NSA layouts (built
  with sizer.load_architecture, the rotor ``sizer analyze`` uses).
* Limit: a massless rigid casing on mounts of 1e15 N/m reproduces the rigid-ground bearing forces
  and today's free-body mount loads (sizer.model.fe.response.mount_outputs, the casing's free
  body of ``sizer analyze``) to 1e-6; the error is the compliance ratio k_bearing / k_mount
  (1.1e8 / 1e15 ~ 1e-7), shown by its tenfold drop for tenfold stiffer mounts.
* A Jeffcott rotor on anisotropic bearings: the two natural frequencies sqrt(k_x / m) and
  sqrt(k_y / m), the elliptical unbalance orbit and its backward whirl between them, the bearing
  force's peak over a revolution, all by hand.
* A Jeffcott rotor on point-mass supports (two levels): the 2-DOF frequencies per direction and
  the support's share of the kinetic energy, by hand; a massless housing in series is the series
  spring.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sizer.model.fe import modes, response
from sizer.model.fe.real import Coefficients, Ellipse, complex_modes, grounded_system, unbalance_response
from sizer.model.fe.rotor import Bearing, Disk, MountLayout, Point, RotorModel, Segment, assemble
from sizer.model.fe.structure import (
    BearingSupport,
    GroundSupport,
    Mount,
    PointMass,
    Pylon,
    RigidCasing,
    Structure,
    casing_on_mounts,
    coupled_system,
)

ENGINES = ("NSA-1HPT", "NSA-2HPT")
REDLINE = 448.9336


# ------------------------------------------------------------------------------ the complex form
def _complex_form_modes(mats, spin, max_frequency):
    """Eigenvalues of the project's complex form, M q'' + (C - i Omega P) q' + K q = 0 (complex
    coordinates, sizer.model.fe.modes' state-space form), each refined by Newton's method on
    (s^2 M + s (C - i Omega P) + K) psi = 0 (the state-space eigenvalues of the low modes carry
    an error of eps |A|, about 1e-8 relative here). Returns [(whirl, s with Im s > 0)]: a root
    with Im s < 0 is a backward whirl at |Im s|, whose real-coordinate root is conj(s)."""
    K, M, P, C = (np.asarray(a, dtype=float) for a in (mats.K, mats.M, mats.P, mats.C))
    n = K.shape[0]
    G = C - 1j * spin * P
    A = np.zeros((2 * n, 2 * n), dtype=complex)
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -np.linalg.solve(M, K)
    A[n:, n:] = -np.linalg.solve(M, G)
    s, vecs = np.linalg.eig(A)
    out = []
    for lam, psi in zip(s, vecs[:n].T):
        if abs(lam.imag) > max_frequency or abs(lam.imag) < 1e-6:
            continue
        v = psi / np.vdot(psi, psi)
        for _ in range(20):
            T = lam * lam * M + lam * G + K
            J = np.zeros((n + 1, n + 1), dtype=complex)
            J[:n, :n], J[:n, n], J[n, :n] = T, (2 * lam * M + G) @ psi, np.conj(v)
            step = np.linalg.solve(J, -np.concatenate([T @ psi, [np.vdot(v, psi) - 1.0]]))
            psi, lam = psi + step[:n], lam + step[n]
            if abs(step[n]) < 1e-15 * abs(lam):
                break
        if -lam.real / abs(lam) >= modes.OVERDAMPED:     # overdamped: no whirl mode (both forms)
            continue
        out.append(("forward", lam) if lam.imag > 0 else ("backward", np.conj(lam)))
    return sorted(out, key=lambda m: m[1].imag)


def _damped(rotor, c):
    return replace(rotor, bearings=tuple(replace(b, damping_Ns_per_m=c) for b in rotor.bearings))


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("damping", [0.0, 5e4])
@pytest.mark.parametrize("spin", [120.0, REDLINE])
def test_isotropic_modes_equal_the_complex_form(nsa_architectures, engine, damping, spin):
    rotor = _damped(nsa_architectures[engine].rotor, damping)
    mats = assemble(rotor)
    ceiling = 2000.0
    expected = _complex_form_modes(mats, spin, ceiling)
    got = complex_modes(grounded_system(rotor), spin, max_frequency_rad_s=ceiling)
    assert len(got) == len(expected) >= 6
    assert [m.whirl for m in got] == [w for w, _ in expected]
    for mode, (_, s) in zip(got, expected):
        assert abs(mode.eigenvalue - s) <= 1e-10 * abs(s)
        # an isotropic rotor's modes are circular: all forward or all backward, no mixing
        assert not mode.mixed and abs(abs(mode.forward_fraction - 0.5) - 0.5) < 1e-9
    # and the complex form's own (unrefined) whirl modes, sizer.model.fe.modes.whirl_modes
    ref = modes.whirl_modes(mats.K, mats.M, mats.P, mats.C, spin, max_frequency_rad_s=ceiling)
    signed = sorted(ref.frequency_rad_s, key=abs)
    assert [m.frequency_rad_s * (1 if m.whirl == "forward" else -1) for m in got] == pytest.approx(signed, rel=1e-6)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("damping", [0.0, 5e4])
def test_isotropic_response_equals_the_complex_form(nsa_architectures, engine, damping):
    """x = Re(q e^{iwt}), y = Im(q e^{iwt}): X = q and Y = -i q at every translation; the slope
    phi = dr/dz gives theta_y = phi and theta_x = i phi; each bearing's force is a circle whose
    radius is the complex form's |k + i w c| |x|."""
    rotor = _damped(nsa_architectures[engine].rotor, damping)
    mats = assemble(rotor)
    system = grounded_system(rotor)
    for spin in (90.0, 125.0, 150.0, REDLINE):
        q = response.solve_response(rotor, mats, spin)
        u = unbalance_response(system, spin, rotor).amplitude
        r, phi = q[0::2], q[1::2]
        scale_r, scale_phi = np.max(np.abs(r)), np.max(np.abs(phi))
        assert np.max(np.abs(u[0::4] - r)) <= 1e-10 * scale_r
        assert np.max(np.abs(u[1::4] + 1j * r)) <= 1e-10 * scale_r
        assert np.max(np.abs(u[3::4] - phi)) <= 1e-10 * scale_phi
        assert np.max(np.abs(u[2::4] - 1j * phi)) <= 1e-10 * scale_phi
        forces = response.bearing_outputs(rotor, mats, spin, q.real, q.imag)
        result = unbalance_response(system, spin, rotor)
        for name, o in forces.items():
            f = result.force(name, "bearing")
            assert f.major == pytest.approx(np.sqrt(o["force_sq"]), rel=1e-10)
            assert f.minor == pytest.approx(f.major, rel=1e-10) and f.whirl == "forward"


# ------------------------------------------------------------------------------ the limit test
#: stated: "infinitely stiff" mounts of 1e15 N/m (7 decades above the 1.1e8 N/m bearings)
STIFF_MOUNT = 1e15


@pytest.mark.parametrize("engine", ENGINES)
def test_stiff_mounts_and_a_massless_casing_give_the_free_body(nsa_architectures, engine):
    """Bearings on a rigid massless casing, two mounts of 1e15 N/m per direction at the layout's
    mount stations: the bearing forces are the rigid-ground ones and the mount forces the free
    body's (response.mount_outputs: A_front = -sum f_b (z_b - z_rm) / (z_fm - z_rm), ...), which
    are the mounts' forces on the casing; the force a mount passes to the pylon is -A."""
    rotor = nsa_architectures[engine].rotor
    mats = assemble(rotor)
    casing = RigidCasing("casing", mass_kg=0.0, cg_z_m=1.0, transverse_inertia_kg_m2=0.0)
    errors = {}
    for k_mount in (STIFF_MOUNT, 10 * STIFF_MOUNT):
        mount = Coefficients.isotropic(k_mount)
        system = coupled_system(rotor, casing_on_mounts(rotor, casing, mount, mount))
        worst = 0.0
        for spin in (100.0, 125.0, 150.0, REDLINE):
            q = response.solve_response(rotor, mats, spin)
            bearings = response.bearing_outputs(rotor, mats, spin, q.real, q.imag)
            free_body = response.mount_outputs(rotor, bearings)
            result = unbalance_response(system, spin, rotor)
            for name, o in bearings.items():
                f, ref = result.force(name, "bearing"), o["force_re"] + 1j * o["force_im"]
                worst = max(worst, abs(f.x - ref) / abs(ref), abs(f.y + 1j * ref) / abs(ref))
            for name, o in free_body.items():
                f, A = result.force(name, "mount"), o["rotating_re"] + 1j * o["rotating_im"]
                worst = max(worst, abs(f.x + A) / abs(A), abs(f.y - 1j * A) / abs(A),
                            abs(f.major - np.sqrt(o["rotating_sq"])) / abs(A))
        errors[k_mount] = worst
    assert errors[STIFF_MOUNT] <= 1e-6
    # the difference is the mounts' compliance: ten times stiffer, ten times closer
    assert errors[10 * STIFF_MOUNT] == pytest.approx(errors[STIFF_MOUNT] / 10, rel=0.05)


# ------------------------------------------------------------------------------ Jeffcott rotors
E, NU, RHO = 2.0e11, 0.3, 7800.0
SPAN, R_SHAFT = 0.8, 0.03
DISK_M, DISK_JP, DISK_JT = 20.0, 0.4, 0.25
ECC = 1e-4
_MOUNTS = MountLayout(Point(2), Point(0), Point(1), Point(1), 0.0, 0.0, 0.0, 0.0, 0.0)


def _jeffcott(kxx, kyy, density=0.0):
    """A disk at midspan of a massless Euler-Bernoulli shaft (exact for a massless beam), on two
    equal bearings. By symmetry the disk's translation decouples from its tilt."""
    segments = tuple(Segment(f"s{i}", SPAN / 2, 0.0, R_SHAFT, E, NU, density, 4) for i in range(2))
    rotor = RotorModel(segments, (Disk("fan", 1, DISK_M, DISK_JP, DISK_JT),),
                       (Bearing("a", 0, kxx), Bearing("b", 2, kxx)), _MOUNTS, ("a", "fan", "b"), ECC, 100.0, 0.0,
                       theory="euler-bernoulli")
    coefficients = {"a": Coefficients(kxx, kyy), "b": Coefficients(kxx, kyy)}
    return rotor, coefficients


def _k_shaft():
    inertia = np.pi / 4 * R_SHAFT**4
    return 48.0 * E * inertia / SPAN**3


def _k_total(k_bearing):
    """The disk's stiffness: the shaft's midspan stiffness in series with the two bearings."""
    return 1.0 / (1.0 / _k_shaft() + 1.0 / (2.0 * k_bearing))


KXX, KYY = 2.0e6, 5.0e6


def _disk_translation(system, mode):
    ix, iy = system.translation(system.fan_node)
    return mode.shape[ix], mode.shape[iy]


def _translates(system, mode):
    """The disk moves (by symmetry it does not in the tilt modes)."""
    return max(abs(v) for v in _disk_translation(system, mode)) > 1e-6 * np.max(np.abs(mode.shape))


def test_anisotropic_jeffcott_frequencies():
    """At zero speed two translational modes, sqrt(k_x / m) and sqrt(k_y / m), each a line
    (planar: no whirl direction); the disk's tilt modes are higher."""
    rotor, coefficients = _jeffcott(KXX, KYY)
    system = grounded_system(rotor, coefficients)
    wx, wy = np.sqrt(_k_total(KXX) / DISK_M), np.sqrt(_k_total(KYY) / DISK_M)
    found = complex_modes(system, 0.0)
    assert [m.frequency_rad_s for m in found[:2]] == pytest.approx([wx, wy], rel=1e-9)
    assert [m.whirl for m in found[:2]] == ["planar", "planar"]
    x_mode, y_mode = (_disk_translation(system, m) for m in found[:2])
    assert abs(x_mode[1]) <= 1e-9 * abs(x_mode[0]) and abs(y_mode[0]) <= 1e-9 * abs(y_mode[1])
    # with spin, the translational modes stay where they are (the disk's gyroscopics act on its tilt)
    spinning = [m for m in complex_modes(system, 300.0) if _translates(system, m)]
    assert [m.frequency_rad_s for m in spinning] == pytest.approx([wx, wy], rel=1e-9)


@pytest.mark.parametrize("spin, whirl", [(200.0, "forward"), (400.0, "backward"), (700.0, "forward")])
def test_anisotropic_jeffcott_orbit(spin, whirl):
    """Unbalance m e at the disk: x = X cos wt, y = Y sin wt with X = m e w^2 / (k_x - m w^2),
    Y = m e w^2 / (k_y - m w^2). The ellipse's semi-axes are |X| and |Y|; it turns forward when
    X and Y have one sign, backward between the two criticals (387 and 522 rad/s here).
    Each bearing carries half of each spring force: semi-axes k_x |X| / 2 and k_y |Y| / 2 in the
    shaft's series spring, the peak over a revolution the larger."""
    rotor, coefficients = _jeffcott(KXX, KYY)
    system = grounded_system(rotor, coefficients)
    result = unbalance_response(system, spin, rotor)
    force = DISK_M * ECC * spin**2
    kx, ky = _k_total(KXX), _k_total(KYY)
    X, Y = force / (kx - DISK_M * spin**2), force / (ky - DISK_M * spin**2)
    orbit = result.fan_orbit
    assert orbit.major == pytest.approx(max(abs(X), abs(Y)), rel=1e-9)
    assert orbit.minor == pytest.approx(min(abs(X), abs(Y)), rel=1e-9)
    assert orbit.whirl == whirl
    assert orbit.x == pytest.approx(X, rel=1e-9, abs=1e-12 * abs(X))
    assert orbit.y == pytest.approx(-1j * Y, rel=1e-9, abs=1e-12 * abs(Y))
    bearing = result.force("a", "bearing")
    expected = (kx * abs(X) / 2, ky * abs(Y) / 2)
    assert bearing.major == pytest.approx(max(expected), rel=1e-9)
    assert bearing.minor == pytest.approx(min(expected), rel=1e-9)
    # the peak over a revolution, sampled: 36000 instants put it within (pi / 36000)^2 / 2
    fx, fy = bearing.at(np.linspace(0.0, 2 * np.pi, 36001))
    assert np.max(np.hypot(fx, fy)) == pytest.approx(bearing.major, rel=1e-8)


def test_ellipse_of_a_general_orbit():
    """x = 3 cos(wt), y = 2 sin(wt + 0.3) by hand: the forward and backward circles and the peak
    |r| over a revolution (sampled), the kappa sign and the major axis's direction."""
    e = Ellipse(3.0 + 0j, 2.0 * np.exp(1j * (0.3 - np.pi / 2)))
    t = np.linspace(0.0, 2 * np.pi, 200001)
    x, y = 3.0 * np.cos(t), 2.0 * np.sin(t + 0.3)
    radius = np.hypot(x, y)
    assert e.major == pytest.approx(radius.max(), rel=1e-9)
    assert e.minor == pytest.approx(radius.min(), rel=1e-9)
    assert e.whirl == "forward"       # x leads y by a quarter turn less 0.3 rad
    k = np.argmax(radius)
    angle = np.arctan2(y[k], x[k])
    angle = (angle + np.pi / 2) % np.pi - np.pi / 2
    assert e.major_angle_rad == pytest.approx(angle, abs=1e-4)
    assert Ellipse(3.0 + 0j, np.conj(e.y)).whirl == "backward"


# ------------------------------------------------------------------------------ two levels, by hand
SUPPORT_M = 8.0
KG_X, KG_Y = 3.0e6, 1.2e7


def _two_dof(k_bearing, k_ground):
    """The disk m1 on k1 (shaft in series with both bearings) on the two supports moving together
    (2 m_s) on 2 k_g: K = [k1 -k1; -k1 k1 + 2 k_g], M = diag(m1, 2 m_s). Returns the two
    frequencies and each mode's support share of the kinetic energy."""
    k1 = _k_total(k_bearing)
    K = np.array([[k1, -k1], [-k1, k1 + 2 * k_ground]])
    Mm = np.diag([DISK_M, 2 * SUPPORT_M])
    w2, v = np.linalg.eig(np.linalg.solve(Mm, K))
    order = np.argsort(w2)
    w2, v = w2[order], v[:, order]
    share = [2 * SUPPORT_M * v[1, j] ** 2 / (DISK_M * v[0, j] ** 2 + 2 * SUPPORT_M * v[1, j] ** 2) for j in range(2)]
    return np.sqrt(w2), share


def _on_point_masses(rotor, coefficients):
    supports = (PointMass("sa", SUPPORT_M), PointMass("sb", SUPPORT_M))
    ground = Coefficients(KG_X, KG_Y)
    bearings = (BearingSupport("a", coefficients["a"], "sa"), BearingSupport("b", coefficients["b"], "sb"))
    return Structure(bodies=supports, bearings=bearings,
                     ground_supports=(GroundSupport("ga", "sa", ground), GroundSupport("gb", "sb", ground)))


def test_two_level_jeffcott_by_hand():
    rotor, coefficients = _jeffcott(KXX, KYY)
    system = coupled_system(rotor, _on_point_masses(rotor, coefficients))
    (wx, share_x), (wy, share_y) = _two_dof(KXX, KG_X), _two_dof(KYY, KG_Y)
    translating = [m for m in complex_modes(system, 0.0) if _translates(system, m)]
    expected = sorted(zip(list(wx) + list(wy), share_x + share_y))
    assert len(translating) == 4
    for mode, (w, share) in zip(translating, expected):
        assert mode.frequency_rad_s == pytest.approx(w, rel=1e-9)
        assert mode.casing_energy_fraction == pytest.approx(share, rel=1e-7)
        assert mode.structural == (share >= 0.5)


def test_massless_housing_is_a_series_spring():
    """A bearing k_b in series with a massless housing k_h is one spring k_b k_h / (k_b + k_h)."""
    rotor, coefficients = _jeffcott(KXX, KYY)
    housing = Coefficients(4.0e6, 9.0e6, kxy=1.0e6, kyx=1.0e6)
    series = {}
    for name in ("a", "b"):
        kb, kh = coefficients[name].stiffness, housing.stiffness
        ks = kb @ np.linalg.solve(kb + kh, kh)
        series[name] = Coefficients(ks[0, 0], ks[1, 1], ks[0, 1], ks[1, 0])
    with_housing = coupled_system(rotor, Structure(bodies=(), bearings=tuple(
        BearingSupport(name, coefficients[name], None, housing=housing) for name in ("a", "b"))))
    equivalent = grounded_system(rotor, series)
    a = [m.eigenvalue for m in complex_modes(with_housing, 250.0)]
    b = [m.eigenvalue for m in complex_modes(equivalent, 250.0)]
    assert a == pytest.approx(b, rel=1e-9)
    for spin in (150.0, 420.0):
        r1, r2 = unbalance_response(with_housing, spin, rotor), unbalance_response(equivalent, spin, rotor)
        assert r1.fan_orbit.major == pytest.approx(r2.fan_orbit.major, rel=1e-9)
        f1, f2 = r1.force("a", "bearing"), r2.force("a", "bearing")
        assert (f1.major, f1.minor) == pytest.approx((f2.major, f2.minor), rel=1e-9)
        # the housing carries the bearing's force (its node has no mass)
        h = r1.force("a.housing", "housing")
        assert (h.x, h.y) == pytest.approx((f1.x, f1.y), rel=1e-9)


def test_mount_forces_balance_the_casing():
    """A casing with mass and pitch inertia: Newton's laws on it, per direction, hold for the
    complex amplitudes (every instant of a revolution). Forces: the bearings' on the casing f_b
    at z_b, the mounts' on the pylon f_m at z_m (so -f_m on the casing); then
    -m w^2 x_cg = sum f_b - sum f_m, and for the rotations (x = x_cg + theta_y (z - z_cg),
    y = y_cg - theta_x (z - z_cg)) -J w^2 theta_y = sum f_bx (z_b - z_cg) - sum f_mx (z_m - z_cg),
    -J w^2 theta_x = -sum f_by (z_b - z_cg) + sum f_my (z_m - z_cg)."""
    rotor, coefficients = _jeffcott(KXX, KYY)
    casing = RigidCasing("casing", mass_kg=50.0, cg_z_m=0.3, transverse_inertia_kg_m2=3.0)
    mounts = {"front": 0.7, "rear": 0.05}
    structure = Structure(
        bodies=(casing,),
        bearings=(BearingSupport("a", coefficients["a"], "casing"), BearingSupport("b", coefficients["b"], "casing")),
        mounts=(Mount("front", "casing", Coefficients(2e7, 3e7, kxy=4e6, cyy=2e3), z_m=mounts["front"]),
                Mount("rear", "casing", Coefficients(1e7, 1.5e7, cxx=1e3), z_m=mounts["rear"])))
    system = coupled_system(rotor, structure)
    z_bearing = {"a": 0.0, "b": SPAN}
    for spin in (150.0, 350.0, 600.0):
        result = unbalance_response(system, spin, rotor)
        x, y, tx, ty = result.amplitude[system.bodies["casing"]]
        fb = {k: np.array([f.x, f.y]) for k, f in result.forces("bearing").items()}
        fm = {k: np.array([f.x, f.y]) for k, f in result.forces("mount").items()}
        scale = max(np.max(np.abs(f)) for f in fb.values())
        w2 = spin**2
        force = sum(fb.values()) - sum(fm.values())
        assert -casing.mass_kg * w2 * np.array([x, y]) == pytest.approx(force, rel=1e-9, abs=1e-9 * scale)
        arm_b = {k: z - casing.cg_z_m for k, z in z_bearing.items()}
        arm_m = {k: z - casing.cg_z_m for k, z in mounts.items()}
        moment_y = sum(fb[k][0] * arm_b[k] for k in fb) - sum(fm[k][0] * arm_m[k] for k in fm)
        moment_x = -sum(fb[k][1] * arm_b[k] for k in fb) + sum(fm[k][1] * arm_m[k] for k in fm)
        j = casing.transverse_inertia_kg_m2
        assert -j * w2 * ty == pytest.approx(moment_y, rel=1e-9, abs=1e-9 * scale)
        assert -j * w2 * tx == pytest.approx(moment_x, rel=1e-9, abs=1e-9 * scale)
    with pytest.raises(ValueError, match="share a name"):
        named_as_a_bearing = replace(structure, mounts=(Mount("a", "casing", Coefficients(1e7, 1e7), z_m=0.5),))
        unbalance_response(coupled_system(rotor, named_as_a_bearing), 100.0, rotor).forces()
    with pytest.raises(ValueError, match="every bearing is placed once"):
        coupled_system(rotor, replace(structure, bearings=structure.bearings[:1]))


def test_pylon_spring_mass():
    """Mounts to a pylon of mass m_p on its own spring k_p: Newton's law on the pylon,
    -m_p w^2 x_p = sum f_m - f_p; a massless pylon is the mounts in series with k_p (one mount:
    one series spring)."""
    rotor, coefficients = _jeffcott(KXX, KYY)
    casing = RigidCasing("casing", 40.0, 0.4, 2.0)
    mount = Coefficients(3e7, 2e7, cxx=5e3, cyy=5e3)
    pylon_k = Coefficients(5e7, 8e7, cxx=1e4, cyy=1e4)
    bearings = (BearingSupport("a", coefficients["a"], "casing"), BearingSupport("b", coefficients["b"], "casing"))
    structure = Structure(bodies=(casing,), bearings=bearings, mounts=(Mount("m", "casing", mount, z_m=0.4),
                                                                       Mount("n", "casing", mount, z_m=0.1)),
                          pylon=Pylon(200.0, pylon_k))
    system = coupled_system(rotor, structure)
    spin = 300.0
    result = unbalance_response(system, spin, rotor)
    xp = result.amplitude[system.bodies["pylon"]]
    fm = sum(np.array([f.x, f.y]) for f in result.forces("mount").values())
    fp = result.force("pylon", "pylon")
    assert -200.0 * spin**2 * xp == pytest.approx(fm - np.array([fp.x, fp.y]), rel=1e-9, abs=1e-9 * np.max(np.abs(fm)))
    # massless pylon under one mount at the casing's centre of gravity: a series spring
    one = replace(structure, mounts=(Mount("m", "casing", mount, z_m=0.4),), pylon=Pylon(0.0, pylon_k))
    k_m, k_p = mount.dynamic(spin), pylon_k.dynamic(spin)
    series = k_m @ np.linalg.solve(k_m + k_p, k_p)
    direct = replace(one, pylon=None)
    a = unbalance_response(coupled_system(rotor, one), spin, rotor)
    # the series mount as one complex stiffness at this speed: K = Re, C = Im / w
    equivalent = Coefficients(series[0, 0].real, series[1, 1].real, series[0, 1].real, series[1, 0].real,
                              series[0, 0].imag / spin, series[1, 1].imag / spin, series[0, 1].imag / spin,
                              series[1, 0].imag / spin)
    b = unbalance_response(coupled_system(rotor, replace(direct, mounts=(Mount("m", "casing", equivalent, 0.4),))),
                           spin, rotor)
    assert a.fan_orbit.major == pytest.approx(b.fan_orbit.major, rel=1e-9)
    fa, fb = a.force("m", "mount"), b.force("m", "mount")
    assert (fa.major, fa.minor) == pytest.approx((fb.major, fb.minor), rel=1e-9)
