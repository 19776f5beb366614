"""A design written into a layout's tree, so that samples of the tree are samples about that design."""

from __future__ import annotations

import copy
from dataclasses import replace

from ..architecture import architecture_from_dict
from ..design import apply_design
from ..errors import InputError
from ..sizing.fe_problem import rotor_leaves


def design_tree(architecture, design: dict | None) -> dict:
    """The validated layout tree with ``design`` (design-variable values, SI) written in."""
    tree = copy.deepcopy(dict(architecture.data))
    variables = architecture.variables("fe")
    names = {v.name for v in variables}
    values = {k: float(v) for k, v in (design or {}).items() if k in names}
    rotor = apply_design(architecture.rotor, variables, values)
    if architecture.form == "two-part":
        for part in ("a", "b"):
            s = rotor.segment(f"shaft_{part}")
            tree["shaft"][part]["outer_radius_m"] = float(s.outer_radius_m)
            tree["shaft"][part]["inner_radius_m"] = float(s.inner_radius_m)
        tree["rotor"]["bearing_span_m"] = float(rotor.segment("shaft_a").length_m)
        for b in rotor.bearings:
            tree["bearings"][f"{b.name}_stiffness_N_per_m"] = float(b.stiffness_N_per_m)
            tree["bearings"][f"{b.name}_damping_Ns_per_m"] = float(b.damping_Ns_per_m)
    else:
        for i, s in enumerate(rotor.segments):
            entry = tree["rotor"]["segment"][i]
            entry.update(outer_radius_m=float(s.outer_radius_m), inner_radius_m=float(s.inner_radius_m),
                         length_m=float(s.length_m), elements=int(s.elements))
        for j, b in enumerate(rotor.bearings):
            entry = tree["rotor"]["bearing"][j]
            entry.update(stiffness_N_per_m=float(b.stiffness_N_per_m), damping_Ns_per_m=float(b.damping_Ns_per_m))
    return tree


def design_architecture(architecture, design: dict | None):
    """The layout with the design written in, checked to be the rotor the sizing evaluates."""
    if not design:
        return architecture
    tree = design_tree(architecture, design)
    arch = architecture_from_dict(tree, architecture.source, architecture.sha256, validated=True)
    arch = replace(arch, length_variables=architecture.length_variables)
    expected = dict(rotor_leaves(apply_design(architecture.rotor, architecture.variables("fe"),
                                              {k: v for k, v in design.items()
                                               if k in {v.name for v in architecture.variables("fe")}})))
    for path, value in rotor_leaves(arch.rotor):
        ref = float(expected[path])
        if abs(float(value) - ref) > 1e-12 * max(abs(ref), 1e-300) and abs(float(value) - ref) > 1e-15:
            raise InputError(architecture.source, allowed=f"the design cannot be written into this layout: its "
                             f"rotor's {path} would be {float(value):.6g}, the sizing's {ref:.6g}", has_value=False)
    return arch
