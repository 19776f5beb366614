"""The engine around the rotor in the layout files (``[structure]``) and in ``sizer analyze``.

* The on-pylon layouts (architectures/coupled/) are the default layouts plus a structure: every
  other table identical, so the two cannot drift; the default trade does not read them.
* Limit test through the layout file: a massless casing on mounts of 1e15 N/m per direction
  reproduces today's ``sizer analyze`` (rigid ground): bearing loads and the free-body mount loads to
  1e-6 (the mounts' compliance, k_bearing / k_mount ~ 1e-7, is the difference; the model-level
  test, tests/test_fe_real.py, shows its tenfold fall for mounts ten times stiffer).
* The picture on NSA-1HPT on its pylon, against issue 19's independent estimate: the mounts carry a
  few kN at redline against the free body's hundreds; the casing modes lie below the rotor's first
  forward critical, which moves up 11-16 %.
* Bad input is one line, exit 2, naming file, key and value.
* A bearing given per direction but isotropic (kxx = kyy, kxy = kyx = 0) gives the isotropic form's
  numbers to 1e-10.
"""

from __future__ import annotations

import copy
import json
import tomllib

import numpy as np
import pytest

from json_keys import json_keys
from sizer import load_architecture
from sizer.analysis import analyze_fe
from sizer.analysis.structure import analyze_structure, real_system, synchronous_criticals
from sizer.model.fe.real import complex_modes
from sizer.studies.trade import DEFAULT_LAYOUTS
from toml_writer import dumps

ON_PYLON = {"NSA-1HPT": "architectures/coupled/nsa_1hpt_on_pylon.toml",
            "NSA-2HPT": "architectures/coupled/nsa_2hpt_on_pylon.toml"}
DEFAULT = {"NSA-1HPT": "architectures/nsa_1hpt.toml", "NSA-2HPT": "architectures/nsa_2hpt.toml"}
EXPLICIT = "architectures/nsa_1hpt_3brg.toml"
#: stated: "infinitely stiff" mounts (7 decades above the 1.1e8 N/m bearings), as tests/test_fe_real.py
STIFF_MOUNT = 1e15


def _tree(path) -> dict:
    with open(path, "rb") as f:
        return tomllib.load(f)


def _write(tmp_path, tree, name="layout.toml"):
    path = tmp_path / name
    path.write_text(dumps(tree))
    return str(path)


def _analyze(run_main, path) -> dict:
    rc, out, err = run_main(["analyze", path, "--json", "--no-warnings"])
    assert rc == 0, err
    return json.loads(out)


# ------------------------------------------------------------------------------ the files
@pytest.mark.parametrize("engine", list(ON_PYLON))
def test_the_on_pylon_layout_is_the_default_one_plus_a_structure(repo_root, engine):
    on, default = _tree(repo_root / ON_PYLON[engine]), _tree(repo_root / DEFAULT[engine])
    assert "structure" in on and "structure" not in default
    strip = {"name", "description", "structure"}
    assert {k: v for k, v in on.items() if k not in strip} == {k: v for k, v in default.items() if k not in strip}
    assert load_architecture(repo_root / ON_PYLON[engine]).warnings == ()


def test_the_default_trade_reads_no_structure(repo_root):
    """The coupled layouts sit in architectures/coupled/, outside the default trade's list and the
    architectures/*.toml glob; no shipped default layout has a [structure]."""
    assert all("coupled" not in p for p in DEFAULT_LAYOUTS)
    for path in sorted((repo_root / "architectures").glob("*.toml")):
        assert load_architecture(path).structure is None, path


@pytest.mark.parametrize("engine", list(ON_PYLON))
def test_the_estimates_are_what_their_comments_say(repo_root, engine):
    """Casing mass = engine mass - rotor mass; the at-rest engine-on-pylon modes at 6.0 and 12.0 Hz,
    each with 2 % of critical damping (the files' reasoning, checked on the model)."""
    arch = load_architecture(repo_root / ON_PYLON[engine])
    rotor = arch.rotor
    casing = arch.structure.casing(rotor)
    assert casing.mass_kg == pytest.approx(rotor.mounts.engine_mass_kg - rotor.fan.mass_kg - rotor.shaft_mass_kg(),
                                           abs=0.1)
    modes = [m for m in complex_modes(real_system(arch), 0.0, 400.0) if m.structural]
    distinct = []
    for m in modes:        # at rest each frequency is a double root (x and y)
        if not distinct or m.natural_frequency_rad_s > 1.001 * distinct[-1].natural_frequency_rad_s:
            distinct.append(m)
    hz = [m.natural_frequency_rad_s / (2 * np.pi) for m in distinct]
    assert hz == pytest.approx([6.0, 12.0], rel=1e-3)
    assert [m.damping_ratio for m in distinct] == pytest.approx([0.02, 0.02], rel=5e-3)


