"""Per-direction (anisotropic) bearings in the two-part NSA form's ``[bearings]``.

``rear_kxx``, ``rear_kyy``, ``rear_kxy``, ``rear_kyx``, ``rear_cxx``, ... (and ``front_...``): the list
form's per-direction keys with the support's name in front, validated the same way.

* Given per direction but isotropic (kxx = kyy = k, cxx = cyy = c), every ``sizer analyze`` number is
  the isotropic layout's to 1e-10, on rigid ground and on the on-pylon structure.
* Anisotropic (kxx = 1.3 k, kyy = 0.7 k on both supports of NSA-1HPT): the natural frequencies at
  rest and at redline, the fan's orbit and the bearing forces against ROSS 2.3 (scratch script in
  tests/data/ross_structure_reference.md, part "nsa"): 1e-7 and 1e-6. Each double frequency at rest
  splits in two, the lower one moving along y (kyy < kxx); the unbalance, which on isotropic
  supports drives only the forward critical, now drives the backward one too, and the orbits are
  ellipses.
* Bad input: one line, exit 2, naming file and key.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from sizer.analysis.structure import real_system, synchronous_criticals
from sizer.architecture import architecture_from_dict
from sizer.design import apply_design
from sizer.model.fe.real import complex_modes, unbalance_response
from test_structure_layouts import _analyze, _same, _write
from test_structure_layouts import _tree as read_tree

NSA = "architectures/nsa_1hpt.toml"
ON_PYLON = "architectures/coupled/nsa_1hpt_on_pylon.toml"
SCALED = "architectures/nsa_1hpt_scaled_fan.toml"
K = 1.10e8                              # both supports of NSA-1HPT (A.2 listing)
REDLINE = 448.9336


def _tree(repo_root, path=NSA) -> dict:
    return read_tree(repo_root / path)


def _per_direction(tree, x=1.0, y=1.0, damping=None):
    b = tree["bearings"]
    for name in ("rear", "front"):
        k = b.pop(f"{name}_stiffness_N_per_m")
        b.update({f"{name}_kxx": x * k, f"{name}_kyy": y * k, f"{name}_kxy": 0.0})
        if damping is not None:
            b.pop(f"{name}_damping_Ns_per_m", None)
            b.update({f"{name}_cxx": damping, f"{name}_cyy": damping})
    return tree


def test_per_direction_but_isotropic_is_the_isotropic_layout(tmp_path, run_main, repo_root):
    """Rigid ground: today's numbers to 1e-10 (the per-direction form adds the real-coordinate
    section); on the pylon, with dampers of 2e4 N s/m: every number to 1e-10."""
    iso = _tree(repo_root)
    per = _per_direction(copy.deepcopy(iso))
    a, b = _analyze(run_main, _write(tmp_path, iso, "iso.toml")), _analyze(run_main, _write(tmp_path, per, "per.toml"))
    assert b["structure"]["model"] == "rigid ground, real coordinates"
    _same(a, {k: v for k, v in b.items() if k not in ("structure", "structure_modes")}
          | {"bearings": {n: {k2: v2 for k2, v2 in e.items() if k2 not in ("orbit", "coupled_force_N")}
                          for n, e in b["bearings"].items()}})
    # the real-coordinate criticals are today's
    assert [m["speed_rad_s"] for m in b["structure_modes"]] == pytest.approx(
        [c["speed_rad_s"] for c in a["critical_speeds"]], rel=1e-9)
    iso = _tree(repo_root, ON_PYLON)
    for name in ("rear", "front"):
        iso["bearings"][f"{name}_damping_Ns_per_m"] = 2e4
    per = _per_direction(copy.deepcopy(iso), damping=2e4)
    _same(_analyze(run_main, _write(tmp_path, iso, "iso_s.toml")),
          _analyze(run_main, _write(tmp_path, per, "per_s.toml")), skip=("architecture", "design_source"))


# ROSS 2.3, scratch script part "nsa": kxx = 1.3 x 1.1e8, kyy = 0.7 x 1.1e8 N/m on both supports, undamped.
# Whirl frequencies [rad/s] below 900 rad/s at rest and at redline (ROSS: B F M B; B F B M)
ROSS_MODES = {0.0: [105.421754, 107.018947, 741.873811, 846.335967],
              REDLINE: [59.194924, 183.231129, 735.091736, 850.839686]}
#: at redline, the fan's unbalance (6.109836616 kg m at node 24): orbit (major, minor) [m] at nodes 0
#: (rear bearing), 16 (front bearing), 24 (fan); bearing force ellipses (major, minor) [N], rear, front
ROSS_ORBITS = {0: (0.00078771321, 0.00049364225), 16: (0.0051514032, 0.0022151242), 24: (0.035297328, 0.03426938)}
ROSS_FORCES = {"rear": (70590.842, 60653.917), "front": (396658.04, 316762.76)}


@pytest.fixture(scope="module")
def anisotropic(repo_root):
    return architecture_from_dict(_per_direction(_tree(repo_root), 1.3, 0.7), source="anisotropic.toml")


def test_anisotropic_nsa_against_ross(anisotropic):
    system = real_system(anisotropic)
    assert anisotropic.rotor.bearing("front").stiffness_N_per_m == pytest.approx(K, rel=1e-15)   # the mean
    for spin, expected in ROSS_MODES.items():
        found = complex_modes(system, spin, max_frequency_rad_s=900.0)
        assert [m.frequency_rad_s for m in found] == pytest.approx(expected, rel=1e-7)
    assert [m.whirl for m in found[:3]] == ["backward", "forward", "backward"]
    response = unbalance_response(system, REDLINE, anisotropic.rotor)
    for node, (major, minor) in ROSS_ORBITS.items():
        orbit = response.orbit(node)
        assert (orbit.major, orbit.minor) == pytest.approx((major, minor), rel=1e-6)
    for name, (major, minor) in ROSS_FORCES.items():
        force = response.force(name, "bearing")
        assert (force.major, force.minor) == pytest.approx((major, minor), rel=1e-6)


def test_anisotropy_splits_the_pairs_and_drives_the_backward_critical(repo_root, anisotropic):
    """At rest each isotropic double frequency (106.45 and 807.92 rad/s) splits into two planar
    modes, the lower one moving along y (the softer kyy), the higher along x. The forward unbalance
    excites on isotropic supports only the forward critical; on these the backward one as well: the
    fan orbit 1e-6 above the backward critical is thousands of times its value at 90 rad/s."""
    iso = architecture_from_dict(_tree(repo_root))
    system = real_system(anisotropic)
    rest = complex_modes(system, 0.0, max_frequency_rad_s=900.0)
    iso_rest = complex_modes(real_system(iso), 0.0, max_frequency_rad_s=900.0)
    assert [m.frequency_rad_s for m in iso_rest] == pytest.approx([106.454, 106.454, 807.915, 807.915], rel=1e-5)
    front = anisotropic.rotor.station_nodes()[1]
    for lower, upper in ((rest[0], rest[1]), (rest[2], rest[3])):
        assert lower.whirl == upper.whirl == "planar"
        shape_lower, shape_upper = lower.shape, upper.shape
        y_lower = abs(shape_lower[4 * front + 1]) / abs(shape_lower[4 * front])
        y_upper = abs(shape_upper[4 * front + 1]) / abs(shape_upper[4 * front])
        assert y_lower > 1e6 and y_upper < 1e-6          # along y, along x
    criticals = synchronous_criticals(system, 900.0)
    backward = next(m.spin_rad_s for m in criticals if m.whirl == "backward")
    assert backward == pytest.approx(93.538, abs=1e-3)
    iso_backward = next(m.spin_rad_s for m in synchronous_criticals(real_system(iso), 900.0) if m.whirl == "backward")

    def rise(arch, critical):
        s = real_system(arch)
        near = unbalance_response(s, critical * (1 + 1e-6), arch.rotor).fan_orbit.major
        return near / unbalance_response(s, 90.0, arch.rotor).fan_orbit.major

    assert rise(anisotropic, backward) > 1000.0
    assert rise(iso, iso_backward) < 2.0
    fan = unbalance_response(system, REDLINE, anisotropic.rotor).fan_orbit
    assert fan.minor < 0.98 * fan.major and fan.whirl == "forward"


def test_analyze_reports_the_anisotropic_nsa(tmp_path, run_main, repo_root):
    data = _analyze(run_main, _write(tmp_path, _per_direction(_tree(repo_root), 1.3, 0.7)))
    front = data["bearings"]["front"]
    assert front["stiffness_N_per_m"] == pytest.approx(K)                    # the complex form's mean
    assert front["coupled_force_N"] == pytest.approx(ROSS_FORCES["front"][0], rel=1e-6)
    assert front["orbit"]["minor_m"] < 0.5 * front["orbit"]["major_m"]
    assert data["structure"]["bearings"]["front"]["coefficients"]["kyy"] == pytest.approx(0.7 * K)


def test_a_sized_stiffness_scales_the_nsa_per_direction_bearing(repo_root):
    """The design's mean stiffness scales kxx and kyy; the tree written back holds the file's keys
    (bearings.front_kxx ...), not a second form, and validates again."""
    arch = architecture_from_dict(_per_direction(_tree(repo_root), 1.3, 0.7))
    design = {"bearing_front_stiffness_N_per_m": 2.2e8}
    rotor = apply_design(arch.rotor, arch.variables("fe"), design)
    c = real_system(arch, rotor).connection("front", "bearing").coefficients
    assert (c.kxx, c.kyy) == pytest.approx((1.3 * 2.2e8, 0.7 * 2.2e8), rel=1e-12)
    tree = arch.design_tree(design)
    assert tree["bearings"]["front_kxx"] == pytest.approx(1.3 * 2.2e8, rel=1e-12)
    assert "front_stiffness_N_per_m" not in tree["bearings"]
    again = architecture_from_dict(tree, validated=True)
    assert again.bearing_coefficients["front"] == c
    assert again.parameters.bearing_front_stiffness_N_per_m == pytest.approx(2.2e8, rel=1e-12)


def _edit(**changes):
    def edit(tree):
        for key, value in changes.items():
            if value is None:
                tree["bearings"].pop(key)
            else:
                tree["bearings"][key] = value
    return edit


BAD = [
    ("both", _edit(rear_kxx=1.2e8, rear_kyy=1.0e8), "bearings.rear_kxx", ["not both", "rear_stiffness_N_per_m"]),
    ("half", _edit(front_stiffness_N_per_m=None, front_kxx=1.2e8), "bearings.front_kyy",
     ["missing", "front_kxx and front_kyy"]),
    ("none", _edit(rear_stiffness_N_per_m=None), "bearings.rear_stiffness_N_per_m", ["rear_kxx and rear_kyy"]),
    ("unknown", _edit(rear_kzz=1e8), "bearings.rear_kzz", ["unknown key"]),
    ("negative", _edit(front_stiffness_N_per_m=None, front_kxx=1.2e8, front_kyy=-1e8), "bearings.front_kyy",
     ["> 0"]),
    ("damping both", _edit(rear_damping_Ns_per_m=2e3, rear_cxx=2e3, rear_cyy=2e3), "bearings.rear_cxx",
     ["not both"]),
]


@pytest.mark.parametrize("case,edit,key,phrases", BAD, ids=[b[0] for b in BAD])
def test_bad_nsa_bearing_is_one_line_exit_2(tmp_path, run_main, repo_root, case, edit, key, phrases):
    tree = _tree(repo_root)
    edit(tree)
    path = _write(tmp_path, tree)
    rc, out, err = run_main(["analyze", path])
    assert rc == 2 and out == "" and "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and path in lines[0] and key in lines[0], err
    for phrase in phrases:
        assert phrase in lines[0], (phrase, lines[0])


def test_the_scaled_fan_takes_per_direction_bearings(tmp_path, run_main, repo_root):
    """The scaled fan supplies both stiffnesses (eq. 110) only when the file gives neither support;
    one given (in either form) needs the other."""
    tree = _tree(repo_root, SCALED)
    tree.setdefault("bearings", {}).update(rear_kxx=1.2e8, rear_kyy=1.0e8)
    rc, out, err = run_main(["analyze", _write(tmp_path, tree, "one.toml")])
    assert rc == 2 and "bearings" in err and "give both stiffnesses or neither" in err
    tree["bearings"].update(front_stiffness_N_per_m=1.1e8)
    data = _analyze(run_main, _write(tmp_path, tree, "both.toml"))
    assert data["bearings"]["rear"]["stiffness_N_per_m"] == pytest.approx(1.1e8)
    assert data["structure"]["bearings"]["rear"]["coefficients"]["kxx"] == pytest.approx(1.2e8)
    assert np.isfinite(data["structure"]["bearings"]["rear"]["coupled_force_N"])
