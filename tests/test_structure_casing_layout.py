"""The casing as beam segments in a layout (``[[structure.casing.segment]]``) and in ``sizer analyze``.

* The layout builds the model's :class:`~sizer.model.fe.casing_beam.BeamCasing` (tested against
  beams, the rigid casing and ROSS in tests/test_structure_casing_beam.py): ``sizer analyze --json``
  gives that model's coupled criticals, bearing and mount forces and orbits to 1e-12, and the
  casing's mass, CG and inertia (by hand) under ``structure.casing``.
* Bad input is one line, exit 2, naming file, key and value.
"""

from __future__ import annotations

import copy
import json
import math
import tomllib

import numpy as np
import pytest

from sizer import load_architecture
from sizer.analysis.structure import synchronous_criticals
from sizer.model.fe.casing_beam import BeamCasing
from sizer.model.fe.real import unbalance_response
from sizer.model.fe.structure import coupled_system
from toml_writer import dumps

ON_PYLON = "architectures/coupled/nsa_1hpt_on_pylon.toml"

#: a casing for NSA-1HPT as beams (test fixture; illustrative): from 0.2 m aft of the rear bearing
#: (the rear mount is 0.0753 m aft of it) to 0.32 m forward of the fan; the core casing a 6 mm steel
#: tube at 0.40 m carrying 1200 kg (HP spool, combustor, accessories), the intermediate case a
#: titanium frame given by its section (0.05 m^2, 0.0075 m^4) carrying 500 kg, the fan case 10 mm of
#: aluminium at 0.93 m carrying 600 kg (containment, nacelle share)
BEAM = {"start_at": "shaft_a.start", "start_offset_m": -0.2, "segment": [
    {"name": "core_casing", "length_m": 1.5, "inner_radius_m": 0.394, "outer_radius_m": 0.40,
     "youngs_modulus_Pa": 200e9, "density_kg_per_m3": 8200.0, "added_mass_kg": 1200.0},
    {"name": "intermediate_case", "length_m": 0.6, "area_m2": 0.05, "area_moment_m4": 0.0075,
     "youngs_modulus_Pa": 110e9, "density_kg_per_m3": 4430.0, "added_mass_kg": 500.0},
    {"name": "fan_case", "length_m": 0.7, "inner_radius_m": 0.92, "outer_radius_m": 0.93,
     "youngs_modulus_Pa": 70e9, "density_kg_per_m3": 2800.0, "added_mass_kg": 600.0, "elements": 10}]}


def _tree(repo_root, casing=None) -> dict:
    with open(repo_root / ON_PYLON, "rb") as f:
        tree = tomllib.load(f)
    tree["structure"]["casing"] = copy.deepcopy(BEAM if casing is None else casing)
    return tree


def _write(tmp_path, tree, name="layout.toml"):
    path = tmp_path / name
    path.write_text(dumps(tree))
    return str(path)


def test_the_layout_builds_the_models_beam_casing(tmp_path, run_main, repo_root):
    path = _write(tmp_path, _tree(repo_root))
    rc, out, err = run_main(["analyze", path, "--json", "--no-warnings"])
    assert rc == 0, err
    data = json.loads(out)
    arch = load_architecture(path)
    casing = arch.structure.casing(arch.rotor)
    assert isinstance(casing, BeamCasing) and casing.theory == "timoshenko"
    assert casing.start_z_m == pytest.approx(-0.2, abs=1e-12) and casing.end_z_m == pytest.approx(2.6, abs=1e-12)
    # by hand: 8200 pi (0.40^2 - 0.394^2) 1.5 + 1200 = 1381.3; 4430 x 0.05 x 0.6 + 500 = 632.9;
    # 2800 pi (0.93^2 - 0.92^2) 0.7 + 600 = 716.7 kg
    masses = [8200 * math.pi * (0.40**2 - 0.394**2) * 1.5 + 1200, 4430 * 0.05 * 0.6 + 500,
              2800 * math.pi * (0.93**2 - 0.92**2) * 0.7 + 600]
    c = data["structure"]["casing"]
    assert c["model"] == "beam" and c["element"] == "timoshenko"
    assert [s["mass_kg"] for s in c["segments"]] == pytest.approx(masses, rel=1e-12)
    assert [s["name"] for s in c["segments"]] == ["core_casing", "intermediate_case", "fan_case"]
    assert c["mass_kg"] == pytest.approx(sum(masses), rel=1e-12)
    mids = [-0.2 + 0.75, 1.3 + 0.3, 1.9 + 0.35]
    assert c["cg_z_m"] == pytest.approx(np.dot(masses, mids) / sum(masses), rel=1e-12)
    assert (c["start_z_m"], c["end_z_m"]) == pytest.approx((-0.2, 2.6), abs=1e-12)
    # sizer analyze reports the model's numbers
    system = coupled_system(arch.rotor, arch.structure.build(arch.rotor))
    speeds = [m.spin_rad_s for m in synchronous_criticals(system, data["structure"]["ceiling_rad_s"])]
    assert [m["speed_rad_s"] for m in data["structure_modes"]] == pytest.approx(speeds, rel=1e-12)
    response = unbalance_response(system, arch.rotor.operating_speed_rad_s, arch.rotor)
    for name in ("front", "rear"):
        assert data["mounts"][name]["force_N"] == pytest.approx(response.force(name, "mount").major, rel=1e-12)
        assert data["bearings"][name]["orbit"]["major_m"] == pytest.approx(
            response.deflection(name, "bearing").major, rel=1e-12)
    # four engine-on-pylon modes below the first forward rotor critical, as on the rigid casing
    assert [m["structural"] for m in data["structure_modes"][:4]] == [True] * 4
    assert 0.05 < data["structure"]["first_forward_shift"] < 0.15
    rc, text, err = run_main(["analyze", path, "--no-warnings"])
    assert rc == 0 and "a beam casing of 3 segments (core_casing, intermediate_case, fan_case" in text


