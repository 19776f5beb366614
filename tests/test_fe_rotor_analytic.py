"""The FE rotor against analytic limits, the thesis's closed form, CasADi, and statics.

Every reference here is worked out in the test: beam frequencies (simply supported,
cantilever with a tip mass), the Jeffcott rotor, the 4-DoF closed form of the thesis
(corrected convention) for a massless shaft, the mesh-convergence rate of each element,
numpy against CasADi, and the free-body balance of the 3-bearing layout.
"""

from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from sizer import load_architecture
from sizer.analysis import analyze, analyze_fe
from sizer.design import apply_design
from sizer.model import MountGeometry, loads
from sizer.model.fe import modes, response
from sizer.model.fe.elements import cowper_shear_coefficient, section_properties
from sizer.model.fe.rotor import Bearing, Disk, MountLayout, Point, RotorModel, Segment, assemble

E, NU, RHO = 2.0e11, 0.3, 7800.0
RI, RO = 0.03, 0.05
_MOUNTS = MountLayout(Point(1, 0.0), Point(0, 0.0), Point(0, 0.0), Point(0, 0.0), 0.0, 0.0, 0.0, 1.0, 1.0)


def _beam(n, theory, length=1.0, k_bearing=1e16, density=RHO, disk=(1e-9, 1e-12, 1e-12), disk_station=1,
          segments=None):
    segs = segments or (Segment("s", length, RI, RO, E, NU, density, n),)
    stations = len(segs) + 1
    return RotorModel(segs, (Disk("fan", disk_station, *disk),),
                      (Bearing("a", 0, k_bearing), Bearing("b", stations - 1, k_bearing)),
                      _MOUNTS, tuple(f"s{i}" for i in range(stations)), 0.0, 1.0, 0.0, theory=theory)


def _natural(model, index):
    mats = assemble(model)
    w2, _ = modes.synchronous_eigenpairs(mats.K, mats.M, 0.0 * mats.P)  # no spin: natural frequencies
    return float(np.sqrt(w2[index - 1]))


AREA, INERTIA = section_properties(RI, RO)
KAPPA = cowper_shear_coefficient(RI, RO, NU)
G = E / (2 * (1 + NU))


def _exact_simply_supported(n, theory, length=1.0):
    """Simply supported uniform beam, mode n, alpha = n pi / L.

    Euler-Bernoulli: w^2 = E I a^4 / (rho A). Rayleigh (rotary inertia): w^2 = E I a^4 /
    (rho A + rho I a^2). Timoshenko: the smaller root of
    (rho^2 I / (kappa G)) w^4 - (rho A + rho I a^2 (1 + E / (kappa G))) w^2 + E I a^4 = 0.
    """
    a = n * np.pi / length
    if theory == "euler-bernoulli":
        return a**2 * np.sqrt(E * INERTIA / (RHO * AREA))
    if theory == "rayleigh":
        return np.sqrt(E * INERTIA * a**4 / (RHO * AREA + RHO * INERTIA * a**2))
    c4 = RHO**2 * INERTIA / (KAPPA * G)
    c2 = -(RHO * AREA + RHO * INERTIA * a**2 * (1 + E / (KAPPA * G)))
    c0 = E * INERTIA * a**4
    return float(np.sqrt(min(np.roots([c4, c2, c0]).real)))


@pytest.mark.parametrize("theory", ["euler-bernoulli", "rayleigh", "timoshenko"])
@pytest.mark.parametrize("mode", [1, 2, 3])
def test_simply_supported_beam_frequencies(theory, mode):
    exact = _exact_simply_supported(mode, theory)
    # 64 elements: h^4 convergence leaves < 1e-6 (EB, Rayleigh), h^2 about 2e-4 at mode 3 (Timoshenko)
    tol = 3e-4 if theory == "timoshenko" else 1e-6
    assert _natural(_beam(64, theory), mode) == pytest.approx(exact, rel=tol)


