"""The design variables: each kind declared once in sizer.design, and everything that names,
bounds, checks or substitutes a variable derives from that declaration.

The bug this fixes: a layout may name a segment's length as a design variable of any name
ending in _m (``length_variable``), but the constraint file's [design.*] name pattern took only
``*_outer_radius_m``, ``*_wall_m``, ``*_length_m`` and ``bearing_span_m``: ``[design.fan_overhang_m]``
was an unknown key, so that variable could not be bounded.
"""

from __future__ import annotations

import tomllib

import pytest

from conftest import REPO_ROOT
from sizer._schema import QUANTITY_RANGES
from sizer.analysis import with_design
from sizer.architecture import architecture_from_dict, load_architecture
from sizer.constraints import DESIGN_VARIABLES, constraints_from_dict
from sizer.design import KINDS, NAME_PATTERN, NSA_BOUNDS, REDUCED_FIELDS, design_quantity, kind_of, unit_of
from sizer.errors import InputError
from sizer.sizing.variables import check_design_keys, resolve_bounds
from sizer.units import display

LAYOUTS = ("nsa_1hpt", "nsa_2hpt", "nsa_1hpt_3brg", "nsa_1hpt_geometry_fan", "nsa_1hpt_scaled_fan")
OBJECTIVE = {"objective": {"minimize": "peak_mount_load"}}


def _overhang_layout():
    """NSA-1HPT-3B with the fan shaft's aft part as the length variable fan_overhang_m."""
    tree = tomllib.loads((REPO_ROOT / "architectures" / "nsa_1hpt_3brg.toml").read_text(encoding="utf-8"))
    seg = next(s for s in tree["rotor"]["segment"] if s["name"] == "fan_shaft")
    seg["length_variable"] = "fan_overhang_m"
    return architecture_from_dict(tree, source="overhang.toml")


def test_a_declared_length_variable_can_be_bounded():
    arch = _overhang_layout()
    names = [v.name for v in arch.variables("fe")]
    assert "fan_overhang_m" in names and "bearing_span_m" in names
    cons = constraints_from_dict({**OBJECTIVE, "design": {"fan_overhang_m": {"lower": 0.20, "upper": 0.30}}},
                                 source="overhang_set.toml")
    check_design_keys(arch.variables("fe"), cons, arch.name)
    bounds = resolve_bounds(arch.variables("fe"), arch.design("fe"), cons)
    assert (bounds["fan_overhang_m"].lower, bounds["fan_overhang_m"].upper) == (0.20, 0.30)
    assert bounds["fan_overhang_m"].source == "constraint file"
    # its default: 0.8-1.2 x the layout's 0.25 m (the length kind's declaration)
    default = resolve_bounds(arch.variables("fe"), arch.design("fe"), constraints_from_dict(OBJECTIVE))
    assert default["fan_overhang_m"].lower == pytest.approx(0.20, rel=1e-12)
    assert default["fan_overhang_m"].upper == pytest.approx(0.30, rel=1e-12)


def test_a_length_bound_is_range_checked_as_a_length():
    with pytest.raises(InputError) as exc:
        constraints_from_dict({**OBJECTIVE, "design": {"fan_overhang_m": {"upper": 1e308}}}, source="c.toml")
    assert exc.value.key == "design.fan_overhang_m.upper" and "a length" in str(exc.value)


@pytest.mark.parametrize("layout", LAYOUTS)
def test_every_variable_of_a_layout_can_be_bounded(layout):
    """Every variable any shipped layout declares passes the constraint schema and the layout
    check, with bounds inside its quantity class (a damper from 0)."""
    arch = load_architecture(REPO_ROOT / "architectures" / f"{layout}.toml")
    design = {}
    for v in arch.variables("fe"):
        lo, hi = QUANTITY_RANGES[v.quantity][:2]
        base = v.get(arch.rotor)
        design[v.name] = {"lower": 0.0 if v.kind == "damping" else max(lo, 0.5 * base), "upper": max(2.0 * base, 1.0)
                          if v.kind == "damping" else min(hi, 2.0 * base)}
    cons = constraints_from_dict({**OBJECTIVE, "design": design}, source="all.toml")
    check_design_keys(arch.variables("fe"), cons, arch.name)
    bounds = resolve_bounds(arch.variables("fe"), arch.design("fe"), cons)
    assert all(b.source == "constraint file" and not b.frozen for b in bounds.values())


def test_the_grammar_names_every_variable_of_its_kind():
    for layout in LAYOUTS:
        arch = load_architecture(REPO_ROOT / "architectures" / f"{layout}.toml")
        for v in arch.variables("fe"):
            assert NAME_PATTERN.match(v.name), v.name
            assert kind_of(v.name).name == v.kind, v.name
            assert unit_of(v.name) == v.unit == KINDS[v.kind].unit
    for name in ("shaft_a_inner_radius_m", "Shaft_m", "bearing_x_stiffness_N", "shaft_a_outer_radius"):
        assert not NAME_PATTERN.match(name), name
    assert design_quantity("shaft_a_wall_m") == "clearance" and design_quantity("fan_overhang_m") == "length"


def test_each_kind_declares_its_units_and_a_reason():
    for kind in KINDS.values():
        assert kind.display_unit == display(1.0, kind.unit)[1]          # the reports' unit of that SI unit
        assert kind.quantity in QUANTITY_RANGES and QUANTITY_RANGES[kind.quantity][2] == kind.unit
        assert len(kind.bounds.why) > 20
    assert KINDS["damping"].default_frozen and KINDS["damping"].zero_allowed
    assert not any(k.default_frozen for name, k in KINDS.items() if name != "damping")


def test_the_thesis_variables_derive_from_one_table():
    """The reduced model's seven variables, in its order (thesis section 5), and the
    RotorParameters fields they set: a wall sets the bore."""
    assert DESIGN_VARIABLES == tuple(NSA_BOUNDS) == (
        "shaft_a_outer_radius_m", "shaft_a_wall_m", "shaft_b_outer_radius_m", "shaft_b_wall_m",
        "bearing_rear_stiffness_N_per_m", "bearing_front_stiffness_N_per_m", "bearing_span_m")
    assert REDUCED_FIELDS == {
        "shaft_a_outer_radius_m": "shaft_a_outer_radius_m", "shaft_a_wall_m": "shaft_a_inner_radius_m",
        "shaft_b_outer_radius_m": "shaft_b_outer_radius_m", "shaft_b_wall_m": "shaft_b_inner_radius_m",
        "bearing_rear_stiffness_N_per_m": "bearing_rear_stiffness_N_per_m",
        "bearing_front_stiffness_N_per_m": "bearing_front_stiffness_N_per_m", "bearing_span_m": "span_m"}
    arch = load_architecture(REPO_ROOT / "architectures" / "nsa_1hpt.toml")
    design = dict(arch.design("reduced"), shaft_a_outer_radius_m=0.06, shaft_a_wall_m=0.008, shaft_b_wall_m=0.01,
                  bearing_front_stiffness_N_per_m=6e7, bearing_span_m=1.7)
    p = with_design(arch.parameters, design)
    assert p.shaft_a_inner_radius_m == 0.06 - 0.008 and p.shaft_b_inner_radius_m == 0.1917 - 0.01
    assert p.span_m == 1.7 and p.bearing_front_stiffness_N_per_m == 6e7 and p.overhang_m == 0.6506
    # the reduced model and the FE rotor read the same design the same way
    rotor = arch.rotor
    fe = {v.name: v.get(rotor) for v in arch.variables("reduced")}
    assert fe == {k: arch.design("reduced")[k] for k in DESIGN_VARIABLES}