def test_a_section_given_by_area_and_moment_is_its_tube(tmp_path, run_main, repo_root):
    """The fan case as (A, I) of its tube: the same analysis to 1e-9."""
    as_section = copy.deepcopy(BEAM)
    fan = as_section["segment"][2]
    ri, ro = fan.pop("inner_radius_m"), fan.pop("outer_radius_m")
    fan.update(area_m2=math.pi * (ro**2 - ri**2), area_moment_m4=math.pi / 4 * (ro**4 - ri**4))
    runs = []
    for name, tree in (("tube.toml", _tree(repo_root)), ("section.toml", _tree(repo_root, as_section))):
        rc, out, err = run_main(["analyze", _write(tmp_path, tree, name), "--json", "--no-warnings"])
        assert rc == 0, err
        runs.append(json.loads(out))
    a, b = runs
    assert [m["speed_rad_s"] for m in a["structure_modes"]] == pytest.approx(
        [m["speed_rad_s"] for m in b["structure_modes"]], rel=1e-9)
    for name in ("front", "rear"):
        assert a["mounts"][name]["force_N"] == pytest.approx(b["mounts"][name]["force_N"], rel=1e-9)


def _set(path, value):
    def edit(casing):
        node = casing
        for part in path[:-1]:
            node = node[part]
        if value is None:
            node.pop(path[-1])
        else:
            node[path[-1]] = value
    return edit


BAD = [
    ("rigid key", _set(("mass_kg",), 2800.0), "structure.casing.mass_kg", ["belongs to the rigid casing"]),
    ("no start", _set(("start_at",), None), "structure.casing.start_at", ["start_position_m"]),
    ("two starts", _set(("start_position_m",), -0.2), "structure.casing.start_position_m", ["once"]),
    ("tube and section", _set(("segment", 0, "area_m2"), 0.01), "structure.casing.segment[0].area_m2",
     ["not both"]),
    ("half a tube", _set(("segment", 0, "inner_radius_m"), None), "structure.casing.segment[0].",
     ["inner_radius_m and outer_radius_m"]),
    ("thin section", _set(("segment", 1, "area_moment_m4"), 1e-4), "structure.casing.segment[1].area_moment_m4",
     ["A^2 / (4 pi)", "0.0001"]),
    ("bore", _set(("segment", 0, "inner_radius_m"), 0.5), "structure.casing.segment[0].inner_radius_m",
     ["less than"]),
    ("unknown", _set(("segment", 0, "thickness_m"), 0.006), "structure.casing.segment[0].thickness_m",
     ["unknown key"]),
    ("theory", _set(("element",), "shell"), "structure.casing.element", ["timoshenko"]),
    ("name", _set(("segment", 1, "name"), "core_casing"), "structure.casing.segment[1].name", ["its own"]),
    ("short", _set(("segment", 0, "length_m"), 0.5), "structure.casing.segment",
     ["bearing front", "off the casing", "z = 1.63 m"]),
    ("mount off", _set(("start_offset_m",), 0.0), "structure.mount.rear.at",
     ["z = -0.0753", "off the casing", "z = 0 to 2.8"]),
    ("length and end", _set(("segment", 0, "end_at"), "shaft_a.end"), "structure.casing.segment[0].end_at",
     ["length_m or its end_at", "one of the two"]),
    ("no length", _set(("segment", 0, "length_m"), None), "structure.casing.segment[0].length_m",
     ["length_m or its end_at"]),
    ("end offset alone", _set(("segment", 0, "end_offset_m"), -0.1), "structure.casing.segment[0].end_offset_m",
     ["offset from end_at"]),
    ("negative added mass", _set(("segment", 0, "added_mass_kg"), -5.0),
     "structure.casing.segment[0].added_mass_kg", [">= 0"]),
]