@pytest.mark.parametrize("theory, rate", [("euler-bernoulli", 4), ("rayleigh", 4), ("timoshenko", 2)])
def test_mesh_convergence_rate(theory, rate):
    """Cubic Hermite (EB, Rayleigh) elements with consistent mass converge as h^4 in frequency.
    The Timoshenko element's interpolation depends on Phi = 12 E I / (kappa G A L_e^2), which
    grows as the elements shrink, so its shape functions tend to shear-dominated ones and the
    frequency error falls as h^2 (ROSS's element, the same matrices, shows the same: see
    docs/fe_model.md). Halving h divides the error by 2^rate."""
    exact = _exact_simply_supported(3, theory)
    errors = [abs(_natural(_beam(n, theory), 3) - exact) / exact for n in (8, 16, 32)]
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    for r in ratios:
        assert r == pytest.approx(2**rate, rel=0.12)


def test_cantilever_with_tip_mass():
    """A massless cantilever with a tip mass m: w = sqrt(3 E I / (m L^3)). The clamp is a very
    stiff 0.1 m segment on two very stiff bearings."""
    clamp = Segment("clamp", 0.1, RI, RO, 1e22, NU, 1e-12, 1)
    beam = Segment("beam", 1.2, RI, RO, E, NU, 1e-12, 8)
    m = 50.0
    model = _beam(0, "euler-bernoulli", segments=(clamp, beam), disk=(m, 1e-12, 1e-12), disk_station=2)
    model = replace(model, bearings=(Bearing("a", 0, 1e18), Bearing("b", 1, 1e18)))
    expected = np.sqrt(3 * E * INERTIA / (m * 1.2**3))
    assert _natural(model, 1) == pytest.approx(expected, rel=1e-6)


def test_jeffcott_rotor():
    """A massless shaft, simply supported on springs k_b, central disk m (no tilt by symmetry):
    1/k = L^3/(48 E I) + 1/(2 k_b); w_cr = sqrt(k/m); undamped response r = eps w^2/(w_cr^2 - w^2)."""
    length, kb, m, eps = 1.0, 5e7, 40.0, 1e-4
    half = Segment("left", length / 2, RI, RO, E, NU, 1e-12, 4), Segment("right", length / 2, RI, RO, E, NU, 1e-12, 4)
    model = _beam(0, "timoshenko", segments=half, k_bearing=kb, disk=(m, 0.2, 0.1), disk_station=1)
    model = replace(model, eccentricity_m=eps)
    k_shaft = 48 * E * INERTIA / length**3
    # Timoshenko shear flexibility of the two halves under the central load: F/2 over each half
    shear = length / (4 * KAPPA * G * AREA)
    k = 1 / (1 / k_shaft + shear + 1 / (2 * kb))
    w_cr = np.sqrt(k / m)
    forward = [c.speed_rad_s for c in analyze_fe("jeffcott", rotor=model, ceiling_rad_s=1e5).critical_speeds
               if c.whirl == "forward"]
    assert forward[0] == pytest.approx(w_cr, rel=1e-9)
    for w in (0.5 * w_cr, 2.0 * w_cr):
        r = analyze_fe("jeffcott", rotor=model, speed_rad_s=w)
        assert r.displacement_m == pytest.approx(eps * w**2 / (w_cr**2 - w**2), rel=1e-9)
        assert r.tilt_rad == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("engine", ["NSA-1HPT", "NSA-2HPT"])
