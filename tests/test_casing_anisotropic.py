"""The engine casing with anisotropic and cross-coupled supports in the forward/backward complex form
(:mod:`sizer.model.fe.casing_fb`).

References:

* the real-coordinate model of the same structure (:func:`sizer.analysis.structure.real_system`, four
  real DOFs a node, itself checked against ROSS's anisotropic and cross-coupled rotors in
  tests/test_fe_real_ross.py): the two forms are one equation under a linear change of unknowns
  (z_f = (X + i Y)/2, z_b = (X - i Y)/2 of the real phasors X, Y), so the undamped synchronous
  criticals, each bearing's and mount's force ellipse, the journals' orbits and the fan's orbit
  relative to the casing agree to round-off (1e-9 asked);
* on isotropic input the forward/backward form is the complex form and a zero second half (1e-12):
  its B parts vanish and the two halves decouple;
* the NLP's CasADi assembly is the numpy one, and its smoothed peak (PEAK_FLOOR) overstates the exact
  |f_f| + |f_b| by at most 2 sqrt(PEAK_FLOOR).
"""

from __future__ import annotations

import tomllib
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from sizer import load_architecture
from sizer.analysis.coupled_verify import real_model_check
from sizer.analysis.structure import real_system, synchronous_criticals
from sizer.design import apply_design
from sizer.inputs.coupled import NotIsotropic, engine_casing, engine_casing_any
from sizer.model.fe import casing_fb
from sizer.model.fe import response as fe_response
from sizer.model.fe.modes import synchronous_eigenpairs
from sizer.model.fe.real import Ellipse, unbalance_response
from sizer.model.fe.rotor import assemble
from toml_writer import dumps

ON_PYLON_2 = "architectures/coupled/nsa_2hpt_on_pylon.toml"
REDLINE = 448.9336
SPEEDS = (40.0, 100.0, 150.0, REDLINE)


def _layout(tmp_path, repo_root, cross=False, pylon=True, housing=False) -> str:
    """NSA-2HPT on its pylon with the front mount twice as stiff vertically as laterally (and 1.5 x
    its damper), the rear bearing 0.9 / 1.1 x its stiffness in x / y with a damper per direction, and a
    pylon spring-mass stiffer vertically (test fixture, illustrative); ``cross``: the rear bearing
    cross-coupled, kxy = kyx = 0.2 k (a symmetric cross term: the pencil stays Hermitian, its roots real)."""
    with open(repo_root / ON_PYLON_2, "rb") as f:
        tree = tomllib.load(f)
    front = tree["structure"]["mount"]["front"]
    k, c = front.pop("stiffness_N_per_m"), front.pop("damping_Ns_per_m")
    front.update(kxx=k, kyy=2 * k, cxx=c, cyy=1.5 * c)
    b = tree["bearings"]
    kr = b.pop("rear_stiffness_N_per_m")
    b.update(rear_kxx=0.9 * kr, rear_kyy=1.1 * kr, rear_cxx=2e3, rear_cyy=3e3)
    if cross:
        b.update(rear_kxy=0.2 * kr, rear_kyx=0.2 * kr)
    if pylon:
        tree["structure"]["pylon"] = {"mass_kg": 800.0, "kxx": 3e7, "kyy": 5e7, "cxx": 1e4, "cyy": 2e4}
    if housing:         # a 40 kg front housing in series, stiffer vertically
        tree["structure"]["bearing"] = {"front": {"housing_kxx": 3e8, "housing_kyy": 4.5e8, "housing_cxx": 2e3,
                                                  "housing_cyy": 3e3, "housing_mass_kg": 40.0}}
    path = tmp_path / "layout.toml"
    path.write_text(dumps(tree))
    return str(path)


def _both(path, cross):
    arch = load_architecture(path)
    build = engine_casing_any if cross else engine_casing
    rotor = replace(arch.rotor, casing=build(arch.structure, dict(arch.bearing_coefficients)))
    return arch, rotor, assemble(rotor), real_system(arch, arch.rotor)


def _rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


@pytest.mark.parametrize("cross", [False, True], ids=["per-direction", "cross-coupled"])
def test_criticals_are_the_real_models(tmp_path, repo_root, cross):
    arch, rotor, mats, system = _both(_layout(tmp_path, repo_root, cross), cross)
    assert rotor.forward_backward and rotor.dof_count == 2 * casing_fb.half_dofs(rotor)
    real = synchronous_criticals(system, 1000.0)
    fb = casing_fb.synchronous_criticals(mats, 1000.0)
    assert len(real) == len(fb) >= 8
    for m, (w, _, share) in zip(real, fb):
        assert _rel(w, m.spin_rad_s) < 1e-9
        # the whirl: the forward half's share of the kinetic energy (the real model's forward circles')
        if m.whirl != "planar":
            assert (share > 0.5) == (m.whirl == "forward")
    if not cross:       # the symmetric pencil of the NLP gives the same roots
        w2, _ = synchronous_eigenpairs(mats.K, mats.M, mats.P, "forward")
        assert np.sqrt(w2[:len(fb)]) == pytest.approx([w for w, _, _ in fb], rel=1e-9)


