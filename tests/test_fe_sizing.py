"""Sizing on the FE rotor: every optimum holds up in an independent rebuild.

References:
* an independent Timoshenko rotor built in this test suite (tests/fe_rebuild.py: real
  coordinates, textbook element matrices, forward criticals as the poles of the unbalance
  response, the casing free body from the thesis's L1..L7), on a mesh twice the layout's,
  with the shafts' real density. Every bearing-deflection, bearing-load, mount and
  fan-orbit limit a result claims to meet must hold there within 2 %, and every value it
  reports must agree within 3 %;
* the envelope theorem: d objective / d limit (the reported multiplier) equals the central
  difference of re-solved optima, within 2 %;
* an eigenpair of the wrong mode satisfies the NLP's eigen-equations, so only the
  independent check can catch it; it must;
* the dense eigen-solve: no forward critical inside an exclusion band.
"""

from __future__ import annotations

import copy
import json
import tomllib
from dataclasses import replace

import numpy as np
import pytest

from fe_rebuild import Rebuild
from sizer import load_architecture
from sizer.analysis import analyze_fe
from sizer.constraints import constraints_from_dict, load_constraints
from sizer.design import apply_design
from sizer.model.fe import modes as fe_modes
from sizer.model.fe.rotor import assemble
from sizer.sizing import ProblemCache, size
from sizer.sizing import fe_problem, fe_solve

SETS = ("baseline", "min_shaft_mass", "windmill_below")
ENGINES = ("NSA-1HPT", "NSA-2HPT")
#: the one shipped case without a design: NSA-2HPT cannot put its first critical below the band
INFEASIBLE = {("NSA-2HPT", "windmill_below")}


@pytest.fixture(scope="module")
def shipped(repo_root, nsa_architectures):
    """Every shipped layout x set sized once on the FE model (one NLP cache)."""
    cache = ProblemCache()
    out = {}
    for s in SETS:
        cons = load_constraints(repo_root / "constraints" / f"{s}.toml")
        for e in ENGINES:
            # two starts (the layout design and one Halton point) keep the suite within CI's
            # time; what is checked is that each optimum found holds, not that it is global
            out[e, s] = (nsa_architectures[e], cons, size(nsa_architectures[e], cons, starts=2, cache=cache,
                                                          transient=False))
    return out


