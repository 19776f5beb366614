"""A design written into a layout's tree, so that samples of the tree are samples about that design."""

from __future__ import annotations

from dataclasses import replace

from ..architecture import architecture_from_dict
from ..design import apply_design
from ..errors import InputError
from ..sizing.fe_problem import rotor_leaves


def design_tree(architecture, design: dict | None) -> dict:
    """The validated layout tree with ``design`` (design-variable values, SI) written in."""
    return architecture.design_tree(design)


def design_architecture(architecture, design: dict | None):
    """The layout with the design written in, checked to be the rotor the sizing evaluates."""
    if not design:
        return architecture
    tree = design_tree(architecture, design)
    arch = architecture_from_dict(tree, architecture.source, architecture.sha256, validated=True)
    arch = replace(arch, length_variables=architecture.length_variables)
    if architecture.coupled:        # the tree holds the [structure]; the rotor stands on it again
        arch = arch.on_structure()
    expected = dict(rotor_leaves(apply_design(architecture.rotor, architecture.variables("fe"),
                                              {k: v for k, v in design.items()
                                               if k in {v.name for v in architecture.variables("fe")}})))
    for path, value in rotor_leaves(arch.rotor):
        ref = float(expected[path])
        if abs(float(value) - ref) > 1e-12 * max(abs(ref), 1e-300) and abs(float(value) - ref) > 1e-15:
            raise InputError(architecture.source, allowed=f"the design cannot be written into this layout: its "
                             f"rotor's {path} would be {float(value):.6g}, the sizing's {ref:.6g}", has_value=False)
    return arch
