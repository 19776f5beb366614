"""Bounds of the design variables for one sizing: the constraint file's, else the registry's.

The variables themselves (names, units, default bounds and their reasons) live in
:mod:`sizer.design`.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..constraints import ConstraintSet
from ..design import ENGINE_KINDS as DESIGN_ENGINE_KINDS
from ..design import NSA_BOUNDS, DesignVariable, kind_of
from ..errors import InputError

#: the seven variables of the thesis model and their default bounds (kept for reports and tests)
SPECS = {name: bounds for name, (bounds, _) in NSA_BOUNDS.items()}


@dataclass(frozen=True)
class Bounds:
    lower: float
    upper: float
    frozen: bool
    source: str  # "default", "constraint file", "frozen"


#: the variable kinds of the engine around the rotor: a layout with a [structure] sized on rigid ground
#: has none of them, and a set that bounds them (for its coupled sizing) serves it too
ENGINE_KINDS = DESIGN_ENGINE_KINDS


def check_design_keys(variables, constraints: ConstraintSet, layout_name: str, on_rigid_ground: bool = False) -> None:
    """Every [design.<var>] of the set must be a design variable of this layout (the reduced
    model ignores the dampers, with a note; see ``fe_only_keys``). ``on_rigid_ground``: the layout has a
    [structure] but is sized without it, so bounds on its mounts and housings do not apply."""
    names = [v.name for v in variables]
    for key in constraints.design:
        kind = kind_of(key)
        if on_rigid_ground and kind is not None and kind.name in ENGINE_KINDS:
            continue
        if key not in names:
            engine = (" (mount and housing stiffnesses are variables of the coupled engine only: a layout with a "
                      "[structure] that names them)" if kind is not None and kind.name in ENGINE_KINDS else "")
            raise InputError(constraints.source, f"design.{key}", allowed=f"not a design variable of {layout_name}"
                             f"{engine}; its variables are: {', '.join(names)}", has_value=False)


def resolve_bounds(variables: tuple[DesignVariable, ...], baseline: dict, constraints: ConstraintSet
                   ) -> dict[str, Bounds]:
    """Bounds per variable: the constraint file's, else the registry's defaults.

    Default bounds are widened to include the layout's own value so that the starting
    design is always inside them. A frozen variable (by the file, or a damper the file
    gives no bounds) is fixed at the layout value.
    """
    out = {}
    user = constraints.design
    for var in variables:
        base = float(baseline[var.name])
        entry = user.get(var.name, {})
        frozen = entry.get("frozen", var.default_frozen and not ("lower" in entry or "upper" in entry))
        if frozen:
            out[var.name] = Bounds(base, base, True, "frozen" if entry.get("frozen") else "frozen (default)")
            continue
        spec = var.bounds
        lo, hi = (spec.lower * base, spec.upper * base) if spec.relative else (spec.lower, spec.upper)
        lo, hi = min(lo, base), max(hi, base)
        lo = entry.get("lower", lo)
        hi = entry.get("upper", hi)
        source = "constraint file" if ("lower" in entry or "upper" in entry) else "default"
        if not lo < hi:
            key = "lower" if "lower" in entry else "upper"
            raise InputError(constraints.source, f"design.{var.name}.{key}", entry.get(key),
                             f"gives an empty range [{lo:g}, {hi:g}] with the default other bound")
        out[var.name] = Bounds(lo, hi, False, source)
    return out
