"""One canonical rotor schema: the two-part NSA form is a preset that expands into the segment,
disk and bearing lists, and the FE rotor built from them is the one the two-part form always gave.

The reference here is the code path the two-part form had before it became a preset, kept in
this file: the FE rotor written straight from the [shaft.a]/[shaft.b]/[bearings]/[mounts]
tables (rear bearing, part A, front bearing, part B, fan; the mounts tied to the bearings with
the lever arms of fig. 25), assembled element by element from ``shaft_element`` and
``disk_element``. Every matrix must match to the last bit (``np.array_equal``), for every shipped
layout, the variants the tests build (another beam theory, a coarse mesh, dampers, another
Poisson's ratio) and a batch of samples (numpy arrays in the leaves, as the uncertainty path
builds them).
"""

from __future__ import annotations

import copy
import os
import re
import subprocess
import sys
import tomllib

import casadi as ca
import numpy as np
import pytest

from conftest import REPO_ROOT
from sizer.architecture import architecture_from_dict, load_architecture
from sizer.design import apply_design
from sizer.errors import InputError
from sizer.model.fe.elements import Element, ElementMatrices, disk_element, shaft_element
from sizer.model.fe.rotor import Bearing, Disk, MountLayout, Point, RotorModel, Segment, assemble

LAYOUTS = ("nsa_1hpt", "nsa_2hpt", "nsa_1hpt_3brg", "nsa_1hpt_geometry_fan", "nsa_1hpt_scaled_fan")


def _tree(name):
    return tomllib.loads((REPO_ROOT / "architectures" / f"{name}.toml").read_text(encoding="utf-8"))


def _variants():
    out = {name: _tree(name) for name in LAYOUTS}
    t = _tree("nsa_1hpt")
    t["mesh"] = {"element": "rayleigh", "shaft_a_elements": 5, "shaft_b_elements": 3}
    out["nsa_1hpt rayleigh, coarse"] = t
    t = _tree("nsa_2hpt")
    t["mesh"] = {"element": "euler-bernoulli"}
    out["nsa_2hpt euler-bernoulli"] = t
    t = _tree("nsa_1hpt")
    t["bearings"].update(rear_damping_Ns_per_m=3e5, front_damping_Ns_per_m=1e5)
    out["nsa_1hpt damped"] = t
    t = _tree("nsa_1hpt")
    t["shaft"]["a"]["poisson_ratio"], t["shaft"]["b"]["poisson_ratio"] = 0.29, 0.33
    out["nsa_1hpt poisson"] = t
    t = _tree("nsa_1hpt")
    t["fan"]["polar_inertia_kg_m2"], t["fan"]["transverse_inertia_kg_m2"] = 10.0, 30.0     # a slender fan
    t["bearings"].pop("front_intact_stiffness_N_per_m")
    out["nsa_1hpt slender fan, no fuse stiffness"] = t
    t = _tree("nsa_1hpt_3brg")
    t["rotor"]["element"] = "rayleigh"
    for s in t["rotor"]["segment"]:
        s.pop("elements")
    out["nsa_1hpt_3brg rayleigh, default mesh"] = t
    return out


VARIANTS = _variants()