# ------------------------------------------------------------------------------ the limit test
@pytest.mark.parametrize("engine", list(ON_PYLON))
def test_stiff_mounts_and_a_massless_casing_reproduce_todays_analyze(tmp_path, run_main, repo_root, engine):
    tree = _tree(repo_root / ON_PYLON[engine])
    tree["structure"]["casing"].update(mass_kg=0.0, transverse_inertia_kg_m2=0.0)
    for mount in tree["structure"]["mount"].values():
        mount.update(stiffness_N_per_m=STIFF_MOUNT, damping_Ns_per_m=0.0)
    coupled = _analyze(run_main, _write(tmp_path, tree))
    today = _analyze(run_main, str(repo_root / DEFAULT[engine]))
    for name, b in today["bearings"].items():
        assert coupled["bearings"][name]["coupled_force_N"] == pytest.approx(b["force_N"], rel=1e-6)
        assert coupled["bearings"][name]["orbit"]["major_m"] == pytest.approx(b["deflection_m"], rel=1e-6)
        assert coupled["bearings"][name]["force_N"] == b["force_N"]          # today's key, unchanged
    for name, m in today["mounts"].items():
        assert coupled["mounts"][name]["force_N"] == pytest.approx(m["rotating_N"], rel=1e-6)
        assert coupled["mounts"][name]["peak_N"] == m["peak_N"]
        assert coupled["structure"]["mounts"][name]["coupled_peak_N"] == pytest.approx(m["peak_N"], rel=1e-6)
    # a massless casing adds no mode: the coupled criticals are today's
    speeds = [c["speed_rad_s"] for c in today["critical_speeds"]]
    modes = coupled["structure_modes"]
    assert [m["speed_rad_s"] for m in modes] == pytest.approx(speeds, rel=1e-6)
    assert [m["whirl"] for m in modes] == [c["whirl"] for c in today["critical_speeds"]]
    assert not any(m["structural"] for m in modes)
    # today's keys keep their values
    assert {k: v for k, v in coupled.items() if k not in ("structure", "structure_modes", "bearings", "mounts",
                                                          "architecture")} \
        == {k: v for k, v in today.items() if k not in ("bearings", "mounts", "architecture")}


@pytest.mark.parametrize("engine", list(DEFAULT))
def test_the_synchronous_criticals_on_rigid_ground_are_todays(nsa_architectures, engine):
    """K psi = Omega^2 (M - i G) psi in real coordinates: the complex form's forward and backward
    criticals (tests/test_fe_rotor_reference.py pins those against ROSS) to 1e-9."""
    arch = nsa_architectures[engine]
    fe = analyze_fe(arch)
    modes = synchronous_criticals(real_system(arch), fe.ceiling_rad_s)
    assert [m.spin_rad_s for m in modes] == pytest.approx([c.speed_rad_s for c in fe.critical_speeds], rel=1e-9)
    assert [m.whirl for m in modes] == [c.whirl for c in fe.critical_speeds]


# ------------------------------------------------------------------------------ the picture
@pytest.fixture(scope="module")
def on_pylon_1hpt(repo_root):
    arch = load_architecture(repo_root / ON_PYLON["NSA-1HPT"])
    fe = analyze_fe(arch)
    return fe, analyze_structure(arch, fe)


