"""``SizingResult.design_frame`` lists every design variable of the layout, and the start points'
Halton sequence is scipy's.

The 3-bearing layout (architectures/nsa_1hpt_3brg.toml) has 17 design variables: an outer radius
and a wall for each of its five segments (10), a stiffness and a damper for each of its three
bearings (6) and the span (1); the thesis's seven are among them. Its FE design adds the five
segments' inner radii (outer radius - wall), e.g. lpt_cone 0.104 - 0.008 = 0.096 m.
"""

from __future__ import annotations

import numpy as np
import pytest

from sizer.architecture import load_architecture
from sizer.constraints import constraints_from_dict
from sizer.sizing import SizingResult
from sizer.sizing.starts import halton
from sizer.sizing.variables import resolve_bounds


def _layout_result(arch, model):
    cons = constraints_from_dict({"objective": {"minimize": "shaft_mass"}})
    design = arch.design(model)
    bounds = resolve_bounds(arch.variables(model), design, cons)
    return SizingResult(
        architecture=arch.name, architecture_source=arch.source, constraint_set=cons.name,
        constraint_source=cons.source, status="optimal", objective_name="shaft_mass", objective_unit="kg",
        objective_value=1.0, baseline_objective=1.0, baseline_feasible=True, design=dict(design),
        baseline_design=dict(design), bounds=bounds, constraints=[], baseline_constraints=[], metrics=None,
        baseline_metrics=None, solver={}, model=model)


def test_design_frame_lists_every_variable_of_the_three_bearing_layout(repo_root):
    arch = load_architecture(repo_root / "architectures" / "nsa_1hpt_3brg.toml")
    frame = _layout_result(arch, "fe").design_frame()
    variables = [v.name for v in arch.variables("fe")]
    assert len(variables) == 17
    assert list(frame["variable"])[:17] == variables
    inner = ["lpt_cone_inner_radius_m", "lpt_shaft_inner_radius_m", "shaft_a_inner_radius_m",
             "fan_shaft_inner_radius_m", "shaft_b_inner_radius_m"]
    assert list(frame["variable"])[17:] == inner
    by_name = frame.set_index("variable")
    assert by_name.loc["lpt_cone_inner_radius_m", "baseline"] == pytest.approx(0.096, abs=1e-12)
    assert by_name.loc["bearing_lpt_stiffness_N_per_m", "unit"] == "N/m"
    assert by_name.loc["bearing_lpt_damping_Ns_per_m", "unit"] == "N s/m"
    assert bool(by_name.loc["bearing_lpt_damping_Ns_per_m", "frozen"])          # a damper is frozen by default
    assert by_name.loc["lpt_cone_wall_m", "unit"] == "m"
    assert np.isnan(by_name.loc["lpt_cone_inner_radius_m", "lower"])              # derived, not a variable


def test_design_frame_of_the_reduced_model_keeps_the_thesis_variables(repo_root):
    arch = load_architecture(repo_root / "architectures" / "nsa_1hpt.toml")
    frame = _layout_result(arch, "reduced").design_frame()
    assert list(frame["variable"]) == [
        "shaft_a_outer_radius_m", "shaft_a_wall_m", "shaft_b_outer_radius_m", "shaft_b_wall_m",
        "bearing_rear_stiffness_N_per_m", "bearing_front_stiffness_N_per_m", "bearing_span_m",
        "shaft_a_inner_radius_m", "shaft_b_inner_radius_m"]
    assert frame.set_index("variable").loc["shaft_b_inner_radius_m", "optimum"] == pytest.approx(0.1713)


@pytest.mark.parametrize("dim", [7, 20, 22, 30])
def test_halton_is_scipys_unscrambled_sequence_from_its_first_point(dim):
    """Points 1..n of the radical-inverse sequence (point 0, the origin, skipped), to rounding, in any
    dimension (more than the 20 bases of the first FE table)."""
    from scipy.stats import qmc

    reference = qmc.Halton(dim, scramble=False)
    reference.fast_forward(1)
    ours = halton(9, dim)
    assert np.isfinite(ours).all()
    assert ours == pytest.approx(reference.random(9), abs=1e-15)
