"""Uncertainty studies on the coupled engine (issue 19 item 4: mount stiffness and casing mass as
uncertain inputs).

References: every sample is a rotor on its casing and mounts, so a study with no spread is the
deterministic coupled analysis (``analyze_fe`` of the same coupled rotor, 1e-10), and a sample with a
mount 1.3 times as stiff is the analysis of the rotor whose mount is (1e-9); the shipped
uncertainty/nsa_on_pylon.toml holds every input of uncertainty/nsa.toml unchanged plus the structure's.
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from sizer import load_architecture
from sizer.analysis.fe import analyze_fe
from sizer.constraints import load_constraints
from sizer.errors import InputError
from sizer.uncertainty.evaluate import BatchEvaluator
from sizer.uncertainty.spec import bind, load_uncertainty, uncertainty_from_dict
from sizer.uncertainty.study import run_uncertainty

ON_PYLON = "architectures/coupled/nsa_2hpt_on_pylon.toml"
RIGID = "architectures/nsa_2hpt.toml"
BASELINE = "constraints/baseline.toml"
STRUCTURE_KEYS = ["structure.mount.front.stiffness_N_per_m", "structure.mount.rear.stiffness_N_per_m",
                  "structure.casing.mass_kg", "structure.casing.transverse_inertia_kg_m2"]


@pytest.fixture(scope="module")
def coupled(repo_root):
    return load_architecture(repo_root / ON_PYLON).on_structure()


@pytest.fixture(scope="module")
def baseline(repo_root):
    return load_constraints(repo_root / BASELINE)


def _zero(keys):
    zero = {"distribution": "normal", "relative": True, "mean": 1.0, "std": 0.0}
    return uncertainty_from_dict({"name": "zero", "inputs": {k: dict(zero) for k in keys}})


def test_the_shipped_file_is_nsa_toml_plus_the_structure(repo_root):
    base = load_uncertainty(repo_root / "uncertainty/nsa.toml")
    pylon = load_uncertainty(repo_root / "uncertainty/nsa_on_pylon.toml")
    assert pylon.keys[:len(base.keys)] == base.keys
    assert pylon.keys[len(base.keys):] == STRUCTURE_KEYS
    for a, b in zip(base.inputs, pylon.inputs):
        assert a == b


def test_zero_spread_is_the_coupled_analysis(coupled, baseline):
    r = run_uncertainty(coupled, baseline, _zero(STRUCTURE_KEYS + ["fan.hub_mass_kg"]), samples=4, seed=1)
    an = analyze_fe(coupled, extras=False)
    ref = an.to_series()
    checked = 0
    for name in ("mounts.front.peak_N", "mounts.rear.peak_N", "bearings.front.force_N", "bearings.rear.force_N",
                 "bearings.front.deflection_m", "response.orbit_m", "critical_speed_rad_s"):
        v = r.values.quantities[name]
        assert np.ptp(v) == 0.0, name
        assert v[0] == pytest.approx(float(ref[name]), rel=1e-10), name
        checked += 1
    assert checked == 7
    # the coupled mount load is the mount's spring force, far below the free body's of the same rotor
    rigid = analyze_fe(coupled.on_rigid_ground(), rotor=replace(coupled.rotor, casing=None), extras=False)
    assert r.values.quantities["mounts.front.peak_N"][0] < 0.2 * rigid.mounts["front"].peak_N


def test_a_sampled_mount_stiffness_is_that_rotors_analysis(coupled, baseline):
    spec = _zero(["structure.mount.front.stiffness_N_per_m", "structure.casing.mass_kg"])
    bound = bind(spec, coupled, baseline)
    ev = BatchEvaluator(coupled, baseline, bound)
    k0, m0 = 4.51e6, 2825.7
    values = np.array([[k0, m0], [1.3 * k0, m0], [k0, 0.9 * m0]])
    out = ev(values).quantities
    c = coupled.rotor.casing
    for i, (k, m) in enumerate(values):
        rotor = replace(coupled.rotor, casing=replace(c, mass_kg=m, mounts=tuple(
            replace(x, stiffness_N_per_m=k) if x.name == "front" else x for x in c.mounts)))
        an = analyze_fe(coupled, rotor=rotor, extras=False).to_series()
        for name in ("mounts.front.peak_N", "mounts.rear.peak_N", "bearings.front.force_N", "response.orbit_m"):
            assert out[name][i] == pytest.approx(float(an[name]), rel=1e-9), (i, name)
    # a stiffer front mount moves the engine modes and so the mount loads: the samples differ
    assert out["mounts.front.peak_N"][1] != out["mounts.front.peak_N"][0]


def test_structure_keys_need_the_coupled_engine_and_a_field_a_batch_sets(repo_root, coupled, baseline):
    on_rigid_ground = load_architecture(repo_root / ON_PYLON)       # its [structure] read, not stood on
    with pytest.raises(InputError, match="engine around the rotor"):
        bind(_zero(["structure.casing.mass_kg"]), on_rigid_ground, baseline)
    with pytest.raises(InputError, match="not a key of the layout"):
        bind(_zero(["structure.casing.mass_kg"]), load_architecture(repo_root / RIGID), baseline)
    with pytest.raises(InputError, match="not one of the structure's keys"):
        bind(_zero(["structure.casing.cg_offset_m"]), coupled, baseline)


def test_cli_studies_a_layout_with_a_structure_on_the_coupled_engine(run_main, repo_root, tmp_path):
    out = tmp_path / "u.xlsx"
    rc, stdout, err = run_main(["uncertainty", str(repo_root / ON_PYLON), "-c", str(repo_root / BASELINE), "-u",
                                str(repo_root / "uncertainty/nsa_on_pylon.toml"), "--samples", "64", "--serial",
                                "--json", "-o", str(out)])
    assert rc == 0, err
    data = json.loads(stdout)
    keys = {i["key"] for i in data["inputs"]}
    assert set(STRUCTURE_KEYS) <= keys
    # the engine modes' separation from the windmill band is among the rows (forward 2, an engine mode)
    assert "windmill_separation_below (forward 2)" in data["exceedance"]
    rho = data["sensitivities"]["spearman"]["mounts.rear.peak_N"]
    assert abs(rho["structure.mount.rear.stiffness_N_per_m"]) > 0.3


def test_the_damping_row_reads_the_rotors_mode(coupled, baseline):
    """The damping-ratio row (forward 3 on the coupled engine: the rotor's first critical) in a study
    with no spread is the sizing's own row at the layout design (the rotor's mode, damped only by the
    2 % mounts: about 5e-4, not the engine mode's 0.02)."""
    from sizer.sizing.fe_problem import EvalSpec, evaluate_design, solve_parameters
    from sizer.sizing.fe_rows import damping_ratio

    r = run_uncertainty(coupled, baseline, _zero(STRUCTURE_KEYS), samples=4, seed=2)
    params = solve_parameters(coupled, baseline, None)
    state = evaluate_design(coupled, coupled.variables("fe"), {}, params, spec=EvalSpec((), 1, 2))
    zeta = float(damping_ratio(state.ctx))
    assert 1e-4 < zeta < 1e-3
    assert r.values.quantities["damping_ratio_forward_1"][0] == pytest.approx(zeta, rel=1e-9)
    assert r.exceedance["damping_ratio (forward 3)"]["probability"] == 1.0       # 5e-4 < the set's 0.01
