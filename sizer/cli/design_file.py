"""``--design RESULT.json``: the design of a ``sizer size --json`` result, checked for a layout."""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import InputError, InputWarning
from .common import WARNINGS

# The project's heavier modules (numpy, CasADi, the sizing, studies and reports) are imported inside
# the functions that use them, not at the top: `sizer --help` imports every command module and must
# load neither numpy nor CasADi (tests/test_layering.py::test_help_loads_neither_numpy_nor_casadi).


def load_design(path, architecture, other_layout: bool = False) -> dict:
    """The design of a ``sizer size --json`` result file for ``architecture`` (InputError naming the
    file and the field otherwise). Every value is checked as a layout's value would be; a design
    sized for another layout is refused unless ``other_layout`` and its variables are this
    layout's exactly. A variable the file leaves out keeps the layout's value."""
    from .._schema import Field, check_value, collecting_warnings
    from ..constraints import design_quantity

    p = Path(path)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(p, allowed="no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(p, allowed=f"cannot be read ({exc})") from None
    except json.JSONDecodeError as exc:
        raise InputError(p, allowed=f"not JSON ({exc.msg}, line {exc.lineno}); expected the output of "
                         "sizer size --json") from None
    except RecursionError:
        raise InputError(p, allowed="not JSON this tool can read (nested too deeply); expected the output of "
                         "sizer size --json") from None
    if not isinstance(data, dict):
        raise InputError(p, allowed="expected a JSON object: the output of sizer size --json")
    design = data.get("design")
    if not isinstance(design, dict):
        status = data.get("status")
        if "design" in data:
            raise InputError(p, "design", design, "a table of {variable: value} (SI), as sizer size --json "
                             "writes it")
        raise InputError(p, "design", allowed="missing" + (f" (the sizing's status is {status!r})"
                                                           if isinstance(status, str) else "")
                         + "; expected the output of sizer size --json with an optimal design", has_value=False)
    variables = {v.name: v for v in architecture.variables("fe")}
    bores = {f"{s.name}_inner_radius_m" for s in architecture.rotor.segments}
    sized_for = data.get("architecture")
    if "architecture" not in data:
        raise InputError(p, "architecture", allowed=f"missing; expected the output of sizer size --json, which names "
                         f"the layout it sized (this one is {architecture.name})", has_value=False)
    if not isinstance(sized_for, str):
        raise InputError(p, "architecture", sized_for, f"the name of the layout the design was sized for, a string "
                         f"(this one is {architecture.name})")
    if sized_for != architecture.name:
        if not other_layout:
            raise InputError(p, "architecture", sized_for, f"the design was sized for {sized_for}, not for "
                             f"{architecture.name} ({architecture.source}); to apply it anyway (its variables must "
                             f"be {architecture.name}'s exactly) pass --design-from-other-layout")
        given = {k for k in design if not k.endswith("_inner_radius_m")}
        if given != set(variables):
            extra, lacking = sorted(given - set(variables)), sorted(set(variables) - given)
            parts = ([f"{sized_for}'s has {', '.join(extra)}"] if extra else []) + (
                [f"it lacks {', '.join(lacking)}"] if lacking else [])
            raise InputError(p, "design", allowed=f"sized for {sized_for}: its variables are not "
                             f"{architecture.name}'s ({'; '.join(parts)}); a design applies to another layout only "
                             "when the variables match exactly", has_value=False)
    for k in design:
        if k not in variables and k not in bores:
            raise InputError(p, f"design.{k}", allowed=f"not a design variable of {architecture.name}; its "
                             f"variables are: {', '.join(variables)}", has_value=False)
    checked = {}
    with collecting_warnings() as found:
        for k, v in design.items():
            var = variables.get(k)
            damping = var is not None and var.kind == "damping"
            spec = Field(unit=var.unit if var else "m", positive=not damping and var is not None,
                         nonnegative=damping or var is None, quantity=design_quantity(k) if var else "bore")
            checked[k] = check_value(p, f"design.{k}", v, spec)
    layout = architecture.design("fe")
    for seg in architecture.rotor.segments:
        outer_key, wall_key, bore_key = (f"{seg.name}_outer_radius_m", f"{seg.name}_wall_m",
                                         f"{seg.name}_inner_radius_m")
        outer, wall = checked.get(outer_key, layout[outer_key]), checked.get(wall_key, layout[wall_key])
        if wall > outer:
            key = wall_key if wall_key in checked else outer_key
            other = outer_key if key == wall_key else wall_key
            raise InputError(p, f"design.{key}", checked[key], f"the wall can be at most the outer radius "
                             f"(design.{other} = {checked.get(other, layout[other]):g}; equal: a solid shaft)")
        if bore_key in checked and abs(checked[bore_key] - (outer - wall)) > 1e-9 * outer:
            raise InputError(p, f"design.{bore_key}", checked[bore_key], f"the outer radius less the wall, "
                             f"{outer - wall:g}, as sizer size writes it (the file's radii do not agree)")
    lacking = [k for k in variables if k not in checked]
    if lacking:       # a reduced-model result has no dampers, for one
        found.append(InputWarning(p, "design", allowed=f"gives no {', '.join(lacking)}: the layout's "
                                  f"{'value is' if len(lacking) == 1 else 'values are'} used (--no-warnings hides "
                                  "this)", has_value=False))
    WARNINGS.note(found)
    return {k: v for k, v in checked.items() if k in variables}