@pytest.fixture(scope="module")
def trees(layout_paths):
    return {e: tomllib.loads(layout_paths[e].read_text(encoding="utf-8")) for e in ENGINES}


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("cset", SETS)
def test_shipped_cases_are_verified_optima(shipped, engine, cset):
    arch, cons, res = shipped[engine, cset]
    if (engine, cset) in INFEASIBLE:
        assert res.status == "infeasible"
        keys = [m["limit_key"] for m in res.diagnosis["limits_to_move"]]
        assert "critical_speed.windmill_separation" in keys
        return
    assert res.status == "optimal"
    v = res.verification
    assert v["passed"] and not v["failures"]
    assert v["mesh_fine"] == {k: 2 * n for k, n in v["mesh"].items()}
    assert v["mesh_refinement_error"] < 5e-3
    assert all(m["ok"] and m["mac_nlp_vs_dense"] > 0.99 for m in v["modes_checked"])
    assert any(c.active and c.physical for c in res.constraints)     # physics binds, not only bounds
    assert res.objective_value < res.baseline_objective


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("cset", SETS)
def test_optimum_equals_numpy_reevaluation(shipped, engine, cset):
    """The reported values are the FE analysis of the design (same mesh) to 1e-9, and meet their limits."""
    arch, cons, res = shipped[engine, cset]
    if not res.optimal:
        pytest.skip("infeasible case")
    rotor = apply_design(arch.rotor, arch.variables("fe"), res.design)
    a = analyze_fe(arch, rotor=rotor)
    by = {c.name: c for c in res.constraints}
    for name in ("front", "rear"):
        if f"bearing_{name}_deflection_m (dynamic)" in by:
            assert by[f"bearing_{name}_deflection_m (dynamic)"].value == pytest.approx(a.bearings[name].deflection_m,
                                                                                       rel=1e-9)
        assert by[f"bearing_{name}_N (dynamic)"].value == pytest.approx(a.bearings[name].force_N, rel=1e-9)
        assert by[f"mount_{name}_N (dynamic)"].value == pytest.approx(a.mounts[name].peak_N, rel=1e-9)
    assert by["fan_orbit_m"].value == pytest.approx(a.orbit_m, rel=1e-9)
    assert by["critical_speed_fraction"].value == pytest.approx(a.critical_speed_fraction, rel=1e-9)
    assert res.metrics.to_dict() == a.to_dict()
    for c in res.constraints:
        assert c.margin_percent >= -1e-4, c.name


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("cset", SETS)
def test_independent_rebuild_holds_every_claim(shipped, trees, engine, cset):
    """The design rebuilt in tests/fe_rebuild.py (32 + 16 elements, real coordinates)."""
    arch, cons, res = shipped[engine, cset]
    if not res.optimal:
        pytest.skip("infeasible case")
    rb = Rebuild(trees[engine], res.design, 32, 16)
    got = rb.outputs()
    claimed = {c.name.replace(" (dynamic)", ""): c for c in res.constraints}
    for key in ("bearing_front_deflection_m", "bearing_rear_deflection_m", "bearing_front_N", "bearing_rear_N",
                "mount_front_N", "mount_rear_N", "fan_orbit_m"):
        c = claimed[key]
        assert got[key] <= 1.02 * c.limit, (key, got[key], c.limit)       # the claim holds within 2 %
        assert got[key] == pytest.approx(c.value, rel=0.03), key          # the value agrees within 3 %
    for part in ("a", "b"):
        key = f"shaft_{part}_von_mises_Pa"
        c = claimed[key]
        # the constraint uses the over-torque factor; the rebuild's torque is the layout's: compare the moment
        m = res.metrics.stress[f"shaft_{part}"].max_bending_moment_Nm
        assert got[f"shaft_{part}_max_moment_Nm"] == pytest.approx(m, rel=0.03)
        assert c.value <= c.limit * (1 + 1e-6)
    assert got["shaft_mass_kg"] == pytest.approx(res.metrics.shaft_mass_kg, rel=1e-9)
    omega = res.metrics.operating_speed_rad_s
    poles = rb.forward_criticals(2.0 * omega)
    reported = res.metrics.forward_critical_speeds_rad_s
    assert len(poles) == len(reported)
    assert poles == pytest.approx(reported, rel=0.03)
    assert poles[0] / omega <= cons.critical_speed["max_fraction_of_redline"] * 1.02


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("cset", SETS)
def test_windmill_claims_hold_on_a_fine_grid_in_the_rebuild(shipped, trees, engine, cset):
    """Every [limits.windmill] row (the NLP carries the response on a 7-speed grid, moved onto
    each maximum) against the rebuild's damped response on 121 speeds across the band: the
    band's maximum meets its limit within 2 % and equals the reported value within 3 %."""
    arch, cons, res = shipped[engine, cset]
    if not res.optimal:
        pytest.skip("infeasible case")
    lo, hi = cons.critical_speed["windmill_band_rad_s"]
    rb = Rebuild(trees[engine], res.design, 32, 16)
    grid = [rb.outputs(w) for w in np.linspace(lo, hi, 121)]
    rows = [c for c in res.constraints if c.name.endswith(" (windmill)")]
    assert {c.name for c in rows} == {f"{k} (windmill)" for k in cons.data["limits"]["windmill"]}
    for c in rows:
        key = c.name.replace(" (windmill)", "")
        worst = max(g[key] for g in grid)
        assert worst <= 1.02 * c.limit, (key, worst, c.limit)
        assert worst == pytest.approx(c.value, rel=0.03), key


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("cset", SETS)
def test_damping_row_is_the_rebuilds_damped_mode(shipped, trees, engine, cset):
    """The damping-ratio row (a damped eigenpair in the NLP) against the rebuild's real
    state-space eigenvalues at the synchronous spin: the same ratio within 3 %, above the
    set's minimum."""
    arch, cons, res = shipped[engine, cset]
    if not res.optimal:
        pytest.skip("infeasible case")
    (row,) = [c for c in res.constraints if c.name == "damping_ratio (forward 1)"]
    rb = Rebuild(trees[engine], res.design, 32, 16)
    speed, zeta = rb.damped_forward_mode(res.metrics.forward_critical_speeds_rad_s[0])
    assert speed == pytest.approx(res.metrics.forward_critical_speeds_rad_s[0], rel=0.03)
    assert zeta == pytest.approx(row.value, rel=0.03)
    assert zeta >= 0.98 * cons.critical_speed["min_damping_ratio"]


