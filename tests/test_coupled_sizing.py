"""Sizing on the coupled engine (issue 19 item 4): the rotor on its casing, mounts and pylon in the
complex form (:mod:`sizer.model.fe.casing`), the mount stiffnesses as design variables.

References:

* the real-coordinate model of the same structure (:func:`sizer.model.fe.structure.coupled_system`,
  itself checked against ROSS in tests/test_fe_real_ross.py): on isotropic input the two forms are
  the same equations, so criticals, bearing forces, mount spring forces and the fan's orbit relative
  to the casing agree to round-off (1e-9 asked);
* the free-body limit: infinitely stiff mounts (1e15 N/m) and a massless casing give the rigid
  ground's bearing forces and the casing free body's rotating mount loads (thesis eqs. 130-135) to
  1e-6;
* the layouts' own reasoning: architectures/coupled/nsa_2hpt_on_pylon.toml chose its mount
  stiffnesses so that the engine's two lowest modes at rest, rotor aboard, are 6.0 and 12.0 Hz
  (37.70 and 75.40 rad/s);
* the sized optimum: IPOPT converged, the verification passed, the real-coordinate model agrees
  (1e-6), the engine modes stay below the windmill band by the set's separation, and the rows the
  rotor owns (its first critical's fraction of redline, its damping) read the rotor's mode, not an
  engine mode.
"""

from __future__ import annotations

import contextlib
import io
import json
from dataclasses import replace

import numpy as np
import pytest

from sizer import cli, load_architecture
from sizer.analysis.coupled_verify import real_model_check
from sizer.constraints import load_constraints
from sizer.design import apply_design, kind_of
from sizer.model.fe import response as fe_response
from sizer.model.fe.casing import CasingMount, engine_modes_first
from sizer.model.fe.modes import critical_speeds, synchronous_eigenpairs
from sizer.model.fe.rotor import assemble
from sizer.quantities import point_values
from sizer.sizing import size

ON_PYLON_2 = "architectures/coupled/nsa_2hpt_on_pylon.toml"
ON_PYLON_1 = "architectures/coupled/nsa_1hpt_on_pylon.toml"
RIGID_2 = "architectures/nsa_2hpt.toml"
BASELINE = "constraints/baseline.toml"