@pytest.mark.parametrize("cross", [False, True], ids=["per-direction", "cross-coupled"])
def test_forces_and_orbits_are_the_real_models(tmp_path, repo_root, cross):
    arch, rotor, mats, system = _both(_layout(tmp_path, repo_root, cross), cross)
    first = system.bodies["casing"].start
    arm = float(arch.rotor.station_z()[arch.rotor.fan.station]) - float(arch.structure.casing(arch.rotor).cg_z_m)
    worst = 0.0
    for w in SPEEDS:
        real = unbalance_response(system, w, arch.rotor)
        q = fe_response.solve_response(rotor, mats, w)
        out = fe_response.point_outputs(rotor, mats, w, q.real, q.imag)
        for c in system.connections_of("bearing"):
            mine = out["bearings"][c.name]
            force, orbit = real.force(c.name, "bearing"), real.deflection(c.name, "bearing")
            worst = max(worst, _rel(mine["force_re"], force.major), _rel(mine["force_minor"], force.minor),
                        _rel(mine["deflection_re"], orbit.major), _rel(mine["deflection_minor"], orbit.minor))
            assert mine["force_im"] == 0.0 and mine["force_sq"] == pytest.approx(force.major**2, rel=1e-9)
            # whirl of the journal's orbit: forward when the forward circle is the larger
            assert (mine["deflection_forward_sq"] > mine["deflection_backward_sq"]) == (orbit.whirl == "forward")
        for c in system.connections_of("mount"):
            worst = max(worst, _rel(out["mounts"][c.name]["rotating_re"], real.force(c.name, "mount").major),
                        _rel(out["mounts"][c.name]["rotating_minor"], real.force(c.name, "mount").minor))
        a, fan = real.amplitude, real.fan_orbit
        relative = Ellipse(fan.x - (a[first] + arm * a[first + 3]), fan.y - (a[first + 1] - arm * a[first + 2]))
        worst = max(worst, _rel(out["fan"][0], relative.major))
        assert out["fan"][1] == 0.0
    assert worst < 1e-9
    # the anisotropy matters: the backward circles are not small (the test would pass on a wrong zero)
    b = out["mounts"]["front"]
    assert b["rotating_backward_sq"] > 1e-3 * b["rotating_forward_sq"]


def test_isotropic_input_is_the_complex_form(tmp_path, repo_root):
    """A mount given per direction with kyy = kxx makes the system forward/backward by structure, with
    every B zero: its first half is the complex form's response, its second zero, and its criticals are
    the complex form's forward and backward ones together."""
    arch = load_architecture(repo_root / ON_PYLON_2).on_structure()
    iso = arch.rotor
    m = iso.casing.mounts[0]
    fb = replace(iso, casing=replace(iso.casing, mounts=(replace(m, stiffness_y_N_per_m=m.stiffness_N_per_m,
                                                                 damping_y_Ns_per_m=m.damping_Ns_per_m),)
                                     + iso.casing.mounts[1:]))
    assert fb.forward_backward and not iso.forward_backward
    mi, mf = assemble(iso), assemble(fb)
    n = iso.dof_count
    for w in SPEEDS:
        qi = fe_response.solve_response(iso, mi, w)
        qf = fe_response.solve_response(fb, mf, w)
        assert np.max(np.abs(qf[:n] - qi)) <= 1e-12 * np.max(np.abs(qi))
        assert np.max(np.abs(qf[n:])) <= 1e-12 * np.max(np.abs(qi))
        # the outputs: a bearing's stretch is the journal less its casing station, a difference of two
        # nearly equal motions, which loses digits in both forms alike (1e-10 of the output)
        oi = fe_response.point_outputs(iso, mi, w, qi.real, qi.imag)
        of = fe_response.point_outputs(fb, mf, w, qf.real, qf.imag)
        for name in iso.bearing_names:
            assert of["bearings"][name]["force_sq"] == pytest.approx(oi["bearings"][name]["force_sq"], rel=1e-10)
        for name in iso.casing.mount_names:
            assert of["mounts"][name]["rotating_sq"] == pytest.approx(oi["mounts"][name]["rotating_sq"], rel=1e-10)
        assert of["fan"][0] ** 2 == pytest.approx(oi["fan"][0] ** 2 + oi["fan"][1] ** 2, rel=1e-10)
    fwd, _ = synchronous_eigenpairs(mi.K, mi.M, mi.P, "forward")
    bwd, _ = synchronous_eigenpairs(mi.K, mi.M, mi.P, "backward")
    both, _ = synchronous_eigenpairs(mf.K, mf.M, mf.P, "forward")
    k = 10
    assert np.sqrt(both[:k]) == pytest.approx(np.sort(np.sqrt(np.concatenate([fwd, bwd])))[:k], rel=1e-12)