# ------------------------------------------------------------------------------ multipliers
MULTIPLIER_CASES = [("NSA-2HPT", "baseline"), ("NSA-1HPT", "baseline")]


@pytest.mark.parametrize("engine, cset", MULTIPLIER_CASES)
def test_multiplier_is_the_finite_difference(shipped, engine, cset):
    """The active load or strength limit with the largest multiplier, moved by +-0.05 %."""
    arch, cons, res = shipped[engine, cset]
    active = [c for c in res.constraints if c.active and c.multiplier != 0.0
              and c.limit_key.split(".")[0] in ("limits", "strength")]
    assert active
    row = max(active, key=lambda c: abs(c.multiplier * c.limit))
    *path, name = row.limit_key.split(".")
    h = 5e-4 * row.limit      # small enough that the active set stays the same
    values = []
    for sign in (-1, 1):
        data = copy.deepcopy(dict(cons.data))
        table = data
        for part in path:
            table = table[part]
        table[name] = row.limit + sign * h
        moved = constraints_from_dict(data, source="fd", default_name=cons.name)
        r = size(arch, moved, starts=1, warm_start=res, transient=False)     # the same local optimum, moved
        assert r.optimal
        values.append(r.objective_value)
    slope = (values[1] - values[0]) / (2 * h)
    assert row.multiplier == pytest.approx(slope, rel=0.02), row.name


# ------------------------------------------------------------------------------ mode tracking
def _branch_and_nlp(arch, cons):
    params = fe_problem.solve_parameters(arch, cons, None)
    branch = fe_problem.branches_for(arch, cons, params)[0]
    return params, fe_problem.FESizingNLP(arch, cons, branch, False)


def test_wrong_mode_is_caught(repo_root, nsa_architectures):
    """Replace the tracked second forward mode of a verified optimum by the third one of a
    dense solve at the same design: an exact eigenpair, so the NLP's equations still hold, but
    not the intended mode. The verification must reject it and say which mode."""
    arch = nsa_architectures["NSA-1HPT"]
    cons = load_constraints(repo_root / "constraints" / "windmill_below.toml")
    res = size(arch, cons, starts=1, transient=False)
    assert res.optimal
    nlp, raw = res.nlp, res.raw
    params = fe_problem.solve_parameters(arch, cons, None)
    ok, info, state = fe_solve.verify(nlp, arch, raw, res.design, params)
    assert ok
    modes, _, _ = nlp._offsets()
    (i_s, sl) = modes[1]
    omega = float(state.rotor.operating_speed_rad_s)
    bad = raw.x.copy()
    bad[i_s] = state.forward[2]
    phi = state.forward_modes[:, 2] / nlp.dof_scale
    bad[sl] = phi * np.sqrt(nlp.n / np.dot(phi, phi))
    # it is an eigenpair: the eigen-equation residual of the NLP is as small as at the optimum
    g = np.array(__import__("casadi").Function("g", [nlp._x, nlp._p], [nlp._g])(bad, res.nlp.parameter_vector(arch, cons)))
    assert np.max(np.abs(g[nlp.n_row_g + nlp.n_obj_g:])) < 1e-7
    fake = replace(raw, x=bad)
    ok, info, _ = fe_solve.verify(nlp, arch, fake, res.design, params)
    assert not ok
    assert any("forward 2" in f and "not the 2. mode" in f for f in info["failures"])
    (entry,) = [m for m in info["modes_checked"] if m["mode"] == "forward 2"]
    assert not entry["ok"]
    assert entry["speed_nlp_rad_s"] == pytest.approx(state.forward[2] * omega)