def _old_two_part_rotor(arch) -> RotorModel:
    """The FE rotor as the two-part form built it before the canonical lists (validated tree)."""
    tree, fan = arch.data, arch.fan
    shaft, bearings, mesh, m = tree["shaft"], tree["bearings"], tree.get("mesh", {}), tree["mounts"]
    elements = {"a": mesh.get("shaft_a_elements", 16), "b": mesh.get("shaft_b_elements", 8)}
    lengths = {"a": tree["rotor"]["bearing_span_m"], "b": tree["rotor"]["overhang_m"]}
    segments = tuple(Segment(f"shaft_{p}", lengths[p], shaft[p]["inner_radius_m"], shaft[p]["outer_radius_m"],
                             shaft[p]["youngs_modulus_Pa"], shaft[p].get("poisson_ratio", 0.3),
                             shaft[p]["density_kg_per_m3"], elements[p]) for p in ("a", "b"))
    rear = Bearing("rear", 0, bearings["rear_stiffness_N_per_m"], bearings.get("rear_damping_Ns_per_m", 0.0))
    front = Bearing("front", 1, bearings["front_stiffness_N_per_m"], bearings.get("front_damping_Ns_per_m", 0.0),
                    bearings.get("front_intact_stiffness_N_per_m"), bearings.get("front_fuse_load_N"))
    mounts = MountLayout(front=Point(1, -(m["L2_m"] - m["L3_m"])), rear=Point(0, -(m["L6_m"] - m["L5_m"])),
                         centre_of_gravity=Point(1, -(m["L2_m"] + m["L4_m"])), thrust_point=Point(1, -m["L2_m"]),
                         thrust_offset_m=m["L7_m"], thrust_angle_rad=m["thrust_angle_rad"],
                         net_thrust_N=m["net_thrust_N"], engine_mass_kg=m["engine_mass_kg"],
                         gravity_m_per_s2=m["gravity_m_per_s2"])
    return RotorModel(segments=segments, disks=(Disk("fan", 2, fan.mass_kg, fan.polar_inertia_kg_m2,
                                                     fan.transverse_inertia_kg_m2),),
                      bearings=(rear, front), mounts=mounts, station_names=("rear bearing", "front bearing", "fan"),
                      eccentricity_m=fan.eccentricity_m, operating_speed_rad_s=tree["rotor"]["operating_speed_rad_s"],
                      lp_shaft_torque_Nm=tree["rotor"]["lp_shaft_torque_Nm"],
                      theory=mesh.get("element", "timoshenko"))


def _old_assemble(model: RotorModel, bearing_stiffness=None):
    """K, M, P, C added up straight from the element functions (numbers or batches)."""
    n = model.dof_count
    batch = model.batch_shape()
    K, M, P, C = (np.zeros(tuple(batch) + (n, n)) for _ in range(4))
    node = 0
    for s in model.segments:
        ke, me, pe = shaft_element(s.length_m / s.elements, s.inner_radius_m, s.outer_radius_m, s.youngs_modulus_Pa,
                                   s.poisson_ratio, s.density_kg_per_m3, model.theory)
        for _ in range(s.elements):
            sl = slice(2 * node, 2 * node + 4)
            K[..., sl, sl] += ke
            M[..., sl, sl] += me
            P[..., sl, sl] += pe
            node += 1
    nodes = model.station_nodes()
    for d in model.disks:
        md, pd = disk_element(d.mass_kg, d.polar_inertia_kg_m2, d.transverse_inertia_kg_m2)
        i = 2 * nodes[d.station]
        M[..., i:i + 2, i:i + 2] += md
        P[..., i:i + 2, i:i + 2] += pd
    for b in model.bearings:
        i = 2 * nodes[b.station]
        K[..., i, i] += (bearing_stiffness or {}).get(b.name, b.stiffness_N_per_m)
        C[..., i, i] += b.damping_Ns_per_m
    return K, M, P, C


def _assert_same_matrices(rotor, reference_rotor):
    stiff = {b.name: b.intact_stiffness_N_per_m for b in rotor.bearings if b.intact_stiffness_N_per_m is not None}
    for intact in ({}, stiff):
        new = assemble(rotor, bearing_stiffness=intact or None)
        for name, old in zip("KMPC", _old_assemble(reference_rotor, intact or None)):
            assert np.array_equal(np.asarray(getattr(new, name)), old), name


@pytest.mark.parametrize("name", list(VARIANTS))
def test_fe_matrices_are_those_of_the_old_path(name):
    arch = architecture_from_dict(VARIANTS[name], source=f"{name}.toml")
    if arch.form == "two-part":
        reference = _old_two_part_rotor(arch)
        assert arch.rotor == reference           # every field, exactly
        assert arch.canonical["rotor"]["segment"][0]["length_variable"] == "bearing_span_m"
    else:
        reference = arch.rotor
    _assert_same_matrices(arch.rotor, reference)
    # a design applied moves the same numbers in both
    variables = arch.variables("fe")
    design = {v.name: v.get(arch.rotor) * 1.07 + (2e5 if v.kind == "damping" else 0.0) for v in variables}
    _assert_same_matrices(apply_design(arch.rotor, variables, design), apply_design(reference, variables, design))


