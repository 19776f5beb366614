"""The worked example of docs/architecture.md: a new limit on a new quantity, in at most three files.

A toy quantity, a segment's outer radius over its wall thickness R/t, is declared once in a
temporary registry (file 1: here, where a real one goes into ``sizer/quantities.py``), limited in a
constraint file (file 2) and sized with on the FE model. Nothing else is edited: the constraint-file
schema, the NLP's residual, the numpy check, the report label and the reduced model's note come from
the declaration.

Hand calculation (NSA-1HPT, architectures/nsa_1hpt.toml, minimum shaft mass, R_A/t_A <= 6 the only
limit). The shaft mass rho pi L (R^2 - (R - t)^2) falls with R, t and L; at fixed R/t = U it is
rho pi L R^2 (2/U - 1/U^2), still falling with R. So every radius and wall sits at its lower bound
(part A 30 mm, part B 100 mm and 6 mm: sizer/design.py NSA_BOUNDS) and the span at 0.8 x 1.63 m
= 1.304 m, except part A's wall, which the limit holds at t_A = R_A / 6 = 5 mm (the bound is 4 mm,
R/t = 7.5 there). The multiplier, d mass / d U at U = 6, with part A steel (8000 kg/m^3):

    rho pi L R^2 (-2/U^2 + 2/U^3) = 8000 pi 1.304 0.03^2 (-2/36 + 2/216) = -1.36555 kg per unit of R/t
"""

from __future__ import annotations

import math

import pytest

from sizer.architecture import load_architecture
from sizer.constraints import load_constraints
from sizer.errors import InputError
from sizer.quantities import REGISTRY, Quantity, active, using
from sizer.reports.labels import label
from sizer.sizing import size
from sizer.sizing.rows import build_rows

LIMIT = 6.0
R_A, L_A, RHO_A = 0.030, 0.8 * 1.63, 8000.0
MULTIPLIER = RHO_A * math.pi * L_A * R_A**2 * (-2 / LIMIT**2 + 2 / LIMIT**3)


def _radius_to_wall(ctx, segment):
    s = ctx.rotor.segment(segment)
    return s.outer_radius_m / (s.outer_radius_m - s.inner_radius_m)


#: the declaration: key grammar, unit, kind, label, JSON name, documentation and the expression
RADIUS_TO_WALL = Quantity("{segment}_radius_to_wall", "-", "total", "{} outer radius / wall",
                          "geometry.{}.radius_to_wall", "segment {}: outer radius / wall thickness (a toy limit)",
                          design=_radius_to_wall, tables=("limits",))

CONSTRAINTS = f"""
[objective]
minimize = "shaft_mass"

[limits]
shaft_a_radius_to_wall = {LIMIT}
"""


@pytest.fixture(scope="module")
def sized(repo_root, tmp_path_factory):
    path = tmp_path_factory.mktemp("registry") / "toy.toml"
    path.write_text(CONSTRAINTS)
    arch = load_architecture(repo_root / "architectures" / "nsa_1hpt.toml")
    with using(REGISTRY.extended(RADIUS_TO_WALL)):
        cons = load_constraints(path)
        result = size(arch, cons, starts=2, transient=False, analysis=False)
        labelled = label("shaft_a_radius_to_wall")
    return path, arch, result, labelled


def test_the_limit_is_active_at_the_hand_checked_wall(sized):
    _, _, result, _ = sized
    assert result.status == "optimal"
    d = result.design
    assert d["shaft_a_outer_radius_m"] == pytest.approx(R_A, rel=1e-6)
    assert d["shaft_a_wall_m"] == pytest.approx(R_A / LIMIT, rel=1e-6)        # 5 mm, above its 4 mm bound
    assert d["bearing_span_m"] == pytest.approx(L_A, rel=1e-6)
    row = next(c for c in result.constraints if c.limit_key == "limits.shaft_a_radius_to_wall")
    assert row.name == "shaft_a_radius_to_wall" and row.unit == "-" and row.kind == "upper"
    assert row.active and row.value == pytest.approx(LIMIT, rel=1e-6)
    assert row.description == "segment shaft_a: outer radius / wall thickness (a toy limit)"
    assert MULTIPLIER == pytest.approx(-1.36555, abs=1e-5)
    assert row.multiplier == pytest.approx(MULTIPLIER, rel=1e-3)


def test_the_label_and_the_reduced_model_come_from_the_declaration(sized):
    path, _, result, labelled = sized
    assert labelled == "shaft_a outer radius / wall"
    with using(REGISTRY.extended(RADIUS_TO_WALL)):
        rows = build_rows(load_constraints(path), "reduced")
    assert [r.name for r in rows] == ["shaft_a_inner_radius_m", "shaft_b_inner_radius_m"]      # not in the thesis model


def test_the_temporary_registry_leaves_nothing_behind(sized):
    path, arch, _, _ = sized
    assert active() is REGISTRY
    assert REGISTRY.find("shaft_a_radius_to_wall") == (None, None)
    with pytest.raises(InputError, match="limits.shaft_a_radius_to_wall.*unknown key"):
        load_constraints(path)


def test_a_segment_the_layout_does_not_have_is_named(tmp_path, repo_root):
    path = tmp_path / "toy.toml"
    path.write_text(CONSTRAINTS.replace("shaft_a_radius", "shaft_c_radius"))
    arch = load_architecture(repo_root / "architectures" / "nsa_1hpt.toml")
    with using(REGISTRY.extended(RADIUS_TO_WALL)):
        cons = load_constraints(path)
        with pytest.raises(InputError, match="limits.shaft_c_radius_to_wall.*no segment 'shaft_c'"):
            size(arch, cons, starts=1, transient=False, analysis=False)