def test_wrong_mode_start_is_retracked(repo_root, nsa_architectures):
    """Started with the wrong mode, the driver re-seeds the modes from a dense solve and ends
    with a verified optimum whose tracked modes are the intended ones (MAC > 0.99 against the
    dense solve)."""
    arch = nsa_architectures["NSA-1HPT"]
    # the mode tracking alone: without the windmilling-load and damping rows (with them the
    # wrong-mode start is locally infeasible, and what is tested here is the re-seeding)
    tree = tomllib.loads((repo_root / "constraints" / "baseline.toml").read_text(encoding="utf-8"))
    del tree["limits"]["windmill"]
    del tree["critical_speed"]["min_damping_ratio"]
    cons = constraints_from_dict(tree, source="tracking.toml", default_name="tracking")
    params, nlp = _branch_and_nlp(arch, cons)
    bounds = fe_solve.resolve_bounds(arch.variables("fe"), arch.design("fe"), cons)
    run = fe_solve.BranchRun(nlp, arch, cons, params, bounds)
    state = fe_problem.evaluate_design(arch, nlp.variables, arch.design("fe"), params, spec=nlp.eval_spec)
    x0 = nlp.start_point(state)
    modes, _, _ = nlp._offsets()
    i_s, sl = modes[1]
    x0[i_s] = state.forward[2]
    phi = state.forward_modes[:, 2] / nlp.dof_scale
    x0[sl] = phi * np.sqrt(nlp.n / np.dot(phi, phi))
    run.cold(x0)
    assert run.verified, ([r[2]["failures"] for r in run.rejected], [(k, a.return_status, a.iterations) for k, a in run.attempts])
    info = run.best[2]
    assert info["passed"] and all(m["ok"] and m["mac_nlp_vs_dense"] > 0.99 for m in info["modes_checked"])
    if run.rejected:
        assert any(kind == "re-tracked" for kind, _ in run.attempts)


# ------------------------------------------------------------------------------ bands, 3 bearings, infeasible
def _dense_forward(arch, design):
    rotor = apply_design(arch.rotor, arch.variables("fe"), design)
    m = assemble(rotor)
    w2, _ = fe_modes.synchronous_eigenpairs(m.K, m.M, m.P, "forward")
    return np.sqrt(w2) / float(rotor.operating_speed_rad_s)


def test_exclusion_band_is_respected(repo_root, nsa_architectures):
    """A band 0.5-1.9 x redline (the NSA-2HPT layout has its shaft-bending mode at 1.57 in it):
    the optimum's dense forward criticals stay out of it."""
    arch = nsa_architectures["NSA-2HPT"]
    tree = tomllib.loads((repo_root / "constraints" / "baseline.toml").read_text(encoding="utf-8"))
    tree["critical_speed"]["exclusion_bands_fraction_of_redline"] = [[0.5, 1.9]]
    # the band alone: no windmilling-load or damping limits (with them this band has no design)
    del tree["limits"]["windmill"]
    del tree["critical_speed"]["min_damping_ratio"]
    cons = constraints_from_dict(tree, source="band.toml", default_name="band")
    res = size(arch, cons, transient=False)
    assert res.optimal and res.verification["passed"]
    s = _dense_forward(arch, res.design)
    assert not np.any((s > 0.5 * (1 + 1e-6)) & (s < 1.9 * (1 - 1e-6))), s
    assert s[1] >= 1.9 * (1 - 1e-6)
    (row,) = [c for c in res.constraints if c.name.startswith("exclusion_band_1_above")]
    assert row.active         # the band binds: the layout's mode had to be pushed out