@pytest.mark.parametrize("name", ["nsa_1hpt", "nsa_2hpt", "nsa_1hpt_3brg"])
def test_a_batch_of_samples_gives_the_old_matrices(name):
    arch = load_architecture(REPO_ROOT / "architectures" / f"{name}.toml")
    data = copy.deepcopy(dict(arch.data))
    spread = np.array([0.9, 1.0, 1.1])
    data["fan"]["hub_mass_kg"] = data["fan"]["hub_mass_kg"] * spread
    if arch.form == "two-part":
        data["rotor"]["overhang_m"] = data["rotor"]["overhang_m"] * spread
        data["bearings"]["rear_stiffness_N_per_m"] = data["bearings"]["rear_stiffness_N_per_m"] * spread[::-1]
    else:
        data["rotor"]["segment"][-1]["length_m"] = data["rotor"]["segment"][-1]["length_m"] * spread
    batch = architecture_from_dict(data, source=name, validated=True)
    assert batch.rotor.batch_shape() == (3,)
    _assert_same_matrices(batch.rotor, _old_two_part_rotor(batch) if arch.form == "two-part" else batch.rotor)


def test_the_symbolic_matrices_are_those_of_the_element_functions():
    """The NLP's CasADi matrices through the Element base: the same expressions, evaluated at
    the layout's design to the last bit of the numeric ones."""
    arch = load_architecture(REPO_ROOT / "architectures" / "nsa_1hpt.toml")
    variables = arch.variables("fe")
    x = {v.name: ca.SX.sym(v.name) for v in variables}
    mats = assemble(apply_design(arch.rotor, variables, x))
    f = ca.Function("f", list(x.values()), [mats.K, mats.M, mats.P, mats.C])
    values = f(*[v.get(arch.rotor) for v in variables])
    layout = assemble(apply_design(arch.rotor, variables, {v.name: v.get(arch.rotor) for v in variables}))
    for got, name in zip(values, "KMPC"):
        assert np.allclose(np.array(got), getattr(layout, name), rtol=1e-14, atol=0.0), name


def test_the_elements_give_m_c_k_g():
    """Each part of the rotor is an Element with its own degrees of freedom; the numbers are
    written out from the element formulas (Friswell et al. 5.63, a rigid disk, a spring)."""
    seg = Segment("s", 1.0, 0.0, 0.05, 200e9, 0.3, 7800.0, 4)
    disk = Disk("d", 1, 10.0, 0.4, 0.2)
    brg = Bearing("b", 0, 1e8, 2e3)
    assert all(isinstance(e, Element) for e in (seg, disk, brg))
    assert (seg.DOFS, disk.DOFS, brg.DOFS) == (4, 2, 1)
    em = seg.matrices("euler-bernoulli")
    mass = 7800.0 * np.pi * 0.05**2 * 0.25                  # rho A L of one of the four elements
    assert em.M[0, 0] == pytest.approx(156.0 / 420.0 * mass, rel=1e-14) and em.C is None
    ei = 200e9 * np.pi / 4 * 0.05**4
    assert em.K[0, 0] == pytest.approx(12.0 * ei / 0.25**3, rel=1e-14)
    assert not np.any(em.G)                                  # Euler-Bernoulli: no shaft gyroscopics
    dm = disk.matrices()
    assert (dm.K, dm.C) == (None, None) and dm.M[1, 1] == 0.2 and dm.G[1, 1] == 0.4 and dm.M[0, 0] == 10.0
    assert brg.matrices() == ElementMatrices(K=1e8, C=2e3)
    assert brg.matrices(stiffness=3e8).K == 3e8


def _readme_list_form() -> dict:
    readme = (REPO_ROOT / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("**One rotor schema.**"):]
    block = re.search(r"```toml\n(.*?)```", section, re.S).group(1)
    tree = tomllib.loads(block)
    nsa = _tree("nsa_1hpt")
    return {"name": nsa["name"], "fan": nsa["fan"], **tree}


def test_the_readme_list_form_of_nsa_1hpt_is_its_rotor():
    two_part = load_architecture(REPO_ROOT / "architectures" / "nsa_1hpt.toml")
    listed = architecture_from_dict(_readme_list_form(), source="readme.toml")
    assert listed.form == "explicit" and not listed.has_reduced_model
    assert listed.variables("fe") == two_part.variables("fe")
    _assert_same_matrices(listed.rotor, two_part.rotor)
    for point in ("front", "rear", "centre_of_gravity", "thrust_point"):
        assert listed.rotor.point_z(getattr(listed.rotor.mounts, point)) == pytest.approx(
            two_part.rotor.point_z(getattr(two_part.rotor.mounts, point)), abs=1e-12)
    # the preset's expansion is this very list form (its defaults filled in)
    written = _readme_list_form()["rotor"]
    for key in ("segment", "bearing"):
        for got, entry in zip(two_part.canonical["rotor"][key], written[key], strict=True):
            assert {k: got[k] for k in entry} == entry