def test_at_redline_the_mounts_carry_a_few_kn_against_the_free_bodys_hundreds(on_pylon_1hpt):
    """Issue 19's estimate: at redline the casing is isolated, the mounts carry 0.008-0.018 (front)
    and 0.027-0.061 (rear) of the free body's load. Asserted: a few kN (1-10) against hundreds
    (> 100 kN), below 0.03 of it, and this model's own numbers (regression, 1e-6)."""
    _, s = on_pylon_1hpt
    for name, (reference_kN, regression_kN) in {"front": (396.0, 3.88277), "rear": (106.3, 1.67732)}.items():
        spring, free_body = s.mounts[name].force.major, s.free_body[name][1]
        assert 1e3 < spring < 10e3 and free_body > 100e3
        assert spring / free_body < 0.03
        assert free_body / 1e3 == pytest.approx(reference_kN, rel=1e-3)
        assert spring / 1e3 == pytest.approx(regression_kN, rel=1e-5)
    # the bearing loads are robust to the structure: 1.01-1.06 of rigid ground (the estimate)
    for name, b in s.bearings.items():
        assert 1.0 < b.force.major / s.rigid_bearing_force_N[name] < 1.06


def test_the_casing_modes_lie_below_the_first_forward_critical_which_moves_up(on_pylon_1hpt):
    """Issue 19's estimate: two casing-dominated modes below the rotor's first forward critical
    (37.5 and 75 rad/s), which moves up 11-16 % (above its mount modes the casing moves against the
    rotor). The estimate states a range from a model whose casing centre of gravity, inertia split
    and mount split it does not give; the range is the tolerance it supports. Ours: +12.2 %."""
    fe, s = on_pylon_1hpt
    structural = [m for m in s.modes if m.structural]
    first = s.first_forward_rad_s
    assert structural and all(m.spin_rad_s < first for m in structural)
    forward = sorted(m.spin_rad_s for m in structural if m.whirl == "forward")
    assert forward == pytest.approx([37.5, 75.0], rel=0.02)          # the estimate's 37.5 and 75 rad/s
    assert 0.11 <= s.first_forward_shift <= 0.16
    assert first == pytest.approx(1.12234 * fe.critical_speed_rad_s, rel=1e-4)


def test_analyze_text_shows_the_coupled_modes_and_mount_loads(run_main, repo_root):
    rc, out, err = run_main(["analyze", str(repo_root / ON_PYLON["NSA-1HPT"])])
    assert rc == 0, err
    section = out[out.index("The engine around the rotor"):]
    assert "structural" in section and "free body kN" in section and "first forward rotor critical" in section
    assert "run this layout on the coupled engine" in section


def test_analyze_json_keys(run_main, repo_root):
    data = _analyze(run_main, str(repo_root / ON_PYLON["NSA-2HPT"]))
    assert set(data["structure_modes"][0]) >= {"speed_rad_s", "whirl", "casing_energy_fraction"}
    for m in data["mounts"].values():
        assert set(m) >= {"stiffness_N_per_m", "force_N", "orbit_m"} and set(m["stiffness_N_per_m"]) == {
            "xx", "yy", "xy", "yx"}
    for b in data["bearings"].values():
        assert set(b["orbit"]) >= {"major_m", "minor_m"}
    assert data["structure"]["windmill"]["band_rad_s"] == [90.0, 150.0]


def test_without_a_structure_analyze_is_unchanged(run_main, repo_root):
    data = _analyze(run_main, str(repo_root / DEFAULT["NSA-1HPT"]))
    assert "structure" not in data and "structure_modes" not in data
    assert "orbit" not in data["bearings"]["front"]


# ------------------------------------------------------------------------------ bad input
def _on_pylon_tree(repo_root):
    return _tree(repo_root / ON_PYLON["NSA-1HPT"])


def _explicit_with(repo_root, bearing_index, **keys):
    tree = _tree(repo_root / EXPLICIT)
    tree["rotor"]["bearing"][bearing_index].update(keys)
    return tree


