"""Every acceptance check of the sizing's verification, fed a design it must reject.

Each test builds a design whose defect only that check can see, so that loosening the check
(its tolerance made 100 x looser) lets the defect through and the test fails:

* MESH_TOLERANCE: an NLP mesh so coarse (2 + 1 elements) that the shaft-bending mode is 0.96 %
  off the twice-finer mesh's, at a limit the coarse design meets exactly;
* MAC_MINIMUM: a tracked forward-1 shape mixed with forward 2 (MAC about 0.9), at the right speed;
* DAMPING_TOLERANCE: a damping ratio 10 % under its limit;
* the windmill search: a lightly damped resonance in the band whose peak lies between the NLP's
  speeds and between the 61 speeds of a grid check, above a limit both grids meet;
* WINDMILL_FAR: the relaxed first solve is taken when, and only when, a start misses a windmill
  limit by more than twice.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from sizer.architecture import architecture_from_dict
from sizer.constraints import constraints_from_dict
from sizer.model.fe import response as fe_response
from sizer.model.fe.modes import mac
from sizer.model.fe.rotor import assemble
from sizer.quantities import point_values
from sizer.sizing import fe_problem, fe_search, fe_verify
from sizer.sizing.variables import resolve_bounds


def _check(arch, tree, design=None):
    """The NLP of a set's first branch, its parameters and the verification of ``design`` (default:
    the layout's) from its exact dense start point: what the NLP would claim at that design."""
    cons = constraints_from_dict(tree, source="check.toml", default_name="check")
    params = fe_problem.solve_parameters(arch, cons, None)
    branch = fe_problem.branches_for(arch, cons, params)[0]
    nlp = fe_problem.FESizingNLP(arch, cons, branch, fe_problem.damped_structure(
        arch, resolve_bounds(arch.variables("fe"), arch.design("fe"), cons)))
    design = dict(arch.design("fe"), **(design or {}))
    state = fe_problem.evaluate_design(arch, nlp.variables, design, params, spec=nlp.eval_spec)
    return nlp, params, design, state


def _coarse_layout(layout_dict, a, b):
    tree = layout_dict("NSA-1HPT")
    tree["mesh"] = {"shaft_a_elements": a, "shaft_b_elements": b}
    return architecture_from_dict(tree, source="coarse.toml")


def test_a_coarse_mesh_is_rejected_on_the_finer_mesh(layout_dict):
    arch = _coarse_layout(layout_dict, 2, 1)
    mats = assemble(arch.rotor)
    from sizer.model.fe.modes import synchronous_eigenpairs

    w2, _ = synchronous_eigenpairs(mats.K, mats.M, mats.P, "forward")
    s2 = float(np.sqrt(w2[1]) / arch.rotor.operating_speed_rad_s)      # 859.43 / 448.93 = 1.9144
    tree = {"objective": {"minimize": "shaft_mass"},
            "critical_speed": {"max_fraction_of_redline": 0.45, "exclusion_bands_fraction_of_redline": [[0.8, s2]]}}
    nlp, params, design, state = _check(arch, tree)
    ok, info, _ = fe_verify.verify(nlp, arch, SimpleNamespace(x=nlp.start_point(state)), design, params)
    assert not ok
    # the twice-finer mesh's shaft-bending mode: 851.24 rad/s, 0.96 % below the coarse one
    assert info["min_margin_percent_fine_mesh"] == pytest.approx(-0.953, abs=0.01)
    assert any("twice-finer mesh exclusion_band_1_above (forward 2)" in f for f in info["failures"])
    # the default mesh (16 + 8) at the same kind of limit passes: its refinement error is 5e-5
    arch = _coarse_layout(layout_dict, 16, 8)
    w2, _ = synchronous_eigenpairs(*(lambda m: (m.K, m.M, m.P))(assemble(arch.rotor)), "forward")
    tree["critical_speed"]["exclusion_bands_fraction_of_redline"] = [[0.8, float(np.sqrt(w2[1]) / 448.9336)]]
    nlp, params, design, state = _check(arch, tree)
    ok, info, _ = fe_verify.verify(nlp, arch, SimpleNamespace(x=nlp.start_point(state)), design, params)
    assert ok, info["failures"]


def test_a_tracked_shape_of_the_wrong_mode_is_rejected(nsa_architectures):
    arch = nsa_architectures["NSA-2HPT"]
    tree = {"objective": {"minimize": "shaft_mass"},
            "critical_speed": {"max_fraction_of_redline": 0.45, "exclusion_bands_fraction_of_redline": [[0.8, 1.2]]}}
    nlp, params, design, state = _check(arch, tree)
    x = nlp.start_point(state)
    (i_s, sl), _ = nlp._offsets()[0][:2]
    # forward 1's shape with a third of forward 2's mixed in: the speed is forward 1's
    mixed = state.forward_modes[:, 0] + 0.33 * state.forward_modes[:, 1] * (
        np.linalg.norm(state.forward_modes[:, 0]) / np.linalg.norm(state.forward_modes[:, 1]))
    assert 0.5 < mac(mixed, state.forward_modes[:, 0]) < 0.98
    phi = mixed / nlp.dof_scale
    x[sl] = phi * np.sqrt(nlp.n / np.dot(phi, phi))
    ok, info, _ = fe_verify.verify(nlp, arch, SimpleNamespace(x=x), design, params)
    assert not ok
    (entry,) = [m for m in info["modes_checked"] if m["mode"] == "forward 1"]
    assert not entry["ok"] and entry["speed_nlp_rad_s"] == pytest.approx(entry["speed_dense_rad_s"], rel=1e-12)
    assert 0.5 < entry["mac_nlp_vs_dense"] < 0.98