def test_three_bearing_layout_sizes(repo_root):
    """NSA-1HPT-3B (booster, LPT overhung behind a third bearing): its second forward critical
    starts inside the default 0.8-1.2 x redline band; the sizer moves it out and verifies."""
    arch = load_architecture(repo_root / "architectures" / "nsa_1hpt_3brg.toml")
    # the layout and the band alone (no windmilling-load or damping rows: minutes of solves)
    tree = tomllib.loads((repo_root / "constraints" / "baseline.toml").read_text(encoding="utf-8"))
    del tree["limits"]["windmill"]
    del tree["critical_speed"]["min_damping_ratio"]
    cons = constraints_from_dict(tree, source="3brg.toml", default_name="3brg")
    s0 = _dense_forward(arch, arch.design("fe"))
    assert np.any((s0 > 0.8) & (s0 < 1.2))
    res = size(arch, cons, starts=2, transient=False)
    assert res.optimal and res.verification["passed"]
    s = _dense_forward(arch, res.design)
    assert not np.any((s > 0.8 * (1 + 1e-6)) & (s < 1.2 * (1 - 1e-6))), s
    assert {"bearing_lpt_stiffness_N_per_m", "lpt_cone_outer_radius_m", "fan_shaft_wall_m"} <= set(res.design)
    assert set(res.metrics.bearings) == {"lpt", "rear", "front"}


def test_infeasible_set_exits_3_with_a_diagnosis(run_main, in_repo):
    """One run (the elastic diagnosis is the expensive part): exit 3 and the JSON diagnosis.
    (The text report of a diagnosis is tested on the reduced model, tests/test_size_cli.py.)"""
    rc, out, err = run_main(["size", "architectures/nsa_1hpt.toml", "-c", "constraints/baseline.toml",
                             "--set", "limits.fan_orbit_m=1e-3", "--starts", "1", "--json"])
    assert rc == 3, err
    data = json.loads(out)
    assert data["status"] == "infeasible"
    moves = {m["limit_key"]: m for m in data["diagnosis"]["limits_to_move"]}
    assert "limits.fan_orbit_m" in moves
    assert moves["limits.fan_orbit_m"]["required_limit"] > 1e-3


def test_static_load_case_is_refused_on_fe(run_main, in_repo):
    rc, out, err = run_main(["size", "architectures/nsa_1hpt.toml", "-c", "tests/data/reduced_sets/baseline.toml"])
    assert rc == 2 and out == ""
    line, = err.strip().splitlines()
    assert "load_cases.bearings" in line and "static" in line and "--model reduced" in line


def test_json_contract(run_main, in_repo):
    rc, out, err = run_main(["size", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml", "--starts", "1",
                             "--json"])
    assert rc == 0, err
    data = json.loads(out)
    assert data["model"] == "fe"
    assert set(data["design"]) >= {"shaft_a_outer_radius_m", "shaft_a_wall_m", "shaft_b_outer_radius_m",
                                   "shaft_b_wall_m", "bearing_rear_stiffness_N_per_m",
                                   "bearing_front_stiffness_N_per_m", "bearing_span_m"}
    names = {c["name"] for c in data["constraints"]}
    assert {"bearing_front_deflection_m (dynamic)", "bearing_rear_N (dynamic)", "fan_orbit_m"} <= names
    v = data["verification"]
    assert v["passed"] is True
    assert {"mesh_refinement_error", "modes_checked", "mesh", "mesh_fine", "method"} <= set(v)
    assert data["metrics"]["model"] == "fe"
    assert data["metrics"]["critical_speed_rad_s"] == data["metrics"]["critical_speeds"][1]["speed_rad_s"]
