"""`sizer whatif` on the coupled engine: a layout with a ``[structure]`` is swept on its casing,
mounts and pylon, as `sizer size` sizes it.

References: each warm-started point of the sweep is the optimum a cold `size` of the same inputs
finds (the same NLP from another start, so 1e-6 relative on the objective and the design); the
points' mount loads are the structure's spring forces, not the free body's (the free body of the
same sized rotor is far larger at redline, where the mounts isolate the casing: an independent estimate gave 30-130 x).
"""

from __future__ import annotations

import json

import pytest

from sizer import load_architecture
from sizer.constraints import constraints_from_dict, load_constraints
from sizer.sizing import size

LAYOUT = "architectures/coupled/nsa_2hpt_on_pylon.toml"
SET = "constraints/baseline.toml"
#: the front bearing's dynamic load limit: active at the baseline set's coupled optimum
SWEEP = "limits.bearing_front_N=600e3:570e3:2"


@pytest.fixture(scope="module")
def sweep(repo_root):
    import contextlib
    import io
    import os

    from sizer import cli

    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    os.chdir(repo_root)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = cli.main(["whatif", LAYOUT, "-c", SET, "--vary", SWEEP, "--json", "--quiet"])
    finally:
        os.chdir(here)
    assert rc == 0, err.getvalue()
    return json.loads(out.getvalue())


def test_the_sweep_runs_on_the_coupled_engine(sweep):
    assert sweep["engine"] == "coupled"
    assert [p["status"] for p in sweep["points"]] == ["optimal", "optimal"]
    # the mount stiffness is a design variable only on the coupled engine
    assert all("mount_rear_stiffness_N_per_m" in p["design"] for p in sweep["points"])
    # a lower front-bearing limit can only cost mount load (the feasible set shrinks)
    first, second = (p["objective"]["value"] for p in sweep["points"])
    assert second >= first * (1 - 1e-9)


def test_each_point_is_the_cold_sizing_of_its_inputs(sweep, repo_root):
    arch = load_architecture(repo_root / LAYOUT).on_structure()
    base = load_constraints(repo_root / SET)
    point = sweep["points"][1]
    data = json.loads(json.dumps(base.data))
    data["limits"]["bearing_front_N"] = point["values"]["limits.bearing_front_N"]
    cold = size(arch, constraints_from_dict(data, base.source, base.sha256, base.name), transient=False,
                analysis=False)
    assert cold.status == "optimal"
    assert point["objective"]["value"] == pytest.approx(cold.objective_value, rel=1e-6)
    for name, value in cold.design.items():
        assert point["design"][name] == pytest.approx(value, rel=1e-5, abs=1e-9), name


def test_the_coupled_mount_loads_are_not_the_free_bodys(sweep, repo_root):
    """The objective is the structure's mount load; the free body of the same layout on rigid
    ground, sized under the same set, is far higher: 632 kN against 28.8 kN measured (22 x; the
    mounts isolate the casing at redline, an independent estimate gave 30-130 x on the layout's own rotor)."""
    rigid = size(load_architecture(repo_root / LAYOUT), load_constraints(repo_root / SET), transient=False,
                 analysis=False)
    assert rigid.status == "optimal"
    assert rigid.objective_value > 10.0 * sweep["points"][0]["objective"]["value"]


def test_engine_coupled_on_a_layout_without_a_structure_is_one_line(in_repo, run_main):
    rc, out, err = run_main(["whatif", "architectures/nsa_2hpt.toml", "-c", SET, "--vary", SWEEP,
                             "--engine", "coupled"])
    assert rc == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err
    assert "--engine" in lines[0] and "[structure]" in lines[0]


def test_a_point_the_coupled_engine_cannot_take_is_one_line_before_any_solve(in_repo, run_main):
    """A sweep that makes a mount cross-coupled: the coupled sizing takes supports per direction only,
    so the point is an input error naming it (checked with every point before the first solve)."""
    rc, out, err = run_main(["whatif", "architectures/coupled/nsa_2hpt_anisotropic_mounts.toml", "-c", SET,
                             "--vary", "structure.mount.front.kxy=1e5:2e5:2"])
    assert rc == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err
    assert "at point 1 of 2" in lines[0] and "cross-coupled" in lines[0] and "--engine rigid" in lines[0]
