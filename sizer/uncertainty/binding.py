"""An uncertainty file's keys checked against a layout and a constraint set (:func:`bind`): the
key must exist there, be a real number, and every sample the distribution can give must be a
value the key allows (a normal stiffness needs a truncation above 0, or lognormal)."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._schema import Field, PatternTable, Table, TableList, typical_warning
from ..architecture import _top_schema
from ..constraints import SCHEMA as CONSTRAINT_SCHEMA
from ..errors import InputError
from ..inputs.coupled import casing_sample_key_allowed
from .spec_file import UncertainInput, UncertaintySpec, is_number, quoted_key

#: layout keys that cannot be uncertain, and why
FIXED_LAYOUT_KEYS = {
    "rotor.operating_speed_rad_s": "the FBO speed is redline N1, a defined value (every sample runs at it)",
    "rotor.idle_speed_rad_s": "ground idle is a defined operating point, not an uncertain input",
    "rotor.windmill_speed_rad_s": "the run-down end belongs to the transient simulation, which sizer "
                                  "uncertainty does not run",
}

#: constraint keys that may be uncertain -> the solve-time parameter they set
_CONSTRAINT_PARAMS = (
    (re.compile(r"^limits\.windmill\.(\w+)$"), "windmill.{0}"),
    (re.compile(r"^limits\.(\w+)$"), "{0}"),
    (re.compile(r"^strength\.(\w+)$"), "{0}"),
    (re.compile(r"^critical_speed\.(max_fraction_of_redline|windmill_separation|min_damping_ratio)$"), "{0}"),
    (re.compile(r"^transient\.limits\.(\w+)$"), "transient.{0}"),
)

_INDEX = re.compile(r"^([a-z_][a-z0-9_]*)\[(\d+)\]$")


def split_key(key: str) -> list:
    """``rotor.segment[1].length_m`` -> ["rotor", "segment", 1, "length_m"]."""
    out = []
    for part in key.split("."):
        m = _INDEX.match(part)
        if m:
            out += [m.group(1), int(m.group(2))]
        else:
            out.append(part)
    return out


def tree_get(tree, parts):
    node = tree
    for p in parts:
        if isinstance(p, int):
            if not isinstance(node, list) or p >= len(node):
                return None
        elif not isinstance(node, dict) or p not in node:
            return None
        node = node[p]
    return node


def tree_set(tree, parts, value):
    node = tree
    for p in parts[:-1]:
        node = node[p]
    node[parts[-1]] = value


def _schema_field(schema, parts):
    node: Any = schema
    for p in parts:
        if isinstance(p, int):
            if not isinstance(node, TableList):
                return None
            node = node.fields
            continue
        if isinstance(node, PatternTable):
            if p in node.fields:
                node = node.fields[p]
                continue
            node = next((spec for rx, spec, _ in node.patterns if rx.match(p)), None)
            if node is None:
                return None
            continue
        if isinstance(node, (Table, TableList)):
            node = node.fields
        if not isinstance(node, dict) or p not in node:
            return None
        node = node[p]
    return node


@dataclass(frozen=True)
class BoundInput:
    """An uncertain input checked against a layout and a constraint set.

    target : "layout" (a key of the layout tree) or "constraints" (a solve-time limit)
    nominal : its value in the layout / the set [SI]
    parts : the key split into tree indices (layout) ; param : the solve-time parameter (constraints)
    """

    input: UncertainInput
    target: str
    nominal: float
    unit: str
    parts: tuple = ()
    param: str = ""

    @property
    def key(self) -> str:
        return self.input.key

    def values(self, u) -> np.ndarray:
        """Samples of the input [SI] from uniform variates u."""
        x = self.input.distribution.ppf(u)
        return self.nominal * x if self.input.relative else x


@dataclass(frozen=True)
class BoundSpec:
    spec: UncertaintySpec
    inputs: tuple
    #: absolute distributions centred outside their key's typical range (InputWarning)
    warnings: tuple = ()

    @property
    def keys(self) -> list:
        return [b.key for b in self.inputs]

    @property
    def correlation(self):
        return self.spec.correlation


def _check_support(source, b: BoundInput, spec_field: Field):
    inp = b.input
    lo, hi = inp.distribution.support()
    if inp.relative:
        lo, hi = sorted((lo * b.nominal, hi * b.nominal))
    where = f"inputs.{quoted_key(inp.key)}"
    what = spec_field.allowed()
    problem = None
    if spec_field.positive and not lo > 0:
        problem = "> 0"
    elif spec_field.nonnegative and not lo >= 0:
        problem = ">= 0"
    elif spec_field.minimum is not None and not lo >= spec_field.minimum:
        problem = f">= {spec_field.minimum:g}"
    elif spec_field.maximum is not None and not (hi < spec_field.maximum if spec_field.exclusive_maximum
                                                 else hi <= spec_field.maximum):
        problem = f"{'<' if spec_field.exclusive_maximum else '<='} {spec_field.maximum:g}"
    if problem:
        hint = ("; truncate it (truncate = [low, high]) or use lognormal" if math.isinf(lo) or math.isinf(hi)
                else "; narrow the distribution or its truncation")
        raise InputError(source, where, inp.describe(), f"samples can reach [{lo:.6g}, {hi:.6g}] but {inp.key} "
                         f"must be {problem} ({what}){hint}")


def _check_structure_key(src, where, parts, architecture):
    """A ``structure.`` key varies the coupled engine's casing: only the fields a batch sets there."""
    if not getattr(architecture, "coupled", False):
        raise InputError(src, where, allowed="belongs to the engine around the rotor, which this study does not "
                         "model (the layout stands on rigid ground)", has_value=False)
    if not casing_sample_key_allowed(parts[1:]):
        raise InputError(src, where, allowed="is not one of the structure's keys a study can vary: "
                         "structure.casing.mass_kg, structure.casing.transverse_inertia_kg_m2, "
                         "structure.mount.<name>.stiffness_N_per_m or .damping_Ns_per_m, structure.pylon.mass_kg, "
                         ".stiffness_N_per_m or .damping_Ns_per_m (isotropic)", has_value=False)