@pytest.mark.parametrize("case,edit,key,phrases", BAD, ids=[b[0] for b in BAD])
def test_bad_beam_casing_is_one_line_exit_2(tmp_path, run_main, repo_root, case, edit, key, phrases):
    tree = _tree(repo_root)
    edit(tree["structure"]["casing"])
    path = _write(tmp_path, tree)
    rc, out, err = run_main(["analyze", path])
    assert rc == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert path in lines[0] and key in lines[0], lines[0]
    for phrase in phrases:
        assert phrase in lines[0], (phrase, lines[0])


@pytest.mark.parametrize("key,value", [("start_at", "shaft_a.start"), ("segment", [])])
def test_a_beam_key_on_a_rigid_casing_is_one_line_exit_2(tmp_path, run_main, repo_root, key, value):
    with open(repo_root / ON_PYLON, "rb") as f:
        tree = tomllib.load(f)
    tree["structure"]["casing"][key] = value
    path = _write(tmp_path, tree)
    rc, out, err = run_main(["analyze", path])
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert f"structure.casing.{key}" in err


def test_a_rigid_casing_without_its_mass_is_one_line_exit_2(tmp_path, run_main, repo_root):
    with open(repo_root / ON_PYLON, "rb") as f:
        tree = tomllib.load(f)
    tree["structure"]["casing"].pop("mass_kg")
    path = _write(tmp_path, tree)
    rc, out, err = run_main(["analyze", path])
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert "structure.casing.mass_kg" in err and "[[structure.casing.segment]]" in err


def test_every_beam_casing_json_key_is_in_the_readme(tmp_path, run_main, repo_root):
    import re

    from json_keys import json_keys

    readme = (repo_root / "README.md").read_text(encoding="utf-8")
    words = set(re.findall(r"[A-Za-z_][A-Za-z0-9_.]*", readme))
    rc, out, err = run_main(["analyze", _write(tmp_path, _tree(repo_root)), "--json", "--no-warnings"])
    assert rc == 0, err
    found = json_keys({"casing": json.loads(out)["structure"]["casing"]}, set())
    assert found >= {"model", "segments", "start_z_m", "end_z_m", "element"}
    assert not sorted(k for k in found if k not in words)


# ------------------------------------------------------------------------------ the shipped estimate
BEAM_FILE = "architectures/coupled/nsa_1hpt_beam_casing.toml"


def test_the_beam_casing_layout_is_the_on_pylon_one_with_its_casing_as_beams(repo_root):
    """Every table but name, description and [structure.casing] is the on-pylon layout's; the beams
    as one rigid body are its rigid estimate (2861.8 kg, z = 1.1577 m, 1885.3 kg m^2) to 1e-5 (the
    added masses are given to 0.01 kg)."""
    with open(repo_root / BEAM_FILE, "rb") as f:
        beam = tomllib.load(f)
    with open(repo_root / ON_PYLON, "rb") as f:
        rigid = tomllib.load(f)
    strip = {"name", "description", "structure"}
    assert {k: v for k, v in beam.items() if k not in strip} == {k: v for k, v in rigid.items() if k not in strip}
    assert {k: v for k, v in beam["structure"].items() if k != "casing"} == \
        {k: v for k, v in rigid["structure"].items() if k != "casing"}
    arch = load_architecture(repo_root / BEAM_FILE)
    assert arch.warnings == ()
    casing = arch.structure.casing(arch.rotor)
    estimate = load_architecture(repo_root / ON_PYLON)
    rigid_casing = estimate.structure.casing(estimate.rotor)
    for key in ("mass_kg", "cg_z_m", "transverse_inertia_kg_m2"):
        assert getattr(casing, key) == pytest.approx(getattr(rigid_casing, key), rel=1e-5), key
    assert [s.added_mass_kg for s in casing.segments] == [1304.26, 769.55, 247.40]
    # each wall by hand: rho pi (r_o^2 - r_i^2) L
    walls = [8200 * math.pi * (0.400**2 - 0.392**2) * 1.5, 4430 * math.pi * (0.550**2 - 0.530**2) * 0.6,
             2800 * math.pi * (0.917**2 - 0.905**2) * 0.6]
    assert [s.mass_kg - s.added_mass_kg for s in casing.segments] == pytest.approx(walls, rel=1e-12)
    assert walls == pytest.approx([244.8, 180.4, 115.4], abs=0.05)        # the file's comments