def test_the_nlp_assembly_is_the_numpy_one(tmp_path, repo_root):
    """The CasADi matrices of the forward/backward form at the layout's values are numpy's (1e-12); the
    NLP's smoothed peak lies within 2 sqrt(PEAK_FLOOR) above the exact one."""
    arch, rotor, mats, _ = _both(_layout(tmp_path, repo_root), False)
    x = ca.SX.sym("k", 2)
    m = rotor.casing.mounts[0]
    sym = replace(rotor, casing=replace(rotor.casing, mounts=(replace(m, stiffness_N_per_m=x[0],
                                                                      stiffness_y_N_per_m=x[1]),)
                                        + rotor.casing.mounts[1:]))
    smats = assemble(sym)
    at = [m.stiffness_N_per_m, m.stiffness_y_N_per_m]
    for name in ("K", "M", "P", "C"):
        got = np.array(ca.Function("f", [x], [getattr(smats, name)])(at))
        want = np.asarray(getattr(mats, name))
        assert np.max(np.abs(got - want)) <= 1e-12 * np.max(np.abs(want))
    q = fe_response.solve_response(rotor, mats, REDLINE)
    qr, qi = ca.SX.sym("qr", q.size), ca.SX.sym("qi", q.size)
    out = fe_response.point_outputs(sym, smats, REDLINE, qr, qi)
    exact = fe_response.point_outputs(rotor, mats, REDLINE, q.real, q.imag)
    values = ca.Function("v", [x, qr, qi], [out["mounts"]["front"]["rotating_re"], out["bearings"]["rear"]["force_re"],
                                            out["fan"][0]])(at, q.real, q.imag)
    for got, want in zip(values, (exact["mounts"]["front"]["rotating_re"], exact["bearings"]["rear"]["force_re"],
                                  exact["fan"][0])):
        assert 0.0 <= float(got) / want - 1.0 <= 2.0 * np.sqrt(casing_fb.PEAK_FLOOR)


def test_the_sizing_refuses_cross_coupling_and_names_it(tmp_path, repo_root):
    arch = load_architecture(_layout(tmp_path, repo_root, cross=True))
    with pytest.raises(NotIsotropic, match="rotor bearing 'rear' is cross-coupled"):
        engine_casing(arch.structure, dict(arch.bearing_coefficients))


@pytest.mark.parametrize("housing", [False, True], ids=["mounts-bearing-pylon", "with-housing"])
def test_the_real_model_check_takes_supports_per_direction(tmp_path, repo_root, housing):
    """The sizing's re-check (:func:`real_model_check`, redline and 31 band speeds) builds the real model
    with the per-direction mounts, housing and rotor bearing of the complex engine: round-off apart."""
    arch = load_architecture(_layout(tmp_path, repo_root, housing=housing)).on_structure()
    assert arch.rotor.forward_backward
    assert [h.bearing for h in arch.rotor.casing.housings] == (["front"] if housing else [])
    check = real_model_check(arch, arch.rotor)
    assert check["agrees"] and check["largest_relative_difference"] < 1e-9
    names = [v.name for v in arch.variables("fe")]
    assert "mount_front_stiffness_x_N_per_m" in names and "mount_rear_stiffness_N_per_m" in names
    if housing:     # one variable, kxx; kyy keeps its ratio 1.5 to it, in the model and in the file written back
        sized = apply_design(arch.rotor, arch.variables("fe"), {"housing_front_stiffness_N_per_m": 2e8})
        h = sized.casing.housing("front")
        assert (h.stiffness_N_per_m, h.stiffness_y_N_per_m) == pytest.approx((2e8, 3e8), rel=1e-15)
        written = arch.design_tree({"housing_front_stiffness_N_per_m": 2e8})["structure"]["bearing"]["front"]
        assert (written["housing_kxx"], written["housing_kyy"]) == pytest.approx((2e8, 3e8), rel=1e-15)
        assert "housing_stiffness_N_per_m" not in written