def test_massless_shaft_is_the_thesis_closed_form(nsa_architectures, engine):
    """With the shaft density -> 0 (Euler-Bernoulli elements are exact for a massless beam), the
    FE rotor is the 4-DoF model of the thesis (corrected convention): eq. 116 critical speeds,
    eqs. 119-120 response, eqs. 128-129 bearing loads with F_SB = 0, and eqs. 134-135 mount loads
    with F_SB = 0 on the FE rotor's own arms (its stations: L1 = L2 + overhang and L5 = span - L2
    differ from the thesis's L1, L5 by 1 mm)."""
    arch = nsa_architectures[engine]
    reduced = analyze(arch, "corrected")
    rotor = replace(arch.rotor.with_density_scale(1e-12), theory="euler-bernoulli")
    fe = analyze_fe(arch, rotor=rotor)
    assert fe.critical_speed_rad_s == pytest.approx(reduced.critical_speed_rad_s, rel=1e-8)
    assert fe.backward_critical_speeds_rad_s[0] == pytest.approx(reduced.backward_critical_speed_rad_s, rel=1e-8)
    assert fe.displacement_m == pytest.approx(reduced.displacement_m, rel=1e-8)
    assert fe.tilt_rad == pytest.approx(reduced.tilt_rad, rel=1e-8)
    p = reduced.parameters
    f_dyn = reduced.loads["dynamic"].unbalance_force_N
    front, rear = loads.bearing_loads(f_dyn, reduced.gyroscopic_moment_Nm, 0.0, p.span_m, p.overhang_m)
    # eqs. 128-129 are the reactions on the rotor, -k x
    assert -fe.bearings["front"].spring_force_N == pytest.approx(front, rel=1e-8)
    assert -fe.bearings["rear"].spring_force_N == pytest.approx(rear, rel=1e-8)
    m = p.mounts
    z_t = p.span_m - m.L2_m
    arms = MountGeometry(L1_m=p.span_m + p.overhang_m - z_t, L2_m=m.L2_m, L3_m=m.L3_m, L4_m=m.L4_m, L5_m=z_t,
                         L6_m=z_t + (m.L6_m - m.L5_m), L7_m=m.L7_m, thrust_angle_rad=m.thrust_angle_rad,
                         net_thrust_N=m.net_thrust_N, engine_mass_kg=m.engine_mass_kg,
                         gravity_m_per_s2=m.gravity_m_per_s2)
    front_m, rear_m = loads.mount_loads(f_dyn, reduced.gyroscopic_moment_Nm, 0.0, arms)
    assert fe.mounts["front"].static_N + fe.mounts["front"].rotating_signed_N == pytest.approx(front_m, rel=1e-8)
    assert fe.mounts["rear"].static_N + fe.mounts["rear"].rotating_signed_N == pytest.approx(rear_m, rel=1e-8)


def test_numpy_and_casadi_agree(nsa_architectures):
    """The same functions on CasADi symbols give the numpy matrices and outputs to 1e-12."""
    arch = nsa_architectures["NSA-2HPT"]
    variables = arch.variables("fe")
    x = ca.SX.sym("x", len(variables))
    rotor_sym = apply_design(arch.rotor, variables, {v.name: x[i] for i, v in enumerate(variables)})
    base = [float(v.get(arch.rotor)) for v in variables]
    # a design away from the layout, with damping
    values = np.array(base) * np.linspace(0.9, 1.1, len(base)) + np.array(
        [3e4 if v.kind == "damping" else 0.0 for v in variables])
    rotor_num = apply_design(arch.rotor, variables, {v.name: values[i] for i, v in enumerate(variables)})
    mats_sym, mats_num = assemble(rotor_sym), assemble(rotor_num)
    for name in ("K", "M", "P", "C"):
        f = ca.Function("f", [x], [getattr(mats_sym, name)])
        a, b = np.array(f(values)), getattr(mats_num, name)
        assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b))
    w = 300.0
    q = response.solve_response(rotor_num, mats_num, w)
    sym_b = response.bearing_outputs(rotor_sym, mats_sym, w, q.real, q.imag)
    num_b = response.bearing_outputs(rotor_num, mats_num, w, q.real, q.imag)
    sym_m = response.mount_outputs(rotor_sym, sym_b)
    num_m = response.mount_outputs(rotor_num, num_b)
    sym_s = response.stress_outputs(rotor_sym, mats_sym, w, q.real, q.imag)
    num_s = response.stress_outputs(rotor_num, mats_num, w, q.real, q.imag)
    pairs = [(sym_b[b][k], num_b[b][k]) for b in num_b for k in num_b[b]]
    pairs += [(sym_m[m][k], num_m[m][k]) for m in num_m for k in num_m[m]]
    pairs += [(s[5], n[5]) for s, n in zip(sym_s, num_s)] + [(s[3], n[3]) for s, n in zip(sym_s, num_s)]
    pairs.append((rotor_sym.shaft_mass_kg(), rotor_num.shaft_mass_kg()))
    f = ca.Function("f", [x], [ca.vertcat(*[p[0] for p in pairs])])
    got = np.array(f(values)).ravel()
    want = np.array([float(p[1]) for p in pairs])
    assert np.allclose(got, want, rtol=1e-12, atol=1e-12 * np.max(np.abs(want)))