BAD = [
    ("unknown-key", lambda t: t["structure"]["mount"]["front"].update(stifness_N_per_m=1e6),
     "structure.mount.front.stifness_N_per_m", ["unknown key", "stiffness_N_per_m"]),
    ("negative-stiffness", lambda t: t["structure"]["mount"]["rear"].update(stiffness_N_per_m=-5e6),
     "structure.mount.rear.stiffness_N_per_m", ["-5000000.0", "> 0"]),
    ("no-such-station", lambda t: t["structure"]["mount"]["rear"].update(at="mounts.aft"),
     "structure.mount.rear.at", ['"mounts.aft"', "a station", "mounts.rear"]),
    ("both-forms", lambda t: t["structure"]["mount"]["front"].update(kxx=5e6, kyy=6e6),
     "structure.mount.front.kxx", ["= 5000000.0", "stiffness_N_per_m = 4.95e+06 is given too", "not both"]),
    ("no-such-bearing", lambda t: t["structure"].setdefault("bearing", {}).update(mid={"casing_at": "mounts.front"}),
     "structure.bearing.mid", ["no such rotor bearing", "rear, front"]),
    ("kxx-without-kyy", lambda t: t["structure"]["mount"]["front"].pop("stiffness_N_per_m") and
     t["structure"]["mount"]["front"].update(kxx=5e6), "structure.mount.front.kyy", ["missing", "kxx and kyy"]),
    ("cg-twice", lambda t: t["structure"]["casing"].update(cg_position_m=1.2), "structure.casing.cg_position_m",
     ["cg_at", "given too"]),
]


@pytest.mark.parametrize("case, edit, key, phrases", BAD, ids=[b[0] for b in BAD])
def test_bad_structure_is_one_line_exit_2(tmp_path, run_main, repo_root, case, edit, key, phrases):
    tree = _on_pylon_tree(repo_root)
    edit(tree)
    path = _write(tmp_path, tree)
    rc, out, err = run_main(["analyze", path])
    assert rc == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert path in lines[0] and key in lines[0], lines[0]
    for phrase in phrases:
        assert phrase in lines[0], (phrase, lines[0])


def test_a_bearing_given_both_ways_is_one_line_exit_2(tmp_path, run_main, repo_root):
    path = _write(tmp_path, _explicit_with(repo_root, 2, kxx=1.1e8, kyy=1.2e8))
    rc, out, err = run_main(["analyze", path])
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert path in err and "rotor.bearing[2].kxx" in err and "110000000.0" in err and "not both" in err


# ------------------------------------------------------------------------------ per-direction input
STRUCTURE_3BRG = {
    "casing": {"mass_kg": 2800.0, "transverse_inertia_kg_m2": 1900.0, "cg_at": "mounts.centre_of_gravity"},
    "bearing": {"lpt": {"housing_stiffness_N_per_m": 5e8}},
    "mount": {"front": {"at": "mounts.front", "kxx": 5e6, "kyy": 8e6, "cxx": 5e3, "cyy": 5e3},
              "rear": {"at": "mounts.rear", "stiffness_N_per_m": 5e6, "damping_Ns_per_m": 2e3}},
}