def test_what_the_flexible_casing_changes(run_main, repo_root):
    """The file's comments: the casing's first bending pair at 197.7 Hz (2.8 x redline), the
    engine-on-pylon modes at 6.00 and 11.99 Hz, the criticals up to the first forward rotor one within
    0.2 % (the second backward one 0.45 %: 777.1 against 780.6 rad/s), the redline mount spring
    loads 3.53 / 3.88 kN (front) and 1.19 / 1.68 kN (rear) against the rigid casing."""
    from sizer.analysis.structure import real_system
    from sizer.model.fe.real import complex_modes

    arch = load_architecture(repo_root / BEAM_FILE)
    rest = complex_modes(real_system(arch), 0.0, max_frequency_rad_s=2500.0)
    hz = sorted({round(m.natural_frequency_rad_s / (2 * math.pi), 2) for m in rest})
    assert hz[:2] == pytest.approx([6.00, 11.99], abs=0.006)
    bending = [m for m in rest if m.casing_energy_fraction > 0.7 and m.natural_frequency_rad_s > 1000.0]
    assert bending[0].natural_frequency_rad_s / (2 * math.pi) == pytest.approx(197.7, abs=0.05)
    assert bending[0].natural_frequency_rad_s > 2.7 * arch.rotor.operating_speed_rad_s
    runs = []
    for path in (BEAM_FILE, ON_PYLON):
        rc, out, err = run_main(["analyze", path, "--json", "--no-warnings"])
        assert rc == 0, err
        runs.append(json.loads(out))
    beam, rigid = runs
    speeds = [[m["speed_rad_s"] for m in run["structure_modes"]] for run in (beam, rigid)]
    assert speeds[0][:6] == pytest.approx(speeds[1][:6], rel=2e-3)
    assert speeds[0][6] / speeds[1][6] == pytest.approx(777.10 / 780.57, abs=1e-4)
    assert [beam["mounts"][n]["force_N"] / 1e3 for n in ("front", "rear")] == pytest.approx([3.53, 1.19], abs=0.005)
    assert [rigid["mounts"][n]["force_N"] / 1e3 for n in ("front", "rear")] == pytest.approx([3.88, 1.68], abs=0.005)


def test_a_segment_that_ends_at_a_station_follows_a_sized_span(repo_root, tmp_path, run_main):
    """The shipped core casing ends 0.28 m aft of the front bearing: a bearing span 0.3 m longer
    lengthens it by 0.3 m (its wall mass with it, 244.8 x 1.8 / 1.5 kg), moves the intermediate and
    fan cases forward with the front bearing, and the coupled system builds. A segment ending aft of
    its start is one line, exit 2."""
    from sizer.analysis.structure import real_system
    from sizer.design import apply_design

    arch = load_architecture(repo_root / BEAM_FILE)
    span = arch.rotor.segments[0].length_m
    rotor = apply_design(arch.rotor, arch.variables("fe"), {"bearing_span_m": span + 0.3})
    casing = arch.structure.casing(rotor)
    core = casing.segments[0]
    assert core.length_m == pytest.approx(1.8, abs=1e-12)
    assert core.mass_kg - core.added_mass_kg == pytest.approx(244.83311195 * 1.8 / 1.5, rel=1e-8)
    assert casing.end_z_m == pytest.approx(2.85, abs=1e-12)
    assert real_system(arch, rotor).dof_count == real_system(arch).dof_count + 3 * 4     # 18 elements, not 15
    tree = _tree(repo_root)
    tree["structure"]["casing"]["segment"][0].pop("length_m")
    tree["structure"]["casing"]["segment"][0].update(end_at="shaft_a.start", end_offset_m=-0.3)
    path = _write(tmp_path, tree)
    rc, out, err = run_main(["analyze", path])
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert "structure.casing.segment[0].end_at" in err and "forward of the segment's start (z = -0.2 m)" in err