def test_three_bearing_layout_balances(repo_root):
    """NSA-1HPT-3B: the bearing reactions balance the unbalance and the rotor's inertia loads
    (force and moment about z = 0), and the mounts balance the bearing forces, the weight and
    the thrust-link load (eq. 130 generalised)."""
    arch = load_architecture(repo_root / "architectures" / "nsa_1hpt_3brg.toml")
    assert not arch.has_reduced_model
    assert arch.rotor.bearing_names == ("lpt", "rear", "front")
    rotor = replace(arch.rotor, bearings=tuple(replace(b, damping_Ns_per_m=2e4) for b in arch.rotor.bearings))
    r = analyze_fe(arch, rotor=rotor)
    mats = assemble(rotor)
    w = r.operating_speed_rad_s
    q = r.response_vector
    z = rotor.node_z()
    translation = np.zeros(rotor.dof_count)
    translation[0::2] = 1.0
    rotation = np.zeros(rotor.dof_count)
    rotation[0::2], rotation[1::2] = z, 1.0
    inertia = w**2 * ((mats.M - mats.P) @ q) - 1j * w * (0 * mats.C @ q)   # D'Alembert loads on the rotor
    unbalance = np.zeros(rotor.dof_count, dtype=complex)
    unbalance[mats.fan_dof] = rotor.fan.mass_kg * rotor.eccentricity_m * w**2
    z_st = rotor.station_z()
    bearing_force = {b.name: (b.stiffness_N_per_m + 1j * w * b.damping_Ns_per_m) * q[mats.bearing_dofs[b.name]]
                     for b in rotor.bearings}
    force = translation @ (unbalance + inertia) - sum(bearing_force.values())
    moment = rotation @ (unbalance + inertia) - sum(f * z_st[b.station] for b, f in
                                                     zip(rotor.bearings, bearing_force.values()))
    scale = abs(unbalance[mats.fan_dof])
    assert abs(force) <= 1e-9 * scale
    assert abs(moment) <= 1e-9 * scale * z[-1]
    # mounts: rotating reactions balance the bearing forces on the casing
    b_out = response.bearing_outputs(rotor, mats, w, q.real, q.imag)
    m_out = response.mount_outputs(rotor, b_out)
    total = sum(bearing_force.values())
    rot = sum(m_out[k]["rotating_re"] + 1j * m_out[k]["rotating_im"] for k in ("front", "rear"))
    assert abs(rot + total) <= 1e-9 * abs(total)
    g = rotor.mounts
    vertical = m_out["front"]["static"] + m_out["rear"]["static"] + g.net_thrust_N * np.tan(g.thrust_angle_rad)
    assert vertical == pytest.approx(g.engine_mass_kg * g.gravity_m_per_s2, rel=1e-12)
    # each bearing and segment is reported by its layout name
    assert set(r.bearings) == {"lpt", "rear", "front"}
    assert set(r.stress) == {"lpt_cone", "lpt_shaft", "shaft_a", "fan_shaft", "shaft_b"}