def bind(spec: UncertaintySpec, architecture, constraints, layout=None) -> BoundSpec:
    """Check every uncertain key against the layout and the constraint set (InputError, exit 2).

    architecture : the layout with the evaluated design written in (its values are the nominal
        ones); layout : the layout as its file gives it, when a design differs from it: a key the
        design changed must then have a relative spread (an absolute one would ignore the design)
    """
    layout_schema = _top_schema(architecture.fan_method, architecture.form)
    out, warnings = [], []
    src = spec.source
    for inp in spec.inputs:
        key = inp.key
        where = f"inputs.{quoted_key(key)}"
        parts = split_key(key)
        root = parts[0]
        if root in CONSTRAINT_SCHEMA:
            param = None
            for rx, fmt in _CONSTRAINT_PARAMS:
                m = rx.match(key)
                if m:
                    param = fmt.format(m.group(1))
                    break
            spec_field = _schema_field(CONSTRAINT_SCHEMA, parts)
            if param is None or not isinstance(spec_field, Field) or spec_field.kind != "float":
                raise InputError(src, where, allowed="not a numeric limit that can be uncertain; uncertain "
                                 "constraint keys are limits.*, limits.windmill.*, strength.*, transient.limits.*, "
                                 "critical_speed.max_fraction_of_redline, critical_speed.windmill_separation and "
                                 "critical_speed.min_damping_ratio", has_value=False)
            nominal = tree_get(constraints.data, parts)
            if nominal is None:
                raise InputError(src, where, allowed=f"the constraint set '{constraints.name}' has no {key} "
                                 f"({constraints.source}): only a limit the set checks can be uncertain",
                                 has_value=False)
            b = BoundInput(inp, "constraints", float(nominal), spec_field.unit, tuple(parts), param)
        else:
            if key in FIXED_LAYOUT_KEYS:
                raise InputError(src, where, allowed=f"cannot be uncertain: {FIXED_LAYOUT_KEYS[key]}",
                                 has_value=False)
            spec_field = _schema_field(layout_schema, parts)
            nominal = tree_get(architecture.data, parts)
            if spec_field is None or nominal is None:
                raise InputError(src, where, allowed=f"not a key of the layout {architecture.name} "
                                 f"({architecture.source}) nor of a constraint file; give a numeric key as "
                                 "for --set, e.g. fan.hub_mass_kg, bearings.front_stiffness_N_per_m, "
                                 "shaft.a.youngs_modulus_Pa, rotor.segment[0].length_m, limits.bearing_front_N",
                                 has_value=False)
            if not isinstance(spec_field, Field) or spec_field.kind != "float" or not is_number(nominal):
                kind = getattr(spec_field, "kind", "a table")
                raise InputError(src, where, allowed=f"is {'a whole number' if kind == 'int' else kind}; only "
                                 "real-valued keys can be uncertain", has_value=False)
            if parts[0] == "structure":
                _check_structure_key(src, where, parts, architecture)
            b = BoundInput(inp, "layout", float(nominal), spec_field.unit, tuple(parts))
            if layout is not None and not inp.relative:
                original = tree_get(layout.data, parts)
                if original is not None and float(original) != float(nominal):
                    raise InputError(src, where, inp.describe(), f"the design sets {key} to {float(nominal):.6g} "
                                     f"(the layout: {float(original):.6g}); a key the design changes needs a spread "
                                     "relative to the design (relative = true)")
        _check_support(src, b, spec_field)
        out.append(b)
        if not inp.relative and spec_field.quantity is not None:     # a relative one follows its nominal
            warning = typical_warning(src, where, inp.distribution.centre, spec_field.quantity)
            if warning is not None:
                warning.has_value = False
                warning.allowed = f"{inp.describe()} is centred at {warning.allowed}"
                warnings.append(warning)
    keys = [b.key for b in out]
    if len(set(keys)) != len(keys):
        raise InputError(src, "inputs", allowed="each key once", has_value=False)
    return BoundSpec(spec, tuple(out), tuple(warnings))
