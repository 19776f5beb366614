"""Sizing on the FE rotor, its mechanisms: an eigenpair of the wrong mode satisfies the NLP's
eigen-equations, so only the independent check can catch it (it must); a start with the
wrong mode is re-tracked; the dense eigen-solve finds no forward critical inside an
exclusion band; the 3-bearing layout; infeasible sets; the JSON contract.

(Split from tests/test_fe_sizing.py so that the two test processes share the FE solves.)
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import replace

import numpy as np
import pytest

from sizer import load_architecture
from sizer.constraints import constraints_from_dict, load_constraints
from sizer.design import apply_design
from sizer.model.fe import modes as fe_modes
from sizer.model.fe.rotor import assemble
from sizer.sizing import fe_problem, fe_search, fe_verify, size
from sizer.sizing.variables import resolve_bounds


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
    ok, info, state = fe_verify.verify(nlp, arch, raw, res.design, params)
    assert ok
    modes, _, _ = nlp._offsets()
    (i_s, sl) = modes[1]
    omega = float(state.rotor.operating_speed_rad_s)
    bad = raw.x.copy()
    bad[i_s] = state.forward[2]
    phi = state.forward_modes[:, 2] / nlp.dof_scale
    bad[sl] = phi * np.sqrt(nlp.n / np.dot(phi, phi))
    # it is an eigenpair: the eigen-equation residual of the NLP is as small as at the optimum
    g_of = __import__("casadi").Function("g", [nlp._x, nlp._p], [nlp._g])
    g = np.array(g_of(bad, res.nlp.parameter_vector(arch, cons)))
    assert np.max(np.abs(g[nlp.n_row_g + nlp.n_obj_g:])) < 1e-7
    fake = replace(raw, x=bad)
    ok, info, _ = fe_verify.verify(nlp, arch, fake, res.design, params)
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
    bounds = resolve_bounds(arch.variables("fe"), arch.design("fe"), cons)
    run = fe_search.BranchRun(nlp, arch, cons, params, bounds)
    state = fe_problem.evaluate_design(arch, nlp.variables, arch.design("fe"), params, spec=nlp.eval_spec)
    x0 = nlp.start_point(state)
    modes, _, _ = nlp._offsets()
    i_s, sl = modes[1]
    x0[i_s] = state.forward[2]
    phi = state.forward_modes[:, 2] / nlp.dof_scale
    x0[sl] = phi * np.sqrt(nlp.n / np.dot(phi, phi))
    run.cold(x0)
    assert run.verified, ([r[2]["failures"] for r in run.rejected],
                          [(k, a.return_status, a.iterations) for k, a in run.attempts])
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