def test_keys_are_named_as_the_file_writes_them():
    two_part = load_architecture(REPO_ROOT / "architectures" / "nsa_1hpt.toml")
    assert two_part.file_key("rotor.segment[0].outer_radius_m") == "shaft.a.outer_radius_m"
    assert two_part.file_key("rotor.segment[0].length_m") == "rotor.bearing_span_m"
    assert two_part.file_key("rotor.segment[1].length_m") == "rotor.overhang_m"
    assert two_part.file_key("rotor.bearing[1].intact_stiffness_N_per_m") == "bearings.front_intact_stiffness_N_per_m"
    assert two_part.file_key("rotor.bearing[0].intact_stiffness_N_per_m") is None    # the rear has no fuse
    assert two_part.file_key("rotor.segment[0].elements") is None    # the [mesh] counts do not follow a length
    listed = load_architecture(REPO_ROOT / "architectures" / "nsa_1hpt_3brg.toml")
    assert listed.file_key("rotor.bearing[2].stiffness_N_per_m") == "rotor.bearing[2].stiffness_N_per_m"
    # the warning of a swapped fused support names the file's key in either form
    tree = _tree("nsa_1hpt")
    tree["bearings"]["front_intact_stiffness_N_per_m"] = 5e7
    (warning,) = architecture_from_dict(tree, source="soft.toml").warnings
    assert warning.key == "bearings.front_intact_stiffness_N_per_m"
    assert "bearings.front_stiffness_N_per_m = 1.1e+08 N/m" in str(warning)
    tree = _readme_list_form()
    tree["rotor"]["bearing"][1]["intact_stiffness_N_per_m"] = 5e7
    (warning,) = architecture_from_dict(tree, source="soft.toml").warnings
    assert warning.key == "rotor.bearing[1].intact_stiffness_N_per_m"


def test_a_design_is_written_where_the_file_keeps_it():
    two_part = load_architecture(REPO_ROOT / "architectures" / "nsa_1hpt.toml")
    tree = two_part.design_tree({"shaft_a_wall_m": 0.008, "bearing_span_m": 1.7, "bearing_front_damping_Ns_per_m": 1e5,
                                 "not_a_variable_m": 3.0})
    assert tree["shaft"]["a"]["outer_radius_m"] == 0.055 and tree["shaft"]["a"]["inner_radius_m"] == 0.055 - 0.008
    assert tree["rotor"]["bearing_span_m"] == 1.7 and tree["bearings"]["front_damping_Ns_per_m"] == 1e5
    assert "mesh" not in tree and "not_a_variable_m" not in str(tree)
    assert two_part.data["rotor"]["bearing_span_m"] == 1.63              # the layout's own tree is untouched
    again = architecture_from_dict(tree, validated=True)
    assert again.rotor.segment("shaft_a").length_m == 1.7 and again.rotor.bearing("front").damping_Ns_per_m == 1e5


def test_a_two_part_layout_and_its_errors_are_unchanged(layout_dict):
    """The preset keeps the file's own key names in its errors (one line, exit 2 at the CLI)."""
    tree = layout_dict("NSA-1HPT")
    tree["shaft"]["a"]["inner_radius_m"] = 0.06
    with pytest.raises(InputError) as exc:
        architecture_from_dict(tree, source="bore.toml")
    assert exc.value.key == "shaft.a.inner_radius_m" and "shaft.a.outer_radius_m = 0.055" in str(exc.value)


def test_a_length_variable_has_a_length_name(layout_dict):
    tree = _tree("nsa_1hpt_3brg")
    tree["rotor"]["segment"][3]["length_variable"] = "fan_shaft_wall_m"
    with pytest.raises(InputError) as exc:
        architecture_from_dict(tree, source="wall.toml")
    assert exc.value.key == "rotor.segment[3].length_variable" and "not a radius or wall name" in str(exc.value)


def test_constraints_do_not_import_the_layout_module(tmp_path):
    code = ("import sys, sizer.constraints; from sizer._schema import apply_overrides; "
            "assert 'sizer.architecture' not in sys.modules, 'imported'")
    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT), "PYTHONDONTWRITEBYTECODE": "1"}
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