def test_a_damping_ratio_under_its_limit_is_rejected(nsa_architectures):
    arch = nsa_architectures["NSA-1HPT"]
    design = {"bearing_front_damping_Ns_per_m": 1e5, "bearing_rear_damping_Ns_per_m": 3e5}
    tree = {"objective": {"minimize": "shaft_mass"},
            "critical_speed": {"max_fraction_of_redline": 0.45, "min_damping_ratio": 0.01},
            "design": {"bearing_front_damping_Ns_per_m": {"lower": 0.0, "upper": 5e5},
                       "bearing_rear_damping_Ns_per_m": {"lower": 0.0, "upper": 5e5}}}
    nlp, params, full, state = _check(arch, tree, design)
    zeta = state.damped_mode[0].real / -abs(state.damped_mode[0])
    tree["critical_speed"]["min_damping_ratio"] = zeta / 0.9          # the design is 10 % short
    nlp, params, full, state = _check(arch, tree, design)
    ok, info, _ = fe_verify.verify(nlp, arch, SimpleNamespace(x=nlp.start_point(state)), full, params)
    assert not ok
    (check,) = info["damping_check"]
    assert not check["ok"] and check["damping_ratio_eigen"] == pytest.approx(0.9 * check["limit"], rel=0.02)
    assert any(f.startswith("damped eigen-solve: forward 1") for f in info["failures"])


def test_a_windmill_peak_between_grid_speeds_is_rejected(nsa_architectures):
    """NSA-1HPT with 3e5 N s/m at both bearings: forward 1 (126.4 rad/s, zeta 0.009) in the band. The
    fan orbit peaks at 1.493 m; the NLP's 5 speeds see far less, and 61 speeds 1.427 m. A limit of
    1.46 m: only the search finds it missed."""
    arch = nsa_architectures["NSA-1HPT"]
    design = {"bearing_front_damping_Ns_per_m": 3e5, "bearing_rear_damping_Ns_per_m": 3e5}
    tree = {"objective": {"minimize": "shaft_mass"},
            "critical_speed": {"windmill_band_rad_s": [90.0, 150.0], "windmill_side": "either"},
            "limits": {"windmill": {"fan_orbit_m": 1.46}},
            "design": {"bearing_front_damping_Ns_per_m": {"lower": 0.0, "upper": 5e5},
                       "bearing_rear_damping_Ns_per_m": {"lower": 0.0, "upper": 5e5}}}
    cons = constraints_from_dict(tree, source="check.toml", default_name="check")
    params = fe_problem.solve_parameters(arch, cons, None)
    nlp = fe_problem.FESizingNLP(arch, cons, fe_problem.Branch(None, (), None), True)
    full = dict(arch.design("fe"), **design)
    state = fe_problem.evaluate_design(arch, nlp.variables, full, params, spec=nlp.eval_spec)
    rotor = state.rotor
    grid61 = fe_response.response_amplitudes(rotor, assemble(rotor), np.linspace(90.0, 150.0, 61),
                                              values=point_values())["fan_orbit_m"]
    row = next(r for r in nlp.rows if r.name == "fan_orbit_m (windmill)")
    assert row.value(state.ctx) < float(np.max(grid61)) < 1.46
    ok, info, _ = fe_verify.verify(nlp, arch, SimpleNamespace(x=nlp.start_point(state)), full, params)
    assert not ok
    (w,) = info["windmill_check"]
    assert w["fine_max"] == pytest.approx(1.493, abs=1e-3) and 126.0 < w["speed_rad_s"] < 127.0
    assert any(f.startswith("windmill band: fan_orbit_m (windmill)") for f in info["failures"])


@pytest.mark.parametrize("factor,far", [(3.0, True), (1.5, False)])
def test_the_relaxed_first_solve_is_for_starts_far_from_the_windmill_limits(repo_root, nsa_architectures,
                                                                            factor, far):
    arch = nsa_architectures["NSA-2HPT"]
    tree = {"objective": {"minimize": "shaft_mass"},
            "critical_speed": {"windmill_band_rad_s": [90.0, 150.0], "windmill_side": "either"},
            "limits": {"windmill": {"mount_front_N": 1.0}}}
    nlp, params, design, state = _check(arch, tree)
    value = next(r for r in nlp.rows if r.load_case == "windmill").value(state.ctx)     # 793 kN at 150 rad/s
    tree["limits"]["windmill"]["mount_front_N"] = value / factor
    nlp, params, design, state = _check(arch, tree)
    cons = constraints_from_dict(tree, source="check.toml", default_name="check")
    run = fe_search.BranchRun(nlp, arch, cons, params, resolve_bounds(arch.variables("fe"), design, cons))
    assert run._windmill_far(state) is far