def run_main(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(argv)
    return rc, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("layout", [ON_PYLON_1, ON_PYLON_2])
def test_the_complex_form_is_the_real_model_on_isotropic_input(repo_root, layout):
    arch = load_architecture(repo_root / layout).on_structure()
    check = real_model_check(arch, arch.rotor)
    assert check["largest_relative_difference"] < 1e-9
    assert check["agrees"]
    assert set(check["values"]) == {"bearing_front_N", "bearing_rear_N", "mount_front_N", "mount_rear_N",
                                    "fan_orbit_m"}


def test_criticals_of_the_complex_form_are_the_real_models(repo_root):
    from sizer.analysis.structure import real_system, synchronous_criticals

    rigid = load_architecture(repo_root / ON_PYLON_2)
    coupled = rigid.on_structure()
    mats = assemble(coupled.rotor)
    cplx = critical_speeds(mats.K, mats.M, mats.P, mats.fan_dof, 600.0)
    real = synchronous_criticals(real_system(rigid), 600.0)
    assert [c.whirl for c in cplx] == [m.whirl for m in real]
    np.testing.assert_allclose([c.speed_rad_s for c in cplx], [m.spin_rad_s for m in real], rtol=1e-9)


def test_engine_modes_at_rest_are_the_layouts_6_and_12_hz(repo_root):
    """The file's reasoning: mounts chosen for 6.0 and 12.0 Hz at rest (no spin: P = 0), rotor aboard."""
    mats = assemble(load_architecture(repo_root / ON_PYLON_2).on_structure().rotor)
    w2, modes = synchronous_eigenpairs(mats.K, mats.M, 0.0 * mats.P, "forward")
    np.testing.assert_allclose(np.sqrt(w2[:2]) / (2 * np.pi), [6.0, 12.0], rtol=5e-3)
    # both are engine modes (most kinetic energy in the casing), the third is the rotor's
    assert engine_modes_first(mats, modes) == 2


def test_free_body_limit(repo_root):
    """Mounts 1e15 N/m and a massless casing: the coupled bearing forces are rigid ground's and the
    mounts' spring forces the free body's rotating loads (the static part is the free body's in both)."""
    arch = load_architecture(repo_root / ON_PYLON_2).on_structure()
    c = arch.rotor.casing
    stiff = replace(arch.rotor, casing=replace(c, mass_kg=0.0, transverse_inertia_kg_m2=0.0,
                                               mounts=tuple(replace(m, stiffness_N_per_m=1e15, damping_Ns_per_m=0.0)
                                                            for m in c.mounts)))
    rigid = replace(arch.rotor, casing=None)
    for w in (120.0, float(rigid.operating_speed_rad_s)):
        out = {}
        for rotor in (stiff, rigid):
            mats = assemble(rotor)
            q = fe_response.solve_response(rotor, mats, w)
            b = fe_response.bearing_outputs(rotor, mats, w, q.real, q.imag)
            out[rotor.casing is None] = (b, fe_response.mount_outputs(rotor, b, w, q.real, q.imag))
        (b_c, m_c), (b_r, m_r) = out[False], out[True]
        for n in b_r:
            assert np.sqrt(b_c[n]["force_sq"]) == pytest.approx(np.sqrt(b_r[n]["force_sq"]), rel=1e-6)
        for n in ("front", "rear"):
            assert np.sqrt(m_c[n]["rotating_sq"]) == pytest.approx(np.sqrt(m_r[n]["rotating_sq"]), rel=1e-6)
            assert m_c[n]["static"] == m_r[n]["static"]


def test_mount_stiffness_is_a_design_variable_of_the_coupled_layout(repo_root, tmp_path):
    rigid = load_architecture(repo_root / ON_PYLON_2)
    coupled = rigid.on_structure()
    names = [v.name for v in coupled.variables("fe")]
    assert names[-2:] == ["mount_front_stiffness_N_per_m", "mount_rear_stiffness_N_per_m"]
    assert "mount_front_stiffness_N_per_m" not in [v.name for v in rigid.variables("fe")]
    assert kind_of("mount_front_stiffness_N_per_m").name == "mount_stiffness"
    v = {x.name: x for x in coupled.variables("fe")}["mount_rear_stiffness_N_per_m"]
    assert v.get(coupled.rotor) == 3.64e6
    # default bounds half to twice the layout's (relative)
    assert (v.bounds.lower, v.bounds.upper, v.bounds.relative) == (0.5, 2.0, True)
    sized = apply_design(coupled.rotor, coupled.variables("fe"), {"mount_rear_stiffness_N_per_m": 5e6})
    assert sized.casing.mount("rear").stiffness_N_per_m == 5e6
    assert sized.casing.mount("front").stiffness_N_per_m == 4.51e6
    tree = coupled.design_tree({"mount_rear_stiffness_N_per_m": 5e6})
    assert tree["structure"]["mount"]["rear"]["stiffness_N_per_m"] == 5e6
    assert isinstance(coupled.rotor.casing.mounts[0], CasingMount)
    assert not coupled.has_reduced_model and rigid.has_reduced_model


@pytest.fixture(scope="module")
def sized(repo_root):
    arch = load_architecture(repo_root / ON_PYLON_2).on_structure()
    cons = load_constraints(repo_root / BASELINE)
    return arch, cons, size(arch, cons, starts=1)


def test_the_coupled_optimum_is_verified_and_holds_in_the_real_model(sized):
    arch, _, result = sized
    assert result.status == "optimal" and result.optimal
    assert result.solver["return_status"] == "Solve_Succeeded"
    assert result.verification["passed"]
    design = {k: v for k, v in result.design.items() if k in {x.name for x in arch.variables("fe")}}
    rotor = apply_design(arch.rotor, arch.variables("fe"), design)
    check = real_model_check(arch, rotor)
    assert check["largest_relative_difference"] < 1e-6
    rows = {(c.limit_key, c.load_case): c for c in result.constraints}
    # the sizing's verified redline rows are the real model's values (the redline is the check's first speed)
    for key in ("bearing_front_N", "bearing_rear_N"):
        assert rows[(f"limits.{key}", "dynamic")].value <= check["values"][key]["real"] * (1 + 1e-6)
    # every mount's bound: half to twice the layout's
    for name, layout in (("front", 4.51e6), ("rear", 3.64e6)):
        k = result.design[f"mount_{name}_stiffness_N_per_m"]
        assert 0.5 * layout * (1 - 1e-6) <= k <= 2.0 * layout * (1 + 1e-6)


def test_engine_modes_are_held_clear_of_the_band_and_the_rotor_rows_read_the_rotor(sized):
    arch, cons, result = sized
    by_name = {c.name: c for c in result.constraints}
    sep = cons.critical_speed["windmill_separation"]
    band = arch.windmill_band_rad_s
    # the branch: two engine modes below the band, the rotor's first above it
    below, above = by_name["windmill_separation_below (forward 2)"], by_name["windmill_separation_above (forward 3)"]
    assert below.value >= sep - 1e-6 and above.value >= sep - 1e-6
    rotor = apply_design(arch.rotor, arch.variables("fe"),
                         {k: v for k, v in result.design.items() if k in {x.name for x in arch.variables("fe")}})
    mats = assemble(rotor)
    w2, modes = synchronous_eigenpairs(mats.K, mats.M, mats.P, "forward")
    w = np.sqrt(w2)
    assert engine_modes_first(mats, modes) == 2
    # forward 2 (an engine mode) 1 - w / 90 >= 15 %, forward 3 (the rotor) w / 150 - 1 >= 15 %
    assert 1 - w[1] / band[0] == pytest.approx(below.value, abs=1e-6)
    assert w[2] / band[1] - 1 == pytest.approx(above.value, abs=1e-6)
    omega = float(rotor.operating_speed_rad_s)
    assert by_name["critical_speed_fraction"].value == pytest.approx(w[2] / omega, rel=1e-6)
    assert "damping_ratio (forward 3)" in by_name


def test_cli_sizes_a_layout_with_a_structure_on_the_coupled_engine(repo_root):
    rc, out, err = run_main(["size", str(repo_root / ON_PYLON_2), "-c", str(repo_root / BASELINE), "--starts", "1",
                             "--json", "--quiet"])
    assert rc == 0, err
    data = json.loads(out)
    check = data["coupled_check"]
    assert check["engine"] == "coupled" and check["misses"] == []
    assert check["optimum"]["real_model"]["agrees"]
    table = check["optimum"]["rigid_ground"]["redline"]
    # on the coupled engine the redline mount load is a small part of the free body's (the casing is isolated)
    assert table["mount_front_N"]["ratio"] < 0.2
    assert "mount_front_stiffness_N_per_m" in data["design"]


def test_engine_flag_rejects_coupled_without_a_structure(repo_root):
    rc, out, err = run_main(["size", str(repo_root / RIGID_2), "-c", str(repo_root / BASELINE), "--engine", "coupled"])
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and "--engine" in err and "[structure]" in err
    assert "Traceback" not in err


def test_trade_sizes_a_layout_with_a_structure_both_ways(repo_root, tmp_path):
    """``sizer trade`` on a coupled layout: the rigid-ground case beside the coupled one, each load row of
    both, and the engine mode that explains the mounts (redline 6-7 x the highest engine mode: isolated)."""
    out = tmp_path / "t.xlsx"
    rc, text, err = run_main(["trade", str(repo_root / ON_PYLON_2), "-c", str(repo_root / BASELINE), "-o", str(out),
                              "--no-reduced", "--starts", "1", "--json", "--quiet"])
    assert rc == 0, err
    data = json.loads(text)
    assert [c["architecture"] for c in data["cases"]] == ["NSA-2HPT on pylon (rigid ground)", "NSA-2HPT on pylon"]
    (pair,) = data["rigid_and_coupled"]
    assert pair["status"] == {"rigid_ground": "optimal", "coupled": "optimal"}
    rows = pair["rows"]
    for key in ("mount_front_N (dynamic)", "mount_rear_N (windmill)", "bearing_front_N (dynamic)"):
        r = rows[key]
        assert r["ratio"] == pytest.approx(r["coupled"] / r["rigid_ground"], rel=1e-12)
    # each case's value is its own sizing's verified row
    rigid_rows = {c["name"]: c["value"] for c in data["cases"][0]["constraints"]}
    assert rows["mount_front_N (dynamic)"]["rigid_ground"] == pytest.approx(rigid_rows["mount_front_N (dynamic)"])
    redline = next(w for w in pair["why"] if w["case"] == "redline")
    omega = 448.9336
    assert redline["transmissibility"] == pytest.approx(1 / ((omega / redline["mode_rad_s"]) ** 2 - 1), rel=1e-12)
    assert omega / redline["mode_rad_s"] > 5
    from openpyxl import load_workbook

    ws = load_workbook(out)["Rigid vs coupled"]
    cells = {ws.cell(row=r, column=1).value: (ws.cell(row=r, column=3).value, ws.cell(row=r, column=4).value)
             for r in range(1, ws.max_row + 1)}
    rigid_kN, coupled_kN = cells["mount_front_N (dynamic)"]
    assert rigid_kN == pytest.approx(rows["mount_front_N (dynamic)"]["rigid_ground"] / 1e3, rel=1e-9)
    assert coupled_kN == pytest.approx(rows["mount_front_N (dynamic)"]["coupled"] / 1e3, rel=1e-9)


def test_the_readme_paste_is_the_programs(repo_root):
    """README "Sizing on the coupled engine" pastes the block of this run; the two models' relative
    differences are round-off (their digits vary between runs) and are compared as numbers below 1e-9."""
    import re

    from sizer.reports.text_coupled import coupled_check_report

    rc, out, err = run_main(["size", str(repo_root / ON_PYLON_2), "-c", str(repo_root / BASELINE), "--json",
                             "--quiet"])
    assert rc == 0, err
    readme = (repo_root / "README.md").read_text(encoding="utf-8")
    m = re.search(r"the end of the output:\n\n```\n(Coupled engine check \(the sizing ran.*?)\n```", readme, re.S)
    assert m, "the pasted coupled sizing check is gone from the README"
    number = r"\d\.\de-\d\d"
    printed = coupled_check_report(json.loads(out)["coupled_check"])
    for text in (m.group(1), printed):
        assert all(float(x) < 1e-9 for x in re.findall(number, text))
    assert re.sub(number, "X", m.group(1)) == re.sub(number, "X", printed)


def test_coupled_transient_settles_onto_the_coupled_steady_response(repo_root):
    """The event on the coupled engine (the casing's coordinates in the reduced basis): heavily damped
    bearings (5e5 N s/m) and the file's 2 % mounts, 12 s at redline with the blade released over 2 s
    (as tests/test_transient.py on rigid ground): every output, mount spring loads and the fan orbit
    relative to the casing included, ends on the coupled steady-state amplitude to 1e-4."""
    from sizer.transient import simulate
    from sizer.transient.event import SpeedProfile, TransientEvent
    from sizer.transient.simulation import steady_state, with_damping

    arch = load_architecture(repo_root / ON_PYLON_2).on_structure()
    rotor = with_damping(arch.rotor, 5e5)
    redline = float(rotor.operating_speed_rad_s)
    event = TransientEvent(SpeedProfile("constant", redline, redline), 12.0, 2.0, fuse=False)
    sim = simulate(arch, rotor=rotor, event=event, check_convergence=False)
    steady = steady_state(rotor, redline)
    mats = assemble(rotor)
    q = fe_response.solve_response(rotor, mats, redline)
    amp = fe_response.response_amplitudes(rotor, mats, np.array([redline]), values=point_values())
    # the steady reference is the coupled one: the mounts' spring loads, the relative fan orbit
    assert steady["mount_front_N"] == pytest.approx(float(amp["mount_front_N"][0]), rel=1e-12)
    assert steady["fan_orbit_m"] == pytest.approx(float(amp["fan_orbit_m"][0]), rel=1e-12)
    assert steady["fan_orbit_m"] != pytest.approx(abs(q[mats.fan_dof]), rel=1e-3)
    last = sim.history["t_s"] >= 11.8
    for key in ("fan_orbit_m", "bearing_front_N", "bearing_rear_N", "mount_front_N", "mount_rear_N"):
        values = sim.history[key][last]
        assert np.max(np.abs(values / steady[key] - 1.0)) < 1e-4, key


HOUSING = """
[structure.bearing.rear]
housing_stiffness_N_per_m = 3.0e8
housing_damping_Ns_per_m = 2.0e3
housing_mass_kg = {mass}
"""


def _with_housing(repo_root, tmp_path, mass="40.0"):
    path = tmp_path / "housing.toml"
    path.write_text((repo_root / ON_PYLON_2).read_text(encoding="utf-8") + HOUSING.format(mass=mass),
                    encoding="utf-8")
    return path


def test_a_housing_in_series_is_sized_and_holds_in_the_real_model(repo_root, tmp_path):
    """A 40 kg rear housing of 3e8 N/m in series: its node joins the complex form, the real model (its
    housing node and spring, tests/test_fe_real*.py) agrees to 1e-9, and its stiffness is a design
    variable, half to twice the layout's; the optimum is verified and agrees too."""
    arch = load_architecture(_with_housing(repo_root, tmp_path)).on_structure()
    names = [v.name for v in arch.variables("fe")]
    assert names[-1] == "housing_rear_stiffness_N_per_m"
    assert arch.rotor.dof_count == arch.rotor.rotor_dof_count + 3
    assert real_model_check(arch, arch.rotor)["largest_relative_difference"] < 1e-9
    result = size(arch, load_constraints(repo_root / BASELINE), starts=1)
    assert result.optimal and result.verification["passed"]
    k = result.design["housing_rear_stiffness_N_per_m"]
    assert 1.5e8 * (1 - 1e-6) <= k <= 6e8 * (1 + 1e-6)
    rotor = apply_design(arch.rotor, arch.variables("fe"), {n: result.design[n] for n in names})
    assert rotor.casing.housing("rear").stiffness_N_per_m == k
    assert real_model_check(arch, rotor)["largest_relative_difference"] < 1e-6
    tree = arch.design_tree({"housing_rear_stiffness_N_per_m": k})
    assert tree["structure"]["bearing"]["rear"]["housing_stiffness_N_per_m"] == k


def test_a_massless_housing_is_one_line_naming_it(repo_root, tmp_path):
    path = _with_housing(repo_root, tmp_path, mass="0.0")
    rc, out, err = run_main(["size", str(path), "-c", str(repo_root / BASELINE), "--engine", "coupled"])
    assert rc == 2 and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert "structure.bearing.rear" in err and "massless" in err and "--engine rigid" in err


def test_a_beam_casing_is_one_line_and_the_trade_sizes_it_on_rigid_ground(repo_root, tmp_path):
    beam = repo_root / "architectures/coupled/nsa_1hpt_beam_casing.toml"
    rc, out, err = run_main(["size", str(beam), "-c", str(repo_root / BASELINE), "--engine", "coupled"])
    assert rc == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "beam segments" in err and "--engine rigid" in err
    # without --engine: the event on rigid ground, one note saying why
    rc, out, err = run_main(["transient", str(beam), "-c", str(repo_root / BASELINE), "--json"])
    assert rc == 0, err
    assert err.count("note:") == 1 and "on rigid ground (structure.casing is beam segments" in err
    rc, out, err = run_main(["trade", str(beam), "-c", str(repo_root / BASELINE), "-o", str(tmp_path / "t.xlsx"),
                             "--no-reduced", "--starts", "1", "--json", "--quiet"])
    assert rc == 0, err
    data = json.loads(out)
    assert [c["architecture"] for c in data["cases"]] == ["NSA-1HPT on pylon, beam casing"]
    assert data["cases"][0]["coupled_check"]["engine"] == "rigid"
    assert "rigid_and_coupled" not in data
    assert "sizer trade: note:" in err and "beam segments" in err


def test_the_rotors_damped_critical_is_tracked_on_the_coupled_engine(repo_root):
    """The layout's rotor mode (forward 3, damped only by the 2 % mounts) continues from its undamped
    mode to the mounts' full damping (Newton's steps stall at round-off on this badly conditioned
    system: that is convergence, not a lost path) and is the eigenpair the sizing's damping row reads."""
    from sizer.analysis.fe import analyze_fe
    from sizer.sizing.fe_problem import EvalSpec, evaluate_design, solve_parameters

    arch = load_architecture(repo_root / ON_PYLON_2).on_structure()
    an = analyze_fe(arch)
    d = next(x for x in an.damped_criticals if x.whirl == "forward" and x.index == 3)
    assert d.status == "tracked" and d.speed_rad_s == pytest.approx(191.13, abs=0.01)
    params = solve_parameters(arch, load_constraints(repo_root / BASELINE), None)
    state = evaluate_design(arch, arch.variables("fe"), {}, params, spec=EvalSpec((), 1, 2))
    lam = state.damped_mode[0]
    # two solvers (continuation + Newton; the state-space eigen-solve) on a system with cond ~ 4e10: 1e-5
    assert d.damping_ratio == pytest.approx(-lam.real / abs(lam), rel=1e-5)
    assert 1e-4 < d.damping_ratio < 1e-3


def test_one_set_bounds_the_mounts_and_serves_both_engines(repo_root, tmp_path):
    """A set with [design.mount_front_stiffness_N_per_m] sizes the coupled engine within those bounds and
    serves the same layout on rigid ground (where the mounts are not variables) and so the trade's two
    cases; on a layout without a [structure] the key is an error naming why."""
    cons = tmp_path / "mounts.toml"
    cons.write_text((repo_root / BASELINE).read_text(encoding="utf-8")
                    + "\n[design.mount_front_stiffness_N_per_m]\nlower = 3e6\nupper = 6e6\n", encoding="utf-8")
    rc, out, err = run_main(["size", str(repo_root / ON_PYLON_2), "-c", str(cons), "--starts", "1", "--json",
                             "--quiet"])
    assert rc == 0, err
    k = json.loads(out)["design"]["mount_front_stiffness_N_per_m"]
    assert 3e6 * (1 - 1e-6) <= k <= 6e6 * (1 + 1e-6)
    rc, out, err = run_main(["size", str(repo_root / ON_PYLON_2), "-c", str(cons), "--starts", "1", "--json",
                             "--quiet", "--engine", "rigid"])
    assert rc == 0, err
    assert "mount_front_stiffness_N_per_m" not in json.loads(out)["design"]
    rc, out, err = run_main(["size", str(repo_root / RIGID_2), "-c", str(cons)])
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert "design.mount_front_stiffness_N_per_m" in err and "coupled engine only" in err