def _numbers(node, prefix=""):
    """Every number of a JSON tree as (dotted key, value)."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _numbers(v, f"{prefix}{k}.")
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _numbers(v, f"{prefix}{i}.")
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield prefix, float(node)


def _same(a: dict, b: dict, skip=("architecture",)):
    left, right = dict(_numbers(a)), dict(_numbers(b))
    left = {k: v for k, v in left.items() if k.split(".")[0] not in skip}
    right = {k: v for k, v in right.items() if k.split(".")[0] not in skip}
    assert set(left) == set(right)
    for k, v in left.items():
        assert right[k] == pytest.approx(v, rel=1e-10, abs=1e-300), k


def test_a_bearing_per_direction_but_isotropic_gives_the_isotropic_numbers(tmp_path, run_main, repo_root):
    """kxx = kyy = k, kxy = kyx = 0 (and cxx = cyy) against stiffness_N_per_m = k: on a structure,
    every analyze number to 1e-10; on rigid ground, today's numbers to 1e-10 (the per-direction
    form adds the real-coordinate section, whose numbers are checked on the structure)."""
    iso = _tree(repo_root / EXPLICIT)
    iso["rotor"]["bearing"][2]["damping_Ns_per_m"] = 2e4
    per = copy.deepcopy(iso)
    b = per["rotor"]["bearing"][2]
    k, c = b.pop("stiffness_N_per_m"), b.pop("damping_Ns_per_m")
    b.update(kxx=k, kyy=k, kxy=0.0, kyx=0.0, cxx=c, cyy=c)
    today_iso = _analyze(run_main, _write(tmp_path, iso, "iso.toml"))
    today_per = _analyze(run_main, _write(tmp_path, per, "per.toml"))
    _same({k_: v for k_, v in today_iso.items()}, {k_: v for k_, v in today_per.items()
                                                    if k_ not in ("structure", "structure_modes")}
          | {"bearings": {n: {k2: v2 for k2, v2 in e.items() if k2 not in ("orbit", "coupled_force_N")}
                          for n, e in today_per["bearings"].items()}})
    iso["structure"] = copy.deepcopy(STRUCTURE_3BRG)
    per["structure"] = copy.deepcopy(STRUCTURE_3BRG)
    _same(_analyze(run_main, _write(tmp_path, iso, "iso_s.toml")),
          _analyze(run_main, _write(tmp_path, per, "per_s.toml")),
          skip=("architecture", "design_source"))


def test_an_anisotropic_bearing_whirls_elliptically(tmp_path, run_main, repo_root):
    """kxx != kyy: the journal's orbit is an ellipse (minor < major); the complex form (and the
    sizing) sees the mean stiffness, the JSON carries every coefficient."""
    tree = _tree(repo_root / EXPLICIT)
    b = tree["rotor"]["bearing"][2]
    b.pop("stiffness_N_per_m")
    b.update(kxx=0.8e8, kyy=1.4e8, kxy=0.1e8, kyx=-0.1e8)
    path = _write(tmp_path, tree)
    data = _analyze(run_main, path)
    front = data["bearings"]["front"]
    assert front["stiffness_N_per_m"] == pytest.approx(1.1e8)
    assert front["orbit"]["minor_m"] < 0.95 * front["orbit"]["major_m"]
    assert data["structure"]["bearings"]["front"]["coefficients"]["kxy"] == 0.1e8
    assert data["structure"]["model"] == "rigid ground, real coordinates"


# ------------------------------------------------------------------------------ the README
def test_the_readme_paste_is_the_programs(run_main, repo_root):
    readme = (repo_root / "README.md").read_text(encoding="utf-8")
    import re

    m = re.search(r"`sizer analyze architectures/coupled/nsa_1hpt_on_pylon.toml` prints today's report.*?\n\n```\n"
                  r"(.*?)```", readme, re.S)
    assert m, "the pasted on-pylon analyze run is gone from the README"
    rc, out, err = run_main(["analyze", "architectures/coupled/nsa_1hpt_on_pylon.toml"])
    assert rc == 0, err
    assert out[out.index("The engine around the rotor ([structure])"):] == m.group(1)


def test_every_structure_json_key_is_in_the_readme(tmp_path, run_main, repo_root):
    import re

    readme = (repo_root / "README.md").read_text(encoding="utf-8")
    words = set(re.findall(r"[A-Za-z_][A-Za-z0-9_.]*", readme))
    tree = _tree(repo_root / EXPLICIT)
    b = tree["rotor"]["bearing"][2]
    b.pop("stiffness_N_per_m")
    b.update(kxx=0.8e8, kyy=1.4e8)
    names = {"front", "rear", "lpt"}
    found = set()
    for data in (_analyze(run_main, "architectures/coupled/nsa_1hpt_on_pylon.toml"),
                 _analyze(run_main, _write(tmp_path, tree))):
        found |= json_keys({"structure_modes": data["structure_modes"], "structure": data["structure"],
                            "bearings": data["bearings"], "mounts": data["mounts"]}, names)
    missing = sorted(k for k in found if k not in words and not re.fullmatch(r"(bearing|mount)_\w+_N", k))
    assert not missing, missing


# ------------------------------------------------------------------------------ housings and the pylon
def _structure_numbers(data):
    return {"structure_modes": data["structure_modes"],
            "mounts": {n: {k: v for k, v in m.items() if k != "free_body_rotating_N"}      # rigid ground's
                       for n, m in data["structure"]["mounts"].items()},
            "fan_orbit": data["structure"]["fan_orbit"],
            "forces": {n: b["coupled_force_N"] for n, b in data["bearings"].items()}}


def test_a_massless_housing_is_a_spring_in_series(tmp_path, run_main, repo_root):
    """housing_stiffness_N_per_m = k_h behind a bearing k_b is one spring k_b k_h / (k_b + k_h) on
    the casing: the coupled modes, mount loads, fan orbit and bearing forces to 1e-9."""
    k_b, k_h = 1.1e8, 4.0e8
    housed = _on_pylon_tree(repo_root)
    housed["structure"]["bearing"] = {"front": {"housing_stiffness_N_per_m": k_h}}
    series = _on_pylon_tree(repo_root)
    series["bearings"]["front_stiffness_N_per_m"] = k_b * k_h / (k_b + k_h)
    a = _structure_numbers(_analyze(run_main, _write(tmp_path, housed, "housed.toml")))
    b = _structure_numbers(_analyze(run_main, _write(tmp_path, series, "series.toml")))
    for (key, x), (_, y) in zip(sorted(_numbers(a)), sorted(_numbers(b))):
        assert x == pytest.approx(y, rel=1e-9, abs=1e-12), key


def test_a_stiff_pylon_is_the_ground(tmp_path, run_main, repo_root):
    """[structure.pylon] with a spring of 1e15 N/m: the mounts' loads and the modes of the pylon-less
    layout to 1e-6 (the pylon's own mode, far above the ceiling, does not appear)."""
    tree = _on_pylon_tree(repo_root)
    tree["structure"]["pylon"] = {"mass_kg": 500.0, "stiffness_N_per_m": STIFF_MOUNT}
    on_pylon = _analyze(run_main, _write(tmp_path, tree))
    ground = _analyze(run_main, str(repo_root / ON_PYLON["NSA-1HPT"]))
    assert on_pylon["structure"]["pylon"] == {"mass_kg": 500.0}
    a, b = _structure_numbers(on_pylon), _structure_numbers(ground)
    assert [m["speed_rad_s"] for m in a["structure_modes"]] == pytest.approx(
        [m["speed_rad_s"] for m in b["structure_modes"]], rel=1e-6)
    for name in ("front", "rear"):
        assert a["mounts"][name]["force_N"] == pytest.approx(b["mounts"][name]["force_N"], rel=1e-6)


def test_a_housing_per_direction_but_isotropic_is_the_isotropic_one(tmp_path, run_main, repo_root):
    iso, per = _on_pylon_tree(repo_root), _on_pylon_tree(repo_root)
    iso["structure"]["bearing"] = {"rear": {"housing_stiffness_N_per_m": 3e8, "housing_damping_Ns_per_m": 1e3,
                                            "housing_mass_kg": 20.0}}
    per["structure"]["bearing"] = {"rear": {"housing_kxx": 3e8, "housing_kyy": 3e8, "housing_kxy": 0.0,
                                            "housing_cxx": 1e3, "housing_cyy": 1e3, "housing_mass_kg": 20.0}}
    _same(_analyze(run_main, _write(tmp_path, iso, "iso.toml")), _analyze(run_main, _write(tmp_path, per, "per.toml")),
          skip=("architecture", "design_source"))


def test_a_sized_stiffness_scales_a_bearing_given_per_direction(repo_root):
    """The design variable of a bearing given per direction is its mean direct stiffness: a design
    scales every coefficient by (design / layout) and the layout tree written back (design_tree,
    what the uncertainty study re-validates) holds the scaled coefficients, not a second form."""
    from sizer.architecture import architecture_from_dict
    from sizer.design import apply_design

    tree = _tree(repo_root / EXPLICIT)
    b = tree["rotor"]["bearing"][2]
    b.pop("stiffness_N_per_m")
    b.update(kxx=0.8e8, kyy=1.4e8, kxy=1e7, cxx=2e4, cyy=4e4)
    arch = architecture_from_dict(tree)
    assert arch.rotor.bearing("front").stiffness_N_per_m == pytest.approx(1.1e8)
    design = {"bearing_front_stiffness_N_per_m": 2.2e8, "bearing_front_damping_Ns_per_m": 6e4}
    rotor = apply_design(arch.rotor, arch.variables("fe"), design)
    c = real_system(arch, rotor).connection("front", "bearing").coefficients
    assert (c.kxx, c.kyy, c.kxy, c.kyx) == pytest.approx((1.6e8, 2.8e8, 2e7, 0.0), rel=1e-12)
    assert (c.cxx, c.cyy) == pytest.approx((4e4, 8e4), rel=1e-12)
    again = architecture_from_dict(arch.design_tree(design), validated=True)
    assert again.bearing_coefficients["front"] == c
    assert again.rotor.bearing("front").stiffness_N_per_m == pytest.approx(2.2e8, rel=1e-12)
